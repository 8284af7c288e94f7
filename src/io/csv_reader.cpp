#include "io/csv_reader.hpp"

#include <fmt/format.h>

#include <charconv>
#include <cmath>

#include "core/errors.hpp"
#include "io/atomic_file.hpp"

namespace granseg {

namespace {

int find_column(const std::vector<std::string>& columns, const std::string& name) {
  for (std::size_t k = 0; k < columns.size(); ++k)
    if (columns[k] == name) return static_cast<int>(k);
  return -1;
}

}  // namespace

int CsvTable::column(const std::string& name) const { return find_column(columns, name); }
int NumericTable::column(const std::string& name) const { return find_column(columns, name); }

std::vector<std::vector<std::string>> parse_csv(std::string_view text, const std::string& source) {
  std::vector<std::vector<std::string>> rows;
  std::vector<std::string> row;
  std::string cell;
  bool quoted = false, any = false;  // inside quotes; the row has begun
  int line = 1, quote_line = 0;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (quoted) {
      if (c == '"' && i + 1 < text.size() && text[i + 1] == '"') {
        cell += '"';
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        if (c == '\n') ++line;
        cell += c;
      }
      continue;
    }
    if (c == '"') {
      quoted = any = true;
      quote_line = line;
    } else if (c == ',') {
      row.push_back(std::move(cell));
      cell.clear();
      any = true;
    } else if (c == '\n') {
      if (any || !cell.empty()) {
        row.push_back(std::move(cell));
        rows.push_back(std::move(row));
      }
      row.clear();
      cell.clear();
      any = false;
      ++line;
    } else if (c != '\r') {
      cell += c;
      any = true;
    }
  }
  if (quoted) throw InputError(fmt::format("{}:{}: a quote is not closed", source, quote_line));
  if (any || !cell.empty()) {
    row.push_back(std::move(cell));
    rows.push_back(std::move(row));
  }
  return rows;
}

CsvTable read_csv(const std::filesystem::path& file) {
  const auto rows = parse_csv(read_file(file), file.string());
  if (rows.empty()) throw InputError(fmt::format("{}: empty file", file.string()));
  CsvTable t;
  t.columns = rows.front();
  for (std::size_t r = 1; r < rows.size(); ++r) {
    if (rows[r].size() != t.columns.size())
      throw InputError(fmt::format("{}: row {}: {} cells, expected {}", file.string(), r + 1, rows[r].size(),
                                   t.columns.size()));
    t.rows.push_back(rows[r]);
  }
  return t;
}

NumericTable read_numeric_csv(const std::filesystem::path& file) {
  const CsvTable c = read_csv(file);
  NumericTable t;
  t.columns = c.columns;
  for (std::size_t r = 0; r < c.rows.size(); ++r) {
    std::vector<double> row;
    for (const auto& cell : c.rows[r]) {
      double v = 0;
      if (cell == "nan" || cell == "NaN") {
        v = NAN;
      } else {
        const auto res = std::from_chars(cell.data(), cell.data() + cell.size(), v);
        if (res.ec != std::errc() || res.ptr != cell.data() + cell.size())
          throw InputError(fmt::format("{}: row {}: '{}' is not a number", file.string(), r + 2, cell));
      }
      row.push_back(v);
    }
    t.rows.push_back(std::move(row));
  }
  return t;
}

}  // namespace granseg
