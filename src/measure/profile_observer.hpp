#pragma once
// profiles.csv: the local concentration across the container, the number of grains of
// each species per unit length (2D), per unit area (3D box: of x-y area) or per unit
// annulus area (cylinder: bins in r), averaged over the samples of each interval.
#include "measure/observer.hpp"

namespace granseg {

// The bins: `bins` across [lo, hi] in x (or r); depth: a 3D box's y extent, so that counts
// become per unit area.
struct ProfileBins {
  int bins = 36;
  double lo = 0, hi = 180;
  double depth = 1;
  bool radial = false;
  double centre(int b) const { return lo + (b + 0.5) * (hi - lo) / bins; }
  double measure(int b) const;  // length or area of bin b
};

template <int D>
class ProfileObserver final : public Observer<D> {
 public:
  ProfileObserver(Schedule schedule, ProfileBins bins);
  std::string_view name() const override { return "profiles"; }
  std::vector<std::string> columns() const override;
  void sample(const Frame<D>& frame) override;
  void write(const Frame<D>& frame, std::vector<Row>& rows) override;
  std::string save() const override;
  void restore(std::string_view bytes) override;

 private:
  void reset();
  ProfileBins bins_;
  std::vector<double> large_, small_;  // sums over samples
  std::int64_t samples_ = 0;
};

extern template class ProfileObserver<2>;
extern template class ProfileObserver<3>;

}  // namespace granseg
