#include "io/atomic_file.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>

#include <fmt/format.h>

#include "core/errors.hpp"

namespace granseg {
namespace {

[[noreturn]] void fail_write(const std::filesystem::path& target, int err) {
  throw OutputError(fmt::format("cannot write {}: {}", target.string(), std::strerror(err)));
}

[[noreturn]] void fail_read(const std::filesystem::path& file, int err) {
  throw InputError(fmt::format("cannot read {}: {}", file.string(), std::strerror(err)));
}

// Writes all of `data`, retrying short writes; returns 0 or the errno of the failure.
int write_all(int fd, std::string_view data) {
  while (!data.empty()) {
    const ssize_t n = ::write(fd, data.data(), data.size());
    if (n < 0) {
      if (errno == EINTR) continue;
      return errno;
    }
    data.remove_prefix(static_cast<std::size_t>(n));
  }
  return 0;
}

// Unique within the process (counter) and across processes (pid); the leading dot
// keeps it out of plain directory listings while it exists.
std::filesystem::path temp_name(const std::filesystem::path& target) {
  static std::atomic<unsigned> counter{0};
  const auto name = fmt::format(".{}.tmp-{}-{}", target.filename().string(),
                                static_cast<long>(::getpid()), counter++);
  return target.parent_path() / name;
}

}  // namespace

void write_file_atomic(const std::filesystem::path& target, std::string_view content) {
  const auto tmp = temp_name(target);
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
  if (fd < 0) fail_write(target, errno);

  int err = write_all(fd, content);
  if (err == 0 && ::fsync(fd) != 0) err = errno;
  // close() can report a deferred write error (e.g. on network file systems).
  if (::close(fd) != 0 && err == 0) err = errno;
  if (err == 0 && ::rename(tmp.c_str(), target.c_str()) != 0) err = errno;
  if (err != 0) {
    ::unlink(tmp.c_str());
    fail_write(target, err);
  }

  // The rename itself is only durable once the directory entry is on disk.
  const auto dir = target.parent_path().empty() ? std::filesystem::path(".") : target.parent_path();
  const int dfd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dfd < 0) fail_write(target, errno);
  // EINVAL: this file system does not sync directories; the rename already happened.
  if (::fsync(dfd) != 0 && errno != EINVAL) err = errno;
  ::close(dfd);
  if (err != 0) fail_write(target, err);
}

std::string read_file(const std::filesystem::path& file) {
  const int fd = ::open(file.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) fail_read(file, errno);
  std::string out;
  char buf[1 << 16];
  for (;;) {
    const ssize_t n = ::read(fd, buf, sizeof buf);
    if (n < 0) {
      if (errno == EINTR) continue;
      const int e = errno;
      ::close(fd);
      fail_read(file, e);
    }
    if (n == 0) break;
    out.append(buf, static_cast<std::size_t>(n));
  }
  ::close(fd);
  return out;
}

}  // namespace granseg
