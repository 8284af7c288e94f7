#include "app/helper_programs.hpp"

#include <dlfcn.h>
#include <fcntl.h>
#include <fmt/format.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <mutex>
#include <sstream>
#include <vector>

#include "core/errors.hpp"

namespace granseg {
namespace fs = std::filesystem;

namespace {

bool holds_scripts(const fs::path& dir) {
  std::error_code ec;
  return fs::is_regular_file(dir / "granseg_plot.py", ec);
}

// The file this code was loaded from: the shared library, or the executable when linked in.
fs::path this_object() {
  Dl_info info{};
  if (dladdr(reinterpret_cast<void*>(&scripts_dir), &info) != 0 && info.dli_fname != nullptr) {
    std::error_code ec;
    const fs::path p = fs::canonical(info.dli_fname, ec);
    if (!ec) return p;
  }
  return {};
}

// A program's full path: `name` itself when it holds a '/', else the first match on PATH.
std::string on_path(const std::string& name) {
  if (name.find('/') != std::string::npos) return ::access(name.c_str(), X_OK) == 0 ? name : "";
  const char* path = std::getenv("PATH");
  std::istringstream dirs(path ? path : "");
  for (std::string dir; std::getline(dirs, dir, ':');) {
    const fs::path p = fs::path(dir.empty() ? "." : dir) / name;
    if (::access(p.c_str(), X_OK) == 0) return p.string();
  }
  return "";
}

// Whether `python` (a full path) runs and imports matplotlib (its output thrown away).
bool has_matplotlib(const std::string& python) {
  const pid_t pid = ::fork();
  if (pid < 0) return false;
  if (pid == 0) {
    const int null = ::open("/dev/null", O_WRONLY);
    if (null >= 0) {
      ::dup2(null, 1);
      ::dup2(null, 2);
    }
    ::execl(python.c_str(), python.c_str(), "-c", "import matplotlib", static_cast<char*>(nullptr));
    ::_exit(127);
  }
  int st = 0;
  while (::waitpid(pid, &st, 0) < 0 && errno == EINTR) {
  }
  return WIFEXITED(st) && WEXITSTATUS(st) == 0;
}

}  // namespace

fs::path installed_share_dir(const std::string& sub, const fs::path& source_sub, const std::string& marker) {
  std::vector<fs::path> candidates;
  std::error_code ec;
  for (const fs::path& from : {this_object(), fs::read_symlink("/proc/self/exe", ec)}) {
    if (from.empty()) continue;
    // PREFIX/bin/granseg, PREFIX/lib/libgranseg.so, PREFIX/lib/glibc-hwcaps/LEVEL/libgranseg.so
    for (fs::path dir = from.parent_path(); !dir.empty() && dir != dir.root_path(); dir = dir.parent_path())
      candidates.push_back(dir.parent_path() / "share" / "granseg" / sub);
  }
  candidates.push_back(fs::path(GRANSEG_SOURCE_DIR) / source_sub);
  for (const auto& c : candidates)
    if (fs::is_regular_file(c / marker, ec)) return c;
  return {};
}

fs::path scripts_dir() {
  if (const char* env = std::getenv("GRANSEG_SCRIPTS"); env != nullptr && *env != '\0') {
    if (!holds_scripts(env)) throw InputError(fmt::format("GRANSEG_SCRIPTS={}: no granseg_plot.py there", env));
    return env;
  }
  fs::path found = installed_share_dir("scripts", "scripts", "granseg_plot.py");
  if (!found.empty()) return found;
  throw InputError("granseg's plotting scripts are not installed beside it (share/granseg/scripts); set "
                   "GRANSEG_SCRIPTS to their folder");
}

std::string plot_python() {
  if (const char* env = std::getenv("GRANSEG_PYTHON"); env != nullptr && *env != '\0') return env;
  static std::once_flag once;
  static std::string found;
  std::call_once(once, [] {
    for (const char* name : {"python3", "/usr/bin/python3"}) {
      const std::string python = on_path(name);
      if (!python.empty() && has_matplotlib(python)) {
        found = python;
        return;
      }
    }
  });
  if (found.empty())
    throw InputError("no python3 with matplotlib found for the plots (install python3-matplotlib, or set "
                     "GRANSEG_PYTHON to a Python that has it)");
  return found;
}

}  // namespace granseg
