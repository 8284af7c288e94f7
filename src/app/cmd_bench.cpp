// `granseg bench`: ns per particle-step on the contract's named systems, after a
// warm-up, for a list of thread counts, with the engine's own time breakdown.
#include <fmt/format.h>
#include <omp.h>
#include <sys/resource.h>

#include <chrono>

#include "app/bench.hpp"
#include "app/run_driver.hpp"
#include "engine/engine.hpp"
#include "io/errors.hpp"
#include "scenario/config_parse.hpp"
#include "scenario/scenario.hpp"

namespace granseg {

std::vector<std::string> bench_system_sets(const std::string& system) {
  if (system == "saw2d") return {};  // the paper's Fig. 2 system is the default config
  if (system == "cyl3d")
    // The LAMMPS anchor's grooved cylinder: diameter 60, 8 layers, 33% large grains of
    // 1.35-1.5, tooth width 8.2 (the paper's 11 grooves over radius 90).
    return {"system.dimension=3", "system.geometry=cylinder", "system.width=60", "system.height=60",
            "grains.large.diameter=1.5", "grains.large.fraction=0.33", "base.tooth_width=8.2"};
  throw InputError(fmt::format("bench: unknown --system '{}' (known: saw2d, cyl3d)", system));
}

namespace {

double peak_rss_mib() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_maxrss) / 1024.0;
}

template <int D>
BenchResult bench_one(const Config& cfg, const std::string& system, int threads, std::int64_t steps,
                      std::int64_t warmup) {
  set_threads(threads);
  auto params = make_engine_params<D>(cfg);
  State<D> s = make_initial_state<D>(cfg, params);
  Engine<D> engine(std::move(params), std::move(s));
  engine.advance(warmup);  // settling and the first driven cycles
  engine.reset_timings();
  const auto t0 = std::chrono::steady_clock::now();
  engine.advance(steps);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const auto& t = engine.timings();
  BenchResult r;
  r.system = system;
  r.threads = threads;
  r.grains = engine.state().size();
  r.steps = steps;
  r.seconds = wall;
  r.ns_per_particle_step = wall * 1e9 / (static_cast<double>(steps) * static_cast<double>(r.grains));
  r.forces = t.forces / wall;
  r.neighbours = t.neighbours / wall;
  r.integrate = t.integrate / wall;
  r.rebuild_interval = t.grain_rebuilds > 0 ? static_cast<double>(steps) / static_cast<double>(t.grain_rebuilds) : 0;
  r.base_rebuild_interval = t.base_rebuilds > 0 ? static_cast<double>(steps) / static_cast<double>(t.base_rebuilds) : 0;
  r.rss_mib = peak_rss_mib();
  std::tie(r.pairs_per_grain, r.base_pairs_per_grain) = engine.list_sizes();
  return r;
}

}  // namespace

BenchResult run_bench(const std::string& system, const std::vector<std::string>& sets, int threads,
                      std::int64_t steps, std::int64_t warmup_steps) {
  std::vector<std::string> all = bench_system_sets(system);
  all.insert(all.end(), sets.begin(), sets.end());
  Config cfg = parse_config_string("", all, "bench");
  cfg.run.settle_cycles = 0;  // the warm-up below settles the bed
  const std::int64_t settle = warmup_steps / 2;
  cfg.run.settle_cycles = static_cast<double>(settle) * cfg.run.dt * cfg.base.frequency;
  if (cfg.system.dimension == 2) return bench_one<2>(cfg, system, threads, steps, warmup_steps);
  return bench_one<3>(cfg, system, threads, steps, warmup_steps);
}

std::string format_bench_json(const BenchResult& r) {
  return fmt::format(
      "{{\"system\": \"{}\", \"threads\": {}, \"grains\": {}, \"steps\": {}, \"seconds\": {:.6g}, "
      "\"ns_per_particle_step\": {:.6g}, \"particle_steps_per_second\": {:.6g}, \"steps_per_second\": {:.6g}, "
      "\"rebuild_interval\": {:.4g}, \"base_rebuild_interval\": {:.4g}, \"share_forces\": {:.3f}, "
      "\"share_neighbours\": {:.3f}, \"share_integrate\": {:.3f}, \"peak_rss_mib\": {:.1f}, "
      "\"pairs_per_grain\": {:.3f}, \"base_pairs_per_grain\": {:.3f}}}",
      r.system, r.threads, r.grains, r.steps, r.seconds, r.ns_per_particle_step, 1e9 / r.ns_per_particle_step,
      static_cast<double>(r.steps) / r.seconds, r.rebuild_interval, r.base_rebuild_interval, r.forces,
      r.neighbours, r.integrate, r.rss_mib, r.pairs_per_grain, r.base_pairs_per_grain);
}

std::string format_bench_text(const BenchResult& r) {
  return fmt::format(
      "{:6} threads={} grains={} steps={}: {:.1f} ns/particle-step, {:.3g} particle-steps/s, {:.0f} steps/s; "
      "lists rebuilt every {:.1f} steps (base {:.1f}); forces {:.0f}%, neighbours {:.0f}%, integrate {:.0f}%; "
      "peak memory {:.0f} MiB ({:.0f} bytes/grain upper bound); list pairs/grain {:.2f}, base {:.2f}",
      r.system, r.threads, r.grains, r.steps, r.ns_per_particle_step, 1e9 / r.ns_per_particle_step,
      static_cast<double>(r.steps) / r.seconds, r.rebuild_interval, r.base_rebuild_interval, 100 * r.forces,
      100 * r.neighbours, 100 * r.integrate, r.rss_mib, r.rss_mib * 1048576.0 / static_cast<double>(r.grains),
      r.pairs_per_grain, r.base_pairs_per_grain);
}

}  // namespace granseg
