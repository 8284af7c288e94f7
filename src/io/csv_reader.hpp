#pragma once
// Reads the CSV files granseg writes (io/csv_writer.hpp): a header line, then rows; a
// cell holding a comma, a quote or a line break is in quotes, a quote in it doubled.
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace granseg {

struct CsvTable {
  std::vector<std::string> columns;
  std::vector<std::vector<std::string>> rows;
  int column(const std::string& name) const;  // -1 if absent
};

struct NumericTable {
  std::vector<std::string> columns;
  std::vector<std::vector<double>> rows;
  int column(const std::string& name) const;  // -1 if absent
};

// The cells of CSV text, row by row (the header the first row). InputError naming
// `source` and the line for an unclosed quote.
std::vector<std::vector<std::string>> parse_csv(std::string_view text, const std::string& source);

// InputError naming the file and line for a row whose cell count is not the header's.
CsvTable read_csv(const std::filesystem::path& file);

// As read_csv, every cell a number; InputError naming the file and line otherwise.
NumericTable read_numeric_csv(const std::filesystem::path& file);

}  // namespace granseg
