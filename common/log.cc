#include "common/log.h"

#include <atomic>
#include <cstdio>
#include <mutex>
#include <utility>

namespace idvo {
namespace {
std::atomic<int> g_level{static_cast<int>(LogLevel::kInfo)};
std::mutex g_sink_mutex;
LogSink g_sink;  // guarded by g_sink_mutex

void Emit(const char* tag, const std::string& message, bool warning = false) {
  {
    std::lock_guard<std::mutex> lock(g_sink_mutex);
    if (g_sink) return g_sink(warning, message);
  }
  std::fprintf(stderr, "idvo: %s%s\n", tag, message.c_str());
}
}  // namespace

void SetLogSink(LogSink sink) {
  std::lock_guard<std::mutex> lock(g_sink_mutex);
  g_sink = std::move(sink);
}

void SetLogLevel(LogLevel level) { g_level = static_cast<int>(level); }
LogLevel GetLogLevel() { return static_cast<LogLevel>(g_level.load()); }

void LogInfo(const std::string& message) {
  if (g_level >= static_cast<int>(LogLevel::kInfo)) Emit("", message);
}
void LogDebug(const std::string& message) {
  if (g_level >= static_cast<int>(LogLevel::kDebug)) Emit("debug: ", message);
}
void LogWarning(const std::string& message) { Emit("warning: ", message, true); }

}  // namespace idvo
