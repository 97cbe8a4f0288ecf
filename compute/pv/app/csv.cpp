#include "csv.h"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

namespace lungstream::pv::cli {
namespace {

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> cells;
  std::string cell;
  std::istringstream in(line);
  while (std::getline(in, cell, ',')) cells.push_back(cell);
  if (!line.empty() && line.back() == ',') cells.emplace_back();
  return cells;
}

std::string trim(const std::string& s) {
  const auto first = s.find_first_not_of(" \t\r");
  if (first == std::string::npos) return "";
  return s.substr(first, s.find_last_not_of(" \t\r") - first + 1);
}

void write_rows(const Table& table, std::ostream& out) {
  for (std::size_t c = 0; c < table.columns.size(); ++c) out << (c ? "," : "") << table.columns[c];
  out << '\n';
  char cell[40];
  for (const auto& row : table.rows) {
    for (std::size_t c = 0; c < row.size(); ++c) {
      if (c) out << ',';
      if (std::isnan(row[c])) continue;
      std::snprintf(cell, sizeof cell, "%.10g", row[c]);
      out << cell;
    }
    out << '\n';
  }
}

}  // namespace

Status write_csv(const Table& table, const std::string& path) {
  if (path == "-") {
    write_rows(table, std::cout);
    return Ok{};
  }
  std::ofstream out(path);
  if (!out) return io_error(path + ": cannot open for writing");
  write_rows(table, out);
  out.flush();
  if (!out) return io_error(path + ": write failed");
  return Ok{};
}

Result<Table> read_csv(const std::string& path, std::size_t max_rows) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) return io_error(path + ": is a directory");
  std::ifstream in(path);
  if (!in) return io_error(path + ": cannot open for reading");
  Table table;
  std::string line;
  std::size_t line_number = 0;
  while (std::getline(in, line)) {
    ++line_number;
    line = trim(line);
    if (line.empty() || line[0] == '#') continue;
    if (table.columns.empty()) {
      for (const auto& name : split(line)) table.columns.push_back(trim(name));
      continue;
    }
    const auto cells = split(line);
    const std::string where = path + ":" + std::to_string(line_number) + ": ";
    if (cells.size() != table.columns.size())
      return parse_error(where + "expected " + std::to_string(table.columns.size()) +
                         " cells, found " + std::to_string(cells.size()));
    if (table.rows.size() >= max_rows)
      return parse_error(path + ": more than " + std::to_string(max_rows) + " rows");
    std::vector<double> row;
    for (const auto& raw : cells) {
      const std::string cell = trim(raw);
      char* end = nullptr;
      errno = 0;
      const double value = std::strtod(cell.c_str(), &end);
      if (cell.empty() || *end != '\0' || errno == ERANGE)
        return parse_error(where + "'" + cell + "' is not a number");
      row.push_back(value);
    }
    table.rows.push_back(std::move(row));
  }
  if (in.bad()) return io_error(path + ": read failed");
  if (table.columns.empty()) return parse_error(path + ": empty file, expected a header row");
  return table;
}

int column_index(const Table& table, const std::string& name) {
  for (std::size_t i = 0; i < table.columns.size(); ++i)
    if (table.columns[i] == name) return static_cast<int>(i);
  return -1;
}

}  // namespace lungstream::pv::cli
