#pragma once
// The separator's side of a run: the feed that inserts grains, and the counts of grains
// fed and gone out by species (the mass balance in series.csv), kept in the checkpoint's
// blocks "feed" and "separator"; when the run finishes, its steady state for run.json.
#include <array>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "engine/engine.hpp"
#include "measure/observer.hpp"
#include "scenario/config.hpp"
#include "scenario/feed.hpp"
#include "scenario/run_plan.hpp"

namespace granseg {

template <int D>
class SeparatorRun {
 public:
  SeparatorRun(const Config& cfg, const RunPlan& plan, const Engine<D>& engine);

  bool active() const { return active_; }
  // After each engine call: grains fed in (from the start of vibration), the grains that
  // left counted; returns those that left.
  std::vector<GrainExit> step(Engine<D>& engine);
  const SeparatorCounts& counts() const { return counts_; }

  std::vector<std::pair<std::string, std::string>> save() const;
  // InputError when a block is missing or malformed.
  void restore(const std::vector<std::pair<std::string, std::string>>& blocks, const std::string& source);

  // The steady state over the second half of the finished run, read back from its
  // series.csv and outlets.csv: per outlet the throughput, the share of large grains and
  // each species' recovery; the hold-up at the end.
  std::vector<std::pair<std::string, double>> summary(const std::filesystem::path& dir) const;

 private:
  Config cfg_;
  bool active_ = false;
  std::unique_ptr<Feeder<D>> feeder_;
  std::array<std::uint64_t, 2> initial_{0, 0};  // grains by species (small, large) before settling
  SeparatorCounts counts_;
};

extern template class SeparatorRun<2>;
extern template class SeparatorRun<3>;

}  // namespace granseg
