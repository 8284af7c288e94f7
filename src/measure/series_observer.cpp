#include "measure/series_observer.hpp"

#include "measure/species_summary.hpp"

namespace granseg {

template <int D>
std::vector<std::string> SeriesObserver<D>::columns() const {
  std::vector<std::string> c{"cycle", "time", "com_large_x", "com_small_x", "com_large_z",
                             "com_small_z", "kinetic_energy", "max_overlap", "grains"};
  if (cylinder_) c.insert(c.end(), {"com_large_r", "com_small_r"});
  if (separator_) c.insert(c.end(), {"fed_small", "fed_large", "out_small", "out_large", "held_small", "held_large"});
  return c;
}

template <int D>
void SeriesObserver<D>::write(const Frame<D>& f, std::vector<Row>& rows) {
  const auto& s = f.state;
  const SpeciesSummary m = summarise(s);
  Row row{f.cycle, s.time, m.com_large_x, m.com_small_x, m.com_large_z,
          m.com_small_z, m.kinetic_energy, f.max_overlap, static_cast<double>(s.size())};
  if (cylinder_) row.insert(row.end(), {m.com_large_r, m.com_small_r});
  if (separator_) {
    const SeparatorCounts none;
    const SeparatorCounts& c = f.separator ? *f.separator : none;
    for (std::size_t sp = 0; sp < 2; ++sp) row.emplace_back(static_cast<double>(c.fed[sp]));
    for (std::size_t sp = 0; sp < 2; ++sp) row.emplace_back(static_cast<double>(c.out[sp]));
    row.emplace_back(static_cast<double>(m.small));  // held: the initial grains count too
    row.emplace_back(static_cast<double>(m.large));
  }
  rows.push_back(std::move(row));
}

template class SeriesObserver<2>;
template class SeriesObserver<3>;

}  // namespace granseg
