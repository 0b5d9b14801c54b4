#include "common/text_parse.h"

#include "common/error.h"
#include "common/file_io.h"

#include <charconv>
#include <cmath>
#include <cstdio>

namespace idvo {

bool LineReader::Next(TextLine* line) {
  if (pos_ >= content_.size()) return false;
  size_t end = content_.find('\n', pos_);
  if (end == std::string_view::npos) end = content_.size();
  std::string_view text = content_.substr(pos_, end - pos_);
  if (!text.empty() && text.back() == '\r') text.remove_suffix(1);
  pos_ = end + 1;
  line->number = ++number_;
  line->text = text;
  return true;
}

size_t FirstInvalidUtf8(std::string_view text) {
  const auto byte = [&](size_t i) { return static_cast<unsigned char>(text[i]); };
  for (size_t i = 0; i < text.size();) {
    const unsigned char c = byte(i);
    size_t length = 0;
    unsigned char low = 0x80, high = 0xBF;  // the allowed range of the second byte
    if (c < 0x80) {
      ++i;
      continue;
    } else if (c >= 0xC2 && c <= 0xDF) {
      length = 2;
    } else if (c >= 0xE0 && c <= 0xEF) {
      length = 3;
      if (c == 0xE0) low = 0xA0;   // no overlong forms
      if (c == 0xED) high = 0x9F;  // no surrogates
    } else if (c >= 0xF0 && c <= 0xF4) {
      length = 4;
      if (c == 0xF0) low = 0x90;
      if (c == 0xF4) high = 0x8F;  // nothing above U+10FFFF
    } else {
      return i;
    }
    if (i + length > text.size() || byte(i + 1) < low || byte(i + 1) > high) return i;
    for (size_t k = 2; k < length; ++k)
      if ((byte(i + k) & 0xC0) != 0x80) return i;
    i += length;
  }
  return std::string_view::npos;
}

std::string ReplaceInvalidUtf8(std::string_view text) {
  std::string out;
  for (;;) {
    const size_t bad = FirstInvalidUtf8(text);
    if (bad == std::string_view::npos) break;
    out.append(text.substr(0, bad));
    out.append("\xEF\xBF\xBD");  // U+FFFD
    text.remove_prefix(bad + 1);
  }
  out.append(text);
  return out;
}

bool IsBlankOrComment(std::string_view line) {
  for (char c : line) {
    if (c == '#') return true;
    if (c != ' ' && c != '\t' && c != '\r') return false;
  }
  return true;
}

void SplitFields(std::string_view line, std::vector<std::string_view>* fields) {
  fields->clear();
  size_t i = 0;
  const size_t n = line.size();
  auto is_separator = [](char c) { return c == ' ' || c == '\t' || c == ',' || c == '\r'; };
  while (i < n) {
    while (i < n && is_separator(line[i])) ++i;
    if (i >= n) break;
    size_t start = i;
    while (i < n && !is_separator(line[i])) ++i;
    fields->push_back(line.substr(start, i - start));
  }
}

bool TryParseDouble(std::string_view token, double* value) {
  if (!token.empty() && token.front() == '+') token.remove_prefix(1);
  if (token.empty()) return false;
  const char* first = token.data();
  const char* last = first + token.size();
  auto [ptr, ec] = std::from_chars(first, last, *value);
  return ec == std::errc() && ptr == last && std::isfinite(*value);
}

bool TryParseInt64(std::string_view token, int64_t* value) {
  if (!token.empty() && token.front() == '+') token.remove_prefix(1);
  if (token.empty()) return false;
  const char* first = token.data();
  const char* last = first + token.size();
  auto [ptr, ec] = std::from_chars(first, last, *value);
  return ec == std::errc() && ptr == last;
}

int64_t FrameNumberOf(const std::string& path) {
  std::string stem = path.substr(path.find_last_of('/') + 1);
  stem = stem.substr(0, stem.rfind('.'));
  int64_t number = 0;
  const bool digits = !stem.empty() && stem.find_first_not_of("0123456789") == std::string::npos;
  if (!digits || !TryParseInt64(stem, &number)) {
    throw InputError(path, 0,
                     "is not named after a frame number (expected digits that fit 64 bits, "
                     "e.g. 0000000042)");
  }
  return number;
}

double ParseDouble(std::string_view token, const std::string& path, int line,
                   const std::string& what) {
  double value = 0.0;
  if (!TryParseDouble(token, &value)) {
    throw InputError(path, line,
                     what + ": expected a finite number, found \"" + std::string(token) + "\"");
  }
  return value;
}

int64_t ParseInt64(std::string_view token, const std::string& path, int line,
                   const std::string& what) {
  int64_t value = 0;
  if (!TryParseInt64(token, &value)) {
    throw InputError(path, line,
                     what + ": expected an integer, found \"" + std::string(token) + "\"");
  }
  return value;
}

std::vector<std::string> SplitList(std::string_view text, char separator) {
  std::vector<std::string> items;
  size_t start = 0;
  while (start <= text.size()) {
    size_t end = text.find(separator, start);
    if (end == std::string_view::npos) end = text.size();
    std::string_view item = text.substr(start, end - start);
    while (!item.empty() && (item.front() == ' ' || item.front() == '\t')) item.remove_prefix(1);
    while (!item.empty() && (item.back() == ' ' || item.back() == '\t')) item.remove_suffix(1);
    if (!item.empty()) items.emplace_back(item);
    start = end + 1;
  }
  return items;
}

std::string FormatNumber(double value, int significant_digits) {
  if (std::isnan(value)) return "n/a";
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), "%.*g", significant_digits, value);
  return buffer;
}

std::vector<double> ReadTimesFile(const std::string& path) {
  const std::string content = ReadTextFile(path);
  LineReader reader(content);
  TextLine line;
  std::vector<std::string_view> fields;
  std::vector<double> times;
  while (reader.Next(&line)) {
    if (IsBlankOrComment(line.text)) continue;
    SplitFields(line.text, &fields);
    if (fields.size() != 1) {
      throw InputError(path, line.number,
                       "expected one time in seconds per line, found " +
                           std::to_string(fields.size()) + " fields");
    }
    const double t = ParseDouble(fields[0], path, line.number, "time");
    if (!times.empty() && t <= times.back()) {
      throw InputError(path, line.number, "time does not increase");
    }
    times.push_back(t);
  }
  if (times.empty()) throw InputError(path, 0, "contains no times (expected one per line)");
  return times;
}

void AppendCsv(std::string* out, double v, char separator) {
  if (std::isfinite(v)) {
    char buffer[32];
    const auto result = std::to_chars(buffer, buffer + sizeof(buffer), v);
    out->append(buffer, result.ptr);
  }
  out->push_back(separator);
}

void AppendCsv(std::string* out, int64_t v, char separator) {
  char buffer[24];
  const auto result = std::to_chars(buffer, buffer + sizeof(buffer), v);
  out->append(buffer, result.ptr);
  out->push_back(separator);
}

void AppendCsv(std::string* out, size_t v, char separator) {
  AppendCsv(out, static_cast<int64_t>(v), separator);
}

}  // namespace idvo
