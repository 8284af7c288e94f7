#include <fmt/format.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <map>
#include <string_view>

#include "app/commands.hpp"
#include "app/helper_programs.hpp"
#include "app/process_pool.hpp"
#include "io/atomic_file.hpp"
#include "io/csv_reader.hpp"
#include "core/errors.hpp"
#include "io/run_json.hpp"
#include "scenario/config_parse.hpp"

namespace granseg {
namespace fs = std::filesystem;

fs::path self_executable() { return fs::read_symlink("/proc/self/exe"); }

pid_t spawn_process(const std::vector<std::string>& args) {
  std::vector<char*> argv;
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  if (::access(argv[0], X_OK) != 0) throw OutputError(fmt::format("cannot start {}", args[0]));
  // The environment without the launcher's rank variables: a run started by a rank (of a
  // sweep under mpirun) is one process, not a rank of a system spread over the job.
  std::vector<char*> envp;
  for (char** e = environ; *e != nullptr; ++e) {
    const std::string_view v(*e);
    bool rank_variable = false;
    for (const std::string_view name : {"OMPI_COMM_WORLD_SIZE=", "OMPI_COMM_WORLD_RANK=", "PMI_SIZE=", "PMI_RANK=",
                                        "PMIX_RANK="})
      rank_variable = rank_variable || v.substr(0, name.size()) == name;
    if (!rank_variable) envp.push_back(*e);
  }
  envp.push_back(nullptr);
  const pid_t parent = ::getpid();
  const pid_t pid = ::fork();
  if (pid < 0) throw OutputError(fmt::format("cannot start {}", args[0]));
  if (pid == 0) {
    // Only async-signal-safe calls between fork and exec (the parent may be threaded).
    // A child outlives a killed parent only long enough to checkpoint: SIGTERM stops a
    // run cleanly, and the rerun resumes it instead of finding it still writing.
    ::prctl(PR_SET_PDEATHSIG, SIGTERM);
    if (::getppid() != parent) ::_exit(127);
    ::execve(argv[0], argv.data(), envp.data());
    ::_exit(127);
  }
  return pid;
}

void run_and_wait(const std::vector<std::string>& args, const std::string& what) {
  int status = 0;
  waitpid(spawn_process(args), &status, 0);
  if (WIFEXITED(status) && WEXITSTATUS(status) == 0) return;
  // The plotting scripts exit 2 for bad input (a directory without runs): so does granseg.
  if (WIFEXITED(status) && WEXITSTATUS(status) == 2) throw InputError(fmt::format("{} failed: bad input", what));
  throw OutputError(fmt::format("{} failed", what));
}

namespace {

// Columns that identify a row (the rest are averaged).
std::size_t key_columns(const std::string& name) {
  if (name == "series.csv") return 2;  // cycle, time
  return 2;                            // cycle and x / r / z
}

void average_file(const std::vector<fs::path>& runs, const std::string& name, const fs::path& out) {
  std::map<std::vector<double>, std::vector<std::vector<double>>> groups;  // key -> rows
  std::vector<std::vector<double>> order;
  std::vector<std::string> columns;
  for (const auto& r : runs) {
    if (!fs::exists(r / name)) return;
    const NumericTable t = read_numeric_csv(r / name);
    if (columns.empty()) columns = t.columns;
    else if (columns != t.columns) throw InputError(fmt::format("{}: columns differ between runs", (r / name).string()));
    const std::size_t k = key_columns(name);
    for (const auto& row : t.rows) {
      std::vector<double> key(row.begin(), row.begin() + static_cast<long>(k));
      auto [it, fresh] = groups.try_emplace(key);
      if (fresh) order.push_back(key);
      it->second.push_back(row);
    }
  }
  const std::size_t k = key_columns(name);
  std::string text;
  for (std::size_t c = 0; c < columns.size(); ++c) text += (c ? "," : "") + columns[c];
  for (std::size_t c = k; c < columns.size(); ++c) text += "," + columns[c] + "_se";
  text += ",runs\n";
  for (const auto& key : order) {
    const auto& rows = groups[key];
    const double n = static_cast<double>(rows.size());
    std::vector<double> mean(columns.size(), 0.0), se(columns.size(), 0.0);
    for (const auto& row : rows)
      for (std::size_t c = 0; c < columns.size(); ++c) mean[c] += row[c] / n;
    for (const auto& row : rows)
      for (std::size_t c = k; c < columns.size(); ++c) se[c] += (row[c] - mean[c]) * (row[c] - mean[c]);
    for (std::size_t c = k; c < columns.size(); ++c) se[c] = n > 1 ? std::sqrt(se[c] / (n - 1) / n) : 0.0;
    for (std::size_t c = 0; c < k; ++c) mean[c] = key[c];  // keys exactly, not re-summed
    for (std::size_t c = 0; c < columns.size(); ++c) text += fmt::format("{}{}", c ? "," : "", mean[c]);
    for (std::size_t c = k; c < columns.size(); ++c) text += fmt::format(",{}", se[c]);
    text += fmt::format(",{}\n", rows.size());
  }
  write_file_atomic(out / name, text);
}

}  // namespace

void average_runs(const std::vector<fs::path>& run_dirs, const fs::path& mean_dir) {
  fs::create_directories(mean_dir);
  for (const char* name : {"series.csv", "profiles.csv", "flow.csv"}) average_file(run_dirs, name, mean_dir);
  // The mean directory is plottable like a run: give it the first run's config.
  if (!run_dirs.empty() && fs::exists(run_dirs[0] / "config.toml"))
    fs::copy_file(run_dirs[0] / "config.toml", mean_dir / "config.toml", fs::copy_options::overwrite_existing);
}

void run_ensemble(const std::string& config_path, const std::vector<std::string>& sets, int runs, int jobs,
                  const fs::path& dir, bool quiet, int threads_per_run) {
  if (runs < 1) throw InputError("--runs must be at least 1");
  if (jobs < 1) jobs = std::max(1, static_cast<int>(sysconf(_SC_NPROCESSORS_ONLN)));
  const Config cfg = config_path.empty() ? parse_config_string("", sets) : parse_config_file(config_path, sets);
  fs::create_directories(dir);
  if (threads_per_run < 0) throw InputError(fmt::format("--threads = {} must be at least 1 (0: cores / jobs)", threads_per_run));
  // Default: the cores shared out among the runs that go at once.
  const int threads = threads_per_run > 0
                          ? threads_per_run
                          : std::max(1, static_cast<int>(sysconf(_SC_NPROCESSORS_ONLN)) / std::min(jobs, runs));
  const std::string exe = self_executable().string();
  std::vector<fs::path> run_dirs;
  std::vector<std::vector<std::string>> commands;
  for (int k = 0; k < runs; ++k) {
    run_dirs.push_back(dir / fmt::format("run-{:02}", k + 1));
    std::vector<std::string> args{exe, "run"};
    if (!config_path.empty()) args.push_back(config_path);
    for (const auto& s : sets) { args.push_back("--set"); args.push_back(s); }
    args.insert(args.end(), {"--out", run_dirs.back().string(), "--seed",
                             std::to_string(cfg.run.seed + static_cast<std::uint64_t>(k)), "--threads",
                             std::to_string(threads), "--quiet"});
    commands.push_back(std::move(args));
  }
  int failed = 0, stopped = 0, ended = 0;
  PoolPace pace(commands.size(), jobs);
  const int stop = run_process_pool(commands, jobs, [&](std::size_t k, const ChildExit& e) {
    ++ended;
    const bool halted = stopped_at_checkpoint(run_dirs[k], e.code);
    if (halted) ++stopped;
    else if (e.code != 0) ++failed;
    if (!quiet)
      fmt::print(stderr, "ensemble: run {} of {} {}{}\n", k + 1, runs,
                 e.code == 0 ? "finished" : halted ? "stopped at its checkpoint" : "FAILED",
                 pace.ended(e.code == 0, e.wall));
    return halted;
  });
  if (stop != 0)
    throw StoppedError(fmt::format("ensemble: stopped by signal {} with {} of {} runs ended ({} stopped at their "
                                   "checkpoints: `granseg resume {}/run-NN` carries each on); no mean written",
                                   stop, ended, runs, stopped, dir.string()),
                       stop);
  if (failed > 0) throw OutputError(fmt::format("ensemble: {} of {} runs failed (see their run.json)", failed, runs));
  average_runs(run_dirs, dir / "mean");
}

namespace {

// A sweep directory is drawn as its phase diagram (from summary.csv), not as a run.
bool is_sweep_dir(const fs::path& d) { return fs::exists(d / "summary.csv") && fs::is_directory(d / "points"); }

}  // namespace

void plot_runs(const std::vector<fs::path>& dirs, const fs::path& out) {
  const std::string python = plot_python();
  const std::string scripts = scripts_dir().string() + "/";
  std::vector<fs::path> runs;
  for (const auto& d : dirs) {
    if (!is_sweep_dir(d)) { runs.push_back(d); continue; }
    std::vector<std::string> args{python, scripts + "sweep_plot.py", d.string()};
    // --out names one PNG: it goes to the sweep only when the sweep is all there is.
    if (!out.empty() && dirs.size() == 1) { args.push_back("--out"); args.push_back(out.string()); }
    run_and_wait(args, fmt::format("plot: the plotting script for {}", d.string()));
  }
  if (runs.empty()) return;
  std::vector<std::string> args{python, scripts + "granseg_plot.py"};
  if (!out.empty()) { args.push_back("--out"); args.push_back(out.string()); }
  for (const auto& d : runs) args.push_back(d.string());
  run_and_wait(args, fmt::format("plot: the plotting script for {}", runs.front().string()));
}

}  // namespace granseg
