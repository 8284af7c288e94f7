#include "measure/profile_observer.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "core/bytes.hpp"

namespace granseg {

double ProfileBins::measure(int b) const {
  const double w = (hi - lo) / bins;
  if (!radial) return w * depth;
  const double r0 = lo + b * w, r1 = r0 + w;
  return std::numbers::pi * (r1 * r1 - r0 * r0);
}

template <int D>
ProfileObserver<D>::ProfileObserver(Schedule schedule, ProfileBins bins) : Observer<D>(schedule), bins_(bins) {
  reset();
}

template <int D>
void ProfileObserver<D>::reset() {
  large_.assign(static_cast<std::size_t>(bins_.bins), 0.0);
  small_ = large_;
  samples_ = 0;
}

template <int D>
std::vector<std::string> ProfileObserver<D>::columns() const {
  return {"cycle", bins_.radial ? "r" : "x", "large", "small"};
}

template <int D>
void ProfileObserver<D>::sample(const Frame<D>& f) {
  const auto& s = f.state;
  const double scale = bins_.bins / (bins_.hi - bins_.lo);
  for (std::size_t i = 0; i < s.size(); ++i) {
    double x = s.pos[i][0];
    if constexpr (D == 3)
      if (bins_.radial) x = std::hypot(s.pos[i][0], s.pos[i][1]);
    const int b = std::clamp(static_cast<int>(std::floor((x - bins_.lo) * scale)), 0, bins_.bins - 1);
    (s.species[i] == Species::large ? large_ : small_)[static_cast<std::size_t>(b)] += 1.0;
  }
  ++samples_;
}

template <int D>
void ProfileObserver<D>::write(const Frame<D>& f, std::vector<Row>& rows) {
  const double n = static_cast<double>(std::max<std::int64_t>(1, samples_));
  for (int b = 0; b < bins_.bins; ++b) {
    const double m = bins_.measure(b) * n;
    const auto k = static_cast<std::size_t>(b);
    rows.push_back({f.cycle, bins_.centre(b), large_[k] / m, small_[k] / m});
  }
  reset();
}

template <int D>
std::string ProfileObserver<D>::save() const {
  return save_arrays(std::vector<std::int64_t>{samples_}, large_, small_);
}

template <int D>
void ProfileObserver<D>::restore(std::string_view bytes) {
  std::vector<std::int64_t> samples(1);
  restore_arrays(bytes, "checkpoint block 'profiles'", samples, large_, small_);
  samples_ = samples[0];
}

template class ProfileObserver<2>;
template class ProfileObserver<3>;

}  // namespace granseg
