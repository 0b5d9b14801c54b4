#pragma once

// A CSV file as the report reads it: a header line of column names, then rows of fields;
// an empty field is an undefined number (NaN), as `idvo evaluate` writes them. Lines starting
// with `#` (the settings record idvo writes first) are comments.

#include <string>
#include <string_view>
#include <vector>

namespace idvo::report {

class CsvTable {
 public:
  // `source` names the file in messages. Throws InputError naming the source and line for an
  // empty file, a missing header or a row whose field count differs from the header's.
  static CsvTable Parse(std::string_view content, const std::string& source);
  static CsvTable Read(const std::string& path);

  const std::string& source() const { return source_; }
  const std::vector<std::string>& columns() const { return columns_; }
  size_t rows() const { return rows_.size(); }
  bool Has(const std::string& column) const;
  // Throws InputError "<source>: has no column <name> (expected ...)" when absent.
  void Require(const std::vector<std::string>& columns) const;

  // The column as numbers (empty field: NaN). Throws InputError naming the file, line and
  // column for a field that is not a number.
  std::vector<double> Numbers(const std::string& column) const;
  std::vector<std::string> Strings(const std::string& column) const;

 private:
  size_t Index(const std::string& column) const;

  std::string source_;
  std::vector<std::string> columns_;
  std::vector<std::vector<std::string>> rows_;
  std::vector<int> line_numbers_;
};

}  // namespace idvo::report
