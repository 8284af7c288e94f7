#pragma once
// What `granseg view` may read under its directory: request paths resolved safely (no
// way out of the directory: no `..`, no absolute paths, no symlink leading outside, no
// hidden files such as the temporaries a writer renames into place), the runs and
// figures a directory holds, a run's snapshot cycles, and the page's own files.
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace granseg {

// `rel` (a decoded request path, '/'-separated, relative to `root`, which must be
// canonical) as the canonical path of an existing file or folder inside `root`; nullopt
// when `rel` is absolute, holds a NUL, a backslash, an empty, `.` or `..` component or
// one starting with '.', or resolves (through symlinks) to a place outside `root`.
// An empty `rel` is `root` itself.
std::optional<std::filesystem::path> resolve_under(const std::filesystem::path& root, std::string_view rel);

// The runs under `root` (itself included, and folders up to three levels down): folders
// holding series.csv or run.json, as '/'-separated paths relative to `root` ("" for
// `root` itself), sorted; hidden folders and snapshots/ are not searched.
std::vector<std::string> find_runs(const std::filesystem::path& root);

// The PNG pictures under `root` (up to four levels down), relative paths, sorted.
std::vector<std::string> find_figures(const std::filesystem::path& root);

// The cycles of a run's snapshots: files snapshots/NNNNNNNN.xyz whose stem is all digits
// (a temporary being written has another name), ascending.
std::vector<long long> snapshot_cycles(const std::filesystem::path& run_dir);

// The path of snapshot `cycle` in the layout the run driver writes (8 digits or more).
std::filesystem::path snapshot_path(const std::filesystem::path& run_dir, long long cycle);

// The folder of the page (index.html, view.js, view.css): $GRANSEG_VIEW_PAGE when set;
// else share/granseg/view beside the installed library or executable; else the source
// tree's share/view (a build tree). InputError when none holds index.html.
std::filesystem::path view_page_dir();

}  // namespace granseg
