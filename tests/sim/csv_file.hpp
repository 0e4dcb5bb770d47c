#pragma once
// Test helper: reads a simulator CSV (metadata, header, rows, trailing comments) with exact number parsing.
#include <charconv>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace bioquad::sim::test {

struct CsvFile {
  std::map<std::string, std::string> meta;  ///< `# key=value` lines before the header
  std::vector<std::string> header;
  std::vector<std::vector<double>> rows;
  std::vector<std::string> trailer;  ///< `#` lines after the header

  std::size_t column(const std::string& name) const {
    for (std::size_t i = 0; i < header.size(); ++i)
      if (header[i] == name) return i;
    throw std::runtime_error("no column " + name);
  }
  double at(std::size_t row, const std::string& name) const { return rows.at(row).at(column(name)); }
};

inline double parse_double(const std::string& text) {
  double x = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), x);
  if (ec != std::errc() || end != text.data() + text.size()) throw std::runtime_error("not a number: '" + text + "'");
  return x;
}

inline std::vector<std::string> split(const std::string& line, char sep) {
  std::vector<std::string> out;
  std::stringstream ss(line);
  for (std::string field; std::getline(ss, field, sep);) out.push_back(field);
  return out;
}

inline CsvFile parse_csv(std::istream& in) {
  CsvFile f;
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("#", 0) == 0) {
      const std::string body = line.substr(line.rfind("# ", 0) == 0 ? 2 : 1);
      const auto eq = body.find('=');
      if (f.header.empty() && eq != std::string::npos) f.meta[body.substr(0, eq)] = body.substr(eq + 1);
      else f.trailer.push_back(body);
    } else if (f.header.empty()) {
      f.header = split(line, ',');
    } else {
      std::vector<double> row;
      for (const std::string& field : split(line, ',')) row.push_back(parse_double(field));
      f.rows.push_back(std::move(row));
    }
  }
  return f;
}

inline CsvFile read_csv(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot open " + path);
  return parse_csv(in);
}

}  // namespace bioquad::sim::test
