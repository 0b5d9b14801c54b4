#include "report/csv_table.h"

#include "common/error.h"
#include "common/file_io.h"
#include "common/text_parse.h"

#include <cmath>

namespace idvo::report {

namespace {

std::vector<std::string> SplitCommas(std::string_view line) {
  std::vector<std::string> fields;
  size_t start = 0;
  while (true) {
    const size_t comma = line.find(',', start);
    fields.emplace_back(
        line.substr(start, comma == std::string_view::npos ? comma : comma - start));
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  return fields;
}

}  // namespace

CsvTable CsvTable::Parse(std::string_view content, const std::string& source) {
  CsvTable table;
  table.source_ = source;
  LineReader reader(content);
  TextLine line;
  bool header = true;
  while (reader.Next(&line)) {
    // `#` lines are comments: idvo starts its CSV files with the settings record.
    if (line.text.empty() || line.text[0] == '#') continue;
    std::vector<std::string> fields = SplitCommas(line.text);
    if (header) {
      for (const auto& f : fields) {
        if (f.empty()) {
          throw InputError(source, line.number, "has an empty column name in the header");
        }
      }
      table.columns_ = std::move(fields);
      header = false;
      continue;
    }
    if (fields.size() != table.columns_.size()) {
      throw InputError(source, line.number,
                       "has " + std::to_string(fields.size()) + " fields but the header names " +
                           std::to_string(table.columns_.size()) + " columns");
    }
    table.rows_.push_back(std::move(fields));
    table.line_numbers_.push_back(line.number);
  }
  if (header) throw InputError(source, 0, "is empty: expected a header line of column names");
  return table;
}

CsvTable CsvTable::Read(const std::string& path) { return Parse(ReadTextFile(path), path); }

bool CsvTable::Has(const std::string& column) const {
  for (const auto& c : columns_) {
    if (c == column) return true;
  }
  return false;
}

void CsvTable::Require(const std::vector<std::string>& columns) const {
  for (const auto& c : columns) {
    if (!Has(c)) {
      std::string expected;
      for (const auto& e : columns) expected += (expected.empty() ? "" : ",") + e;
      throw InputError(source_, 1,
                       "has no column \"" + c + "\" (expected the columns " + expected +
                           "; was it written by an older idvo?)");
    }
  }
}

size_t CsvTable::Index(const std::string& column) const {
  for (size_t i = 0; i < columns_.size(); ++i) {
    if (columns_[i] == column) return i;
  }
  Require({column});
  return 0;
}

std::vector<double> CsvTable::Numbers(const std::string& column) const {
  const size_t c = Index(column);
  std::vector<double> values(rows_.size());
  for (size_t r = 0; r < rows_.size(); ++r) {
    const std::string& field = rows_[r][c];
    if (field.empty()) {
      values[r] = std::nan("");
    } else if (!TryParseDouble(field, &values[r])) {
      throw InputError(
          source_, line_numbers_[r],
          "column " + column + ": expected a number or an empty field, found \"" + field + "\"");
    }
  }
  return values;
}

std::vector<std::string> CsvTable::Strings(const std::string& column) const {
  const size_t c = Index(column);
  std::vector<std::string> values;
  values.reserve(rows_.size());
  for (const auto& row : rows_) values.push_back(row[c]);
  return values;
}

}  // namespace idvo::report
