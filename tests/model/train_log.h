#pragma once

// The rows of a run's CSV logs (log.csv, validation.csv) as numbers, for the trainer's suites.

#include <cmath>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace idvo::testing {

// Every row after the header, each field a number (an empty field is NaN).
inline std::vector<std::vector<double>> ReadLog(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);  // header
  std::vector<std::vector<double>> rows;
  while (std::getline(in, line)) {
    std::vector<double> row;
    std::stringstream fields(line);
    std::string field;
    while (std::getline(fields, field, ',')) row.push_back(field.empty() ? NAN : std::stod(field));
    rows.push_back(row);
  }
  return rows;
}

}  // namespace idvo::testing
