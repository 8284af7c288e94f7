#pragma once
// The granseg subcommands, one function each (the CLI in main.cpp only parses).
#include <sys/types.h>

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "scenario/config.hpp"

namespace granseg {

// `granseg check`: the resolved config and the numbers derived from it.
void print_check(const Config& cfg, const std::string& source);
// `granseg check --keys`: every config key as a Markdown table (docs/config.md holds it).
void print_config_keys();

// `granseg render`: a PNG of a run's snapshot (the last one, or the one nearest `cycle`).
std::filesystem::path render_run(const std::filesystem::path& dir, std::optional<double> cycle,
                                 const std::filesystem::path& out);
// Several snapshots of one run stacked into one picture (the paper's Fig. 1).
// `granseg render DIR --movie`: every snapshot as one frame of an MP4 (ffmpeg), at `fps`
// frames per second; default output DIR/figures/movie.mp4.
std::filesystem::path render_movie(const std::filesystem::path& dir, const std::filesystem::path& out, double fps);

void render_run_strip(const std::filesystem::path& dir, const std::vector<double>& cycles,
                      const std::filesystem::path& out);

// `granseg plot`: the run's figures, drawn by scripts/granseg_plot.py (matplotlib).
void plot_runs(const std::vector<std::filesystem::path>& dirs, const std::filesystem::path& out);

// `granseg ensemble`: `runs` runs with seeds seed, seed+1, ... in dir/run-NN (as
// separate processes, `jobs` at a time, `threads_per_run` threads each; 0: the cores
// shared out), then their mean in dir/mean.
void run_ensemble(const std::string& config_path, const std::vector<std::string>& sets, int runs,
                  int jobs, const std::filesystem::path& dir, bool quiet, int threads_per_run = 0);

// Mean over runs of series.csv, profiles.csv and flow.csv, row by row (rows must
// match: the same cycles and bins), with the standard error in *_se columns.
void average_runs(const std::vector<std::filesystem::path>& run_dirs, const std::filesystem::path& mean_dir);

// The path of the running executable (for spawning runs).
std::filesystem::path self_executable();

// Starts a child process (argv[0] must be a path); OutputError if it cannot start.
pid_t spawn_process(const std::vector<std::string>& args);

// Runs a helper program (the plotting scripts, ffmpeg) to its end: InputError if it
// exits 2 (bad input), OutputError for any other failure.
void run_and_wait(const std::vector<std::string>& args, const std::string& what);

}  // namespace granseg

namespace granseg {

// `granseg paper FIG [--quick]`: runs the experiment behind a paper figure (fig1 ...
// fig5, flow, laws, separator) into `out` and draws it. jobs: runs at a time (0: cores);
// threads: threads per run (0: the cores shared out over the runs going at once).
void run_paper(const std::string& figure, bool quick, const std::filesystem::path& out, int jobs,
               int threads = 0);

// `granseg sweep SWEEP.toml`: a grid of ensembles into `out`, `jobs` runs at a time;
// under mpirun the runs spread over the ranks.
void run_sweep(const std::string& sweep_file, const std::filesystem::path& out, int jobs);

// `granseg view DIR`: serves the page for the run (or runs) under `dir` at host:port
// (port 0: a free one), prints its URL, and serves until SIGINT or SIGTERM.
void run_view(const std::filesystem::path& dir, const std::string& host, int port);

}  // namespace granseg
