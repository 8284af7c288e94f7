#include "app/run_driver.hpp"

#include <fmt/format.h>
#include <omp.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <memory>

#include "app/build_info.hpp"
#include "app/observer_list.hpp"
#include "app/run_setup.hpp"
#include "app/separator_run.hpp"
#include "app/slab_split.hpp"
#include "app/snapshot_writer.hpp"
#include "app/stop_signal.hpp"
#include "core/errors.hpp"
#include "engine/engine.hpp"
#include "io/atomic_file.hpp"
#include "io/checkpoint.hpp"
#include "io/csv_writer.hpp"
#include "io/run_json.hpp"
#include "scenario/config_parse.hpp"
#include "scenario/scenario.hpp"

namespace granseg {
namespace fs = std::filesystem;

namespace {

std::string format_duration(double s) {
  if (!std::isfinite(s) || s < 0) return "?";
  const auto t = static_cast<long long>(s + 0.5);
  if (t >= 3600) return fmt::format("{}h{:02}m", t / 3600, (t / 60) % 60);
  if (t >= 60) return fmt::format("{}m{:02}s", t / 60, t % 60);
  return fmt::format("{}s", t);
}

// A run from its start or its checkpoint to its end (or a signal): the engine advanced in
// whole stretches between outputs, the observers sampled and written on their schedules,
// snapshots, checkpoints, progress and run.json.
template <int D>
class Driver {
 public:
  Driver(Config cfg, fs::path dir, const RunOptions& opt)
      : cfg_(std::move(cfg)), dir_(std::move(dir)), opt_(opt), plan_(make_run_plan(cfg_)) {
    p_snapshot_ = plan_.period_steps(cfg_.output.snapshot_every);
    p_ckpt_ = plan_.period_steps(cfg_.output.checkpoint_every);
    p_sample_ = sample_period(plan_);
    end_step_ = plan_.run_steps;
    stop_step_ = end_step_;
  }

  // `resume --cycles N` short of the planned end: stop (checkpointed, status "stopped")
  // at this step instead, leaving the plan as it is.
  void stop_at(std::int64_t step) { stop_step_ = std::min(step, end_step_); }

  void start_fresh() {
    // The initial state first: a bad [initial] file is bad input that must leave the
    // directory (perhaps an earlier run's, with its checkpoint) untouched.
    RunSetup<D> setup = make_run_setup<D>(cfg_);
    fs::create_directories(dir_ / "snapshots");
    fs::create_directories(dir_ / "checkpoint");
    fs::create_directories(dir_ / "figures");
    fs::remove(dir_ / "checkpoint" / "state.bin");
    config_text_ = to_toml(cfg_);
    write_file_atomic(dir_ / "config.toml", config_text_);
    info_.start_time = iso_time_now();
    make_engine(std::move(setup.params), std::move(setup.initial), false);
    start_parts(false);
    run_loop(state().step == 0);
  }

  void start_resumed(Checkpoint<D> ck, const std::string& source) {
    observers_ = make_observers<D>(cfg_, plan_);
    // The CSVs are cut back to the sizes the checkpoint recorded: exactly this run's
    // outputs, never another file a crafted checkpoint might name.
    if (ck.csv_bytes.size() != observers_.size())
      throw InputError(fmt::format("checkpoint {}: records {} output sizes, expected {}", source, ck.csv_bytes.size(),
                                   observers_.size()));
    for (const auto& o : observers_) {
      const std::string file = std::string(o->name()) + ".csv";
      if (std::count_if(ck.csv_bytes.begin(), ck.csv_bytes.end(), [&](const auto& e) { return e.first == file; }) != 1)
        throw InputError(fmt::format("checkpoint {}: does not record the size of {} once", source, file));
    }
    remove_stale_temporaries();
    // The planned end may have moved (resume --cycles past it): the run's config says so.
    config_text_ = to_toml(cfg_);
    write_file_atomic(dir_ / "config.toml", config_text_);
    info_.start_time = ck.start_time;
    for (const auto& [name, bytes] : ck.csv_bytes) CsvWriter::truncate(dir_ / name, bytes);
    make_engine(make_engine_params<D>(cfg_, plan_), std::move(ck.state), true);
    for (const auto& o : observers_) {
      const std::string* block = ck.block(o->name());
      if (!block) throw InputError(fmt::format("checkpoint {}: has no block '{}'", source, o->name()));
      o->restore(*block);
    }
    separator_ = std::make_unique<SeparatorRun<D>>(cfg_, plan_, engine());
    if (separator_->active()) separator_->restore(ck.blocks, source);
    start_parts(true);
    run_loop(false);
  }

 private:
  // One process's engine, or this rank's share of the system under mpirun -np N > 1
  // (app/slab_split.hpp; the driver runs on rank 0 only).
  void make_engine(EngineParams<D> params, State<D> state, bool forces_valid) {
    params_ = params;  // the whole system's (a rank's engine may hold only its share)
    if (sweep_detail::launched_ranks() > 1) split_ = std::make_unique<SlabSplit<D>>(std::move(params), state, forces_valid);
    else engine_ = std::make_unique<Engine<D>>(std::move(params), std::move(state), forces_valid);
  }
  bool has_engine() const { return engine_ || split_; }
  Engine<D>& engine() { return split_ ? split_->local() : *engine_; }
  const Engine<D>& engine() const { return split_ ? split_->local() : *engine_; }
  // The whole state (gathered from the ranks after each stretch).
  const State<D>& state() const { return split_ ? split_->whole() : engine_->state(); }
  double max_overlap() const { return split_ ? split_->max_overlap() : engine_->last_max_overlap(); }
  void advance(std::int64_t steps) {
    if (split_) split_->advance(steps);
    else engine_->advance(steps);
  }

  // The observers, their CSV files, the snapshots and the separator, then status running.
  void start_parts(bool resume) {
    if (observers_.empty()) observers_ = make_observers<D>(cfg_, plan_);
    if (!separator_) separator_ = std::make_unique<SeparatorRun<D>>(cfg_, plan_, engine());
    for (const auto& o : observers_)
      writers_.emplace_back(dir_ / (std::string(o->name()) + ".csv"), o->columns(), resume);
    std::optional<double> resumed_at;
    if (resume) resumed_at = plan_.cycle_of(state().step);
    snapshots_ = std::make_unique<SnapshotWriter<D>>(cfg_, plan_, params_, dir_, resumed_at);
    set_status("running", "");
  }

  // Temporaries of atomic writes that a killed run left behind (".NAME.tmp-PID-N").
  void remove_stale_temporaries() {
    for (const fs::path& d : {dir_, dir_ / "snapshots", dir_ / "geometry", dir_ / "checkpoint"}) {
      std::error_code ec;
      for (fs::directory_iterator it(d, ec), end; !ec && it != end; it.increment(ec)) {
        const std::string name = it->path().filename().string();
        if (name.size() > 1 && name[0] == '.' && name.find(".tmp-") != std::string::npos && it->is_regular_file(ec))
          fs::remove(it->path(), ec);
      }
    }
  }

  Frame<D> frame(std::int64_t step, std::span<const GrainExit> exits = {}) const {
    return Frame<D>{state(), step, plan_.cycle_of(step), max_overlap(), exits,
                    separator_->active() ? &separator_->counts() : nullptr};
  }

  void run_loop(bool outputs_at_start) {
    const auto& s = state();
    const auto t_start = std::chrono::steady_clock::now();
    auto t_last = t_start;
    const std::int64_t first = s.step;
    std::string stopped_by;  // set when a signal ended the loop
    try {
      if (outputs_at_start) outputs(s.step);
      while (s.step < stop_step_) {
        // Whole stretches between outputs in one call: the engine then starts each next
        // step inside the last one's force sweep (same bits as step by step). The
        // separator feeds and counts after every step.
        advance(separator_->active() ? 1 : steps_to_next_output(s.step));
        const std::vector<GrainExit> exits = separator_->step(engine());
        const Frame<D> after = frame(s.step, exits);
        for (const auto& o : observers_) o->on_step(after);
        if (s.step >= 0) outputs(s.step);
        if (stop_signal() != 0) {
          checkpoint();
          stopped_by = fmt::format("stopped by signal {} at cycle {}", stop_signal(), plan_.cycle_of(s.step));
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
      // Stopped by a signal: run.json already says so; StoppedError is thrown below, as
      // the run did not fail.
      if (stopped_by.empty()) {
        if (s.step <= 0 || s.step % p_ckpt_ != 0) checkpoint();
        finish_progress();
        if (s.step < end_step_)
          set_status("stopped", fmt::format("stopped at cycle {} as resume --cycles asked; the run is planned "
                                            "to cycle {}", plan_.cycle_of(s.step), cfg_.run.cycles));
        else
          set_status("finished", "");
      }
    } catch (const std::exception& e) {
      finish_progress();
      try {
        set_status("failed", e.what());
      } catch (...) {
      }
      throw;
    }
    if (split_) split_->finish();
    // Not a success: a script that chains commands must not go on to plot half a run.
    if (!stopped_by.empty())
      throw StoppedError(fmt::format("{}: {}; checkpointed, `granseg resume {}` carries on", dir_.string(), stopped_by,
                                     dir_.string()),
                         stop_signal());
  }

  // Steps from `step` to the next one at which outputs() does something, or the run
  // stops (outputs begin at step 0, after the settling); at most a sample period, so that
  // signals and progress are seen often.
  std::int64_t steps_to_next_output(std::int64_t step) const {
    std::int64_t next = std::min(stop_step_, step + p_sample_);
    auto at_next = [&](std::int64_t p) {
      if (p > 0) next = std::min(next, (step / p + 1) * p);
    };
    if (step < 0) {
      next = std::min<std::int64_t>(next, 0);
    } else {
      for (std::int64_t p : {p_sample_, p_snapshot_, p_ckpt_}) at_next(p);
      for (const auto& o : observers_) {
        at_next(o->schedule().sample_every);
        at_next(o->schedule().write_every);
      }
    }
    if (step < end_step_) next = std::min(next, end_step_);
    return std::max<std::int64_t>(1, next - step);
  }

  void outputs(std::int64_t step) {
    const Frame<D> f = frame(step);
    for (std::size_t k = 0; k < observers_.size(); ++k) {
      Observer<D>& o = *observers_[k];
      const Schedule when = o.schedule();
      if (when.samples_at(step)) o.sample(f);
      if (!when.writes_at(step)) continue;
      rows_.clear();
      o.write(f, rows_);
      for (const Row& row : rows_) writers_[k].row_cells(row);
    }
    if (step % p_snapshot_ == 0 || step == end_step_) snapshots_->write(state(), plan_.cycle_of(step));
    if (step > 0 && step % p_ckpt_ == 0) checkpoint();
  }

  void checkpoint() {
    for (auto& w : writers_) w.sync();
    Checkpoint<D> ck;
    ck.config_toml = config_text_;
    ck.state = state();
    for (std::size_t k = 0; k < observers_.size(); ++k) {
      ck.csv_bytes.emplace_back(std::string(observers_[k]->name()) + ".csv", writers_[k].bytes());
      ck.blocks.emplace_back(std::string(observers_[k]->name()), observers_[k]->save());
    }
    if (separator_->active())
      for (auto& b : separator_->save()) ck.blocks.push_back(std::move(b));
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
    info_.cycles_done = has_engine() ? std::max(0.0, plan_.cycle_of(state().step)) : 0.0;
    info_.cycles_planned = cfg_.run.cycles;
    info_.end_time = status == "running" ? "" : iso_time_now();
    info_.message = message;
    info_.extra = {{"grains", static_cast<double>(has_engine() ? state().size() : plan_.grains)},
                   {"gamma", plan_.gamma},
                   {"steps_per_cycle", plan_.steps_per_cycle}};
    if (has_engine() && engine().timings().steps > 0) add_engine_rates();
    if (split_) add_split();
    if (status == "finished" && separator_ && separator_->active()) {
      for (auto& w : writers_) w.sync();
      for (auto& e : separator_->summary(dir_)) info_.extra.push_back(std::move(e));
    }
    write_run_json(dir_ / "run.json", info_);
  }

  // How fast this invocation's engine went (since the run or its resume started): the
  // numbers `granseg bench` reports, for the real run.
  void add_engine_rates() {
    const StepTimings& t = engine().timings();
    const double steps = static_cast<double>(t.steps);
    const double secs = t.forces + t.neighbours + t.integrate;
    const double grains = static_cast<double>(std::max<std::size_t>(1, engine().state().size()));
    info_.extra.emplace_back("engine_steps", steps);
    info_.extra.emplace_back("engine_ns_per_grain_step", 1e9 * secs / (steps * grains));
    info_.extra.emplace_back("engine_share_forces", t.forces / secs);
    info_.extra.emplace_back("engine_share_neighbours", t.neighbours / secs);
    info_.extra.emplace_back("steps_per_list_rebuild",
                             steps / static_cast<double>(std::max<std::int64_t>(1, t.grain_rebuilds)));
    info_.extra.emplace_back("steps_per_base_list_rebuild",
                             steps / static_cast<double>(std::max<std::int64_t>(1, t.base_rebuilds)));
  }

  // The decomposition: ranks, cell columns along x and their width, each slab's first
  // column, and rank 0's communication per step.
  void add_split() {
    info_.extra.emplace_back("mpi_ranks", split_->ranks());
    info_.extra.emplace_back("mpi_x_columns", split_->columns());
    info_.extra.emplace_back("mpi_column_width", split_->column_width());
    for (int r = 0; r < split_->ranks(); ++r)
      info_.extra.emplace_back(fmt::format("mpi_slab_{}_first_column", r), split_->slab_starts()[static_cast<std::size_t>(r)]);
    const CommTally c = split_->comm();
    if (c.steps > 0) {
      info_.extra.emplace_back("mpi_rank0_bytes_per_step", c.bytes / static_cast<double>(c.steps));
      info_.extra.emplace_back("mpi_rank0_comm_seconds_per_step", c.seconds / static_cast<double>(c.steps));
      info_.extra.emplace_back("mpi_grain_exchanges", static_cast<double>(c.migrations));
    }
  }

  void progress(std::int64_t first, double elapsed) {
    if (opt_.quiet || !opt_.progress || !isatty(STDERR_FILENO)) return;
    const auto& s = state();
    const double done = static_cast<double>(s.step - first);
    const double rate = done / std::max(elapsed, 1e-9);  // steps per second
    const double left = static_cast<double>(end_step_ - s.step) / std::max(rate, 1e-9);
    const char* phase = s.step < 0 ? "settling" : "cycle";
    fmt::print(stderr, "\r{} {:.0f}/{:.0f}  {:.1f} cycles/s  ETA {}   ", phase, plan_.cycle_of(s.step),
               cfg_.run.cycles, rate / plan_.steps_per_cycle, format_duration(left));
    progress_shown_ = true;
  }
  void finish_progress() {
    if (progress_shown_) fmt::print(stderr, "\n");
    progress_shown_ = false;
  }

  Config cfg_;
  fs::path dir_;
  RunOptions opt_;
  RunPlan plan_;
  std::string config_text_;
  std::unique_ptr<Engine<D>> engine_;
  EngineParams<D> params_;
  std::unique_ptr<SlabSplit<D>> split_;
  ObserverList<D> observers_;
  std::vector<CsvWriter> writers_;  // one per observer
  std::vector<Row> rows_;           // an observer's rows, reused
  std::unique_ptr<SnapshotWriter<D>> snapshots_;
  std::unique_ptr<SeparatorRun<D>> separator_;
  std::int64_t p_snapshot_, p_ckpt_, p_sample_, end_step_, stop_step_;
  RunInfo info_;
  bool progress_shown_ = false;
};

}  // namespace

int set_threads(int requested) {
  const int n = requested > 0 ? requested : omp_get_num_procs();
  omp_set_num_threads(n);
  return n;
}

// Under mpirun -np N > 1 (app/slab_split.hpp): the checks every rank makes alike first
// (bad input ends every rank the same way), then rank 0 drives the run and the other
// ranks follow it; a failure after that, on any rank, ends the whole job with its exit
// code (mpirun reports the rank), leaving the last checkpoint as it was.
template <int D>
void run_split(const Config& cfg, const EngineParams<D>& params, const std::function<void()>& drive,
               const std::function<void()>& follow) {
  const int ranks = sweep_detail::launched_ranks();
  if (cfg.feed.enabled || !cfg.outlets.empty())
    throw InputError(fmt::format("mpirun -np {}: the separator (feed, outlets) runs on one process only; run it "
                                 "without mpirun", ranks));
  SlabSplit<D>::check(params, ranks);
  MpiScope mpi;
  try {
    if (sweep_detail::launched_rank() == 0) drive();
    else follow();
  } catch (const StoppedError&) {
    throw;  // rank 0, after the others were let go
  } catch (const std::exception& e) {
    const int code = dynamic_cast<const InputError*>(&e) ? 2 : dynamic_cast<const InstabilityError*>(&e) ? 3 : 1;
    fmt::print(stderr, "granseg: rank {} of {}: {}{}\n", sweep_detail::launched_rank(), ranks,
               code == 3 ? "unstable: " : "", e.what());
    abort_job(code);
  }
}

template <int D>
void run_fresh(const Config& cfg, const RunOptions& options) {
  if (sweep_detail::launched_ranks() <= 1) {
    Driver<D>(cfg, options.out, options).start_fresh();
    return;
  }
  run_split<D>(
      cfg, make_engine_params<D>(cfg, make_run_plan(cfg)), [&] { Driver<D>(cfg, options.out, options).start_fresh(); },
      [&] {
        RunSetup<D> setup = make_run_setup<D>(cfg);
        SlabSplit<D> split(std::move(setup.params), setup.initial, false);
        split.follow();
      });
}

// The stop-signal guard goes up before the state is built (which takes a while for a
// large bed), so a signal at any moment after run.json says "running" ends in a
// checkpoint and "stopped", never in a run.json that says "running" for a dead run.
void run_simulation(const Config& cfg, const RunOptions& options) {
  StopSignalGuard guard;
  set_threads(options.threads > 0 ? options.threads : cfg.run.threads);
  if (cfg.system.dimension == 2) run_fresh<2>(cfg, options);
  else run_fresh<3>(cfg, options);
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
      const RunPlan plan = make_run_plan(cfg);
      const std::int64_t at = ck.state.step + std::max<std::int64_t>(1, plan.steps_for(*more_cycles));
      if (at > plan.run_steps) {
        const double done = static_cast<double>(ck.state.step) * cfg.run.dt * cfg.base.frequency;
        cfg.run.cycles = done + *more_cycles;
      } else {
        stop = at;
      }
    }
    set_threads(options.threads > 0 ? options.threads : cfg.run.threads);
    auto drive = [&] {
      Driver<D> driver(cfg, dir, options);
      if (stop) driver.stop_at(*stop);
      driver.start_resumed(std::move(ck), file.string());
    };
    if (sweep_detail::launched_ranks() <= 1) {
      drive();
      return;
    }
    const EngineParams<D> params = make_engine_params<D>(cfg, make_run_plan(cfg));
    run_split<D>(cfg, params, drive, [&] {
      SlabSplit<D> split(params, ck.state, true);
      split.follow();
    });
  };
  if (checkpoint_dimension(bytes, file.string()) == 2) go(std::integral_constant<int, 2>{});
  else go(std::integral_constant<int, 3>{});
}

}  // namespace granseg
