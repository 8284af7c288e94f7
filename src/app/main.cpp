// granseg: the command line. Parses arguments and hands each subcommand to its
// function; maps errors to the contract's exit codes (2 bad input, 3 unstable, 1 other);
// work stopped by SIGINT/SIGTERM ends by that signal once its checkpoints are written.
#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <csignal>
#include <cstdio>
#include <optional>

#include "app/bench.hpp"
#include "app/build_info.hpp"
#include "app/commands.hpp"
#include "app/run_driver.hpp"
#include "core/errors.hpp"
#include "io/run_json.hpp"
#include "scenario/config_parse.hpp"

using namespace granseg;
namespace fs = std::filesystem;

namespace {

// The status a run left in its run.json ("finished", "stopped", ...).
std::string run_status(const fs::path& dir) {
  const std::string s = read_run_status(dir / "run.json");
  return s.empty() ? "unknown" : s;
}

Config load(const std::string& path, const std::vector<std::string>& sets) {
  return path.empty() ? parse_config_string("", sets, "<defaults>") : parse_config_file(path, sets);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"granseg: vibrated granular layers on a sawtooth base (Rapaport's segregation model)"};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string(build_version()) + " (" + build_commit() + ")");

  std::string config;
  std::vector<std::string> sets;
  std::string out;
  std::optional<std::uint64_t> seed;
  int threads = 0;
  bool quiet = false;

  auto* run = app.add_subcommand("run", "one simulation (no CONFIG: the paper's Fig. 2 system)");
  run->add_option("CONFIG", config, "TOML config file")->check(CLI::ExistingFile);
  run->add_option("--out", out, "run directory (default runs/latest)");
  run->add_option("--set", sets, "override a config key: KEY=VALUE (dotted key)");
  run->add_option("--seed", seed, "random seed (overrides run.seed)")->check(CLI::NonNegativeNumber);
  run->add_option("--threads", threads, "threads (0: all cores)");
  run->add_flag("--quiet", quiet, "no progress display");

  std::string dir;
  std::optional<double> cycles;
  auto* resume = app.add_subcommand("resume", "continue a run from its last checkpoint");
  resume->add_option("DIR", dir, "run directory")->required();
  resume->add_option("--cycles", cycles, "run N more cycles instead of to the planned end");
  resume->add_option("--threads", threads, "threads (0: as the run's config)");
  resume->add_flag("--quiet", quiet, "no progress display");

  auto* check = app.add_subcommand("check", "validate a config and print derived numbers");
  check->add_option("CONFIG", config, "TOML config file")->check(CLI::ExistingFile);
  check->add_option("--set", sets, "override a config key: KEY=VALUE");

  std::optional<double> cycle;
  auto* render = app.add_subcommand("render", "PNG picture of a run's snapshot");
  render->add_option("DIR", dir, "run directory")->required();
  render->add_option("--cycle", cycle, "snapshot nearest this cycle (default: the last)");
  render->add_option("--out", out, "PNG file (default DIR/figures/snapshot-CYCLE.png; with --movie DIR/figures/movie.mp4)");
  bool movie = false;
  double fps = 10;
  render->add_flag("--movie", movie, "every snapshot as a frame of an MP4 (needs ffmpeg)");
  render->add_option("--fps", fps, "frames per second of --movie (default 10)");

  std::vector<std::string> dirs;
  auto* plot = app.add_subcommand("plot", "the run's figures (profiles, centre of mass, trajectories, flow)");
  plot->add_option("DIR", dirs, "run directories")->required();
  plot->add_option("--out", out, "combined PNG (default: only DIR/figures/*.png)");

  int runs = 1, jobs = 0;
  auto* ensemble = app.add_subcommand("ensemble", "N independent runs and their mean");
  ensemble->add_option("CONFIG", config, "TOML config file")->check(CLI::ExistingFile);
  ensemble->add_option("--runs", runs, "number of runs")->required();
  ensemble->add_option("--jobs", jobs, "runs at a time (default: all cores)");
  ensemble->add_option("--out", out, "ensemble directory (default runs/ensemble)");
  ensemble->add_option("--set", sets, "override a config key: KEY=VALUE");
  ensemble->add_flag("--quiet", quiet, "no messages");
  ensemble->add_option("--threads", threads, "threads per run (default: cores / jobs)");

  std::string figure;
  bool quick = false;
  auto* paper = app.add_subcommand("paper", "run and draw a paper figure's experiment: fig1..fig5, flow, laws");
  paper->add_option("FIG", figure, "fig1, fig2, fig3, fig4, fig5, flow, laws")->required();
  paper->add_flag("--quick", quick, "a reduced version that finishes in minutes");
  paper->add_option("--out", out, "output directory (default runs/paper/FIG)");
  paper->add_option("--jobs", jobs, "runs at a time (default: all cores)");
  paper->add_option("--threads", threads, "threads per run (default: the cores shared out over the runs at once)");

  std::string sweep_file;
  auto* sweep = app.add_subcommand("sweep", "a grid of ensembles from a sweep file (spread over MPI ranks under mpirun)");
  sweep->add_option("SWEEP", sweep_file, "sweep TOML file")->required()->check(CLI::ExistingFile);
  sweep->add_option("--out", out, "sweep directory (default runs/sweep)");
  sweep->add_option("--jobs", jobs, "runs at a time on this machine (default: all cores)");

  std::string system = "saw2d";
  std::vector<int> bench_threads;
  std::int64_t bench_steps = 5000, bench_warmup = 4000;
  int bench_rounds = 1;
  bool json = false;
  auto* bench = app.add_subcommand("bench", "ns per particle-step on a standard system (saw2d, cyl3d)");
  bench->add_option("--system", system, "saw2d (the Fig. 2 system) or cyl3d (3D grooved cylinder)");
  bench->add_option("--threads", bench_threads, "thread counts to measure (default: 1 and all cores)");
  bench->add_option("--steps", bench_steps, "timed steps (after the warm-up)");
  bench->add_option("--warmup", bench_warmup, "untimed steps first (half settling, half driven)");
  bench->add_option("--set", sets, "override a config key: KEY=VALUE");
  bench->add_option("--rounds", bench_rounds,
                    "above 1: the thread counts take turns on one engine, steps/rounds steps each a round, "
                    "and the speed ratios are given round by round (for machines whose speed drifts)")
      ->check(CLI::Range(1, 100000));
  bench->add_flag("--json", json, "one JSON object per measurement");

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
    if (*run) {
      Config cfg = load(config, sets);
      if (seed) cfg.run.seed = *seed;
      RunOptions opt;
      opt.out = out.empty() ? fs::path("runs/latest") : fs::path(out);
      opt.threads = threads;
      opt.quiet = quiet;
      run_simulation(cfg, opt);
      if (!quiet) fmt::print("granseg: run {}; outputs in {}\n", run_status(opt.out), opt.out.string());
    } else if (*resume) {
      RunOptions opt;
      opt.threads = threads;
      opt.quiet = quiet;
      resume_simulation(dir, cycles, opt);
      if (!quiet) fmt::print("granseg: run {}; outputs in {}\n", run_status(dir), dir);
    } else if (*check) {
      print_check(load(config, sets), config.empty() ? "<defaults>" : config);
    } else if (*render) {
      if (movie && cycle) throw InputError("render: --movie uses every snapshot; drop --cycle");
      fmt::print("{}\n", (movie ? render_movie(dir, out, fps) : render_run(dir, cycle, out)).string());
    } else if (*plot) {
      std::vector<fs::path> paths(dirs.begin(), dirs.end());
      plot_runs(paths, out);
    } else if (*paper) {
      run_paper(figure, quick, out, jobs, threads);
    } else if (*sweep) {
      run_sweep(sweep_file, out.empty() ? fs::path("runs/sweep") : fs::path(out), jobs);
    } else if (*bench) {
      if (bench_threads.empty()) {
        bench_threads.push_back(1);
        if (set_threads(0) > 1) bench_threads.push_back(set_threads(0));
      }
      if (bench_rounds > 1) {
        const InterleavedBench b =
            run_bench_interleaved(system, sets, bench_threads, bench_steps, bench_warmup, bench_rounds);
        for (const auto& r : b.results) fmt::print("{}\n", json ? format_bench_json(r) : format_bench_text(r));
        if (!json && b.results.size() > 1) fmt::print("{}\n", format_round_ratios(b));
      } else {
        for (int t : bench_threads) {
          const BenchResult r = run_bench(system, sets, t, bench_steps, bench_warmup);
          fmt::print("{}\n", json ? format_bench_json(r) : format_bench_text(r));
          std::fflush(stdout);
        }
      }
    } else if (*ensemble) {
      run_ensemble(config, sets, runs, jobs, out.empty() ? fs::path("runs/ensemble") : fs::path(out), quiet, threads);
    }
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
