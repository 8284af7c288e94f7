#include "measure/outlet_observer.hpp"

#include "core/bytes.hpp"

namespace granseg {

template <int D>
void OutletObserver<D>::on_step(const Frame<D>& f) {
  for (const GrainExit& e : f.exits) {
    const auto k = static_cast<std::size_t>(e.opening);
    if (k >= interval_.size()) continue;
    const std::size_t sp = e.species == Species::large ? 1 : 0;
    ++interval_[k][sp];
    ++total_[k][sp];
  }
}

template <int D>
void OutletObserver<D>::write(const Frame<D>& f, std::vector<Row>& rows) {
  for (std::size_t k = 0; k < interval_.size(); ++k) {
    rows.push_back({f.cycle, static_cast<double>(k), static_cast<double>(interval_[k][0]),
                    static_cast<double>(interval_[k][1])});
    interval_[k] = {0, 0};
  }
}

template <int D>
std::string OutletObserver<D>::save() const {
  return save_arrays(interval_, total_);
}

template <int D>
void OutletObserver<D>::restore(std::string_view bytes) {
  restore_arrays(bytes, "checkpoint block 'outlets'", interval_, total_);
}

template class OutletObserver<2>;
template class OutletObserver<3>;

}  // namespace granseg
