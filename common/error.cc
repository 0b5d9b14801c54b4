#include "common/error.h"

namespace idvo {
namespace {

std::string FormatMessage(const std::string& path, int line, const std::string& message) {
  std::string out = path;
  if (line > 0) out += ":" + std::to_string(line);
  out += ": ";
  out += message;
  // One line, always: a stray newline in a message would split the error.
  for (char& c : out) {
    if (c == '\n' || c == '\r') c = ' ';
  }
  return out;
}

}  // namespace

InputError::InputError(const std::string& path, int line, const std::string& message)
    : std::runtime_error(FormatMessage(path, line, message)), path_(path), line_(line) {}

InputError::InputError(const std::string& message) : std::runtime_error(message) {}

}  // namespace idvo
