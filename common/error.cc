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

std::string PrintableLine(const std::string& message, size_t max_bytes) {
  std::string text = message;
  if (text.size() > max_bytes) {
    const size_t head = max_bytes * 3 / 4, tail = max_bytes / 4;
    text = text.substr(0, head) + " ... (" + std::to_string(text.size() - head - tail) +
           " bytes left out) ... " + text.substr(text.size() - tail);
  }
  std::string out;
  out.reserve(text.size());
  static const char* const kHex = "0123456789abcdef";
  for (const char c : text) {
    const auto byte = static_cast<unsigned char>(c);
    if (byte < 0x20 || byte == 0x7f) {
      out += "\\x";
      out += kHex[byte >> 4];
      out += kHex[byte & 15];
    } else {
      out += c;
    }
  }
  return out;
}

}  // namespace idvo
