#pragma once
// Reads a numeric CSV written by granseg (header line, then numbers).
#include <filesystem>
#include <string>
#include <vector>

namespace granseg {

struct NumericTable {
  std::vector<std::string> columns;
  std::vector<std::vector<double>> rows;
  int column(const std::string& name) const;  // -1 if absent
};

// InputError naming the file and line for anything that is not a number.
NumericTable read_numeric_csv(const std::filesystem::path& file);

}  // namespace granseg
