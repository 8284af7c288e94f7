#include "io/csv_writer.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>
#include <utility>

#include "core/errors.hpp"

namespace granseg {
namespace {

[[noreturn]] void fail_write(const std::filesystem::path& file, int err) {
  throw OutputError(fmt::format("cannot write {}: {}", file.string(), std::strerror(err)));
}

std::string header_line(const std::vector<std::string>& columns) {
  std::string line;
  for (std::size_t i = 0; i < columns.size(); ++i) {
    if (i > 0) line += ',';
    line += columns[i];
  }
  line += '\n';
  return line;
}

// The first line of an open file (with its newline), read without moving the offset.
std::string first_line(int fd, std::size_t max_len) {
  std::string buf(max_len, '\0');
  const ssize_t n = ::pread(fd, buf.data(), buf.size(), 0);
  buf.resize(n > 0 ? static_cast<std::size_t>(n) : 0);
  const auto nl = buf.find('\n');
  if (nl != std::string::npos) buf.resize(nl + 1);
  return buf;
}

}  // namespace

CsvWriter::CsvWriter(std::filesystem::path file, std::vector<std::string> columns, bool resume)
    : file_(std::move(file)), columns_(columns.size()) {
  // Read access when resuming, to compare the existing header with ours.
  const int flags = (resume ? O_RDWR | O_APPEND : O_WRONLY | O_TRUNC) | O_CREAT | O_CLOEXEC;
  fd_ = ::open(file_.c_str(), flags, 0666);
  if (fd_ < 0) fail_write(file_, errno);
  struct stat st {};
  if (::fstat(fd_, &st) != 0) {
    const int e = errno;
    ::close(fd_);
    fd_ = -1;
    fail_write(file_, e);
  }
  bytes_ = static_cast<std::uint64_t>(st.st_size);
  const std::string header = header_line(columns);
  if (bytes_ == 0) {
    write_line(header);
  } else if (const auto existing = first_line(fd_, header.size() + 1); existing != header) {
    ::close(fd_);
    fd_ = -1;
    auto shown = existing;
    if (!shown.empty() && shown.back() == '\n') shown.pop_back();
    throw InputError(fmt::format("{}: its header '{}' is not this run's '{}'", file_.string(),
                                 shown, header.substr(0, header.size() - 1)));
  }
}

CsvWriter::CsvWriter(CsvWriter&& other) noexcept
    : file_(std::move(other.file_)), columns_(other.columns_),
      fd_(std::exchange(other.fd_, -1)), bytes_(other.bytes_) {}

CsvWriter& CsvWriter::operator=(CsvWriter&& other) noexcept {
  if (this != &other) {
    if (fd_ >= 0) ::close(fd_);
    file_ = std::move(other.file_);
    columns_ = other.columns_;
    fd_ = std::exchange(other.fd_, -1);
    bytes_ = other.bytes_;
  }
  return *this;
}

CsvWriter::~CsvWriter() {
  if (fd_ >= 0) ::close(fd_);
}

void CsvWriter::row_values(std::span<const double> cells) {
  std::string line;
  for (std::size_t i = 0; i < cells.size(); ++i) append_cell(line, i, cells[i]);
  finish_row(line, cells.size());
}

void CsvWriter::row_cells(std::span<const Cell> cells) {
  std::string line;
  for (std::size_t i = 0; i < cells.size(); ++i)
    std::visit([&](const auto& v) { append_cell(line, i, v); }, cells[i]);
  finish_row(line, cells.size());
}

void CsvWriter::append_text(std::string& line, std::string_view text) {
  if (text.find_first_of(",\"\r\n") == std::string_view::npos) {
    line += text;
    return;
  }
  line += '"';
  for (const char c : text) {
    if (c == '"') line += '"';
    line += c;
  }
  line += '"';
}

void CsvWriter::finish_row(std::string& line, std::size_t cells) {
  // A wrong cell count is a programming error, not a user's: it would shift columns.
  if (cells != columns_)
    throw std::logic_error(fmt::format("{}: row has {} cells for {} columns", file_.string(),
                                       cells, columns_));
  line += '\n';
  write_line(line);
}

void CsvWriter::write_line(std::string_view line) {
  std::string_view rest = line;
  while (!rest.empty()) {
    const ssize_t n = ::write(fd_, rest.data(), rest.size());
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      const int e = errno;
      // Take back the part of the line that did get in, so the file stays whole rows.
      if (rest.size() != line.size()) {
        [[maybe_unused]] const int r = ::ftruncate(fd_, static_cast<off_t>(bytes_));
      }
      fail_write(file_, e);
    }
    rest.remove_prefix(static_cast<std::size_t>(n));
  }
  bytes_ += line.size();
}

void CsvWriter::sync() {
  if (::fsync(fd_) != 0) fail_write(file_, errno);
}

void CsvWriter::truncate(const std::filesystem::path& file, std::uint64_t bytes) {
  const int fd = ::open(file.c_str(), O_WRONLY | O_CLOEXEC);
  if (fd < 0) {
    if (errno == ENOENT && bytes == 0) return;
    throw InputError(fmt::format("cannot open {} to restart: {}", file.string(), std::strerror(errno)));
  }
  struct stat st {};
  int err = ::fstat(fd, &st) == 0 ? 0 : errno;
  if (err == 0 && static_cast<std::uint64_t>(st.st_size) < bytes) {
    ::close(fd);
    throw InputError(fmt::format("{} has {} bytes, fewer than the {} its checkpoint recorded",
                                 file.string(), st.st_size, bytes));
  }
  if (err == 0 && ::ftruncate(fd, static_cast<off_t>(bytes)) != 0) err = errno;
  if (err == 0 && ::fsync(fd) != 0) err = errno;
  ::close(fd);
  if (err != 0) fail_write(file, err);
}

}  // namespace granseg
