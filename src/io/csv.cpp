#include "levysim/io/csv.hpp"

#include <fmt/format.h>

#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace levysim {

int CsvTable::column(const std::string& name) const {
  for (std::size_t i = 0; i < header.size(); ++i)
    if (header[i] == name) return static_cast<int>(i);
  return -1;
}

double CsvTable::number(std::size_t r, const std::string& name) const {
  const int c = column(name);
  if (c < 0) throw std::runtime_error(fmt::format("the CSV has no column '{}'", name));
  const auto& row = rows.at(r);
  if (static_cast<std::size_t>(c) >= row.size() || row[static_cast<std::size_t>(c)].empty())
    return std::numeric_limits<double>::quiet_NaN();
  return std::stod(row[static_cast<std::size_t>(c)]);
}

CsvTable parse_csv(const std::string& text) {
  CsvTable t;
  std::istringstream in(text);
  std::string line;
  bool first = true;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    std::vector<std::string> f;
    std::size_t s = 0;
    for (;;) {
      const auto c = line.find(',', s);
      f.push_back(line.substr(s, c == std::string::npos ? std::string::npos : c - s));
      if (c == std::string::npos) break;
      s = c + 1;
    }
    if (first)
      t.header = std::move(f), first = false;
    else
      t.rows.push_back(std::move(f));
  }
  return t;
}

CsvTable read_csv_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(fmt::format("{}: cannot open", path));
  std::stringstream ss;
  ss << in.rdbuf();
  return parse_csv(ss.str());
}

}  // namespace levysim
