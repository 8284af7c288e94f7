#pragma once
// The separator's feed: grains enter at `feed.rate` per cycle over feed.x, without
// overlapping anything. Grain k of the feed is due at step floor(k / rate x steps per
// cycle); its species, size and place are drawn from the counter-based stream
// (seed, feed, k x 64 + attempt), so a restarted run inserts exactly the same grains.
#include <cstdint>

#include "engine/engine_params.hpp"
#include "engine/state.hpp"
#include "scenario/config.hpp"
#include "scenario/run_plan.hpp"

namespace granseg {

struct FeedCounters {
  std::uint64_t next = 0;                  // index of the next feed grain due
  std::uint64_t small = 0, large = 0;      // grains fed so far
};

template <int D>
class Feeder {
 public:
  Feeder(const Config& cfg, const RunPlan& plan, const EngineParams<D>& params);

  // Inserts every grain due by `step` (vibration steps, >= 0) that finds room; those
  // that do not are retried at the next step. Returns the number inserted.
  // InputError when the backlog shows the rate cannot be inserted.
  int insert_due(State<D>& s, std::int64_t step, double base_offset);

  FeedCounters counters;

 private:
  bool try_insert(State<D>& s, std::uint64_t k, double base_offset);
  double surface_height(const State<D>& s, double floor) const;

  Config cfg_;
  double steps_per_cycle_;
  double base_top_, base_diameter_;
};

extern template class Feeder<2>;
extern template class Feeder<3>;

}  // namespace granseg
