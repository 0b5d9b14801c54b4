#include "common/progress.h"

#include "common/log.h"

#include <cstdio>
#include <unistd.h>

namespace idvo {

Progress::Progress(std::string label, size_t total, std::string unit)
    : label_(std::move(label)), unit_(std::move(unit)), total_(total), tty_(::isatty(2) != 0) {
  start_ = last_draw_ = std::chrono::steady_clock::now();
}

Progress::~Progress() { Finish(); }

void Progress::Advance(size_t count) {
  done_ += count;
  if (GetLogLevel() == LogLevel::kQuiet) return;
  const auto now = std::chrono::steady_clock::now();
  if (tty_) {
    if (now - last_draw_ > std::chrono::milliseconds(200) || done_ == total_) Draw(false);
  } else {
    const int decile = total_ == 0 ? 10 : static_cast<int>(10 * done_ / total_);
    if (decile != last_decile_) {
      last_decile_ = decile;
      Draw(true);
    }
  }
}

void Progress::Finish() {
  if (finished_) return;
  finished_ = true;
  if (GetLogLevel() == LogLevel::kQuiet) return;
  if (tty_) {
    Draw(false);
    std::fputc('\n', stderr);
  }
}

void Progress::Draw(bool final_line) {
  last_draw_ = std::chrono::steady_clock::now();
  const double elapsed = std::chrono::duration<double>(last_draw_ - start_).count();
  const double rate = elapsed > 0 ? static_cast<double>(done_) / elapsed : 0.0;
  const double eta = rate > 0 ? static_cast<double>(total_ - done_) / rate : 0.0;
  const int width = 24;
  const int filled = total_ == 0 ? width : static_cast<int>(width * done_ / total_);
  std::string bar(static_cast<size_t>(filled), '#');
  bar.resize(width, ' ');
  std::fprintf(stderr, "%sidvo: %s [%s] %3d%% %zu/%zu %s, %.1f/s, ETA %.0f s%s", tty_ ? "\r" : "",
               label_.c_str(), bar.c_str(),
               total_ == 0 ? 100 : static_cast<int>(100 * done_ / total_), done_, total_,
               unit_.c_str(), rate, eta, final_line ? "\n" : "");
  std::fflush(stderr);
}

}  // namespace idvo
