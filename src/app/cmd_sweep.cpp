// `granseg sweep SWEEP.toml`: a grid of ensembles (CONTRACT.md, "Sweep file").
//
//   DIR/sweep.toml                 copy of the sweep file
//   DIR/points/NAME/config.toml    the point's resolved config (the base seed)
//   DIR/points/NAME/run-NN/        one `granseg run` each, seed = base seed + NN - 1
//   DIR/points/NAME/mean/          average_runs over the point's finished runs
//   DIR/summary.csv                per point: axis values, METRIC_mean, METRIC_se, runs
//
// NAME joins "key=value" per axis with "__" (base.teeth=20__grains.large.diameter=1.2),
// characters other than [A-Za-z0-9._+=-] becoming '_'. A run counts as done when its
// run.json says "finished" and its config.toml reads as the point's config (a key added
// to granseg since counts with its default: config_file_matches); a run with that config
// that was stopped by a signal or killed is resumed from its checkpoint (exact restart).
// So rerunning the same command after a kill or a Ctrl-C (or after editing the grid)
// carries on exactly the missing, unfinished or stale runs, and the summary, computed
// only from finished runs' files in grid order, comes out bit for bit the same.
//
// SIGINT / SIGTERM to a local sweep stop it like `paper`: no new run starts, the runs
// going checkpoint, nothing is summarised, and the sweep ends by that signal.
//
// Runs are child processes of the binary (GRANSEG_RUN_BINARY in the environment names
// another one: the tests, whose own executable is the test runner, use it). Locally
// `jobs` run at a time, the longest (cycles x grains) first; under mpirun the ranks
// share them through rank 0's work queue (sweep_mpi.cpp).
#include <fmt/format.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <functional>
#include <map>
#include <numeric>
#include <optional>

#include "app/commands.hpp"
#include "app/process_pool.hpp"
#include "io/atomic_file.hpp"
#include "core/errors.hpp"
#include "io/run_json.hpp"
#include "app/run_metrics.hpp"
#include "scenario/config_parse.hpp"
#include "scenario/run_plan.hpp"
#include "scenario/sweep_parse.hpp"

namespace granseg {
namespace fs = std::filesystem;

// Shared with sweep_mpi.cpp, which declares them too: this feature has no private header.
namespace sweep_detail {
std::vector<std::string> run_command(const std::vector<std::string>& args, int threads);
pid_t spawn_run(const std::vector<std::string>& args, int threads);
int exit_code_of(int wait_status);
int launched_ranks();
int launched_rank();
#ifdef GRANSEG_HAVE_MPI
bool run_mpi_queue(const std::function<std::vector<std::vector<std::string>>()>& prepare,
                   const std::function<void(std::size_t, int)>& report, const std::function<void()>& finish);
#endif
}  // namespace sweep_detail

namespace sweep_detail {

// `granseg <args> [--threads N]` as a full command line.
std::vector<std::string> run_command(const std::vector<std::string>& args, int threads) {
  const char* other = std::getenv("GRANSEG_RUN_BINARY");
  std::vector<std::string> full{other && *other ? std::string(other) : self_executable().string()};
  full.insert(full.end(), args.begin(), args.end());
  if (threads > 0) { full.emplace_back("--threads"); full.push_back(std::to_string(threads)); }
  return full;
}

// Starts it (spawn_process: the child gets SIGTERM, and checkpoints, if the sweep dies).
pid_t spawn_run(const std::vector<std::string>& args, int threads) {
  return spawn_process(run_command(args, threads));
}

int exit_code_of(int wait_status) {
  if (WIFEXITED(wait_status)) return WEXITSTATUS(wait_status);
  if (WIFSIGNALED(wait_status)) return 128 + WTERMSIG(wait_status);
  return 1;
}

namespace {
int env_int(const char* name) {
  const char* v = std::getenv(name);
  return v && *v ? std::atoi(v) : -1;
}
}  // namespace

// The launcher's environment says whether this process is one of several MPI ranks
// (OpenMPI's mpirun, MPICH's Hydra, Slurm's srun with PMIx); 1 when not launched.
int launched_ranks() {
  for (const char* name : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE"})
    if (const int n = env_int(name); n > 0) return n;
  if (std::getenv("PMIX_RANK") != nullptr)
    if (const int n = env_int("SLURM_NTASKS"); n > 0) return n;
  return 1;
}

int launched_rank() {
  for (const char* name : {"OMPI_COMM_WORLD_RANK", "PMI_RANK", "PMIX_RANK"})
    if (const int r = env_int(name); r >= 0) return r;
  return 0;
}

}  // namespace sweep_detail

namespace {


struct Point {
  std::string name;
  std::vector<std::string> values;  // axis value text, as given to --set
  fs::path dir;
  Config cfg;
  std::vector<std::string> sets;
};

struct Task {
  std::size_t point = 0, run = 0;
  double cost = 0;
  std::vector<std::string> args;
};

std::string safe_name_part(std::string_view s) {
  std::string out;
  for (const char c : s) {
    const bool keep = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                      c == '.' || c == '_' || c == '+' || c == '=' || c == '-';
    if (c == '"') continue;
    const char put = keep ? c : '_';
    if (put == '_' && !out.empty() && out.back() == '_') continue;
    out += put;
  }
  while (!out.empty() && out.back() == '_') out.pop_back();
  return out;
}

// A TOML value's text as a CSV field: strings without their quotes, and quoted by CSV's
// rules when the text holds a comma or a quote (arrays do).
std::string csv_field(std::string text) {
  if (text.size() >= 2 && text.front() == '"' && text.back() == '"') text = text.substr(1, text.size() - 2);
  if (text.find_first_of(",\"\n") == std::string::npos) return text;
  std::string out = "\"";
  for (const char c : text) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + "\"";
}

class Sweep {
 public:
  Sweep(std::string file, fs::path out) : file_(std::move(file)), out_(std::move(out)) {}

  // Reads the grid, writes the point directories, clears every run that is not done,
  // and returns the children's arguments, longest runs first.
  std::vector<std::vector<std::string>> prepare() {
    const SweepSpec spec = parse_sweep_file(file_);
    runs_ = spec.runs;
    for (const auto& [key, values] : spec.axes) axis_keys_.push_back(key);
    const std::string base = spec.config_path.empty() ? "" : fs::absolute(spec.config_path).string();
    const auto grid = sweep_points(spec);
    std::map<std::string, int> seen;
    for (std::size_t p = 0; p < grid.size(); ++p) {
      Point pt;
      pt.sets = grid[p];
      std::string name;
      for (std::size_t a = 0; a < axis_keys_.size(); ++a) {
        const std::string& kv = grid[p][spec.sets.size() + a];
        pt.values.push_back(kv.substr(axis_keys_[a].size() + 1));
        name += (a ? "__" : "") + safe_name_part(kv);
      }
      if (name.empty()) name = "point";
      // Names must stay unique and fit a file name even when the values do not.
      if (name.size() > 200) name = fmt::format("point-{:04}", p + 1);
      if (seen[name]++ > 0) name += fmt::format("__{:04}", p + 1);
      pt.name = name;
      pt.dir = out_ / "points" / name;
      try {
        pt.cfg = base.empty() ? parse_config_string("", pt.sets, "<defaults>") : parse_config_file(base, pt.sets);
      } catch (const InputError& e) {
        throw InputError(fmt::format("sweep: point {}: {}", name, e.what()));
      }
      points_.push_back(std::move(pt));
    }

    fs::create_directories(out_ / "points");
    write_file_atomic(out_ / "sweep.toml", read_file(file_));
    std::size_t done = 0, resumed = 0;
    for (std::size_t p = 0; p < points_.size(); ++p) {
      const Point& pt = points_[p];
      fs::create_directories(pt.dir);
      write_if_changed(pt.dir / "config.toml", to_toml(pt.cfg));
      const RunPlan d = make_run_plan(pt.cfg);
      const double cost = static_cast<double>(d.settle_steps + d.run_steps) * static_cast<double>(d.grains);
      for (int k = 0; k < runs_; ++k) {
        const fs::path rd = run_dir(p, k);
        if (done_metrics(p, k)) { ++done; continue; }
        Task t{p, static_cast<std::size_t>(k), cost, {}};
        Config expected = pt.cfg;
        expected.run.seed = seed(p, k);
        if (run_dir_state(rd, expected) == RunDirState::resumable) {
          t.args = {"resume", rd.string(), "--quiet"};
          ++resumed;
        } else {
          fs::remove_all(rd);  // partial without a checkpoint, or stale: start it over
          t.args = {"run"};
          if (!base.empty()) t.args.push_back(base);
          for (const auto& s : pt.sets) { t.args.emplace_back("--set"); t.args.push_back(s); }
          t.args.insert(t.args.end(), {"--seed", std::to_string(seed(p, k)), "--quiet", "--out", rd.string()});
        }
        tasks_.push_back(std::move(t));
      }
    }
    std::stable_sort(tasks_.begin(), tasks_.end(), [](const Task& a, const Task& b) { return a.cost > b.cost; });
    fmt::print(stderr, "sweep: {} points x {} runs: {} to run ({} resumed from their checkpoints), {} finished already\n",
               points_.size(), runs_, tasks_.size(), resumed, done);
    std::vector<std::vector<std::string>> out;
    for (const auto& t : tasks_) out.push_back(t.args);
    return out;
  }

  // Returns true for a run stopped by a signal at its checkpoint (a signal sent to it
  // alone stops the sweep too: see run_process_pool).
  bool report(std::size_t i, int code, const std::string& pace = "") {
    const Task& t = tasks_.at(i);
    ++reported_;
    const bool stopped = stopped_at_checkpoint(run_dir(t.point, static_cast<int>(t.run)), code);
    if (stopped) ++stopped_;
    else if (code != 0) ++failed_;
    fmt::print(stderr, "sweep: [{}/{}] {}/run-{:02} {}{}\n", reported_, tasks_.size(), points_[t.point].name,
               t.run + 1,
               code == 0 ? "finished"
               : stopped ? "stopped at its checkpoint"
                         : fmt::format("FAILED (exit code {})", code),
               pace);
    return stopped;
  }

  // After a signal: where the sweep stands, and no summary (half a grid is no result).
  [[noreturn]] void stopped(int sig) const {
    const std::size_t ended = reported_ - stopped_ - failed_;
    throw StoppedError(fmt::format("sweep: stopped by signal {}: {} of {} runs to go finished, {} stopped at their "
                                   "checkpoints, {} failed, {} not started; no summary. Run the same command "
                                   "again to carry on (finished runs are kept, stopped ones resume)",
                                   sig, ended, tasks_.size(), stopped_, failed_, tasks_.size() - reported_),
                       sig);
  }

  // summary.csv (and each point's mean/) from the finished runs; then the failures.
  void finish() {
    std::string text;
    for (const auto& k : axis_keys_) text += csv_field(k) + ",";
    for (const auto& m : metric_names()) text += m + "_mean," + m + "_se,";
    text += "runs\n";
    int missing = 0;
    for (std::size_t p = 0; p < points_.size(); ++p) {
      std::vector<std::vector<double>> values;  // per run, the metrics
      std::vector<fs::path> finished;
      for (int k = 0; k < runs_; ++k) {
        const auto m = done_metrics(p, k);
        if (!m) { ++missing; continue; }
        finished.push_back(run_dir(p, k));
        values.push_back(*m);
      }
      if (!finished.empty()) {
        try {
          average_runs(finished, points_[p].dir / "mean");
        } catch (const std::exception& e) {
          fmt::print(stderr, "sweep: point {}: no mean/ ({})\n", points_[p].name, e.what());
        }
      }
      for (const auto& v : points_[p].values) text += csv_field(v) + ",";
      for (std::size_t m = 0; m < metric_names().size(); ++m) {
        const auto [mean, se] = mean_and_se(values, m);
        text += fmt::format("{},{},", mean, se);
      }
      text += fmt::format("{}\n", finished.size());
    }
    write_file_atomic(out_ / "summary.csv", text);
    fmt::print(stderr, "sweep: summary in {}\n", (out_ / "summary.csv").string());
    if (missing > 0)
      throw OutputError(fmt::format("sweep: {} of {} runs did not finish (see their run.json); summary.csv "
                                    "has the finished ones; the same command again retries the rest",
                                    missing, points_.size() * static_cast<std::size_t>(runs_)));
  }

 private:
  fs::path run_dir(std::size_t p, int k) const { return points_[p].dir / fmt::format("run-{:02}", k + 1); }
  std::uint64_t seed(std::size_t p, int k) const { return points_[p].cfg.run.seed + static_cast<std::uint64_t>(k); }

  // The metrics of run k of point p if it is done: finished, with this sweep's config,
  // and measurable (a finished run whose files were damaged is run again).
  std::optional<std::vector<double>> done_metrics(std::size_t p, int k) {
    const auto key = std::make_pair(p, k);
    if (const auto it = measured_.find(key); it != measured_.end()) return it->second;
    const fs::path rd = run_dir(p, k);
    if (read_run_status(rd / "run.json") != "finished") return std::nullopt;
    Config c = points_[p].cfg;
    c.run.seed = seed(p, k);
    if (!config_file_matches((rd / "config.toml").string(), c)) return std::nullopt;
    try {
      return measured_[key] = metric_values(measure_run(rd));
    } catch (const InputError& e) {
      fmt::print(stderr, "sweep: {}/run-{:02} cannot be measured ({}); it will be run again\n", points_[p].name,
                 k + 1, e.what());
      return std::nullopt;
    }
  }

  static void write_if_changed(const fs::path& file, const std::string& text) {
    std::error_code ec;
    if (fs::exists(file, ec)) {
      try {
        if (read_file(file) == text) return;
      } catch (const InputError&) {
      }
    }
    write_file_atomic(file, text);
  }

  // Mean and standard error of metric m over the runs where it is defined; the
  // standard error needs two runs.
  static std::pair<double, double> mean_and_se(const std::vector<std::vector<double>>& values, std::size_t m) {
    double sum = 0;
    std::size_t n = 0;
    for (const auto& v : values)
      if (std::isfinite(v[m])) { sum += v[m]; ++n; }
    if (n == 0) return {NAN, NAN};
    const double mean = sum / static_cast<double>(n);
    if (n < 2) return {mean, NAN};
    double ss = 0;
    for (const auto& v : values)
      if (std::isfinite(v[m])) ss += (v[m] - mean) * (v[m] - mean);
    return {mean, std::sqrt(ss / static_cast<double>(n - 1) / static_cast<double>(n))};
  }

  std::string file_;
  fs::path out_;
  int runs_ = 1;
  std::vector<std::string> axis_keys_;
  std::vector<Point> points_;
  std::vector<Task> tasks_;
  std::map<std::pair<std::size_t, int>, std::vector<double>> measured_;  // runs found done
  std::size_t reported_ = 0, stopped_ = 0, failed_ = 0;
};

void run_local(Sweep& sweep, int jobs) {
  const auto tasks = sweep.prepare();
  if (jobs < 1) jobs = std::max(1, static_cast<int>(sysconf(_SC_NPROCESSORS_ONLN)));
  // Runs side by side get one thread each; a lone run uses what its config says.
  const int threads = jobs > 1 ? 1 : 0;
  std::vector<std::vector<std::string>> commands;
  for (const auto& args : tasks) commands.push_back(sweep_detail::run_command(args, threads));
  PoolPace pace(commands.size(), jobs);
  const int sig = run_process_pool(commands, jobs, [&](std::size_t k, const ChildExit& e) {
    return sweep.report(k, e.code, pace.ended(e.code == 0, e.wall));
  });
  if (sig != 0) sweep.stopped(sig);
  sweep.finish();
}

}  // namespace

void run_sweep(const std::string& sweep_file, const fs::path& out, int jobs) {
  const fs::path dir = fs::absolute(out.empty() ? fs::path("runs/sweep") : out);
  Sweep sweep(sweep_file, dir);
#ifdef GRANSEG_HAVE_MPI
  if (sweep_detail::launched_ranks() > 1 &&
      sweep_detail::run_mpi_queue([&] { return sweep.prepare(); },
                                  [&](std::size_t k, int code) { sweep.report(k, code); },
                                  [&] { sweep.finish(); }))
    return;
#else
  if (sweep_detail::launched_ranks() > 1) {
    // Without MPI the ranks cannot share the queue: rank 0 does it all, the others leave
    // rather than run the same grid into the same directories.
    if (sweep_detail::launched_rank() != 0) return;
    fmt::print(stderr, "sweep: this granseg was built without MPI; rank 0 runs the whole sweep\n");
  }
#endif
  run_local(sweep, jobs);
}

}  // namespace granseg
