// `granseg bench`: ns per particle-step on the contract's named systems, after a
// warm-up, for a list of thread counts, with the engine's own time breakdown.
#include <fmt/format.h>
#include <omp.h>
#include <sys/resource.h>

#include <algorithm>
#include <chrono>

#include "app/bench.hpp"
#include "app/run_driver.hpp"
#include "app/run_setup.hpp"
#include "engine/engine.hpp"
#include "engine/threading.hpp"
#include "core/errors.hpp"
#include "scenario/config_parse.hpp"

namespace granseg {

std::vector<std::string> bench_system_sets(const std::string& system) {
  if (system == "saw2d") return {};  // the paper's Fig. 2 system is the default config
  if (system == "cyl3d")
    // The grooved cylinder of the LAMMPS comparison (bench/lammps): diameter 60, 8 layers,
    // 33% large grains of 1.35-1.5, tooth width 8.2 (the paper's 11 grooves over radius 90).
    return {"system.dimension=3", "system.geometry=cylinder", "system.width=60", "system.height=60",
            "grains.large.diameter=1.5", "grains.large.fraction=0.33", "base.tooth_width=8.2"};
  if (system == "bed3d")
    // The like-for-like 3D bed of the LAMMPS comparison (bench/lammps/in.bed3d): 40 x 40,
    // periodic sides, a flat base, 8 layers (13 369 spheres), linear spring k = 1000, the
    // history-free transverse force, dt 0.005, skin 0.3.
    return {"system.dimension=3", "system.geometry=box", "system.width=40", "system.depth=40",
            "system.sides=periodic", "base.shape=flat", "contact.law=linear", "contact.stiffness=1000"};
  throw InputError(fmt::format("bench: unknown --system '{}' (known: saw2d, cyl3d, bed3d)", system));
}

namespace {

double median_of(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const std::size_t m = v.size();
  return m % 2 ? v[m / 2] : 0.5 * (v[m / 2 - 1] + v[m / 2]);
}

double peak_rss_mib() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_maxrss) / 1024.0;
}

// Runs `steps` timed steps on `threads` threads and adds them to r (seconds, steps, list
// builds and the engine's breakdown, in seconds until finish() makes it shares); returns
// their wall seconds.
template <int D>
double time_steps(Engine<D>& engine, int threads, std::int64_t steps, BenchResult& r) {
  set_threads(threads);
  if (team_suits(threads)) r.hand_offs_ns.push_back(1e9 * team_hand_off_seconds(threads, 2000));
  engine.reset_timings();
  const auto t0 = std::chrono::steady_clock::now();
  engine.advance(steps);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const auto& t = engine.timings();
  r.threads = threads;
  r.steps += steps;
  r.seconds += wall;
  r.forces += t.forces;
  r.neighbours += t.neighbours;
  r.integrate += t.integrate;
  r.rebuilds += t.grain_rebuilds;
  r.base_rebuilds += t.base_rebuilds;
  return wall;
}

template <int D>
void finish(const Engine<D>& engine, const std::string& system, BenchResult& r) {
  r.system = system;
  r.grains = engine.state().size();
  const double steps = static_cast<double>(r.steps);
  r.ns_per_particle_step = r.seconds * 1e9 / (steps * static_cast<double>(r.grains));
  r.forces /= r.seconds;
  r.neighbours /= r.seconds;
  r.integrate /= r.seconds;
  r.rebuild_interval = r.rebuilds > 0 ? steps / static_cast<double>(r.rebuilds) : 0;
  r.base_rebuild_interval = r.base_rebuilds > 0 ? steps / static_cast<double>(r.base_rebuilds) : 0;
  r.rss_mib = peak_rss_mib();
  std::tie(r.pairs_per_grain, r.base_pairs_per_grain) = engine.list_sizes();
  r.hand_off_ns = median_of(r.hand_offs_ns);
}

template <int D>
Engine<D> warmed_engine(const Config& cfg, int threads, std::int64_t warmup) {
  set_threads(threads);
  RunSetup<D> setup = make_run_setup<D>(cfg);
  Engine<D> engine(std::move(setup.params), std::move(setup.initial));
  engine.advance(warmup);  // settling and the first driven cycles
  return engine;
}

template <int D>
BenchResult bench_one(const Config& cfg, const std::string& system, int threads, std::int64_t steps,
                      std::int64_t warmup) {
  Engine<D> engine = warmed_engine<D>(cfg, threads, warmup);
  BenchResult r;
  time_steps(engine, threads, steps, r);
  finish(engine, system, r);
  return r;
}

template <int D>
InterleavedBench bench_interleaved(const Config& cfg, const std::string& system, const std::vector<int>& threads,
                                   std::int64_t steps, std::int64_t warmup, int rounds) {
  Engine<D> engine = warmed_engine<D>(cfg, threads.front(), warmup);
  InterleavedBench out;
  out.results.resize(threads.size());
  out.round_seconds.assign(threads.size(), std::vector<double>(static_cast<std::size_t>(rounds)));
  const std::int64_t per_round = std::max<std::int64_t>(1, steps / rounds);
  for (int k = 0; k < rounds; ++k)
    for (std::size_t c = 0; c < threads.size(); ++c)
      out.round_seconds[c][static_cast<std::size_t>(k)] = time_steps(engine, threads[c], per_round, out.results[c]);
  for (auto& r : out.results) finish(engine, system, r);
  return out;
}

}  // namespace

Config bench_config(const std::string& system, const std::vector<std::string>& sets, std::int64_t warmup_steps) {
  std::vector<std::string> all = bench_system_sets(system);
  all.insert(all.end(), sets.begin(), sets.end());
  Config cfg = parse_config_string("", all, "bench");
  const std::int64_t settle = warmup_steps / 2;  // the warm-up settles the bed first
  cfg.run.settle_cycles = static_cast<double>(settle) * cfg.run.dt * cfg.base.frequency;
  return cfg;
}

BenchResult run_bench(const std::string& system, const std::vector<std::string>& sets, int threads,
                      std::int64_t steps, std::int64_t warmup_steps) {
  const Config cfg = bench_config(system, sets, warmup_steps);
  if (cfg.system.dimension == 2) return bench_one<2>(cfg, system, threads, steps, warmup_steps);
  return bench_one<3>(cfg, system, threads, steps, warmup_steps);
}

InterleavedBench run_bench_interleaved(const std::string& system, const std::vector<std::string>& sets,
                                       const std::vector<int>& threads, std::int64_t steps,
                                       std::int64_t warmup_steps, int rounds) {
  if (threads.empty()) throw InputError("bench: no thread counts to interleave");
  if (rounds < 1) throw InputError(fmt::format("bench: --rounds must be at least 1 (got {})", rounds));
  const Config cfg = bench_config(system, sets, warmup_steps);
  if (cfg.system.dimension == 2) return bench_interleaved<2>(cfg, system, threads, steps, warmup_steps, rounds);
  return bench_interleaved<3>(cfg, system, threads, steps, warmup_steps, rounds);
}

namespace {

// The rounds' speed ratios split at the median hand-off: the rounds with the faster
// hand-offs against those with the slower ones.
std::string hand_off_split(const std::vector<double>& first, const std::vector<double>& these,
                           const std::vector<double>& hand_offs) {
  const double cut = median_of(hand_offs);
  std::vector<double> quick, slow;
  for (std::size_t k = 0; k < hand_offs.size(); ++k) (hand_offs[k] <= cut ? quick : slow).push_back(first[k] / these[k]);
  const auto [lo, hi] = std::minmax_element(hand_offs.begin(), hand_offs.end());
  return fmt::format("; team hand-off {:.0f} - {:.0f} ns, median {:.0f}: median speed-up {:.3f}x in the {} rounds "
                     "at or under it, {:.3f}x in the {} over",
                     *lo, *hi, cut, median_of(quick), quick.size(), median_of(slow), slow.size());
}

}  // namespace

std::string format_round_ratios(const InterleavedBench& b) {
  std::string out;
  const auto& first = b.round_seconds.front();
  for (std::size_t c = 1; c < b.results.size(); ++c) {
    std::vector<double> ratio(first.size());
    for (std::size_t k = 0; k < first.size(); ++k) ratio[k] = first[k] / b.round_seconds[c][k];
    const auto [lo, hi] = std::minmax_element(ratio.begin(), ratio.end());
    out += fmt::format("{}speed of {} threads over {} thread{}, round by round ({} rounds): median {:.3f}x, "
                       "range {:.3f}x - {:.3f}x",
                       out.empty() ? "" : "\n", b.results[c].threads, b.results[0].threads,
                       b.results[0].threads == 1 ? "" : "s", ratio.size(), median_of(ratio), *lo, *hi);
    const auto& h = b.results[c].hand_offs_ns;
    if (h.size() == ratio.size()) out += hand_off_split(first, b.round_seconds[c], h);
  }
  return out;
}

namespace {

std::string split_json(const BenchResult& r) {
  if (r.ranks <= 1) return "";
  return fmt::format(", \"ranks\": {}, \"compute_seconds_per_step\": {:.6g}, \"comm_seconds_per_step\": {:.6g}, "
                     "\"comm_bytes_per_step\": {:.6g}, \"steps_per_exchange\": {:.4g}",
                     r.ranks, r.compute_seconds_per_step, r.comm_seconds_per_step, r.comm_bytes_per_step,
                     r.steps_per_exchange);
}

std::string split_text(const BenchResult& r) {
  if (r.ranks <= 1) return "";
  return fmt::format("; {} ranks, per step: compute {:.1f} us, communication {:.1f} us (slowest rank), {:.0f} bytes "
                     "sent (all ranks); grains exchanged every {:.1f} steps",
                     r.ranks, 1e6 * r.compute_seconds_per_step, 1e6 * r.comm_seconds_per_step, r.comm_bytes_per_step,
                     r.steps_per_exchange);
}

}  // namespace

std::string format_bench_json(const BenchResult& r) {
  return fmt::format(
      "{{\"system\": \"{}\", \"threads\": {}, \"grains\": {}, \"steps\": {}, \"seconds\": {:.6g}, "
      "\"ns_per_particle_step\": {:.6g}, \"particle_steps_per_second\": {:.6g}, \"steps_per_second\": {:.6g}, "
      "\"rebuild_interval\": {:.4g}, \"base_rebuild_interval\": {:.4g}, \"share_forces\": {:.3f}, "
      "\"share_neighbours\": {:.3f}, \"share_integrate\": {:.3f}, \"peak_rss_mib\": {:.1f}, "
      "\"pairs_per_grain\": {:.3f}, \"base_pairs_per_grain\": {:.3f}, \"hand_off_ns\": {:.0f}{}}}",
      r.system, r.threads, r.grains, r.steps, r.seconds, r.ns_per_particle_step, 1e9 / r.ns_per_particle_step,
      static_cast<double>(r.steps) / r.seconds, r.rebuild_interval, r.base_rebuild_interval, r.forces,
      r.neighbours, r.integrate, r.rss_mib, r.pairs_per_grain, r.base_pairs_per_grain, r.hand_off_ns, split_json(r));
}

std::string format_bench_text(const BenchResult& r) {
  return fmt::format(
      "{:6} threads={} grains={} steps={}: {:.1f} ns/particle-step, {:.3g} particle-steps/s, {:.0f} steps/s; "
      "lists rebuilt every {:.1f} steps (base {:.1f}); forces {:.0f}%, neighbours {:.0f}%, integrate {:.0f}%; "
      "peak memory {:.0f} MiB ({:.0f} bytes/grain upper bound); list pairs/grain {:.2f}, base {:.2f}{}{}",
      r.system, r.threads, r.grains, r.steps, r.ns_per_particle_step, 1e9 / r.ns_per_particle_step,
      static_cast<double>(r.steps) / r.seconds, r.rebuild_interval, r.base_rebuild_interval, 100 * r.forces,
      100 * r.neighbours, 100 * r.integrate, r.rss_mib, r.rss_mib * 1048576.0 / static_cast<double>(r.grains),
      r.pairs_per_grain, r.base_pairs_per_grain,
      r.hand_off_ns > 0 ? fmt::format("; team hand-off {:.0f} ns", r.hand_off_ns) : std::string(), split_text(r));
}

}  // namespace granseg
