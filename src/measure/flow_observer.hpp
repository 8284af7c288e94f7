#pragma once
// flow.csv: the mean horizontal velocity (radial velocity in a cylinder) of the grains
// in each height bin, averaged over the samples of each interval: the stratified-flow
// profile. Bins no grain visited are not written.
#include "measure/observer.hpp"

namespace granseg {

struct FlowBins {
  double z0 = -1.5, bin = 1.0;  // the lowest bin starts at z0
  int bins = 100;
  bool radial = false;
};

template <int D>
class FlowObserver final : public Observer<D> {
 public:
  FlowObserver(Schedule schedule, FlowBins bins);
  std::string_view name() const override { return "flow"; }
  std::vector<std::string> columns() const override { return {"cycle", "z", "vx"}; }
  void sample(const Frame<D>& frame) override;
  void write(const Frame<D>& frame, std::vector<Row>& rows) override;
  std::string save() const override;
  void restore(std::string_view bytes) override;

 private:
  void reset();
  FlowBins bins_;
  std::vector<double> sum_v_, count_;
};

extern template class FlowObserver<2>;
extern template class FlowObserver<3>;

}  // namespace granseg
