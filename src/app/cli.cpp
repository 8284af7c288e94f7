// The granseg command line. Parses arguments and hands each subcommand to its function; maps errors to the exit codes (2 bad input, 3 unstable, 1 other); work
// stopped by SIGINT/SIGTERM ends by that signal once its checkpoints are written.
#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <csignal>
#include <cstdio>
#include <optional>

#include "app/bench.hpp"
#include "app/build_info.hpp"
#include "app/cli.hpp"
#include "app/commands.hpp"
#include "app/run_driver.hpp"
#include "app/slab_split.hpp"
#include "core/errors.hpp"
#include "io/run_json.hpp"
#include "scenario/config_parse.hpp"

using namespace granseg;
namespace fs = std::filesystem;

namespace {

// Every option of every subcommand (CLI11 writes into these).
struct Args {
  std::string config, out, dir, figure, sweep_file, system = "saw2d";
  std::vector<std::string> sets, dirs;
  std::optional<std::uint64_t> seed;
  std::optional<double> cycles, cycle;
  int threads = 0, runs = 1, jobs = 0, bench_rounds = 1;
  bool quiet = false, movie = false, quick = false, json = false, keys = false;
  double fps = 10;
  std::vector<int> bench_threads;
  std::int64_t bench_steps = 5000, bench_warmup = 4000;
  std::string host = "127.0.0.1";
  int port = 8080;
};

struct Commands {
  CLI::App *run, *resume, *check, *render, *plot, *ensemble, *paper, *sweep, *bench, *view;
};

void add_run_commands(CLI::App& app, Args& a, Commands& c) {
  c.run = app.add_subcommand("run", "one simulation (no CONFIG: the paper's Fig. 2 system)");
  c.run->add_option("CONFIG", a.config, "TOML config file")->check(CLI::ExistingFile);
  c.run->add_option("--out", a.out, "run directory (default runs/latest)");
  c.run->add_option("--set", a.sets, "override a config key: KEY=VALUE (dotted key)");
  c.run->add_option("--seed", a.seed, "random seed (overrides run.seed)")->check(CLI::NonNegativeNumber);
  c.run->add_option("--threads", a.threads, "threads (0: all cores)");
  c.run->add_flag("--quiet", a.quiet, "no progress display");

  c.resume = app.add_subcommand("resume", "continue a run from its last checkpoint");
  c.resume->add_option("DIR", a.dir, "run directory")->required();
  c.resume->add_option("--cycles", a.cycles, "run N more cycles instead of to the planned end");
  c.resume->add_option("--threads", a.threads, "threads (0: as the run's config)");
  c.resume->add_flag("--quiet", a.quiet, "no progress display");

  c.check = app.add_subcommand("check", "validate a config and print derived numbers");
  c.check->add_option("CONFIG", a.config, "TOML config file")->check(CLI::ExistingFile);
  c.check->add_option("--set", a.sets, "override a config key: KEY=VALUE");
  c.check->add_flag("--keys", a.keys, "print every config key (meaning, allowed values, default) as a Markdown table");

  c.ensemble = app.add_subcommand("ensemble", "N independent runs and their mean");
  c.ensemble->add_option("CONFIG", a.config, "TOML config file")->check(CLI::ExistingFile);
  c.ensemble->add_option("--runs", a.runs, "number of runs")->required();
  c.ensemble->add_option("--jobs", a.jobs, "runs at a time (default: all cores)");
  c.ensemble->add_option("--out", a.out, "ensemble directory (default runs/ensemble)");
  c.ensemble->add_option("--set", a.sets, "override a config key: KEY=VALUE");
  c.ensemble->add_flag("--quiet", a.quiet, "no messages");
  c.ensemble->add_option("--threads", a.threads, "threads per run (default: cores / jobs)");
}

void add_output_commands(CLI::App& app, Args& a, Commands& c) {
  c.render = app.add_subcommand("render", "PNG picture of a run's snapshot");
  c.render->add_option("DIR", a.dir, "run directory")->required();
  c.render->add_option("--cycle", a.cycle, "snapshot nearest this cycle (default: the last)");
  c.render->add_option("--out", a.out,
                       "PNG file (default DIR/figures/snapshot-CYCLE.png; with --movie DIR/figures/movie.mp4)");
  c.render->add_flag("--movie", a.movie, "every snapshot as a frame of an MP4 (needs ffmpeg)");
  c.render->add_option("--fps", a.fps, "frames per second of --movie (default 10)");

  c.plot = app.add_subcommand("plot", "the run's figures (profiles, centre of mass, trajectories, flow)");
  c.plot->add_option("DIR", a.dirs, "run directories")->required();
  c.plot->add_option("--out", a.out, "combined PNG (default: only DIR/figures/*.png)");
}

void add_view_command(CLI::App& app, Args& a, Commands& c) {
  c.view = app.add_subcommand("view", "watch a run (or an ensemble, a paper experiment) in the browser, live while it runs");
  c.view->add_option("DIR", a.dir, "run directory, or a folder of runs")->required()->check(CLI::ExistingDirectory);
  c.view->add_option("--port", a.port, "TCP port (default 8080; 0: any free port)");
  c.view->add_option("--host", a.host, "address to listen on (default 127.0.0.1: this machine only)");
}

void add_experiment_commands(CLI::App& app, Args& a, Commands& c) {
  c.paper = app.add_subcommand("paper", "run and draw a paper figure's experiment: fig1..fig5, flow, laws, separator");
  c.paper->add_option("FIG", a.figure, "fig1, fig2, fig3, fig4, fig5, flow, laws, separator")->required();
  c.paper->add_flag("--quick", a.quick, "a reduced version that finishes in minutes");
  c.paper->add_option("--out", a.out, "output directory (default runs/paper/FIG)");
  c.paper->add_option("--jobs", a.jobs, "runs at a time (default: all cores)");
  c.paper->add_option("--threads", a.threads, "threads per run (default: the cores shared out over the runs at once)");

  c.sweep = app.add_subcommand("sweep", "a grid of ensembles from a sweep file (spread over MPI ranks under mpirun)");
  c.sweep->add_option("SWEEP", a.sweep_file, "sweep TOML file")->required()->check(CLI::ExistingFile);
  c.sweep->add_option("--out", a.out, "sweep directory (default runs/sweep)");
  c.sweep->add_option("--jobs", a.jobs, "runs at a time on this machine (default: all cores)");

  c.bench = app.add_subcommand("bench", "ns per particle-step on a standard system (saw2d, cyl3d, bed3d)");
  c.bench->add_option("--system", a.system, "saw2d (the Fig. 2 system), cyl3d (3D grooved cylinder) or bed3d (3D periodic bed on a flat base)");
  c.bench->add_option("--threads", a.bench_threads, "thread counts to measure (default: 1 and all cores)");
  c.bench->add_option("--steps", a.bench_steps, "timed steps (after the warm-up)");
  c.bench->add_option("--warmup", a.bench_warmup, "untimed steps first (half settling, half driven)");
  c.bench->add_option("--set", a.sets, "override a config key: KEY=VALUE");
  c.bench->add_option("--rounds", a.bench_rounds,
                      "above 1: the thread counts take turns on one engine, steps/rounds steps each a round, "
                      "and the speed ratios are given round by round (for machines whose speed drifts)")
      ->check(CLI::Range(1, 100000));
  c.bench->add_flag("--json", a.json, "one JSON object per measurement");
}

// The status a run left in its run.json ("finished", "stopped", ...).
std::string run_status(const fs::path& dir) {
  const std::string s = read_run_status(dir / "run.json");
  return s.empty() ? "unknown" : s;
}

Config load(const std::string& path, const std::vector<std::string>& sets) {
  return path.empty() ? parse_config_string("", sets, "<defaults>") : parse_config_file(path, sets);
}

// Under mpirun -np N > 1: one system over the ranks, each count of threads per rank in
// turn (default 1); rank 0 prints.
void bench_over_ranks(const Args& a) {
  MpiScope mpi;
  const std::vector<int> threads = a.bench_threads.empty() ? std::vector<int>{1} : a.bench_threads;
  for (int t : threads) {
    const BenchResult r = run_bench_split(a.system, a.sets, t, a.bench_steps, a.bench_warmup);
    if (sweep_detail::launched_rank() != 0) continue;
    fmt::print("{}\n", a.json ? format_bench_json(r) : format_bench_text(r));
    std::fflush(stdout);
  }
}

void bench(Args& a) {
  if (sweep_detail::launched_ranks() > 1) {
    bench_over_ranks(a);
    return;
  }
  if (a.bench_threads.empty()) {
    a.bench_threads.push_back(1);
    if (set_threads(0) > 1) a.bench_threads.push_back(set_threads(0));
  }
  if (a.bench_rounds > 1) {
    const InterleavedBench b =
        run_bench_interleaved(a.system, a.sets, a.bench_threads, a.bench_steps, a.bench_warmup, a.bench_rounds);
    for (const auto& r : b.results) fmt::print("{}\n", a.json ? format_bench_json(r) : format_bench_text(r));
    if (!a.json && b.results.size() > 1) fmt::print("{}\n", format_round_ratios(b));
    return;
  }
  for (int t : a.bench_threads) {
    const BenchResult r = run_bench(a.system, a.sets, t, a.bench_steps, a.bench_warmup);
    fmt::print("{}\n", a.json ? format_bench_json(r) : format_bench_text(r));
    std::fflush(stdout);
  }
}

void dispatch(const Commands& c, Args& a) {
  if (*c.run) {
    Config cfg = load(a.config, a.sets);
    if (a.seed) cfg.run.seed = *a.seed;
    RunOptions opt;
    opt.out = a.out.empty() ? fs::path("runs/latest") : fs::path(a.out);
    opt.threads = a.threads;
    opt.quiet = a.quiet;
    run_simulation(cfg, opt);
    if (!a.quiet) fmt::print("granseg: run {}; outputs in {}\n", run_status(opt.out), opt.out.string());
  } else if (*c.resume) {
    RunOptions opt;
    opt.threads = a.threads;
    opt.quiet = a.quiet;
    resume_simulation(a.dir, a.cycles, opt);
    if (!a.quiet) fmt::print("granseg: run {}; outputs in {}\n", run_status(a.dir), a.dir);
  } else if (*c.check) {
    if (a.keys) print_config_keys();
    else print_check(load(a.config, a.sets), a.config.empty() ? "<defaults>" : a.config);
  } else if (*c.render) {
    if (a.movie && a.cycle) throw InputError("render: --movie uses every snapshot; drop --cycle");
    fmt::print("{}\n", (a.movie ? render_movie(a.dir, a.out, a.fps) : render_run(a.dir, a.cycle, a.out)).string());
  } else if (*c.plot) {
    plot_runs(std::vector<fs::path>(a.dirs.begin(), a.dirs.end()), a.out);
  } else if (*c.paper) {
    run_paper(a.figure, a.quick, a.out, a.jobs, a.threads);
  } else if (*c.sweep) {
    run_sweep(a.sweep_file, a.out.empty() ? fs::path("runs/sweep") : fs::path(a.out), a.jobs);
  } else if (*c.bench) {
    bench(a);
  } else if (*c.view) {
    run_view(a.dir, a.host, a.port);
  } else if (*c.ensemble) {
    run_ensemble(a.config, a.sets, a.runs, a.jobs, a.out.empty() ? fs::path("runs/ensemble") : fs::path(a.out),
                 a.quiet, a.threads);
  }
}

}  // namespace

int granseg::cli_main(int argc, char** argv) {
  CLI::App app{"granseg: vibrated granular layers on a sawtooth base (Rapaport's segregation model)"};
  app.require_subcommand(1);
  app.set_version_flag("--version", fmt::format("granseg {} ({}, kernels {})", build_version(), build_commit(),
                                                build_kernels()));
  Args args;
  Commands commands{};
  add_run_commands(app, args, commands);
  add_output_commands(app, args, commands);
  add_experiment_commands(app, args, commands);
  add_view_command(app, args, commands);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    fmt::print(stderr, "granseg: {}\n", e.what());
    return 2;
  }
  try {
    dispatch(commands, args);
  } catch (const StoppedError& e) {
    fmt::print(stderr, "granseg: {}\n", e.what());
    std::fflush(stderr);
    std::signal(e.signal_number, SIG_DFL);
    std::raise(e.signal_number);
    return 1;  // only if the signal did not end the process
  } catch (const InputError& e) {
    fmt::print(stderr, "granseg: {}\n", e.what());
    return 2;
  } catch (const InstabilityError& e) {
    fmt::print(stderr, "granseg: unstable: {}\n", e.what());
    return 3;
  } catch (const std::exception& e) {
    fmt::print(stderr, "granseg: {}\n", e.what());
    return 1;
  }
  return 0;
}
