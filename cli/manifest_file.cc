#include "cli/manifest_file.h"

#include "common/error.h"
#include "common/file_io.h"
#include "common/text_parse.h"

#include <nlohmann/json.hpp>
#include <toml.hpp>

#include <algorithm>
#include <filesystem>
#include <iterator>
#include <sstream>

namespace idvo::cli {
namespace {

nlohmann::json ToJson(const toml::value& v, const std::string& path) {
  if (v.is_table()) {
    nlohmann::json out = nlohmann::json::object();
    for (const auto& [key, item] : v.as_table()) out[key] = ToJson(item, path);
    return out;
  }
  if (v.is_array()) {
    nlohmann::json out = nlohmann::json::array();
    for (const auto& item : v.as_array()) out.push_back(ToJson(item, path));
    return out;
  }
  if (v.is_string()) return v.as_string().str;
  if (v.is_integer()) return v.as_integer();
  if (v.is_floating()) return v.as_floating();
  if (v.is_boolean()) return v.as_boolean();
  throw InputError(path, static_cast<int>(v.location().line()),
                   "dates and times have no meaning in a manifest");
}

// toml11's messages span several lines; the first names what went wrong.
std::string FirstLine(const std::string& text) {
  std::string line = text.substr(0, text.find('\n'));
  const size_t bracket = line.find("] ");
  if (line.rfind("[error]", 0) == 0 && bracket != std::string::npos) {
    line = line.substr(bracket + 2);
  }
  return line;
}

// toml11 parses nested arrays and inline tables recursively, so a hostile file of a few
// hundred kilobytes of '[' overflows the stack. A manifest needs a handful of levels: anything
// nested deeper than kMaxNesting (outside strings and comments) is refused before parsing.
constexpr int kMaxNesting = 32;

void CheckNesting(const std::string& text, const std::string& path) {
  int depth = 0, line = 1;
  char quote = 0;  // the quote of the string we are in, 0 outside
  bool comment = false;
  for (size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (c == '\n') {
      ++line;
      comment = false;
      continue;
    }
    if (comment) continue;
    if (quote != 0) {
      if (c == '\\' && quote == '"') {
        ++i;  // an escaped character of a basic string
      } else if (c == quote) {
        quote = 0;
      }
      continue;
    }
    if (c == '#') {
      comment = true;
    } else if (c == '"' || c == '\'') {
      quote = c;
    } else if (c == '[' || c == '{') {
      if (++depth > kMaxNesting) {
        throw InputError(path, line,
                         "nests arrays or tables more than " + std::to_string(kMaxNesting) +
                             " deep; a manifest needs a few levels");
      }
    } else if ((c == ']' || c == '}') && depth > 0) {
      --depth;
    }
  }
}

}  // namespace

evaluate::Manifest ReadManifestFile(const std::string& path) {
  if (std::filesystem::path(path).extension() != ".toml") return evaluate::ReadManifestJson(path);
  const std::string text = ReadTextFile(path);
  // TOML is UTF-8; checked here because toml11's own check reads past its buffer on some
  // invalid sequences inside a literal string (found by fuzzing).
  if (const size_t bad = FirstInvalidUtf8(text); bad != std::string::npos) {
    const int line = 1 + static_cast<int>(std::count(text.begin(), text.begin() + bad, '\n'));
    throw InputError(
        path, line,
        "is not valid UTF-8 at byte " + std::to_string(bad) + " (TOML files are UTF-8)");
  }
  CheckNesting(text, path);
  std::istringstream parsed(text);
  toml::value doc;
  try {
    doc = toml::parse(parsed, path);
  } catch (const toml::syntax_error& e) {
    throw InputError(path, static_cast<int>(e.location().line()),
                     "is not valid TOML: " + FirstLine(e.what()));
  } catch (const std::exception& e) {
    throw InputError(path, 0, "is not valid TOML: " + FirstLine(e.what()));
  }
  return evaluate::ManifestFromJson(ToJson(doc, path), path);
}

}  // namespace idvo::cli
