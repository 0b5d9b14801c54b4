#include "cli/manifest_file.h"

#include "common/error.h"

#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>
#include <toml.hpp>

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

}  // namespace

evaluate::Manifest ReadManifestFile(const std::string& path) {
  if (std::filesystem::path(path).extension() != ".toml") return evaluate::ReadManifestJson(path);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, 0, "cannot be opened");
  toml::value doc;
  try {
    doc = toml::parse(in, path);
  } catch (const toml::syntax_error& e) {
    throw InputError(path, static_cast<int>(e.location().line()),
                     "is not valid TOML: " + FirstLine(e.what()));
  } catch (const std::exception& e) {
    throw InputError(path, 0, "is not valid TOML: " + FirstLine(e.what()));
  }
  return evaluate::ManifestFromJson(ToJson(doc, path), path);
}

}  // namespace idvo::cli
