#include "ingest/kitti_text.h"

#include "common/error.h"
#include "common/file_io.h"
#include "common/text_parse.h"

#include <cstdio>
#include <unordered_map>

namespace idvo::ingest {
namespace {

std::string_view Trim(std::string_view text) {
  auto is_space = [](char c) { return c == ' ' || c == '\t' || c == '\r'; };
  while (!text.empty() && is_space(text.front())) text.remove_prefix(1);
  while (!text.empty() && is_space(text.back())) text.remove_suffix(1);
  return text;
}

bool HasSpace(std::string_view text) { return text.find_first_of(" \t") != std::string_view::npos; }

std::string CountText(size_t count) {
  return std::to_string(count) + (count == 1 ? " number" : " numbers");
}

}  // namespace

const KeyValueEntry* KeyValueFile::Find(const std::string& key) const {
  for (const KeyValueEntry& entry : entries) {
    if (entry.key == key) return &entry;
  }
  return nullptr;
}

std::vector<double> KeyValueFile::Numbers(const std::string& key, size_t expected_count) const {
  const KeyValueEntry* entry = Find(key);
  if (entry == nullptr) {
    throw InputError(path, 0,
                     "missing key \"" + key + "\" (expected " + CountText(expected_count) + ")");
  }
  std::vector<std::string_view> fields;
  SplitFields(entry->value, &fields);
  if (fields.size() != expected_count) {
    throw InputError(path, entry->line,
                     key + ": expected " + CountText(expected_count) + ", found " +
                         std::to_string(fields.size()));
  }
  std::vector<double> values(fields.size());
  for (size_t i = 0; i < fields.size(); ++i) {
    // The message is built only on failure.
    if (!TryParseDouble(fields[i], &values[i])) {
      ParseDouble(fields[i], path, entry->line, key + " number " + std::to_string(i + 1));
    }
  }
  return values;
}

const std::string& KeyValueFile::Text(const std::string& key) const {
  const KeyValueEntry* entry = Find(key);
  if (entry == nullptr) throw InputError(path, 0, "missing key \"" + key + "\"");
  return entry->value;
}

KeyValueFile ParseKeyValueFile(std::string_view content, const std::string& path) {
  KeyValueFile file;
  file.path = path;
  std::unordered_map<std::string, int> first_line;
  LineReader reader(content);
  TextLine line;
  while (reader.Next(&line)) {
    if (Trim(line.text).empty()) continue;
    const size_t colon = line.text.find(':');
    const std::string_view key =
        colon == std::string_view::npos ? std::string_view() : Trim(line.text.substr(0, colon));
    if (key.empty() || HasSpace(key)) {
      throw InputError(path, line.number,
                       "expected \"key: values\" (as \"P_rect_02: 7.215377e+02 ...\"), found \"" +
                           std::string(line.text) + "\"");
    }
    KeyValueEntry entry;
    entry.key = std::string(key);
    entry.value = std::string(Trim(line.text.substr(colon + 1)));
    entry.line = line.number;
    const auto [it, inserted] = first_line.emplace(entry.key, line.number);
    if (!inserted) {
      throw InputError(path, line.number,
                       "key \"" + entry.key + "\" given twice (first on line " +
                           std::to_string(it->second) + ")");
    }
    file.entries.push_back(std::move(entry));
  }
  return file;
}

KeyValueFile ReadKeyValueFile(const std::string& path) {
  return ParseKeyValueFile(ReadTextFile(path), path);
}

std::string FormatKeyValueLine(const std::string& key, const std::vector<double>& values,
                               const char* number_format) {
  std::string out = key + ":";
  char buffer[48];
  for (double value : values) {
    out += ' ';
    std::snprintf(buffer, sizeof(buffer), number_format, value);
    out += buffer;
  }
  out += '\n';
  return out;
}

}  // namespace idvo::ingest
