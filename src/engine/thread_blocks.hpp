#pragma once
// The grains each thread owns in the force sweep: block b, grains start(b) .. start(b+1)-1,
// swept by thread b. Fixed at each grain-list build. The CPUs of a shared machine run at
// different speeds, so each build moves the blocks' shares half way towards the threads'
// measured speeds (grains swept per second since the last build), and the threads then
// finish their sweeps together. Only which thread sums which grain depends on the blocks,
// never the sums.
#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

namespace granseg {

class ThreadBlocks {
 public:
  // New blocks for n grains and `blocks` threads, from the speeds measured since the
  // last call (equal shares for a new thread count); the clocks start again.
  void resize(std::size_t n, std::size_t blocks);

  std::size_t count() const { return starts_.empty() ? 0 : starts_.size() - 1; }
  const std::vector<std::uint32_t>& starts() const { return starts_; }
  std::uint32_t start(std::size_t b) const { return starts_[b]; }

  // Where share b of n items starts when `parts` threads share them out by the blocks'
  // shares (equal shares while there are none for that many threads); ascending in b,
  // from 0 to n.
  std::int64_t share_start(std::size_t b, std::size_t parts, std::int64_t n) const;
  // The calling thread's stretch [first, last) of n items, inside a parallel part.
  std::pair<std::int64_t, std::int64_t> this_threads_share(std::int64_t n) const;

  // Seconds thread t spent on its sweep (added up until the next resize).
  void add_sweep_time(std::size_t t, double seconds) {
    if (t < clock_.size()) clock_[t].seconds += seconds;
  }

 private:
  struct alignas(64) Clock { double seconds = 0; };
  std::vector<std::uint32_t> starts_;
  std::vector<double> share_;
  std::vector<Clock> clock_;
};

}  // namespace granseg
