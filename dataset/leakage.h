#pragma once

#include <cstdint>
#include <map>
#include <set>
#include <string>
#include <vector>

namespace idvo::dataset {

// The leakage guard: does a training store hold frames of what a model is evaluated on? KITTI
// odometry sequences 00-10 were cut from KITTI raw drives (the devkit's mapping, in
// ../shared/data/kitti/splits/odometry_to_raw.txt), so a store of raw drives can contain an
// odometry test sequence without naming it. The split files are read at run time from a path
// the user gives.
//
// Drive names are compared without KITTI's "_sync"/"_extract" suffix (2011_09_26_drive_0002),
// sequence names as two digits ("9" is "09").

// Raw frames `first`..`last` (inclusive) of a raw drive.
struct RawRange {
  std::string drive;  // 2011_09_30_drive_0033
  int64_t first = 0;
  int64_t last = 0;
};

struct OdometryToRaw {
  std::map<std::string, RawRange> sequences;  // "09" -> its raw drive and frames
  std::string path;                           // the file read ("" when built by hand)
};

// Reads odometry_to_raw.txt: lines `NN YYYY_MM_DD_drive_NNNN first last`, `#` comments and
// blank lines skipped. Throws InputError `path:line: ...` on a malformed line, a repeated
// sequence or first > last, and `path: ...` when it lists no sequence.
OdometryToRaw ReadOdometryToRaw(const std::string& path);

// Reads a list of raw drives: one drive name per line (test_scenes_eigen.txt), or one image
// path per line whose folders name the drive (test_files_eigen.txt:
// 2011_09_26/2011_09_26_drive_0002_sync/image_02/data/0000000069.png; only the first field of
// a line counts, so monodepth-style "path frame side" lists work too). Returns the drive names
// without suffix. Throws InputError `path:line: ...` on a line that names no drive.
std::set<std::string> ReadDriveList(const std::string& path);

// The frames of a store, by source.
struct StoreFrames {
  std::string path;
  std::map<std::string, std::vector<int64_t>> raw;       // raw drive -> sorted unique frame ids
  std::map<std::string, std::vector<int64_t>> odometry;  // sequence -> sorted unique frame ids
};

// Reads the shots' kind, drive and frame_ids of a training store (dataset/store.h; frames are
// not read). Throws InputError when the file is no store or a shot has an unknown kind.
StoreFrames ReadStoreFrames(const std::string& store_path);

// Store frames that fall inside what is evaluated.
struct Overlap {
  std::string evaluated;  // "odometry sequence 09" | "Eigen test drive 2011_09_26_drive_0002"
  std::string source;     // "raw drive 2011_09_30_drive_0033 frames 0-1590" |
                          // "odometry sequence 09" |
                          // "odometry sequence 04 (raw drive 2011_09_30_drive_0016 frames 0-270)"
  size_t frames = 0;      // distinct frame numbers of the store inside (cameras 2 and 3 count once)
  // The first and last of them: raw frame numbers when the source names a raw drive (for an
  // odometry shot in depth evaluation: mapped, raw = range first + odometry frame id), the
  // sequence's own numbers for an odometry shot in odometry evaluation.
  int64_t first = 0;
  int64_t last = 0;
};

// Odometry evaluation of `sequences`: for each sequence (in the given order), the store's raw
// frames of its drive within [first, last] of `map` (sequences `map` does not list, such as
// 11-21, have no raw part), then the store's odometry shots of the same sequence (all frames).
std::vector<Overlap> OdometryOverlaps(const StoreFrames& store, const OdometryToRaw& map,
                                      const std::vector<std::string>& sequences);

// Depth evaluation on `test_drives` (raw drive names, suffix optional): for each drive in name
// order, the store's raw frames of it, then the store's odometry shots whose sequence `map`
// says was cut from it (frames mapped raw = first + odometry frame id, counted when inside
// [first, last]). With an empty `map` odometry shots are not checked.
std::vector<Overlap> DepthOverlaps(const StoreFrames& store,
                                   const std::set<std::string>& test_drives,
                                   const OdometryToRaw& map);

// One overlap as DescribeOverlaps lists it: "odometry sequence 09 (raw drive
// 2011_09_30_drive_0033 frames 0-1590: 412 frames, 120-531)".
std::string DescribeOverlap(const Overlap& overlap);

// One line for an error or a warning, "" when `overlaps` is empty: "training store S contains
// frames of what it is evaluated on: odometry sequence 09 (raw drive 2011_09_30_drive_0033
// frames 0-1590: 412 frames, 120-531); ... (pass --allow-overlap to evaluate anyway, flagged)".
std::string DescribeOverlaps(const std::string& store_path, const std::vector<Overlap>& overlaps);

// The drive name without KITTI's "_sync" or "_extract" suffix.
std::string DriveWithoutSuffix(const std::string& drive);

}  // namespace idvo::dataset
