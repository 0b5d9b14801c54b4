#include "common/log.h"

#include <atomic>
#include <cstdio>

namespace idvo {
namespace {
std::atomic<int> g_level{static_cast<int>(LogLevel::kInfo)};

void Emit(const char* tag, const std::string& message) {
  std::fprintf(stderr, "idvo: %s%s\n", tag, message.c_str());
}
}  // namespace

void SetLogLevel(LogLevel level) { g_level = static_cast<int>(level); }
LogLevel GetLogLevel() { return static_cast<LogLevel>(g_level.load()); }

void LogInfo(const std::string& message) {
  if (g_level >= static_cast<int>(LogLevel::kInfo)) Emit("", message);
}
void LogDebug(const std::string& message) {
  if (g_level >= static_cast<int>(LogLevel::kDebug)) Emit("debug: ", message);
}
void LogWarning(const std::string& message) { Emit("warning: ", message); }

}  // namespace idvo
