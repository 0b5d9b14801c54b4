#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace idvo::ingest {

// A KITTI "key: values" text file (calib_cam_to_cam.txt, calib_velo_to_cam.txt,
// calib_imu_to_velo.txt, the odometry calib.txt): one `key: v1 v2 ...` per line.
struct KeyValueEntry {
  std::string key;
  std::string value;  // the text after "key: ", trimmed
  int line = 0;       // 1-based line number, for error messages
};

struct KeyValueFile {
  std::string path;
  std::vector<KeyValueEntry> entries;  // in file order

  // The entry for `key`, or nullptr.
  const KeyValueEntry* Find(const std::string& key) const;
  // The numbers of `key`; throws InputError `path: missing key "P_rect_02" (expected 12
  // numbers)` or `path:line: P_rect_02: expected 12 numbers, found 11` (or a bad number).
  std::vector<double> Numbers(const std::string& key, size_t expected_count) const;
  // The text of `key` (for calib_time); throws InputError when missing.
  const std::string& Text(const std::string& key) const;
};

// Parses `content` (read from `path`). Throws InputError for a non-empty line without
// "key:" or a key given twice.
KeyValueFile ParseKeyValueFile(std::string_view content, const std::string& path);
KeyValueFile ReadKeyValueFile(const std::string& path);

// Writes `key: v1 v2 ...` with numbers in KITTI's `%e` form (1.234567e+00) by default (the
// odometry calib.txt uses "%.12e"), one line, `\n`.
std::string FormatKeyValueLine(const std::string& key, const std::vector<double>& values,
                               const char* number_format = "%e");

}  // namespace idvo::ingest
