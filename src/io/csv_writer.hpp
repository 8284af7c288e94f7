#pragma once
// Appends rows to a CSV output (series.csv, profiles.csv, ...). Each row goes to the
// file as one complete line in a single write(), so a reader never sees half a row,
// and on restart the file is cut back to the size a checkpoint recorded.
#include <cstdint>
#include <filesystem>
#include <iterator>
#include <span>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include <fmt/format.h>

#include "core/row.hpp"

namespace granseg {

class CsvWriter {
 public:
  // Opens `file`. Without `resume` the file is created (or emptied) and the header
  // written. With `resume` rows are appended to the existing file, whose header must
  // be the same; a missing or empty file gets the header.
  CsvWriter(std::filesystem::path file, std::vector<std::string> columns, bool resume);
  CsvWriter(CsvWriter&& other) noexcept;
  CsvWriter& operator=(CsvWriter&& other) noexcept;
  CsvWriter(const CsvWriter&) = delete;
  CsvWriter& operator=(const CsvWriter&) = delete;
  ~CsvWriter();

  // One row, one cell per column: numbers (doubles in shortest round-trip form) or
  // strings (quoted when they hold a comma, quote or line break).
  template <class... Cells>
  void row(const Cells&... cells) {
    std::string line;
    std::size_t n = 0;
    ((append_cell(line, n++, cells)), ...);
    finish_row(line, n);
  }
  // A row of numbers only.
  void row_values(std::span<const double> cells);
  // A row as the observers make it.
  void row_cells(std::span<const Cell> cells);

  // Current size of the file in bytes (what a checkpoint records).
  std::uint64_t bytes() const { return bytes_; }
  // Makes the rows written so far durable (before a checkpoint records bytes()).
  void sync();
  const std::filesystem::path& path() const { return file_; }

  // Cuts `file` back to `bytes` on restart. InputError if the file is shorter than
  // that (it does not match the checkpoint); OutputError if it cannot be changed.
  static void truncate(const std::filesystem::path& file, std::uint64_t bytes);

 private:
  template <class T>
  static void append_cell(std::string& line, std::size_t index, const T& v) {
    if (index > 0) line += ',';
    if constexpr (std::is_arithmetic_v<T> && !std::is_same_v<T, bool> && !std::is_same_v<T, char>) {
      fmt::format_to(std::back_inserter(line), "{}", v);
    } else {
      append_text(line, std::string_view(v));
    }
  }
  static void append_text(std::string& line, std::string_view text);
  void finish_row(std::string& line, std::size_t cells);
  void write_line(std::string_view line);

  std::filesystem::path file_;
  std::size_t columns_ = 0;
  int fd_ = -1;
  std::uint64_t bytes_ = 0;
};

}  // namespace granseg
