#pragma once
// `granseg bench`: performance of the engine on named standard systems.
#include <cstdint>
#include <string>
#include <vector>

namespace granseg {

struct BenchResult {
  std::string system;
  int threads = 1;
  std::size_t grains = 0;
  std::int64_t steps = 0;
  double seconds = 0, ns_per_particle_step = 0;
  double forces = 0, neighbours = 0, integrate = 0;  // shares of the wall time
  double rebuild_interval = 0, base_rebuild_interval = 0;
  double rss_mib = 0;
  double pairs_per_grain = 0, base_pairs_per_grain = 0;
};

// The --set overrides that make a named system (saw2d: the paper's Fig. 2 system;
// cyl3d: the 3D grooved cylinder of diameter 60). InputError for an unknown name.
std::vector<std::string> bench_system_sets(const std::string& system);

BenchResult run_bench(const std::string& system, const std::vector<std::string>& sets, int threads,
                      std::int64_t steps, std::int64_t warmup_steps);

std::string format_bench_json(const BenchResult& r);
std::string format_bench_text(const BenchResult& r);

}  // namespace granseg
