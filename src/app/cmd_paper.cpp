// `granseg paper FIG`: runs the experiment behind one of the paper's figures (the
// table is in paper_experiments.cpp), averages its ensembles, draws the figure into
// OUT/figures/ and writes OUT/README.md with the commands, wall times and key numbers.
#include <fmt/format.h>
#include <fmt/ranges.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <tuple>

#include "app/commands.hpp"
#include "app/paper_experiments.hpp"
#include "app/process_pool.hpp"
#include "io/atomic_file.hpp"
#include "io/csv_reader.hpp"
#include "core/errors.hpp"
#include "io/run_json.hpp"
#include "scenario/config_parse.hpp"
#include "scenario/run_plan.hpp"

namespace granseg {
namespace fs = std::filesystem;

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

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

std::string shell_quote(const std::string& s) {
  if (s.find_first_of(" \t\"'\\$`*?[]{}()<>|;&!#~") == std::string::npos && !s.empty()) return s;
  std::string q = "'";
  for (char c : s) {
    if (c == '\'') q += "'\\''";
    else q += c;
  }
  return q + "'";
}

std::string command_line(const std::vector<std::string>& args) {
  std::string s;
  for (const auto& a : args) {
    if (!s.empty()) s += ' ';
    s += shell_quote(a);
  }
  return s;
}

struct Task {
  std::size_t variant = 0;
  fs::path dir;
  std::string key;  // dir relative to the experiment's folder: its row in times.csv
  std::uint64_t seed = 1;
  std::vector<std::string> args;      // argv of the process to start, args[0] the executable
  std::vector<std::string> run_args;  // the `granseg run` that makes this run from scratch
  double wall = 0;
  double cpu = 0;  // user + system time of the run's process(es), over every invocation
  int code = -1;   // exit code; -1 not run
  bool stopped = false;  // stopped by a signal, checkpointed: resumed next time
  bool reused = false;  // finished by an earlier invocation: not run again
};

// OUT/times.csv: wall and CPU seconds spent on each run, summed over the invocations
// that worked on it (a run resumed in a later session keeps its earlier time).
using RunTimes = std::map<std::string, std::pair<double, double>>;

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

// Runs every task not already finished, `jobs` at a time, as separate granseg
// processes; each one's wall and CPU time is added to `times` (saved after each).
// A signal, or a run stopped by one, stops the experiment (see run_process_pool).
// Returns that signal, 0 when every run ended by itself.
int run_pool(std::vector<Task>& tasks, int jobs, const std::string& figure, const fs::path& out,
             RunTimes& times) {
  std::vector<std::size_t> todo;
  std::vector<std::vector<std::string>> commands;
  for (std::size_t k = 0; k < tasks.size(); ++k)
    if (!tasks[k].reused) {
      todo.push_back(k);
      commands.push_back(tasks[k].args);
    }
  std::size_t done = 0;
  PoolPace pace(todo.size(), jobs);
  return run_process_pool(commands, jobs, [&](std::size_t c, const ChildExit& e) {
    Task& t = tasks[todo[c]];
    t.code = e.code;
    // A run stopped by a signal (sent to it alone, or to the whole process group by
    // Ctrl-C) has a checkpoint: the next invocation resumes it.
    t.stopped = stopped_at_checkpoint(t.dir, t.code);
    auto& [wall, cpu] = times[t.key];
    wall += e.wall;
    cpu += e.cpu;
    t.wall = wall;
    t.cpu = cpu;
    write_times(out / "times.csv", times);
    ++done;
    fmt::print(stderr, "paper {}: [{}/{}] {} {} in {:.0f} s ({:.0f} s CPU){}\n", figure, done, todo.size(),
               t.dir.string(),
               t.code == 0  ? "finished"
               : t.stopped ? "stopped at its checkpoint"
                           : fmt::format("FAILED (exit {})", t.code),
               e.wall, e.cpu, pace.ended(t.code == 0, t.wall));
    return t.stopped;
  });
}


fs::path paper_script() { return fs::path(GRANSEG_SOURCE_DIR) / "scripts" / "paper_figures.py"; }

// Draws one of paper_figures.py's figures (`kind`) from the given run or mean folders.
void run_figure_script(const std::string& kind, const fs::path& png, const std::string& title,
                       const std::vector<fs::path>& data_dirs) {
  std::vector<std::string> args{"/usr/bin/python3", paper_script().string(), kind, "--out", png.string(),
                                "--title", title};
  for (const auto& d : data_dirs) args.push_back(d.string());
  run_and_wait(args, fmt::format("paper: the figure script ({})", command_line(args)));
}

// A variant's data: the mean of its runs (written to out/<variant>/mean) or its one run.
fs::path variant_data(const PaperVariant& v, const std::vector<fs::path>& runs, const fs::path& out) {
  if (v.runs <= 1) return runs.front();
  const fs::path mean = out / v.name / "mean";
  average_runs(runs, mean);
  return mean;
}

// ------------------------------------------------------------------ key numbers

std::vector<double> column(const NumericTable& t, const std::string& name) {
  std::vector<double> v;
  const int c = t.column(name);
  if (c < 0) return v;
  for (const auto& r : t.rows) v.push_back(r[static_cast<std::size_t>(c)]);
  return v;
}

// First value, and the mean over the last tenth of the samples (one sample is noisy).
struct StartEnd {
  double start = NAN, end = NAN;
};

StartEnd start_end(const std::vector<double>& v) {
  StartEnd s;
  if (v.empty()) return s;
  s.start = v.front();
  const std::size_t n = std::max<std::size_t>(1, v.size() / 10);
  double sum = 0;
  for (std::size_t i = v.size() - n; i < v.size(); ++i) sum += v[i];
  s.end = sum / static_cast<double>(n);
  return s;
}

struct ComNumbers {
  bool ok = false, radial = false;
  StartEnd large, small;
  double last_cycle = 0;
};

ComNumbers com_numbers(const fs::path& dir) {
  ComNumbers c;
  if (!fs::exists(dir / "series.csv")) return c;
  const NumericTable t = read_numeric_csv(dir / "series.csv");
  if (t.rows.empty()) return c;
  c.radial = t.column("com_large_r") >= 0;
  const std::string axis = c.radial ? "r" : "x";
  c.large = start_end(column(t, "com_large_" + axis));
  c.small = start_end(column(t, "com_small_" + axis));
  c.last_cycle = column(t, "cycle").back();
  c.ok = true;
  return c;
}

// Words for where the large grains ended up relative to the small ones; a gap under 2%
// of the width (radius) is within the run-to-run scatter of these sizes.
std::string direction(const ComNumbers& c, double width) {
  if (!c.ok || std::isnan(c.large.end) || std::isnan(c.small.end)) return "n/a";
  const double gap = c.large.end - c.small.end;
  const double scale = c.radial ? 0.5 * width : width;
  if (std::abs(gap) < 0.02 * scale) return "no clear separation";
  if (c.radial) return gap > 0 ? "large outwards" : "large inwards";
  return gap < 0 ? "large left" : "large right";
}

// Share of the large grains in the left half of the box, from the last profile block
// (0.5 when uniform).
std::optional<double> left_share(const fs::path& dir, double width) {
  if (!fs::exists(dir / "profiles.csv")) return std::nullopt;
  const NumericTable t = read_numeric_csv(dir / "profiles.csv");
  const auto cyc = column(t, "cycle"), x = column(t, "x"), large = column(t, "large");
  if (cyc.empty() || x.empty() || large.empty()) return std::nullopt;
  double left = 0, all = 0;
  for (std::size_t i = 0; i < cyc.size(); ++i) {
    if (cyc[i] != cyc.back()) continue;
    all += large[i];
    if (x[i] < 0.5 * width) left += large[i];
  }
  if (all <= 0) return std::nullopt;
  return left / all;
}

// The flow profile averaged over all blocks but the first (the start-up transient),
// per height bin.
struct FlowNumbers {
  bool ok = false;
  std::vector<double> z, vx;
  int blocks = 0;
};

FlowNumbers flow_numbers(const fs::path& dir) {
  FlowNumbers f;
  if (!fs::exists(dir / "flow.csv")) return f;
  const NumericTable t = read_numeric_csv(dir / "flow.csv");
  const auto cyc = column(t, "cycle"), z = column(t, "z"), vx = column(t, "vx");
  if (cyc.empty() || z.empty() || vx.empty()) return f;
  const double first = *std::min_element(cyc.begin(), cyc.end());
  const bool skip_first = *std::max_element(cyc.begin(), cyc.end()) > first;
  std::map<double, std::pair<double, int>> bins;
  std::map<double, bool> cycles;
  for (std::size_t i = 0; i < cyc.size(); ++i) {
    if (skip_first && cyc[i] == first) continue;
    auto& [sum, n] = bins[z[i]];
    sum += vx[i];
    ++n;
    cycles[cyc[i]] = true;
  }
  for (const auto& [zz, sn] : bins) {
    if (sn.second < static_cast<int>(cycles.size())) continue;  // a height reached only now and then: noise
    f.z.push_back(zz);
    f.vx.push_back(sn.first / sn.second);
  }
  f.blocks = static_cast<int>(cycles.size());
  f.ok = !f.z.empty();
  return f;
}

std::string fmt_num(double v, int digits = 2) {
  if (std::isnan(v)) return "n/a";
  return fmt::format("{:.{}f}", v, digits);
}

// ------------------------------------------------------------------ the experiment

struct VariantResult {
  std::vector<fs::path> runs;  // finished runs
  fs::path data;               // the mean (ensembles) or the run itself
  double wall = 0;             // summed wall time of its runs
  double cpu = 0;              // summed CPU time of its runs
  int failed = 0;
};

std::string figure_kind(PaperFigure f) {
  switch (f) {
    case PaperFigure::strip: return "strip";
    case PaperFigure::profiles: return "profiles";
    case PaperFigure::com: return "com";
    case PaperFigure::trajectories: return "trajectories";
    case PaperFigure::flow: return "flow";
    case PaperFigure::cylinder: return "cylinder";
    case PaperFigure::separator: return "separator";
  }
  return "?";
}

// A stopped experiment still shows what is complete: the variants whose runs all
// finished, averaged as the finished experiment will average them, drawn into `png`
// (centre-of-mass and flow figures only, whose curves stand on their own; a profile or
// a snapshot of part of an ensemble would read as the result). Returns the README's
// paragraph on it, empty when nothing is drawn. A failure to draw is reported there and
// does not change how the stop ends.
std::string draw_partial(const PaperExperiment& e, const std::vector<Task>& tasks, const fs::path& out,
                         const fs::path& png, const std::string& title) {
  fs::remove(png);
  if (e.figure != PaperFigure::com && e.figure != PaperFigure::flow) return "";
  std::vector<std::string> complete;
  try {
    std::vector<fs::path> data_dirs;
    for (std::size_t k = 0; k < e.variants.size(); ++k) {
      std::vector<fs::path> runs;
      bool all = true;
      for (const auto& t : tasks)
        if (t.variant == k) {
          all = all && t.code == 0;
          runs.push_back(t.dir);
        }
      if (!all || runs.empty()) continue;
      data_dirs.push_back(variant_data(e.variants[k], runs, out));
      complete.push_back(e.variants[k].name);
    }
    if (complete.empty()) return "";
    run_figure_script(figure_kind(e.figure), png,
                      fmt::format("{} (partial: {} of {} curves)", title, complete.size(), e.variants.size()),
                      data_dirs);
  } catch (const std::exception& ex) {
    return fmt::format("\nThe partial figure was not drawn: {}\n", ex.what());
  }
  return fmt::format("\nfigures/{}: the {} of {} curves whose runs all finished ({}), each the mean of its runs.\n",
                     png.filename().string(), complete.size(), e.variants.size(), fmt::join(complete, ", "));
}

}  // namespace

void run_paper(const std::string& figure, bool quick, const fs::path& out_arg, int jobs, int threads_per_run) {
  const PaperScale scale = scale_from_env(quick);
  const PaperExperiment e = paper_experiment(figure, scale);  // InputError for unknown names
  const fs::path out = out_arg.empty()
                           ? fs::path("runs/paper") / (scale == PaperScale::full ? figure : figure + "-" + scale_name(scale))
                           : out_arg;
  const int cores = std::max(1, static_cast<int>(sysconf(_SC_NPROCESSORS_ONLN)));
  if (jobs < 1) jobs = cores;

  // Every config is checked before anything runs, so a bad one costs nothing.
  std::vector<Config> configs;
  for (const auto& v : e.variants) configs.push_back(parse_config_string("", v.sets, "paper " + figure + "/" + v.name));

  std::vector<Task> tasks;
  for (std::size_t k = 0; k < e.variants.size(); ++k) {
    const auto& v = e.variants[k];
    for (int r = 0; r < v.runs; ++r) {
      Task t;
      t.variant = k;
      t.dir = v.runs > 1 ? out / v.name / fmt::format("run-{:02}", r + 1) : out / v.name;
      t.seed = configs[k].run.seed + static_cast<std::uint64_t>(r);
      tasks.push_back(t);
    }
  }
  // Cores split evenly over the runs going at once; one run alone gets them all.
  const int concurrent = std::min<int>(jobs, static_cast<int>(tasks.size()));
  const int threads = threads_per_run > 0 ? threads_per_run : std::max(1, cores / std::max(1, concurrent));
  const std::string exe = granseg_executable().string();
  // An earlier invocation's runs are kept where they are this experiment's: finished
  // ones are reused, interrupted ones resumed from their checkpoint (so a long
  // experiment can be carried over several sessions by repeating its command). Any
  // other content of the variant directories (stale runs, means) is removed: it would
  // mix into this experiment's figures.
  fs::create_directories(out / "figures");
  const RunTimes earlier = read_times(out / "times.csv");
  RunTimes times;  // the rows of the runs carried over; fresh runs start at zero
  std::set<fs::path> keep;  // run directories left in place
  std::size_t reused = 0, resumed = 0;
  for (auto& t : tasks) {
    Config expected = configs[t.variant];
    expected.run.seed = t.seed;
    t.key = fs::relative(t.dir, out).generic_string();
    t.run_args = {exe, "run"};
    for (const auto& s : e.variants[t.variant].sets) {
      t.run_args.push_back("--set");
      t.run_args.push_back(s);
    }
    t.run_args.insert(t.run_args.end(), {"--out", t.dir.string(), "--seed", std::to_string(t.seed), "--threads",
                                         std::to_string(threads), "--quiet"});
    switch (run_dir_state(t.dir, expected)) {
      case RunDirState::finished:
        t.reused = true;
        t.code = 0;
        ++reused;
        break;
      case RunDirState::resumable:
        t.args = {exe, "resume", t.dir.string(), "--threads", std::to_string(threads), "--quiet"};
        ++resumed;
        break;
      case RunDirState::none:
        t.args = t.run_args;
        continue;
    }
    keep.insert(t.dir);
    if (const auto it = earlier.find(t.key); it != earlier.end()) {
      times[t.key] = it->second;
      std::tie(t.wall, t.cpu) = it->second;
    }
  }
  for (const auto& v : e.variants) {
    const fs::path vd = out / v.name;
    std::error_code ec;
    if (keep.count(vd) || !fs::is_directory(vd, ec)) continue;
    for (const auto& entry : fs::directory_iterator(vd))
      if (!keep.count(entry.path())) fs::remove_all(entry.path());
  }
  write_times(out / "times.csv", times);
  fmt::print(stderr, "paper {} ({}): {} runs ({} finished already, {} to resume), {} at a time, {} thread(s) each, "
             "into {}\n",
             figure, scale_name(scale), tasks.size(), reused, resumed, concurrent, threads, out.string());

  const std::string title = fmt::format("{}{}", e.caption.substr(0, e.caption.find(':')),
                                        scale == PaperScale::full ? "" : fmt::format(" ({} form)", scale_name(scale)));
  const fs::path partial_png = out / "figures" / (figure + "-partial.png");
  const auto t0 = Clock::now();
  if (const int sig = run_pool(tasks, jobs, figure, out, times); sig != 0) {
    std::size_t finished = 0, stopped = 0, failed = 0;
    for (const auto& t : tasks) {
      if (t.code == 0) ++finished;
      else if (t.stopped) ++stopped;
      else if (t.code > 0) ++failed;
    }
    const std::size_t waiting = tasks.size() - finished - stopped - failed;
    const std::string where = fmt::format(
        "stopped by signal {}: {} of {} runs finished, {} stopped at their checkpoints, {} failed, {} not started",
        sig, finished, tasks.size(), stopped, failed, waiting);
    const std::string partial = draw_partial(e, tasks, out, partial_png, title);
    write_file_atomic(out / "README.md",
                      fmt::format("# granseg paper {}{}: not finished\n\n{} ({}). Run the same command again to carry "
                                  "on: finished runs are kept and stopped ones resume from their checkpoints.\n{}",
                                  figure, scale == PaperScale::full ? "" : " --quick", where, iso_time_now(), partial));
    throw StoppedError(fmt::format("paper {}: {}; run the same command again to carry on", figure, where), sig);
  }
  fs::remove(partial_png);  // the whole figure replaces it
  const double run_wall = seconds_since(t0);

  std::vector<VariantResult> results(e.variants.size());
  for (const auto& t : tasks) {
    auto& r = results[t.variant];
    r.wall += t.wall;
    r.cpu += t.cpu;
    if (t.code == 0) r.runs.push_back(t.dir);
    else ++r.failed;
  }
  for (std::size_t k = 0; k < e.variants.size(); ++k) {
    auto& r = results[k];
    if (!r.runs.empty()) r.data = variant_data(e.variants[k], r.runs, out);
  }

  // ---- figures
  const fs::path figs = out / "figures";
  const fs::path main_png = figs / (figure + ".png");
  std::vector<std::string> figure_notes;
  std::vector<fs::path> data_dirs;
  for (const auto& r : results)
    if (!r.data.empty()) data_dirs.push_back(r.data);
  const auto t_fig = Clock::now();
  std::string figure_error;  // reported after README.md is written, so the numbers survive
  std::string separator_table;  // separator: the operating sweep's table, from the figure script
  if (!data_dirs.empty()) try {
    auto script = [&](const std::string& kind, const fs::path& png) { run_figure_script(kind, png, title, data_dirs); };
    switch (e.figure) {
      case PaperFigure::strip:
        render_run_strip(data_dirs.front(), e.strip_cycles, main_png);
        figure_notes.push_back(fmt::format("figures/{}.png: snapshots at cycles {}", figure,
                                           fmt::join(e.strip_cycles, ", ")));
        break;
      case PaperFigure::profiles: {
        // granseg_plot.py draws the mean's figures into mean/figures; the profiles are this one.
        plot_runs({data_dirs.front()}, {});
        fs::copy_file(data_dirs.front() / "figures" / "profiles.png", main_png, fs::copy_options::overwrite_existing);
        figure_notes.push_back(fmt::format("figures/{}.png: ensemble-mean concentration profiles, normalised by "
                                           "the container mean and smoothed (also {}/figures/)",
                                           figure, fs::relative(data_dirs.front(), out).string()));
        break;
      }
      case PaperFigure::com:
        script("com", main_png);
        figure_notes.push_back(fmt::format("figures/{}.png: ensemble-mean centre of mass of the large grains", figure));
        break;
      case PaperFigure::trajectories:
        script("trajectories", main_png);
        figure_notes.push_back(fmt::format("figures/{}.png: last five trajectory points per tracked grain", figure));
        break;
      case PaperFigure::flow:
        script("flow", main_png);
        figure_notes.push_back(fmt::format("figures/{}.png: ensemble-mean horizontal velocity against height", figure));
        break;
      case PaperFigure::cylinder: {
        const fs::path com_png = figs / (figure + "-com.png");
        script("cylinder", com_png);
        figure_notes.push_back(fmt::format("figures/{}-com.png: radial centre of mass of each species", figure));
        try {
          render_run(data_dirs.front(), std::nullopt, main_png);
          figure_notes.push_back(fmt::format("figures/{}.png: the last snapshot", figure));
        } catch (const std::exception& ex) {
          // The 3D renderer may be missing from this build; the measurement stands anyway.
          figure_notes.push_back(fmt::format("figures/{}.png: not drawn ({})", figure, ex.what()));
          fmt::print(stderr, "paper {}: snapshot not rendered: {}\n", figure, ex.what());
        }
        break;
      }
      case PaperFigure::separator: {
        const fs::path map_png = figs / (figure + "-map.png");
        script("separator", map_png);
        separator_table = read_file(figs / (figure + "-map.md"));
        figure_notes.push_back(fmt::format("figures/{}-map.png: purity of each product over feed rate x large-outlet "
                                           "height, and the outflow of the chosen point", figure));
        const auto at = separator_table.find("best: ");
        const std::string best =
            at == std::string::npos ? "none" : separator_table.substr(at + 6, separator_table.find('\n', at) - at - 6);
        if (best != "none") {
          render_run(best, std::nullopt, main_png);
          figure_notes.push_back(fmt::format("figures/{}.png: the chosen point's last snapshot (feed band and outlets "
                                             "marked)", figure));
          try {
            render_movie(best, figs / (figure + ".mp4"), 10);
            figure_notes.push_back(fmt::format("figures/{}.mp4: the chosen point's run, one frame per snapshot", figure));
          } catch (const std::exception& ex) {
            figure_notes.push_back(fmt::format("figures/{}.mp4: not made ({})", figure, ex.what()));
          }
        }
        break;
      }
    }
  } catch (const std::exception& ex) {
    figure_error = ex.what();
    figure_notes.push_back(fmt::format("drawing failed: {}", ex.what()));
  }
  const double fig_wall = seconds_since(t_fig);
  const double total_wall = seconds_since(t0);

  // ---- README.md: what ran, how long it took, and what it showed
  std::string md;
  md += fmt::format("# granseg paper {} ({} form)\n\n", figure, scale_name(scale));
  md += e.caption + ".\n\n";
  md += fmt::format("Repeat: `granseg paper {}{} --out {}`{}\n\n", figure, scale == PaperScale::quick ? " --quick" : "",
                    out.string(), scale == PaperScale::tiny ? " with GRANSEG_PAPER_SCALE=tiny" : "");
  md += fmt::format("- scale: {}; width {}, {} cycles per run\n", scale_name(scale), e.width, e.cycles);
  md += fmt::format("- runs: {} ({} at a time, {} thread(s) each, {} cores)\n", tasks.size(), concurrent, threads, cores);
  if (reused + resumed > 0)
    md += fmt::format("- carried over from earlier invocations of this command: {} runs finished, {} resumed from "
                      "their checkpoints; per-run times (times.csv) sum every invocation, the wall time below is "
                      "this one's\n",
                      reused, resumed);
  double cpu = 0;
  for (const auto& t : tasks) cpu += t.cpu;
  md += fmt::format("- wall time: {:.0f} s in all ({:.0f} s simulating, {:.0f} s drawing); CPU time of the runs (every invocation) "
                    "{:.0f} s\n",
                    total_wall, run_wall, fig_wall, cpu);
  md += fmt::format("- figure kind: {}\n\n", figure_kind(e.figure));

  md += "## Results\n\n";
  const bool radial = e.figure == PaperFigure::cylinder;
  const std::string ax = radial ? "r" : "x";
  if (e.figure == PaperFigure::separator) {
    md += "Steady state: the second half of each run. Throughput: grains per cycle out of each outlet; purity: "
          "share of the wanted species in each product (large on the left, small on the right); recovery: share "
          "of each species fed that left by its own outlet; hold-up: grains in the box at the end. The chosen "
          "point has the best mean purity among those whose outflow is at least 80% of the feed.\n\n";
    md += separator_table.empty() ? "(no table: the figure step failed)\n" : separator_table;
  } else if (e.figure != PaperFigure::flow) {  // the flow experiment has one species only
    md += fmt::format("| variant | teeth (width) | runs | large com_{0} start | large com_{0} end | small com_{0} end | "
                      "large - small |{1} direction | wall per run (s) | CPU per run (s) |\n",
                      ax, radial ? "" : " large in left half |");
    md += radial ? "|---|---|---|---|---|---|---|---|---|---|\n" : "|---|---|---|---|---|---|---|---|---|---|---|\n";
    for (std::size_t k = 0; k < e.variants.size(); ++k) {
      const auto& r = results[k];
      const ComNumbers c = r.data.empty() ? ComNumbers{} : com_numbers(r.data);
      const auto share = radial || r.data.empty() ? std::nullopt : left_share(r.data, configs[k].system.width);
      const int n = static_cast<int>(r.runs.size()) + r.failed;
      md += fmt::format("| {} | {} ({:.3g}) | {}{} | {} | {} | {} | {} |", e.variants[k].name, configs[k].base.teeth,
                        make_run_plan(configs[k]).tooth_width, r.runs.size(), r.failed ? fmt::format(" ({} failed)", r.failed) : "",
                        fmt_num(c.large.start), fmt_num(c.large.end), fmt_num(c.small.end),
                        fmt_num(c.large.end - c.small.end));
      if (!radial) md += fmt::format(" {} |", share ? fmt_num(*share) : "n/a");
      md += fmt::format(" {} | {:.0f} | {:.0f} |\n", direction(c, configs[k].system.width), n ? r.wall / n : 0.0,
                        n ? r.cpu / n : 0.0);
    }
    md += fmt::format("\nStart: the first sample after settling; end: the mean over the last tenth of the samples "
                      "(of the ensemble mean where runs > 1). Uniform: {}. Variants are named by the paper's tooth "
                      "count; reduced scales keep its tooth width, so they have fewer teeth.\n",
                      radial ? "com_r = R * 2/3 for both species" : "com_x = width / 2, left-half share 0.5");
  }
  if (e.figure == PaperFigure::flow && !results.front().data.empty()) {
    const FlowNumbers f = flow_numbers(results.front().data);
    if (f.ok) {
      const auto hi = std::max_element(f.vx.begin(), f.vx.end()), lo = std::min_element(f.vx.begin(), f.vx.end());
      const auto ih = static_cast<std::size_t>(hi - f.vx.begin()), il = static_cast<std::size_t>(lo - f.vx.begin());
      md += fmt::format("\nFlow (mean of {} blocks after the first): largest vx = {:+.4f} at z = {:.1f}, smallest vx = "
                        "{:+.4f} at z = {:.1f}; {}.\n",
                        f.blocks, *hi, f.z[ih], *lo, f.z[il],
                        *hi > 0 && *lo < 0 ? "oppositely directed flows at different heights" : "one direction only");
      md += "\n| z | vx |\n|---|---|\n";
      for (std::size_t i = 0; i < f.z.size(); ++i) md += fmt::format("| {:.1f} | {:+.4f} |\n", f.z[i], f.vx[i]);
    }
  }

  md += "\n## Figures\n\n";
  for (const auto& n : figure_notes) md += "- " + n + "\n";
  md += "\n## Runs\n\nEach run directory holds its fully resolved config.toml and run.json. The commands make "
        "each run from scratch (an interrupted one was continued with `granseg resume DIR`, which gives the same "
        "files).\n\n";
  for (std::size_t k = 0; k < e.variants.size(); ++k) {
    md += fmt::format("### {}\n\n```\n", e.variants[k].name);
    for (const auto& t : tasks)
      if (t.variant == k) md += command_line(t.run_args) + "\n";
    md += "```\n\n";
  }
  write_file_atomic(out / "README.md", md);

  int failed = 0;
  bool unstable = false;
  for (const auto& t : tasks)
    if (t.code != 0) {
      ++failed;
      unstable |= t.code == 3;
    }
  fmt::print("granseg paper {}: {:.0f} s; figures in {}, summary in {}\n", figure, total_wall, figs.string(),
             (out / "README.md").string());
  if (failed > 0) {
    const std::string msg = fmt::format("paper {}: {} of {} runs failed (see their run.json; {} has the rest)", figure,
                                        failed, tasks.size(), (out / "README.md").string());
    if (unstable) throw InstabilityError(msg);
    throw OutputError(msg);
  }
  if (!figure_error.empty()) throw OutputError(fmt::format("paper {}: {}", figure, figure_error));
}

}  // namespace granseg
