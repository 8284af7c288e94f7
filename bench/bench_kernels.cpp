// Google Benchmark microbenchmarks: the force kernel and the neighbour build on the
// paper's 2D bed, widened so the grain count sweeps 10^3 .. 10^5 at a fixed layer
// depth: a cost per grain that stays flat shows there is no hidden O(N^2).
#include <benchmark/benchmark.h>

#include <map>
#include <memory>

#include "engine/engine.hpp"
#include "scenario/config_parse.hpp"
#include "app/run_setup.hpp"

using namespace granseg;

namespace {

// A settled, vibrating bed of about `grains` grains (built once per size).
Engine<2>& bed(int grains) {
  static std::map<int, std::unique_ptr<Engine<2>>> cache;
  auto& e = cache[grains];
  if (!e) {
    Config c = default_config();
    c.system.width = 180.0 * grains / 1472.0;
    c.base.teeth = std::max(1, static_cast<int>(c.system.width / 9.0));
    c.run.settle_cycles = 2;
    RunSetup<2> setup = make_run_setup<2>(c);
    e = std::make_unique<Engine<2>>(std::move(setup.params), std::move(setup.initial));
    e->advance(2000);  // settle, then a few cycles of vibration
  }
  return *e;
}

void BM_Step(benchmark::State& st) {
  auto& e = bed(static_cast<int>(st.range(0)));
  for (auto _ : st) e.step();
  st.counters["ns_per_grain_step"] = benchmark::Counter(
      static_cast<double>(st.iterations()) * static_cast<double>(e.state().size()),
      benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  st.counters["grains"] = static_cast<double>(e.state().size());
}

void BM_Forces(benchmark::State& st) {
  auto& e = bed(static_cast<int>(st.range(0)));
  for (auto _ : st) e.compute_forces();
  st.counters["ns_per_grain"] = benchmark::Counter(
      static_cast<double>(st.iterations()) * static_cast<double>(e.state().size()),
      benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

}  // namespace

BENCHMARK(BM_Step)->Arg(1000)->Arg(10000)->Arg(100000)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Forces)->Arg(1000)->Arg(10000)->Arg(100000)->Unit(benchmark::kMicrosecond);
BENCHMARK_MAIN();
