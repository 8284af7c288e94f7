// `granseg paper`: the plan (which runs, which are done) and running what is not.
#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <set>
#include <sstream>
#include <tuple>

#include "app/commands.hpp"
#include "app/paper_job.hpp"
#include "app/process_pool.hpp"
#include "core/errors.hpp"
#include "io/atomic_file.hpp"
#include "scenario/config_parse.hpp"

namespace granseg {
namespace fs = std::filesystem;

namespace {

// GRANSEG_PAPER_SCALE=tiny shrinks every experiment to seconds (for the tests);
// anything else set there is a mistake worth stopping for.
PaperScale scale_from_env(bool quick) {
  const char* v = std::getenv("GRANSEG_PAPER_SCALE");
  if (v == nullptr || *v == '\0') return quick ? PaperScale::quick : PaperScale::full;
  const std::string s = v;
  if (s == "tiny") return PaperScale::tiny;
  if (s == "quick") return PaperScale::quick;
  if (s == "full") return PaperScale::full;
  throw InputError(fmt::format("GRANSEG_PAPER_SCALE must be tiny, quick or full, got '{}'", s));
}

// The granseg binary that runs the simulations: GRANSEG_EXE when set (a test binary
// calling run_paper is not granseg itself), else the running executable.
fs::path granseg_executable() {
  if (const char* v = std::getenv("GRANSEG_EXE"); v != nullptr && *v != '\0') return v;
  return self_executable();
}

RunTimes read_times(const fs::path& file) {
  RunTimes t;
  std::error_code ec;
  if (!fs::is_regular_file(file, ec)) return t;
  std::istringstream in(read_file(file));
  std::string line;
  std::getline(in, line);  // header
  while (std::getline(in, line)) {
    const auto a = line.find(','), b = line.rfind(',');
    if (a == std::string::npos || a == b) continue;
    try {
      t[line.substr(0, a)] = {std::stod(line.substr(a + 1, b - a - 1)), std::stod(line.substr(b + 1))};
    } catch (const std::exception&) {
    }
  }
  return t;
}

void write_times(const fs::path& file, const RunTimes& t) {
  std::string text = "run,wall_s,cpu_s\n";
  for (const auto& [run, wc] : t) text += fmt::format("{},{:.3f},{:.3f}\n", run, wc.first, wc.second);
  write_file_atomic(file, text);
}

std::vector<PaperTask> tasks_of(const PaperExperiment& e, const std::vector<Config>& configs, const fs::path& out) {
  std::vector<PaperTask> tasks;
  for (std::size_t k = 0; k < e.variants.size(); ++k) {
    const auto& v = e.variants[k];
    for (int r = 0; r < v.runs; ++r) {
      PaperTask t;
      t.variant = k;
      t.dir = v.runs > 1 ? out / v.name / fmt::format("run-{:02}", r + 1) : out / v.name;
      t.seed = configs[k].run.seed + static_cast<std::uint64_t>(r);
      tasks.push_back(t);
    }
  }
  return tasks;
}

// An earlier invocation's runs are kept where they are this experiment's: finished ones
// are reused, interrupted ones resumed from their checkpoint (so a long experiment can be
// carried on by repeating its command). Any other content of the variant directories
// (stale runs, means) is removed: it would mix into this experiment's figures.
void reuse_earlier_runs(PaperJob& job, const std::string& exe) {
  const RunTimes earlier = read_times(job.out / "times.csv");
  std::set<fs::path> keep;  // run directories left in place
  for (auto& t : job.tasks) {
    Config expected = job.configs[t.variant];
    expected.run.seed = t.seed;
    t.key = fs::relative(t.dir, job.out).generic_string();
    t.run_args = {exe, "run"};
    for (const auto& s : job.experiment.variants[t.variant].sets) {
      t.run_args.push_back("--set");
      t.run_args.push_back(s);
    }
    t.run_args.insert(t.run_args.end(), {"--out", t.dir.string(), "--seed", std::to_string(t.seed), "--threads",
                                         std::to_string(job.threads), "--quiet"});
    switch (run_dir_state(t.dir, expected)) {
      case RunDirState::finished:
        t.reused = true;
        t.code = 0;
        ++job.reused;
        break;
      case RunDirState::resumable:
        t.args = {exe, "resume", t.dir.string(), "--threads", std::to_string(job.threads), "--quiet"};
        ++job.resumed;
        break;
      case RunDirState::none:
        t.args = t.run_args;
        continue;
    }
    keep.insert(t.dir);
    if (const auto it = earlier.find(t.key); it != earlier.end()) {
      job.times[t.key] = it->second;
      std::tie(t.wall, t.cpu) = it->second;
    }
  }
  for (const auto& v : job.experiment.variants) {
    const fs::path vd = job.out / v.name;
    std::error_code ec;
    if (keep.count(vd) || !fs::is_directory(vd, ec)) continue;
    for (const auto& entry : fs::directory_iterator(vd))
      if (!keep.count(entry.path())) fs::remove_all(entry.path());
  }
}

}  // namespace

PaperJob plan_paper(const std::string& figure, bool quick, const fs::path& out_arg, int jobs, int threads) {
  const PaperScale scale = scale_from_env(quick);
  PaperJob job;
  job.experiment = paper_experiment(figure, scale);  // InputError for unknown names
  const PaperExperiment& e = job.experiment;
  job.out = out_arg.empty()
                ? fs::path("runs/paper") / (scale == PaperScale::full ? figure : figure + "-" + scale_name(scale))
                : out_arg;
  job.cores = std::max(1, static_cast<int>(sysconf(_SC_NPROCESSORS_ONLN)));
  job.jobs = jobs < 1 ? job.cores : jobs;
  // Every config is checked before anything runs, so a bad one costs nothing.
  for (const auto& v : e.variants)
    job.configs.push_back(parse_config_string("", v.sets, "paper " + figure + "/" + v.name));
  job.tasks = tasks_of(e, job.configs, job.out);
  // Cores split evenly over the runs going at once; one run alone gets them all.
  job.concurrent = std::min<int>(job.jobs, static_cast<int>(job.tasks.size()));
  job.threads = threads > 0 ? threads : std::max(1, job.cores / std::max(1, job.concurrent));
  fs::create_directories(job.out / "figures");
  reuse_earlier_runs(job, granseg_executable().string());
  write_times(job.out / "times.csv", job.times);
  job.title = fmt::format("{}{}", e.caption.substr(0, e.caption.find(':')),
                          scale == PaperScale::full ? "" : fmt::format(" ({} form)", scale_name(scale)));
  fmt::print(stderr,
             "paper {} ({}): {} runs ({} finished already, {} to resume), {} at a time, {} thread(s) each, into {}\n",
             figure, scale_name(scale), job.tasks.size(), job.reused, job.resumed, job.concurrent, job.threads,
             job.out.string());
  return job;
}

// Each run's wall and CPU time is added to times.csv as it ends. A signal, or a run
// stopped by one, stops the experiment (see run_process_pool).
int run_paper_tasks(PaperJob& job) {
  std::vector<std::size_t> todo;
  std::vector<std::vector<std::string>> commands;
  for (std::size_t k = 0; k < job.tasks.size(); ++k)
    if (!job.tasks[k].reused) {
      todo.push_back(k);
      commands.push_back(job.tasks[k].args);
    }
  std::size_t done = 0;
  PoolPace pace(todo.size(), job.jobs);
  return run_process_pool(commands, job.jobs, [&](std::size_t c, const ChildExit& e) {
    PaperTask& t = job.tasks[todo[c]];
    t.code = e.code;
    // A run stopped by a signal (sent to it alone, or to the whole process group by
    // Ctrl-C) has a checkpoint: the next invocation resumes it.
    t.stopped = stopped_at_checkpoint(t.dir, t.code);
    auto& [wall, cpu] = job.times[t.key];
    wall += e.wall;
    cpu += e.cpu;
    t.wall = wall;
    t.cpu = cpu;
    write_times(job.out / "times.csv", job.times);
    ++done;
    fmt::print(stderr, "paper {}: [{}/{}] {} {} in {:.0f} s ({:.0f} s CPU){}\n", job.experiment.name, done, todo.size(),
               t.dir.string(),
               t.code == 0  ? "finished"
               : t.stopped ? "stopped at its checkpoint"
                           : fmt::format("FAILED (exit {})", t.code),
               e.wall, e.cpu, pace.ended(t.code == 0, t.wall));
    return t.stopped;
  });
}

std::vector<VariantResult> collect_results(const PaperJob& job) {
  std::vector<VariantResult> results(job.experiment.variants.size());
  for (const auto& t : job.tasks) {
    auto& r = results[t.variant];
    r.wall += t.wall;
    r.cpu += t.cpu;
    if (t.code == 0) r.runs.push_back(t.dir);
    else ++r.failed;
  }
  for (std::size_t k = 0; k < results.size(); ++k)
    if (!results[k].runs.empty()) results[k].data = variant_data(job.experiment.variants[k], results[k].runs, job.out);
  return results;
}

}  // namespace granseg
