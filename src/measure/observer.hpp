#pragma once
// An observer measures the running system and owns what it has summed: it names its
// CSV file and columns, says how often it samples and writes, turns its sums into rows
// for the interval ending now, and saves and restores those sums for a checkpoint. The
// run driver keeps a list of them and knows nothing more of any.
#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "core/row.hpp"
#include "engine/state.hpp"

namespace granseg {

// The separator's running totals by species (0 small, 1 large): fed in and gone out.
struct SeparatorCounts {
  std::array<std::uint64_t, 2> fed{}, out{};
};

// What an observer sees at a step of the vibrated run (step >= 0), or, for on_step,
// after any engine call, settling included.
template <int D>
struct Frame {
  const State<D>& state;
  std::int64_t step = 0;
  double cycle = 0;
  double max_overlap = 0;                   // the last force pass's largest overlap
  std::span<const GrainExit> exits = {};     // grains that left since the last frame
  const SeparatorCounts* separator = nullptr;  // with a feed or outlets
};

// When an observer samples and writes, in steps of the vibrated run (0: never samples).
// Writing is at multiples of write_every, from step 0 when write_at_zero, else from the
// first interval's end.
struct Schedule {
  std::int64_t sample_every = 0;
  std::int64_t write_every = 1;
  bool write_at_zero = true;
  bool samples_at(std::int64_t step) const { return sample_every > 0 && step % sample_every == 0; }
  bool writes_at(std::int64_t step) const { return step % write_every == 0 && (write_at_zero || step > 0); }
};

template <int D>
class Observer {
 public:
  explicit Observer(Schedule schedule) : schedule_(schedule) {}
  virtual ~Observer() = default;
  // Its name: the CSV file NAME.csv and its block in a checkpoint.
  virtual std::string_view name() const = 0;
  virtual std::vector<std::string> columns() const = 0;
  Schedule schedule() const { return schedule_; }
  // After every engine call, settling included (the separator's outlets count exits).
  virtual void on_step(const Frame<D>& /*frame*/) {}
  // At its sample steps.
  virtual void sample(const Frame<D>& /*frame*/) {}
  // At its write steps: the rows for the interval ending now.
  virtual void write(const Frame<D>& frame, std::vector<Row>& rows) = 0;
  // Its running sums, as bytes of its own making, and back (InputError when they do
  // not fit this observer, e.g. another bin count).
  virtual std::string save() const { return {}; }
  virtual void restore(std::string_view /*bytes*/) {}

 private:
  Schedule schedule_;
};

}  // namespace granseg
