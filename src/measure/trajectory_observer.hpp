#pragma once
// trajectories.csv: the positions of a tracked share of the grains at each interval.
// Grains are chosen by id with a seeded hash, so a grain keeps (or never has) its tag
// for the whole run, fed grains included.
#include <cstdint>

#include "measure/observer.hpp"

namespace granseg {

bool is_tracked(std::uint64_t seed, std::uint64_t id, double fraction);

template <int D>
class TrajectoryObserver final : public Observer<D> {
 public:
  TrajectoryObserver(Schedule schedule, std::uint64_t seed, double fraction)
      : Observer<D>(schedule), seed_(seed), fraction_(fraction) {}
  std::string_view name() const override { return "trajectories"; }
  std::vector<std::string> columns() const override;
  void write(const Frame<D>& frame, std::vector<Row>& rows) override;

 private:
  std::uint64_t seed_;
  double fraction_;
};

extern template class TrajectoryObserver<2>;
extern template class TrajectoryObserver<3>;

}  // namespace granseg
