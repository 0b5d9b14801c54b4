#pragma once

#include <stdexcept>
#include <string>

namespace idvo {

// An error in user input: a path, a file's content, a flag value. Its message is one line,
// `path:line: what was found, what was expected` (compiler style, so editors can jump to it),
// or `path: ...` when no single line is at fault. `main` turns it into that line on stderr
// and a non-zero exit. Programmer errors are assertions, never InputError.
class InputError : public std::runtime_error {
 public:
  // `line` is 1-based; 0 means the file as a whole.
  InputError(const std::string& path, int line, const std::string& message);
  // An error that belongs to no file (for example two flags that contradict each other).
  explicit InputError(const std::string& message);

  const std::string& path() const { return path_; }
  int line() const { return line_; }

 private:
  std::string path_;
  int line_ = 0;
};

// `message` as one printable line of at most about `max_bytes`: control bytes (a newline, an
// escape sequence, the bytes of a binary file echoed in a message) become \xNN, and a longer
// message keeps its start and its end around "... (N bytes left out) ...". For every error a
// command prints.
std::string PrintableLine(const std::string& message, size_t max_bytes = 2000);

}  // namespace idvo
