// CSV in and out for the PV tools: numeric columns with a header row.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "lungstream/result.h"

namespace lungstream::pv::cli {

struct Table {
  std::vector<std::string> columns;
  std::vector<std::vector<double>> rows;  // NaN stands for an empty cell
};

// Writes `table` to `path`, or to standard output when path is "-".
Status write_csv(const Table& table, const std::string& path);

// Reads a numeric CSV with a header. Errors name the file, the line and the
// problem: unreadable file, no header, a non-numeric cell, a ragged row, more
// than `max_rows` rows.
Result<Table> read_csv(const std::string& path, std::size_t max_rows = 10'000'000);

// Index of `name` in the header, or -1.
int column_index(const Table& table, const std::string& name);

}  // namespace lungstream::pv::cli
