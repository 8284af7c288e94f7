// `granseg bench` under mpirun -np N > 1: one system in slabs over the ranks
// (app/slab_split.hpp), timed after the warm-up; the compute (each rank's engine) and the
// communication (ghosts, grain exchanges, the per-step reduction) per step.
#include <fmt/format.h>

#include <chrono>

#include "app/bench.hpp"
#include "app/run_driver.hpp"
#include "app/run_setup.hpp"
#include "app/slab_split.hpp"

namespace granseg {
namespace {

template <int D>
BenchResult bench_split(const Config& cfg, const std::string& system, int threads, std::int64_t steps,
                        std::int64_t warmup) {
  set_threads(threads);
  RunSetup<D> setup = make_run_setup<D>(cfg);
  const std::size_t grains = setup.initial.size();
  SlabSplit<D> split(std::move(setup.params), setup.initial, false);
  split.advance(warmup);  // every rank calls it: the step count is broadcast from rank 0
  split.reset_comm();
  split.local().reset_timings();
  split.max_over_ranks(0);  // all ranks start the clock together
  const auto t0 = std::chrono::steady_clock::now();
  split.advance(steps);
  const double wall = split.max_over_ranks(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  const StepTimings& t = split.local().timings();
  const double compute = split.max_over_ranks(t.forces + t.neighbours + t.integrate);
  const CommTally c = split.comm_over_ranks();
  BenchResult r;
  r.system = system;
  r.threads = threads;
  r.grains = grains;
  r.steps = steps;
  r.seconds = wall;
  const double n = static_cast<double>(steps);
  r.ns_per_particle_step = wall * 1e9 / (n * static_cast<double>(grains));
  r.forces = t.forces / wall;
  r.neighbours = t.neighbours / wall;
  r.integrate = t.integrate / wall;
  r.rebuilds = t.grain_rebuilds;
  r.base_rebuilds = t.base_rebuilds;
  r.rebuild_interval = t.grain_rebuilds > 0 ? n / static_cast<double>(t.grain_rebuilds) : 0;
  r.base_rebuild_interval = t.base_rebuilds > 0 ? n / static_cast<double>(t.base_rebuilds) : 0;
  std::tie(r.pairs_per_grain, r.base_pairs_per_grain) = split.local().list_sizes();
  r.ranks = split.ranks();
  r.compute_seconds_per_step = compute / n;
  r.comm_seconds_per_step = c.seconds / n;
  r.comm_bytes_per_step = c.bytes / n;
  r.steps_per_exchange = c.migrations > 0 ? n / static_cast<double>(c.migrations) : 0;
  return r;
}

}  // namespace

BenchResult run_bench_split(const std::string& system, const std::vector<std::string>& sets, int threads,
                            std::int64_t steps, std::int64_t warmup_steps) {
  const Config cfg = bench_config(system, sets, warmup_steps);
  if (cfg.system.dimension == 2) return bench_split<2>(cfg, system, threads, steps, warmup_steps);
  return bench_split<3>(cfg, system, threads, steps, warmup_steps);
}

}  // namespace granseg
