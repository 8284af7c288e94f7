#include "scenario/feed.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "core/random.hpp"
#include "core/errors.hpp"

namespace granseg {

template <int D>
Feeder<D>::Feeder(const Config& cfg, const RunPlan& plan, const EngineParams<D>& params)
    : cfg_(cfg),
      steps_per_cycle_(plan.steps_per_cycle),
      base_top_(params.base.top()),
      base_diameter_(params.base.diameter) {}

// The top of the layer under the feed: walking up the grain tops in the feed column
// (feed.x widened by one diameter) from the base, the last one within a grain and a
// half of the one below. Grains flying above a gap (fed ones still falling, grains
// thrown up by the base) do not count: were they the surface, each new grain would
// enter above the last and the feed would climb to the lid.
template <int D>
double Feeder<D>::surface_height(const State<D>& s, double floor) const {
  std::vector<double> tops;
  for (std::size_t i = 0; i < s.size(); ++i) {
    const double x = s.pos[i][0];
    if (x >= cfg_.feed.x0 - 1.0 && x <= cfg_.feed.x1 + 1.0) tops.push_back(s.pos[i][D - 1] + 0.5 * s.diameter[i]);
  }
  std::sort(tops.begin(), tops.end());
  const double gap = 1.5 * std::max(cfg_.feed.large.diameter, cfg_.feed.small.diameter);
  double top = floor;
  for (const double t : tops) {
    if (t > top + gap) break;
    top = std::max(top, t);
  }
  return top;
}

template <int D>
bool Feeder<D>::try_insert(State<D>& s, std::uint64_t k, double base_offset) {
  const auto& f = cfg_.feed;
  const double lowest = base_top_ + base_offset + 0.5 * base_diameter_;
  const double surface = surface_height(s, lowest);
  for (std::uint64_t attempt = 0; attempt < 64; ++attempt) {
    const Uniform4 u = uniform4(cfg_.run.seed, Stream::feed, k * 64 + attempt);
    const bool large = u.u[0] < f.fraction;
    const double nominal = large ? f.large.diameter : f.small.diameter;
    const double d = nominal * (1.0 - cfg_.grains.spread * u.u[1]);
    Vec<D> r{};
    r[0] = f.x0 + 0.5 * d + u.u[2] * std::max(0.0, f.x1 - f.x0 - d);
    if constexpr (D == 3) r[1] = u.u[3] * cfg_.system.depth;
    // Default entry height: a little (two large diameters) above the layer's surface.
    r[D - 1] = f.z ? *f.z : surface + 2.0 * std::max(f.large.diameter, f.small.diameter);
    if (r[D - 1] - 0.5 * d < lowest) continue;
    if (r[D - 1] >= cfg_.system.height - d) continue;
    bool clear = true;
    for (std::size_t i = 0; i < s.size() && clear; ++i) {
      const double sigma = 0.5 * (d + s.diameter[i]);
      if (norm2(s.pos[i] - r) < sigma * sigma) clear = false;
    }
    if (!clear) continue;
    s.add(large ? Species::large : Species::small, d, r, cfg_.grains.density);
    s.vel.back()[D - 1] = -f.speed;
    ++(large ? counters.large : counters.small);
    return true;
  }
  return false;
}

template <int D>
int Feeder<D>::insert_due(State<D>& s, std::int64_t step, double base_offset) {
  int inserted = 0;
  while (true) {
    const auto due = static_cast<std::int64_t>(
        std::floor(static_cast<double>(counters.next) / cfg_.feed.rate * steps_per_cycle_));
    if (due > step) break;
    if (!try_insert(s, counters.next, base_offset)) {
      // Behind by more than a cycle's worth of grains (and at least ten): the feed
      // region cannot take this rate.
      const double behind = static_cast<double>(step - due) / steps_per_cycle_ * cfg_.feed.rate;
      if (behind > std::max(10.0, cfg_.feed.rate))
        throw InputError(fmt::format(
            "feed.rate = {} grains per cycle cannot be inserted: at cycle {:.0f} the feed region {} is "
            "full ({:.0f} grains behind)", cfg_.feed.rate, static_cast<double>(step) / steps_per_cycle_,
            fmt::format("[{}, {}]", cfg_.feed.x0, cfg_.feed.x1), behind));
      break;
    }
    ++counters.next;
    ++inserted;
  }
  return inserted;
}

template class Feeder<2>;
template class Feeder<3>;

}  // namespace granseg
