#pragma once

#include <chrono>
#include <cstddef>
#include <string>

namespace idvo {

// A progress line on stderr for long runs: `label [#####     ] 45% 90/200 frames, 12.3/s,
// ETA 9 s`. Redrawn in place at most 5 times a second on a terminal, printed every 10 %
// otherwise (logs stay short); silent with --quiet.
class Progress {
 public:
  Progress(std::string label, size_t total, std::string unit = "frames");
  ~Progress();
  void Advance(size_t count = 1);
  void Finish();

 private:
  void Draw(bool final_line);

  std::string label_;
  std::string unit_;
  size_t total_ = 0;
  size_t done_ = 0;
  bool tty_ = false;
  bool finished_ = false;
  int last_decile_ = -1;
  std::chrono::steady_clock::time_point start_;
  std::chrono::steady_clock::time_point last_draw_;
};

}  // namespace idvo
