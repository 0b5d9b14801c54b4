#pragma once

#include <functional>
#include <string>

namespace idvo {

enum class LogLevel { kQuiet = 0, kInfo = 1, kDebug = 2 };

// Process-wide verbosity, set once by the CLI (`--quiet`, `--verbose`).
void SetLogLevel(LogLevel level);
LogLevel GetLogLevel();

// Messages go to stderr prefixed with `idvo: ` so that stdout stays clean for tables.
void LogInfo(const std::string& message);
void LogDebug(const std::string& message);
// Warnings are printed even with --quiet: they flag a result the user must know about.
void LogWarning(const std::string& message);

// Where messages go instead of stderr (a front end that is not a terminal: the Python module
// turns warnings into Python warnings). Called from any thread, with the message without the
// `idvo: ` prefix and with `warning` true for LogWarning. An empty function restores stderr.
using LogSink = std::function<void(bool warning, const std::string& message)>;
void SetLogSink(LogSink sink);

}  // namespace idvo
