#pragma once
// `granseg bench`: performance of the engine on named standard systems.
#include <cstdint>
#include <string>
#include <vector>

#include "scenario/config.hpp"

namespace granseg {

struct BenchResult {
  std::string system;
  int threads = 1;
  std::size_t grains = 0;
  std::int64_t steps = 0;
  double seconds = 0, ns_per_particle_step = 0;
  double forces = 0, neighbours = 0, integrate = 0;  // shares of the wall time
  std::int64_t rebuilds = 0, base_rebuilds = 0;  // list builds in the timed steps
  double rebuild_interval = 0, base_rebuild_interval = 0;
  double rss_mib = 0;
  double pairs_per_grain = 0, base_pairs_per_grain = 0;
  // Where a team of threads ran the steps: its hand-off (team_hand_off_seconds) just
  // before each timed run or round, in ns, and their median (0 if no team ran). It says
  // how much sharing a step between the CPUs cost at that moment; on a shared virtual
  // machine the speed of several threads moves with it.
  std::vector<double> hand_offs_ns;
  double hand_off_ns = 0;
  // Under mpirun -np N > 1 (one system in slabs, app/slab_split.hpp), per timed step:
  // the slowest rank's engine time and communication time (ghosts, grain exchanges, the
  // displacement reduction), the bytes all ranks sent, and the steps per grain exchange.
  int ranks = 1;
  double compute_seconds_per_step = 0, comm_seconds_per_step = 0, comm_bytes_per_step = 0;
  double steps_per_exchange = 0;
};

// The --set overrides that make a named system (saw2d: the paper's Fig. 2 system;
// cyl3d: the 3D grooved cylinder of diameter 60). InputError for an unknown name.
std::vector<std::string> bench_system_sets(const std::string& system);

// The config of a named system with the overrides, settling for half the warm-up.
Config bench_config(const std::string& system, const std::vector<std::string>& sets, std::int64_t warmup_steps);

BenchResult run_bench(const std::string& system, const std::vector<std::string>& sets, int threads,
                      std::int64_t steps, std::int64_t warmup_steps);

// The same under mpirun -np N > 1: one system over the N ranks (collective; rank 0's
// result holds the totals).
BenchResult run_bench_split(const std::string& system, const std::vector<std::string>& sets, int threads,
                            std::int64_t steps, std::int64_t warmup_steps);

// Thread counts measured in turn on one warmed-up engine: `rounds` rounds, each running
// steps / rounds timed steps at every count in the given order. On a shared machine whose
// speed drifts by 15% within minutes, separate runs for each count compare two moments;
// interleaved rounds compare each round's counts at (almost) one moment.
struct InterleavedBench {
  std::vector<BenchResult> results;              // per thread count, over all rounds
  std::vector<std::vector<double>> round_seconds;  // [count][round]
};
InterleavedBench run_bench_interleaved(const std::string& system, const std::vector<std::string>& sets,
                                       const std::vector<int>& threads, std::int64_t steps,
                                       std::int64_t warmup_steps, int rounds);
// Per thread count after the first: the median and range over the rounds of the first
// count's time over its time, one line each.
std::string format_round_ratios(const InterleavedBench& b);

std::string format_bench_json(const BenchResult& r);
std::string format_bench_text(const BenchResult& r);

}  // namespace granseg
