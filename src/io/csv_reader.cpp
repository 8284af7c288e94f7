#include "io/csv_reader.hpp"

#include <fmt/format.h>

#include <charconv>
#include <sstream>

#include "io/atomic_file.hpp"
#include "core/errors.hpp"

namespace granseg {

namespace {
std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::string cell;
  std::istringstream in(line);
  while (std::getline(in, cell, ',')) out.push_back(cell);
  if (!line.empty() && line.back() == ',') out.emplace_back();
  return out;
}
}  // namespace

int NumericTable::column(const std::string& name) const {
  for (std::size_t k = 0; k < columns.size(); ++k)
    if (columns[k] == name) return static_cast<int>(k);
  return -1;
}

NumericTable read_numeric_csv(const std::filesystem::path& file) {
  const std::string text = read_file(file);
  std::istringstream in(text);
  std::string line;
  NumericTable t;
  if (!std::getline(in, line)) throw InputError(fmt::format("{}: empty file", file.string()));
  t.columns = split(line);
  int lineno = 1;
  while (std::getline(in, line)) {
    ++lineno;
    if (line.empty()) continue;
    const auto cells = split(line);
    if (cells.size() != t.columns.size())
      throw InputError(fmt::format("{}:{}: {} cells, expected {}", file.string(), lineno, cells.size(), t.columns.size()));
    std::vector<double> row;
    for (const auto& c : cells) {
      double v = 0;
      if (c == "nan" || c == "NaN") v = NAN;
      else {
        const auto r = std::from_chars(c.data(), c.data() + c.size(), v);
        if (r.ec != std::errc() || r.ptr != c.data() + c.size())
          throw InputError(fmt::format("{}:{}: '{}' is not a number", file.string(), lineno, c));
      }
      row.push_back(v);
    }
    t.rows.push_back(std::move(row));
  }
  return t;
}

}  // namespace granseg
