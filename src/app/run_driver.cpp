#include "app/run_driver.hpp"

#include <fmt/format.h>
#include <omp.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>

#include "app/build_info.hpp"
#include "app/stop_signal.hpp"
#include "engine/engine.hpp"
#include "io/atomic_file.hpp"
#include "io/checkpoint.hpp"
#include "io/csv_writer.hpp"
#include "core/errors.hpp"
#include "io/run_json.hpp"
#include "io/vtp.hpp"
#include "io/xyz.hpp"
#include "io/csv_reader.hpp"
#include "measure/observers.hpp"
#include "measure/outlet_tally.hpp"
#include "scenario/feed.hpp"
#include "scenario/config_parse.hpp"
#include "scenario/scenario.hpp"

namespace granseg {
namespace fs = std::filesystem;

namespace {

// Steps between events of an output written every `cycles` cycles.
std::int64_t period_steps(const Config& c, double cycles) {
  return std::max<std::int64_t>(1, steps_for_cycles(c, cycles));
}

std::string format_duration(double s) {
  if (!std::isfinite(s) || s < 0) return "?";
  const auto t = static_cast<long long>(s + 0.5);
  if (t >= 3600) return fmt::format("{}h{:02}m", t / 3600, (t / 60) % 60);
  if (t >= 60) return fmt::format("{}m{:02}s", t / 60, t % 60);
  return fmt::format("{}s", t);
}

template <int D>
class Driver {
 public:
  Driver(Config cfg, fs::path dir, const RunOptions& opt) : cfg_(std::move(cfg)), dir_(std::move(dir)), opt_(opt) {
    derived_ = derive(cfg_);
    cylinder_ = D == 3 && cfg_.system.geometry == Geometry::cylinder;
    p_series_ = period_steps(cfg_, cfg_.output.series_every);
    p_profile_ = period_steps(cfg_, cfg_.output.profile_every);
    p_flow_ = period_steps(cfg_, cfg_.output.flow_every);
    p_snapshot_ = period_steps(cfg_, cfg_.output.snapshot_every);
    p_traj_ = period_steps(cfg_, cfg_.output.trajectory_every);
    p_ckpt_ = period_steps(cfg_, cfg_.output.checkpoint_every);
    p_sample_ = std::max<std::int64_t>(1, std::llround(derived_.steps_per_cycle / 10.0));
    end_step_ = derived_.run_steps;
    stop_step_ = end_step_;
  }

  // `resume --cycles N` short of the planned end: stop (checkpointed, status "stopped")
  // at this step instead, leaving the plan as it is.
  void stop_at(std::int64_t step) { stop_step_ = std::min(step, end_step_); }

  void start_fresh() {
    // The initial state first: a bad [initial] file is bad input that must leave the
    // directory (perhaps an earlier run's, with its checkpoint) untouched.
    auto params = make_engine_params<D>(cfg_);
    State<D> s = make_initial_state<D>(cfg_, params);
    fs::create_directories(dir_ / "snapshots");
    fs::create_directories(dir_ / "checkpoint");
    fs::create_directories(dir_ / "figures");
    fs::remove(dir_ / "checkpoint" / "state.bin");
    config_text_ = to_toml(cfg_);
    write_file_atomic(dir_ / "config.toml", config_text_);
    info_.start_time = iso_time_now();
    engine_ = std::make_unique<Engine<D>>(std::move(params), std::move(s));
    init_separator();
    for (std::size_t i = 0; i < engine_->state().size(); ++i)
      ++initial_[engine_->state().species[i] == Species::large ? 1 : 0];
    init_observers();
    open_writers(false);
    set_status("running", "");
    run_loop(engine_->state().step == 0);
  }

  void start_resumed(Checkpoint<D> ck, const std::string& source) {
    // The CSVs are cut back to the sizes the checkpoint recorded: exactly this run's
    // four outputs, never another file a crafted checkpoint might name.
    std::vector<std::string> csvs{"series.csv", "profiles.csv", "flow.csv", "trajectories.csv"};
    if (!cfg_.outlets.empty()) csvs.push_back("outlets.csv");
    if (ck.csv_bytes.size() != csvs.size())
      throw InputError(fmt::format("checkpoint {}: records {} output sizes, expected {}", source,
                                   ck.csv_bytes.size(), csvs.size()));
    for (const auto& name : csvs)
      if (std::count_if(ck.csv_bytes.begin(), ck.csv_bytes.end(), [&](const auto& e) { return e.first == name; }) != 1)
        throw InputError(fmt::format("checkpoint {}: does not record the size of {} once", source, name));
    remove_stale_temporaries();
    // The planned end may have moved (resume --cycles past it): the run's config says so.
    config_text_ = to_toml(cfg_);
    write_file_atomic(dir_ / "config.toml", config_text_);
    info_.start_time = ck.start_time;
    for (const auto& [name, bytes] : ck.csv_bytes) CsvWriter::truncate(dir_ / name, bytes);
    auto params = make_engine_params<D>(cfg_);
    engine_ = std::make_unique<Engine<D>>(std::move(params), std::move(ck.state), true);
    init_separator();
    restore_separator(ck.counters);
    profile_ = ck.profile;
    flow_ = ck.flow;
    open_writers(true);
    set_status("running", "");
    run_loop(false);
  }

 private:
  // Temporaries of atomic writes that a killed run left behind (".NAME.tmp-PID-N").
  void remove_stale_temporaries() {
    for (const fs::path& d : {dir_, dir_ / "snapshots", dir_ / "checkpoint"}) {
      std::error_code ec;
      for (fs::directory_iterator it(d, ec), end; !ec && it != end; it.increment(ec)) {
        const std::string name = it->path().filename().string();
        if (name.size() > 1 && name[0] == '.' && name.find(".tmp-") != std::string::npos && it->is_regular_file(ec))
          fs::remove(it->path(), ec);
      }
    }
  }

  void init_observers() {
    profile_.bins = cfg_.output.profile_bins;
    profile_.radial = cylinder_;
    profile_.lo = 0;
    profile_.hi = cylinder_ ? 0.5 * cfg_.system.width : cfg_.system.width;
    profile_.depth = D == 3 && !cylinder_ ? cfg_.system.depth : 1.0;
    profile_.reset();
    flow_.bin = cfg_.output.flow_bin;
    flow_.z0 = -1.5;
    flow_.bins = std::max(1, static_cast<int>(std::ceil((cfg_.system.height - flow_.z0) / flow_.bin)));
    flow_.radial = cylinder_;
    flow_.reset();
  }

  // The separator: feed and outlets, when the config has them.
  bool separator() const { return cfg_.feed.enabled || !cfg_.outlets.empty(); }
  void init_separator() {
    if (cfg_.feed.enabled) feeder_ = std::make_unique<Feeder<D>>(cfg_, engine_->params());
    tally_ = OutletTally(cfg_.outlets.size());
  }
  std::vector<std::pair<std::string, double>> separator_counters() const {
    auto c = tally_.counters();
    c.emplace_back("initial.small", static_cast<double>(initial_[0]));
    c.emplace_back("initial.large", static_cast<double>(initial_[1]));
    if (feeder_) {
      c.emplace_back("feed.next", static_cast<double>(feeder_->counters.next));
      c.emplace_back("feed.small", static_cast<double>(feeder_->counters.small));
      c.emplace_back("feed.large", static_cast<double>(feeder_->counters.large));
    }
    return c;
  }
  void restore_separator(const std::vector<std::pair<std::string, double>>& c) {
    tally_.restore(c);
    for (const auto& [name, v] : c) {
      const auto n = static_cast<std::uint64_t>(v);
      if (name == "initial.small") initial_[0] = n;
      if (name == "initial.large") initial_[1] = n;
      if (!feeder_) continue;
      if (name == "feed.next") feeder_->counters.next = n;
      if (name == "feed.small") feeder_->counters.small = n;
      if (name == "feed.large") feeder_->counters.large = n;
    }
  }
  // After each step: feed grains in, count the grains that left.
  void separator_step(std::int64_t step) {
    if (feeder_ && step >= 0 && feeder_->insert_due(engine_->state(), step, engine_->base_offset()) > 0)
      engine_->state_changed();
    for (const auto& e : engine_->take_exits()) tally_.record(e.opening, e.species);
  }
  // The steady state over the second half of the run, into run.json: per outlet the
  // throughput (grains per cycle) and share of large grains (the purity of a large
  // product; 1 - it for a small one); per species the recovery; the hold-up.
  void add_separator_summary() {
    series_->sync();
    const NumericTable series = read_numeric_csv(dir_ / "series.csv");
    const double from = 0.5 * cfg_.run.cycles;
    const int c_cycle = series.column("cycle"), c_fs = series.column("fed_small"), c_fl = series.column("fed_large");
    const int c_hs = series.column("held_small"), c_hl = series.column("held_large");
    if (series.rows.empty() || c_fs < 0) return;
    const auto* start = &series.rows.back();
    for (const auto& r : series.rows)
      if (r[static_cast<std::size_t>(c_cycle)] >= from) { start = &r; break; }
    const auto& end = series.rows.back();
    auto col = [](const std::vector<double>& r, int c) { return r[static_cast<std::size_t>(c)]; };
    const double fed_small = col(end, c_fs) - col(*start, c_fs), fed_large = col(end, c_fl) - col(*start, c_fl);
    info_.extra.emplace_back("initial_small", static_cast<double>(initial_[0]));
    info_.extra.emplace_back("initial_large", static_cast<double>(initial_[1]));
    info_.extra.emplace_back("steady_from_cycle", col(*start, c_cycle));
    info_.extra.emplace_back("holdup_small", col(end, c_hs));
    info_.extra.emplace_back("holdup_large", col(end, c_hl));
    if (!outlets_) return;
    outlets_->sync();
    const NumericTable out = read_numeric_csv(dir_ / "outlets.csv");
    const SeparatorSummary sum = summarise_outlets(out.rows, cfg_.outlets.size(), col(*start, c_cycle),
                                                   col(end, c_cycle), fed_small, fed_large);
    for (std::size_t k = 0; k < cfg_.outlets.size(); ++k) {
      info_.extra.emplace_back(fmt::format("outlet{}_throughput", k), sum.throughput[k]);
      info_.extra.emplace_back(fmt::format("outlet{}_large_share", k), sum.large_share[k]);
      info_.extra.emplace_back(fmt::format("outlet{}_recovery_large", k), sum.recovery_of_large[k]);
      info_.extra.emplace_back(fmt::format("outlet{}_recovery_small", k), sum.recovery_of_small[k]);
    }
    info_.extra.emplace_back("recovery_large", sum.recovery_large);
    info_.extra.emplace_back("recovery_small", sum.recovery_small);
  }

  std::uint64_t fed(std::size_t species) const {
    return feeder_ ? (species ? feeder_->counters.large : feeder_->counters.small) : 0;
  }

  void open_writers(bool resume) {
    std::vector<std::string> series{"cycle", "time", "com_large_x", "com_small_x", "com_large_z",
                                    "com_small_z", "kinetic_energy", "max_overlap", "grains"};
    if (cylinder_) { series.push_back("com_large_r"); series.push_back("com_small_r"); }
    if (separator())
      for (const char* c : {"fed_small", "fed_large", "out_small", "out_large", "held_small", "held_large"})
        series.push_back(c);
    series_ = std::make_unique<CsvWriter>(dir_ / "series.csv", series, resume);
    if (!cfg_.outlets.empty())
      outlets_ = std::make_unique<CsvWriter>(
          dir_ / "outlets.csv", std::vector<std::string>{"cycle", "outlet", "small", "large"}, resume);
    profiles_ = std::make_unique<CsvWriter>(
        dir_ / "profiles.csv", std::vector<std::string>{"cycle", cylinder_ ? "r" : "x", "large", "small"}, resume);
    flow_csv_ = std::make_unique<CsvWriter>(dir_ / "flow.csv", std::vector<std::string>{"cycle", "z", "vx"}, resume);
    std::vector<std::string> traj{"id", "species", "cycle", "x"};
    if (D == 3) traj.push_back("y");
    traj.push_back("z");
    traj_ = std::make_unique<CsvWriter>(dir_ / "trajectories.csv", traj, resume);
  }

  double cycle_of(std::int64_t step) const { return static_cast<double>(step) / derived_.steps_per_cycle; }

  void run_loop(bool outputs_at_start) {
    auto& s = engine_->state();
    const auto t_start = std::chrono::steady_clock::now();
    auto t_last = t_start;
    const std::int64_t first = s.step;
    std::string stopped_by;  // set when a signal ended the loop
    try {
      if (outputs_at_start) outputs(s.step);
      while (s.step < stop_step_) {
        // Whole stretches between outputs in one call: the engine then starts each next
        // step inside the last one's force sweep (same bits as step by step).
        engine_->advance(separator() ? 1 : steps_to_next_output(s.step));
        if (separator()) separator_step(s.step);
        if (s.step >= 0) outputs(s.step);
        if (stop_signal() != 0) {
          checkpoint();
          stopped_by = fmt::format("stopped by signal {} at cycle {}", stop_signal(), cycle_of(s.step));
          set_status("stopped", stopped_by);
          finish_progress();
          break;
        }
        const auto now = std::chrono::steady_clock::now();
        if (now - t_last > std::chrono::seconds(1)) {
          t_last = now;
          progress(first, std::chrono::duration<double>(now - t_start).count());
        }
      }
      // Stopped by a signal: run.json already says so; StoppedError is thrown below, outside
      // this try, as the run did not fail.
      if (stopped_by.empty()) {
        if (s.step <= 0 || s.step % p_ckpt_ != 0) checkpoint();
        finish_progress();
        if (s.step < end_step_)
          set_status("stopped", fmt::format("stopped at cycle {} as resume --cycles asked; the run is planned "
                                            "to cycle {}", cycle_of(s.step), cfg_.run.cycles));
        else
          set_status("finished", "");
      }
    } catch (const InputError& e) {
      finish_progress();
      try { set_status("failed", e.what()); } catch (...) {}
      throw;
    } catch (const InstabilityError& e) {
      finish_progress();
      set_status("failed", e.what());
      throw;
    } catch (const std::exception& e) {
      finish_progress();
      try { set_status("failed", e.what()); } catch (...) {}
      throw;
    }
    // Not a success: a script that chains commands must not go on to plot half a run.
    if (!stopped_by.empty())
      throw StoppedError(fmt::format("{}: {}; checkpointed, `granseg resume {}` carries on", dir_.string(),
                                     stopped_by, dir_.string()),
                         stop_signal());
  }

  // Steps from `step` to the next one at which outputs() does something, or the run
  // stops (outputs begin at step 0, after the settling).
  std::int64_t steps_to_next_output(std::int64_t step) const {
    // At most a sample period, so that signals and progress are seen as often as before.
    std::int64_t next = std::min(stop_step_, step + p_sample_);
    if (step < 0) next = std::min<std::int64_t>(next, 0);
    else
      for (std::int64_t p : {p_sample_, p_series_, p_profile_, p_flow_, p_traj_, p_snapshot_, p_ckpt_})
        next = std::min(next, (step / p + 1) * p);
    if (step < end_step_) next = std::min(next, end_step_);
    return std::max<std::int64_t>(1, next - step);
  }

  void outputs(std::int64_t step) {
    auto& s = engine_->state();
    if (step % p_sample_ == 0) {
      profile_.sample(s);
      flow_.sample(s);
    }
    if (step % p_series_ == 0) write_series(step);
    if (step > 0 && step % p_profile_ == 0) write_profile(step);
    if (step > 0 && step % p_flow_ == 0) write_flow(step);
    if (step % p_traj_ == 0) write_trajectories(step);
    if (step % p_snapshot_ == 0 || step == end_step_) write_snapshot(step);
    if (step > 0 && step % p_ckpt_ == 0) checkpoint();
  }

  void write_series(std::int64_t step) {
    const auto& s = engine_->state();
    const SpeciesSummary m = summarise(s);
    std::vector<double> row{cycle_of(step), s.time, m.com_large_x, m.com_small_x, m.com_large_z,
                            m.com_small_z, m.kinetic_energy, engine_->last_max_overlap(),
                            static_cast<double>(s.size())};
    if (cylinder_) { row.push_back(m.com_large_r); row.push_back(m.com_small_r); }
    if (separator()) {
      // The mass balance: fed = out + held for each species, exactly, at every sample
      // (held counts the initial grains too).
      for (std::size_t sp = 0; sp < 2; ++sp) row.push_back(static_cast<double>(fed(sp)));
      for (std::size_t sp = 0; sp < 2; ++sp) row.push_back(static_cast<double>(tally_.out(sp)));
      row.push_back(static_cast<double>(m.small));
      row.push_back(static_cast<double>(m.large));
    }
    series_->row_values(row);
    if (outlets_) {
      for (std::size_t k = 0; k < tally_.interval.size(); ++k)
        outlets_->row_values(std::vector<double>{cycle_of(step), static_cast<double>(k),
                                                 static_cast<double>(tally_.interval[k][0]),
                                                 static_cast<double>(tally_.interval[k][1])});
      tally_.reset_interval();
    }
  }

  void write_profile(std::int64_t step) {
    const double n = static_cast<double>(std::max<std::int64_t>(1, profile_.samples));
    for (int b = 0; b < profile_.bins; ++b) {
      const double m = profile_.measure(b) * n;
      const auto k = static_cast<std::size_t>(b);
      profiles_->row_values(std::vector<double>{cycle_of(step), profile_.centre(b), profile_.large[k] / m,
                                                profile_.small[k] / m});
    }
    profile_.reset();
  }

  void write_flow(std::int64_t step) {
    for (int b = 0; b < flow_.bins; ++b) {
      const auto k = static_cast<std::size_t>(b);
      if (flow_.count[k] <= 0) continue;
      flow_csv_->row_values(std::vector<double>{cycle_of(step), flow_.z0 + (b + 0.5) * flow_.bin,
                                                flow_.sum_v[k] / flow_.count[k]});
    }
    flow_.reset();
  }

  void write_trajectories(std::int64_t step) {
    const auto& s = engine_->state();
    const double c = cycle_of(step);
    for (std::size_t i = 0; i < s.size(); ++i) {
      if (!is_tracked(cfg_.run.seed, s.id[i], cfg_.output.trajectory_fraction)) continue;
      const char* sp = s.species[i] == Species::large ? "large" : "small";
      if constexpr (D == 2) traj_->row(s.id[i], sp, c, s.pos[i][0], s.pos[i][1]);
      else traj_->row(s.id[i], sp, c, s.pos[i][0], s.pos[i][1], s.pos[i][2]);
    }
  }

  void write_snapshot(std::int64_t step) {
    const auto& s = engine_->state();
    const double c = cycle_of(step);
    const auto name = fmt::format("{:08}", std::llround(c));
    const bool periodic = cfg_.system.sides == Sides::periodic && !cylinder_;
    write_file_atomic(dir_ / "snapshots" / (name + ".xyz"),
                      format_xyz<D>(s, c, s.time, cfg_.system.width, cfg_.system.depth,
                                    cfg_.system.height, periodic, D == 3 && !cylinder_));
    write_file_atomic(dir_ / "snapshots" / (name + ".vtp"), format_vtp<D>(s, c));
  }

  void checkpoint() {
    series_->sync(); profiles_->sync(); flow_csv_->sync(); traj_->sync();
    if (outlets_) outlets_->sync();
    Checkpoint<D> ck;
    ck.config_toml = config_text_;
    ck.state = engine_->state();
    ck.profile = profile_;
    ck.flow = flow_;
    ck.csv_bytes = {{"series.csv", series_->bytes()}, {"profiles.csv", profiles_->bytes()},
                    {"flow.csv", flow_csv_->bytes()}, {"trajectories.csv", traj_->bytes()}};
    if (outlets_) ck.csv_bytes.emplace_back("outlets.csv", outlets_->bytes());
    ck.counters = separator_counters();
    ck.start_time = info_.start_time;
    write_file_atomic(dir_ / "checkpoint" / "state.bin", encode_checkpoint(ck));
    set_status("running", "");
  }

  void set_status(const std::string& status, const std::string& message) {
    info_.version = build_version();
    info_.git_commit = build_commit();
    info_.status = status;
    info_.seed = cfg_.run.seed;
    info_.threads = omp_get_max_threads();
    info_.cycles_done = engine_ ? std::max(0.0, cycle_of(engine_->state().step)) : 0.0;
    info_.cycles_planned = cfg_.run.cycles;
    info_.end_time = status == "running" ? "" : iso_time_now();
    info_.message = message;
    info_.extra = {{"grains", static_cast<double>(engine_ ? engine_->state().size() : derived_.grains)},
                   {"gamma", derived_.gamma},
                   {"steps_per_cycle", derived_.steps_per_cycle}};
    if (engine_ && engine_->timings().steps > 0) add_engine_rates();
    if (status == "finished" && separator()) add_separator_summary();
    write_run_json(dir_ / "run.json", info_);
  }

  // How fast this invocation's engine went (since the run or its resume started): the
  // numbers `granseg bench` reports, for the real run.
  void add_engine_rates() {
    const StepTimings& t = engine_->timings();
    const double steps = static_cast<double>(t.steps);
    const double secs = t.forces + t.neighbours + t.integrate;
    const double grains = static_cast<double>(std::max<std::size_t>(1, engine_->state().size()));
    info_.extra.emplace_back("engine_steps", steps);
    info_.extra.emplace_back("engine_ns_per_grain_step", 1e9 * secs / (steps * grains));
    info_.extra.emplace_back("engine_share_forces", t.forces / secs);
    info_.extra.emplace_back("engine_share_neighbours", t.neighbours / secs);
    info_.extra.emplace_back("steps_per_list_rebuild", steps / static_cast<double>(std::max<std::int64_t>(1, t.grain_rebuilds)));
    info_.extra.emplace_back("steps_per_base_list_rebuild", steps / static_cast<double>(std::max<std::int64_t>(1, t.base_rebuilds)));
  }

  void progress(std::int64_t first, double elapsed) {
    if (opt_.quiet || !opt_.progress || !isatty(STDERR_FILENO)) return;
    const auto& s = engine_->state();
    const double done = static_cast<double>(s.step - first);
    const double rate = done / std::max(elapsed, 1e-9);  // steps per second
    const double left = static_cast<double>(end_step_ - s.step) / std::max(rate, 1e-9);
    const char* phase = s.step < 0 ? "settling" : "cycle";
    fmt::print(stderr, "\r{} {:.0f}/{:.0f}  {:.1f} cycles/s  ETA {}   ", phase, cycle_of(s.step),
               cfg_.run.cycles, rate / derived_.steps_per_cycle, format_duration(left));
    progress_shown_ = true;
  }
  void finish_progress() {
    if (progress_shown_) fmt::print(stderr, "\n");
    progress_shown_ = false;
  }

  Config cfg_;
  fs::path dir_;
  RunOptions opt_;
  Derived derived_;
  bool cylinder_ = false;
  std::string config_text_;
  std::unique_ptr<Engine<D>> engine_;
  ProfileAccumulator profile_;
  FlowAccumulator flow_;
  std::unique_ptr<CsvWriter> series_, profiles_, flow_csv_, traj_, outlets_;
  std::unique_ptr<Feeder<D>> feeder_;
  OutletTally tally_;
  std::array<std::uint64_t, 2> initial_{0, 0};  // grains by species (small, large) before settling
  std::int64_t p_series_, p_profile_, p_flow_, p_snapshot_, p_traj_, p_ckpt_, p_sample_, end_step_, stop_step_;
  RunInfo info_;
  bool progress_shown_ = false;
};

}  // namespace

int set_threads(int requested) {
  const int n = requested > 0 ? requested : omp_get_num_procs();
  omp_set_num_threads(n);
  return n;
}

// The stop-signal guard goes up before the state is built (which takes a while for a
// large bed), so a signal at any moment after run.json says "running" ends in a
// checkpoint and "stopped", never in a run.json that says "running" for a dead run.
void run_simulation(const Config& cfg, const RunOptions& options) {
  StopSignalGuard guard;
  set_threads(options.threads > 0 ? options.threads : cfg.run.threads);
  if (cfg.system.dimension == 2) Driver<2>(cfg, options.out, options).start_fresh();
  else Driver<3>(cfg, options.out, options).start_fresh();
}

void resume_simulation(const fs::path& dir, std::optional<double> more_cycles, const RunOptions& options) {
  StopSignalGuard guard;
  const fs::path file = dir / "checkpoint" / "state.bin";
  if (!fs::exists(file)) throw InputError(fmt::format("{}: no checkpoint to resume from", file.string()));
  if (more_cycles && !(std::isfinite(*more_cycles) && *more_cycles > 0))
    throw InputError(fmt::format("--cycles must be a positive number of cycles, got {}", *more_cycles));
  const std::string bytes = read_file(file);
  auto go = [&](auto dim) {
    constexpr int D = decltype(dim)::value;
    Checkpoint<D> ck = decode_checkpoint<D>(bytes, file.string());
    Config cfg = parse_config_string(ck.config_toml, {}, file.string());
    if (cfg.system.dimension != D)
      throw InputError(fmt::format("checkpoint {}: holds a {}D state but its config says system.dimension = {}",
                                   file.string(), D, cfg.system.dimension));
    // --cycles N: N more cycles. Short of the planned end the run stops there and the
    // plan stays; past it, the planned end moves.
    std::optional<std::int64_t> stop;
    if (more_cycles) {
      const std::int64_t at = ck.state.step + std::max<std::int64_t>(1, steps_for_cycles(cfg, *more_cycles));
      if (at > derive(cfg).run_steps) {
        const double done = static_cast<double>(ck.state.step) * cfg.run.dt * cfg.base.frequency;
        cfg.run.cycles = done + *more_cycles;
      } else {
        stop = at;
      }
    }
    set_threads(options.threads > 0 ? options.threads : cfg.run.threads);
    Driver<D> driver(cfg, dir, options);
    if (stop) driver.stop_at(*stop);
    driver.start_resumed(std::move(ck), file.string());
  };
  if (checkpoint_dimension(bytes, file.string()) == 2) go(std::integral_constant<int, 2>{});
  else go(std::integral_constant<int, 3>{});
}

}  // namespace granseg
