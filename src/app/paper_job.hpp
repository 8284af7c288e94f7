#pragma once
// One invocation of `granseg paper FIG`, in four steps, one file each:
//   plan   (paper_plan.cpp)    the experiment's runs, which are finished, which resume;
//   run    (paper_plan.cpp)    the runs not finished, a few at a time, as processes;
//   draw   (paper_draw.cpp)    the figure from the runs and ensemble means;
//   report (paper_report.cpp)  OUT/README.md: commands, wall times, key numbers.
// cmd_paper.cpp strings them together.
#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "app/paper_experiments.hpp"
#include "scenario/config.hpp"

namespace granseg {

struct PaperTask {
  std::size_t variant = 0;
  std::filesystem::path dir;
  std::string key;  // dir relative to the experiment's folder: its row in times.csv
  std::uint64_t seed = 1;
  std::vector<std::string> args;      // argv of the process to start, args[0] the executable
  std::vector<std::string> run_args;  // the `granseg run` that makes this run from scratch
  double wall = 0;
  double cpu = 0;        // user + system time of the run's process(es), over every invocation
  int code = -1;         // exit code; -1 not run
  bool stopped = false;  // stopped by a signal, checkpointed: resumed next time
  bool reused = false;   // finished by an earlier invocation: not run again
};

// OUT/times.csv: wall and CPU seconds spent on each run, summed over the invocations
// that worked on it (a resumed run keeps its earlier time).
using RunTimes = std::map<std::string, std::pair<double, double>>;

struct PaperJob {
  PaperExperiment experiment;
  std::filesystem::path out;
  std::vector<Config> configs;  // per variant
  std::vector<PaperTask> tasks;
  int jobs = 1, concurrent = 1, threads = 1, cores = 1;
  std::size_t reused = 0, resumed = 0;
  RunTimes times;
  std::string title;  // of the figures
};

// The finished runs of a variant, and the folder its figure reads (the mean or the run).
struct VariantResult {
  std::vector<std::filesystem::path> runs;
  std::filesystem::path data;
  double wall = 0, cpu = 0;  // summed over its runs
  int failed = 0;
};

// What the draw step made: a line per figure for the README, the separator's table,
// and the error that stopped drawing (empty if none).
struct DrawnFigures {
  std::vector<std::string> notes;
  std::string separator_table;
  std::string error;
};

// Plans the experiment into `out`: checks every config, keeps the finished runs of an
// earlier invocation, resumes the interrupted ones, clears anything else in the variant
// folders, writes times.csv.
PaperJob plan_paper(const std::string& figure, bool quick, const std::filesystem::path& out, int jobs, int threads);

// Runs the tasks not finished; returns the signal that stopped them, 0 if none did.
int run_paper_tasks(PaperJob& job);

// The results per variant (its mean computed where it has several runs).
std::vector<VariantResult> collect_results(const PaperJob& job);

DrawnFigures draw_paper_figures(const PaperJob& job, const std::vector<VariantResult>& results);

// A stopped experiment's figure of the variants whose runs all finished (centre-of-mass
// and flow figures only), into `png`; returns the README's paragraph on it.
std::string draw_partial(const PaperJob& job, const std::filesystem::path& png);

struct PaperTimes {
  double total = 0, running = 0, drawing = 0;  // wall seconds of this invocation
};
std::string paper_readme(const PaperJob& job, const std::vector<VariantResult>& results, const DrawnFigures& drawn,
                         const PaperTimes& times);

// The figure script's kind for a figure ("strip", "profiles", ...).
std::string figure_kind(PaperFigure f);

// A variant's data folder: the mean of its runs (written to out/<variant>/mean) or its one run.
std::filesystem::path variant_data(const PaperVariant& v, const std::vector<std::filesystem::path>& runs,
                                   const std::filesystem::path& out);

// Draws one of scripts/paper_figures.py's figures (`kind`) from the given folders.
void run_figure_script(const std::string& kind, const std::filesystem::path& png, const std::string& title,
                       const std::vector<std::filesystem::path>& data_dirs);

// An argument list as a shell command line.
std::string command_line(const std::vector<std::string>& args);

}  // namespace granseg
