#pragma once
/// @file csv.hpp
/// The CSV levysim writes, read back: a header line and rows of comma-separated fields
/// (no quoting; levysim writes none). Used for summary.csv by the gate and the charts.

#include <string>
#include <vector>

namespace levysim {

struct CsvTable {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  /// Index of a column, or -1.
  int column(const std::string& name) const;
  /// The number in row r, column `name`; NaN if empty. Throws std::runtime_error if the
  /// column is missing.
  double number(std::size_t r, const std::string& name) const;
};

CsvTable parse_csv(const std::string& text);
/// Reads a file; throws std::runtime_error naming it when it cannot be opened.
CsvTable read_csv_file(const std::string& path);

}  // namespace levysim
