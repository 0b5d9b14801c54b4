#pragma once

#include "common/pose_text.h"
#include "evaluate/trajectory.h"

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace idvo::evaluate {

// Detects the format of `path`: a folder is a snippet folder; a file is classified by the
// column count of its first data line (12 KITTI, 13 KITTI with index, 8 TUM). Throws
// InputError naming the file and line when no format fits.
TrajectoryFormat DetectFormat(const std::string& path);

// Reads a full trajectory (not a snippet folder). Every data line must have the format's
// column count and finite numbers, every rotation must be orthonormal to 1e-3 with
// determinant > 0, KITTI-13 indices and TUM stamps must increase strictly. Any violation
// throws InputError `path:line: what was expected`.
Trajectory ReadTrajectory(const std::string& path,
                          TrajectoryFormat format = TrajectoryFormat::kAuto);
// The same, with the FNV-1a 64 of the file's bytes in `*fnv1a64` (read once for both).
Trajectory ReadTrajectory(const std::string& path, TrajectoryFormat format, uint64_t* fnv1a64);

// The checks ReadTrajectory makes, for a trajectory built in memory: at least one pose, as many
// frame ids (and stamps, when any) as poses, every pose finite with a last row 0 0 0 1 and a
// rotation CheckRotation accepts, frame ids >= 0 and stamps strictly increasing, and a format
// of kKitti, kKittiIndexed or kTum (with stamps). Throws InputError naming `t.path` and the
// pose ("pose 12: ...").
void CheckTrajectory(const Trajectory& t);

// Reads an SfMLearner snippet folder: every `<digits>.txt` file is one snippet in TUM format.
SnippetSet ReadSnippetFolder(const std::string& folder);

// Reads a KITTI `times.txt` (one time in seconds per line), strictly increasing.
std::vector<double> ReadTimes(const std::string& path);

// Serialises a trajectory as KITTI 12 columns (or 13 with `with_index`), `%.9e` numbers,
// or as TUM lines (needs timestamps). Used by tests and by later stages' writers.
std::string FormatKitti(const Trajectory& trajectory, bool with_index = false);
std::string FormatTum(const Trajectory& trajectory);

}  // namespace idvo::evaluate
