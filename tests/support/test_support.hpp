#pragma once
// What many test files need: a scratch directory that cleans up after itself, whole-file
// reads, and running the granseg binary as a child process with its exit code and output.
#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace granseg::testing {

namespace fs = std::filesystem;

class TempDir {
 public:
  explicit TempDir(const std::string& prefix = "granseg-test") {
    std::string tmpl = (fs::temp_directory_path() / (prefix + "-XXXXXX")).string();
    if (::mkdtemp(tmpl.data()) == nullptr) throw std::runtime_error("mkdtemp failed");
    path_ = tmpl;
  }
  ~TempDir() {
    std::error_code ec;
    fs::permissions(path_, fs::perms::owner_all, fs::perm_options::add, ec);
    fs::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const fs::path& path() const { return path_; }
  fs::path operator/(const std::string& name) const { return path_ / name; }

 private:
  fs::path path_;
};

inline std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

struct Proc {
  int code = -1;  // exit status, or 128 + signal
  std::string out, err;
};

// Runs `program` with `args`, stdout and stderr captured; an alarm of `limit_s` seconds
// keeps a wrongly accepted long run from hanging the suite.
inline Proc run_process(const std::string& program, const std::vector<std::string>& args, unsigned limit_s = 120) {
  static int counter = 0;
  const std::string base = (fs::temp_directory_path() / ("granseg-test-proc-" + std::to_string(::getpid()) + "-" +
                                                         std::to_string(counter++)))
                               .string();
  const pid_t pid = ::fork();
  if (pid == 0) {
    const int o = ::open((base + ".out").c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int e = ::open((base + ".err").c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (o < 0 || e < 0) ::_exit(126);
    ::dup2(o, 1);
    ::dup2(e, 2);
    ::alarm(limit_s);
    std::vector<char*> argv{const_cast<char*>(program.c_str())};
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    ::execv(argv[0], argv.data());
    ::_exit(127);
  }
  Proc p;
  int st = 0;
  while (::waitpid(pid, &st, 0) < 0 && errno == EINTR) {}
  p.code = WIFEXITED(st) ? WEXITSTATUS(st) : WIFSIGNALED(st) ? 128 + WTERMSIG(st) : -1;
  p.out = slurp(base + ".out");
  p.err = slurp(base + ".err");
  fs::remove(base + ".out");
  fs::remove(base + ".err");
  return p;
}

// Polls `done` every 200 us until it holds or `limit` passes; returns whether it held.
template <class Pred>
bool wait_until(Pred done, std::chrono::milliseconds limit = std::chrono::seconds(60)) {
  const auto t0 = std::chrono::steady_clock::now();
  while (!done()) {
    if (std::chrono::steady_clock::now() - t0 > limit) return false;
    std::this_thread::sleep_for(std::chrono::microseconds(200));
  }
  return true;
}

// The raw wait status of child `pid` (for WIFSIGNALED / WTERMSIG).
inline int wait_status(pid_t pid) {
  int st = 0;
  while (::waitpid(pid, &st, 0) < 0 && errno == EINTR) {}
  return st;
}

#ifdef GRANSEG_BINARY
inline Proc run_granseg(const std::vector<std::string>& args, unsigned limit_s = 120) {
  return run_process(GRANSEG_BINARY, args, limit_s);
}

// Starts granseg with `args` in the background, stderr into `err` (or /dev/null when
// empty), for tests that signal it while it works; reap it with wait_status.
inline pid_t start_granseg(const std::vector<std::string>& args, const fs::path& err = {}, unsigned limit_s = 120) {
  std::vector<std::string> all{GRANSEG_BINARY};
  all.insert(all.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : all) argv.push_back(a.data());
  argv.push_back(nullptr);
  const std::string err_file = err.empty() ? std::string("/dev/null") : err.string();
  const pid_t pid = ::fork();
  if (pid == 0) {
    const int e = ::open(err_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (e < 0) ::_exit(126);
    ::dup2(e, 2);
    ::alarm(limit_s);
    ::execv(argv[0], argv.data());
    ::_exit(127);
  }
  return pid;
}
#endif

}  // namespace granseg::testing
