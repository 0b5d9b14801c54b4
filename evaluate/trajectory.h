#pragma once

#include "common/enum_names.h"
#include "common/geometry.h"

#include <cstdint>
#include <string>
#include <vector>

namespace idvo::evaluate {

// File formats of trajectories (protocols §1).
IDVO_ENUM(TrajectoryFormat, (kAuto, "auto"),  // detect from content (and from a folder: snippets)
          (kKitti, "kitti"),  // 12 numbers a line, row-major 3x4 [R|t], line i = frame i
          (kKittiIndexed,
           "kitti13"),    // 13 numbers: frame index, then the 12; frames may be missing
          (kTum, "tum"),  // timestamp tx ty tz qx qy qz qw; `#` comments; spaces, tabs or commas
          (kSnippets, "snippets")  // SfMLearner: a folder of TUM files %06d.txt, one per window
);
IDVO_ENUM_ALIASES(TrajectoryFormat, (kKitti, "kitti12"), (kSnippets, "sfmlearner"));

// Inverse of FormatName; also accepts "kitti12". Throws InputError on unknown names.
TrajectoryFormat ParseFormatName(const std::string& name);

// A full trajectory as read from one file.
struct Trajectory {
  std::vector<Pose> world_from_cam;  // pose i, as read (see common/geometry.h)
  std::vector<int64_t> frame_ids;    // frame of pose i: line order for KITTI 12 and TUM,
                                     // the first column for KITTI 13
  std::vector<double> timestamps_s;  // TUM stamps, or times.txt when attached; else empty
  TrajectoryFormat format = TrajectoryFormat::kKitti;
  std::string path;

  size_t size() const { return world_from_cam.size(); }
};

// One SfMLearner snippet: consecutive frames, poses expressed in the snippet's first frame.
struct Snippet {
  int64_t first_frame = 0;           // from the file name %06d.txt
  std::vector<double> timestamps_s;  // first column of the TUM lines
  std::vector<Pose> first_from_cam;  // pose of each frame in the snippet's first frame
  std::string path;
};

struct SnippetSet {
  std::vector<Snippet> snippets;  // sorted by first_frame
  std::string path;               // the folder
};

}  // namespace idvo::evaluate
