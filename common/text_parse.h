#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace idvo {

// One line of a text file, with its 1-based number (for error messages).
struct TextLine {
  int number = 0;
  std::string_view text;
};

// FNV-1a 64 of bytes, incrementally: Fnv1a64(Fnv1a64(kFnv1a64Basis, a), b) hashes a + b.
inline constexpr uint64_t kFnv1a64Basis = 14695981039346656037ULL;
inline uint64_t Fnv1a64(uint64_t hash, std::string_view bytes) {
  for (unsigned char c : bytes) {
    hash ^= c;
    hash *= 1099511628211ULL;
  }
  return hash;
}

// Iterates over the lines of a text buffer; accepts `\n` and `\r\n` endings.
class LineReader {
 public:
  explicit LineReader(std::string_view content) : content_(content) {}
  // Returns false at the end of the buffer.
  bool Next(TextLine* line);

 private:
  std::string_view content_;
  size_t pos_ = 0;
  int number_ = 0;
};

// The byte offset of the first byte of `text` that is not part of a well-formed UTF-8
// sequence (RFC 3629: no overlong forms, no surrogates, nothing above U+10FFFF), or npos.
size_t FirstInvalidUtf8(std::string_view text);

// `text` with every byte that FirstInvalidUtf8 would name replaced by U+FFFD (what a JSON
// value may then hold: names and strings read from a corrupted binary file).
std::string ReplaceInvalidUtf8(std::string_view text);

// True for lines that carry no data: empty, only whitespace, or a `#` comment.
bool IsBlankOrComment(std::string_view line);

// Splits a line into fields separated by any run of spaces, tabs or commas (the separators
// TUM files use; KITTI files use single spaces).
void SplitFields(std::string_view line, std::vector<std::string_view>* fields);

// Strict number parsing: the whole token must be a finite decimal number (a leading `+` is
// allowed, `nan` and `inf` are not). Returns false instead of throwing.
bool TryParseDouble(std::string_view token, double* value);
bool TryParseInt64(std::string_view token, int64_t* value);

// As above, but throws InputError `path:line: <what>: expected a finite number, found "tok"`.
double ParseDouble(std::string_view token, const std::string& path, int line,
                   const std::string& what);
int64_t ParseInt64(std::string_view token, const std::string& path, int line,
                   const std::string& what);

// The frame number a file is named after (KITTI: 0000000042.png, 000042.txt): its stem, digits
// only, that fits int64. Throws InputError naming the file otherwise (23 digits overflowed).
int64_t FrameNumberOf(const std::string& path);

// Reads a file of one time in seconds per line (KITTI `times.txt`), strictly increasing; blank
// and `#` lines are skipped. Throws InputError naming the file and line.
std::vector<double> ReadTimesFile(const std::string& path);

// Splits `a,b,c` (flag values such as `--sequences 09,10`); empty items are dropped.
std::vector<std::string> SplitList(std::string_view text, char separator = ',');

// CSV fields: the shortest decimal that reads back as exactly `v` (std::to_chars); an
// undefined (non-finite) value is an empty field. `separator` follows the field.
void AppendCsv(std::string* out, double v, char separator);
void AppendCsv(std::string* out, int64_t v, char separator);
void AppendCsv(std::string* out, size_t v, char separator);

// `printf("%.*g")` into a std::string; used for human-readable tables.
std::string FormatNumber(double value, int significant_digits = 5);

}  // namespace idvo
