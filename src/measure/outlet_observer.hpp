#pragma once
// outlets.csv: the grains that left through each outlet, by species, per interval (the
// series' interval); its totals feed the separator's summary.
#include <array>
#include <cstdint>

#include "measure/observer.hpp"

namespace granseg {

template <int D>
class OutletObserver final : public Observer<D> {
 public:
  OutletObserver(Schedule schedule, std::size_t outlets)
      : Observer<D>(schedule), interval_(outlets, {0, 0}), total_(outlets, {0, 0}) {}
  std::string_view name() const override { return "outlets"; }
  std::vector<std::string> columns() const override { return {"cycle", "outlet", "small", "large"}; }
  void on_step(const Frame<D>& frame) override;
  void write(const Frame<D>& frame, std::vector<Row>& rows) override;
  std::string save() const override;
  void restore(std::string_view bytes) override;

 private:
  std::vector<std::array<std::uint64_t, 2>> interval_, total_;  // [outlet][0 small, 1 large]
};

extern template class OutletObserver<2>;
extern template class OutletObserver<3>;

}  // namespace granseg
