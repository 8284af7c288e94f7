#include "app/view_files.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cstdlib>

#include "app/helper_programs.hpp"
#include "core/errors.hpp"

namespace granseg {
namespace fs = std::filesystem;

namespace {

// Whether `p` (canonical) is `root` (canonical) or inside it, compared component by
// component so that /data/run2 is not inside /data/run.
bool inside(const fs::path& root, const fs::path& p) {
  auto r = root.begin(), q = p.begin();
  for (; r != root.end(); ++r, ++q)
    if (q == p.end() || *q != *r) return false;
  return true;
}

bool all_digits(const std::string& s) {
  return !s.empty() && std::all_of(s.begin(), s.end(), [](char c) { return c >= '0' && c <= '9'; });
}

bool skipped_folder(const fs::path& p) {
  const std::string name = p.filename().string();
  return name.empty() || name.front() == '.' || name == "snapshots" || name == "checkpoint";
}

void walk(const fs::path& root, const fs::path& dir, int depth, const auto& visit) {
  std::error_code ec;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    const fs::path p = it->path();
    if (p.filename().string().front() == '.') continue;
    std::error_code e2;
    // A symlink is followed only when it stays inside root.
    const fs::path canon = fs::canonical(p, e2);
    if (e2 || !inside(root, canon)) continue;
    visit(p, fs::is_directory(canon, e2));
    if (depth > 0 && fs::is_directory(canon, e2) && !skipped_folder(p)) walk(root, p, depth - 1, visit);
  }
}

std::string relative_to(const fs::path& root, const fs::path& p) { return p.lexically_relative(root).generic_string(); }

}  // namespace

std::optional<fs::path> resolve_under(const fs::path& root, std::string_view rel) {
  if (rel.find('\0') != std::string_view::npos || rel.find('\\') != std::string_view::npos) return std::nullopt;
  if (!rel.empty() && rel.front() == '/') return std::nullopt;
  fs::path joined = root;
  if (!rel.empty()) {
    std::size_t start = 0;
    while (true) {
      const std::size_t slash = rel.find('/', start);
      const std::string_view part = rel.substr(start, slash == std::string_view::npos ? slash : slash - start);
      if (part.empty() || part.front() == '.') return std::nullopt;  // "", ".", "..", hidden files
      joined /= std::string(part);
      if (slash == std::string_view::npos) break;
      start = slash + 1;
    }
  }
  std::error_code ec;
  const fs::path canon = fs::canonical(joined, ec);
  if (ec || !inside(root, canon)) return std::nullopt;
  return canon;
}

std::vector<std::string> find_runs(const fs::path& root) {
  std::vector<std::string> runs;
  const auto is_run = [](const fs::path& d) {
    std::error_code ec;
    return fs::is_regular_file(d / "series.csv", ec) || fs::is_regular_file(d / "run.json", ec);
  };
  if (is_run(root)) runs.emplace_back("");
  walk(root, root, 2, [&](const fs::path& p, bool dir) {
    if (dir && !skipped_folder(p) && is_run(p)) runs.push_back(relative_to(root, p));
  });
  std::sort(runs.begin(), runs.end());
  return runs;
}

std::vector<std::string> find_figures(const fs::path& root) {
  std::vector<std::string> out;
  walk(root, root, 3, [&](const fs::path& p, bool dir) {
    if (!dir && p.extension() == ".png") out.push_back(relative_to(root, p));
  });
  std::sort(out.begin(), out.end());
  return out;
}

std::vector<long long> snapshot_cycles(const fs::path& run_dir) {
  std::vector<long long> out;
  std::error_code ec;
  for (fs::directory_iterator it(run_dir / "snapshots", ec), end; !ec && it != end; it.increment(ec)) {
    const fs::path& p = it->path();
    const std::string stem = p.stem().string();
    if (p.extension() != ".xyz" || !all_digits(stem) || stem.size() > 18) continue;
    out.push_back(std::stoll(stem));
  }
  std::sort(out.begin(), out.end());
  return out;
}

fs::path snapshot_path(const fs::path& run_dir, long long cycle) {
  return run_dir / "snapshots" / fmt::format("{:08}.xyz", cycle);
}

fs::path view_page_dir() {
  if (const char* env = std::getenv("GRANSEG_VIEW_PAGE"); env != nullptr && *env != '\0') {
    std::error_code ec;
    if (!fs::is_regular_file(fs::path(env) / "index.html", ec))
      throw InputError(fmt::format("GRANSEG_VIEW_PAGE={}: no index.html there", env));
    return env;
  }
  fs::path found = installed_share_dir("view", fs::path("share") / "view", "index.html");
  if (found.empty())
    throw InputError("granseg view's page is not installed beside it (share/granseg/view); set GRANSEG_VIEW_PAGE "
                     "to its folder");
  return found;
}

}  // namespace granseg
