#include "engine/thread_blocks.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>

namespace granseg {

void ThreadBlocks::resize(std::size_t n, std::size_t blocks) {
  if (share_.size() != blocks || starts_.size() != blocks + 1 || clock_.size() != blocks) {
    share_.assign(blocks, 1.0 / static_cast<double>(blocks));
  } else if (blocks > 1) {
    std::vector<double> speed(blocks);
    double total = 0;
    for (std::size_t b = 0; b < blocks; ++b) {
      const double grains = starts_[b + 1] - starts_[b];
      speed[b] = clock_[b].seconds > 0 ? grains / clock_[b].seconds : 0;
      total += speed[b];
    }
    if (std::all_of(speed.begin(), speed.end(), [](double x) { return x > 0; })) {
      // Half way to the measured shares, so that one slow stretch moves the blocks little;
      // no share below a quarter of an equal one.
      double sum = 0;
      for (std::size_t b = 0; b < blocks; ++b) {
        share_[b] = std::max(0.25 / static_cast<double>(blocks), 0.5 * (share_[b] + speed[b] / total));
        sum += share_[b];
      }
      for (double& x : share_) x /= sum;
    }
  }
  clock_.assign(blocks, Clock{});
  starts_.resize(blocks + 1);
  for (std::size_t b = 0; b <= blocks; ++b)
    starts_[b] = static_cast<std::uint32_t>(share_start(b, blocks, static_cast<std::int64_t>(n)));
}

std::int64_t ThreadBlocks::share_start(std::size_t b, std::size_t parts, std::int64_t n) const {
  if (b >= parts) return n;
  if (share_.size() != parts) return n * static_cast<std::int64_t>(b) / static_cast<std::int64_t>(parts);
  double cumulative = 0;
  for (std::size_t k = 0; k < b; ++k) cumulative += share_[k];
  return std::clamp<std::int64_t>(std::llround(cumulative * static_cast<double>(n)), 0, n);
}

std::pair<std::int64_t, std::int64_t> ThreadBlocks::this_threads_share(std::int64_t n) const {
  const auto me = static_cast<std::size_t>(omp_get_thread_num());
  const auto team = static_cast<std::size_t>(omp_get_num_threads());
  return {share_start(me, team, n), share_start(me + 1, team, n)};
}

}  // namespace granseg
