#include "measure/flow_observer.hpp"

#include <cmath>

#include "core/bytes.hpp"

namespace granseg {

template <int D>
FlowObserver<D>::FlowObserver(Schedule schedule, FlowBins bins) : Observer<D>(schedule), bins_(bins) {
  reset();
}

template <int D>
void FlowObserver<D>::reset() {
  sum_v_.assign(static_cast<std::size_t>(bins_.bins), 0.0);
  count_ = sum_v_;
}

template <int D>
void FlowObserver<D>::sample(const Frame<D>& f) {
  const auto& s = f.state;
  for (std::size_t i = 0; i < s.size(); ++i) {
    const int b = static_cast<int>(std::floor((s.pos[i][D - 1] - bins_.z0) / bins_.bin));
    if (b < 0 || b >= bins_.bins) continue;
    double v = s.vel[i][0];
    if constexpr (D == 3) {
      if (bins_.radial) {
        const double rho = std::hypot(s.pos[i][0], s.pos[i][1]);
        v = rho > 0 ? (s.vel[i][0] * s.pos[i][0] + s.vel[i][1] * s.pos[i][1]) / rho : 0.0;
      }
    }
    sum_v_[static_cast<std::size_t>(b)] += v;
    count_[static_cast<std::size_t>(b)] += 1.0;
  }
}

template <int D>
void FlowObserver<D>::write(const Frame<D>& f, std::vector<Row>& rows) {
  for (int b = 0; b < bins_.bins; ++b) {
    const auto k = static_cast<std::size_t>(b);
    if (count_[k] <= 0) continue;
    rows.push_back({f.cycle, bins_.z0 + (b + 0.5) * bins_.bin, sum_v_[k] / count_[k]});
  }
  reset();
}

template <int D>
std::string FlowObserver<D>::save() const {
  return save_arrays(sum_v_, count_);
}

template <int D>
void FlowObserver<D>::restore(std::string_view bytes) {
  restore_arrays(bytes, "checkpoint block 'flow'", sum_v_, count_);
}

template class FlowObserver<2>;
template class FlowObserver<3>;

}  // namespace granseg
