#pragma once
// series.csv: one row per sample of the species' centres of mass, the kinetic energy per
// grain, the largest overlap and the grain count; in a cylinder also the radial centres
// of mass; with a feed or outlets the separator's mass balance (fed = out + held for
// each species, exactly, at every row).
#include "measure/observer.hpp"

namespace granseg {

template <int D>
class SeriesObserver final : public Observer<D> {
 public:
  SeriesObserver(Schedule schedule, bool cylinder, bool separator)
      : Observer<D>(schedule), cylinder_(cylinder), separator_(separator) {}
  std::string_view name() const override { return "series"; }
  std::vector<std::string> columns() const override;
  void write(const Frame<D>& frame, std::vector<Row>& rows) override;

 private:
  bool cylinder_, separator_;
};

extern template class SeriesObserver<2>;
extern template class SeriesObserver<3>;

}  // namespace granseg
