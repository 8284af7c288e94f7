#include "measure/trajectory_observer.hpp"

#include "core/random.hpp"

namespace granseg {

bool is_tracked(std::uint64_t seed, std::uint64_t id, double fraction) {
  return uniform(seed, Stream::tracking, id) < fraction;
}

template <int D>
std::vector<std::string> TrajectoryObserver<D>::columns() const {
  if constexpr (D == 2) return {"id", "species", "cycle", "x", "z"};
  else return {"id", "species", "cycle", "x", "y", "z"};
}

template <int D>
void TrajectoryObserver<D>::write(const Frame<D>& f, std::vector<Row>& rows) {
  const auto& s = f.state;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (!is_tracked(seed_, s.id[i], fraction_)) continue;
    Row row{s.id[i], std::string(s.species[i] == Species::large ? "large" : "small"), f.cycle};
    for (int a = 0; a < D; ++a) row.emplace_back(s.pos[i][a]);
    rows.push_back(std::move(row));
  }
}

template class TrajectoryObserver<2>;
template class TrajectoryObserver<3>;

}  // namespace granseg
