#include "measure/separator_summary.hpp"

#include <algorithm>
#include <array>

namespace granseg {

SeparatorSummary summarise_outlets(const std::vector<std::vector<double>>& rows, std::size_t outlets,
                                   double from_cycle, double to_cycle, double fed_small, double fed_large) {
  SeparatorSummary s;
  s.cycles = std::max(1e-12, to_cycle - from_cycle);
  std::vector<std::array<double, 2>> n(outlets, {0, 0});
  for (const auto& r : rows) {
    if (r.size() < 4 || r[0] <= from_cycle) continue;  // rows count the interval ending at r[0]
    const auto k = static_cast<std::size_t>(r[1]);
    if (k >= outlets) continue;
    n[k][0] += r[2];
    n[k][1] += r[3];
  }
  // An outlet nothing left through has no composition (NaN, null in run.json).
  std::size_t best_large = outlets, best_small = outlets;
  for (std::size_t k = 0; k < outlets; ++k) {
    const double all = n[k][0] + n[k][1];
    s.throughput.push_back(all / s.cycles);
    s.large_share.push_back(all > 0 ? n[k][1] / all : std::nan(""));
    s.recovery_of_large.push_back(fed_large > 0 ? n[k][1] / fed_large : std::nan(""));
    s.recovery_of_small.push_back(fed_small > 0 ? n[k][0] / fed_small : std::nan(""));
    if (all == 0) continue;
    if (best_large == outlets || s.large_share[k] > s.large_share[best_large]) best_large = k;
    if (best_small == outlets || s.large_share[k] < s.large_share[best_small]) best_small = k;
  }
  if (best_large < outlets) s.recovery_large = s.recovery_of_large[best_large];
  if (best_small < outlets) s.recovery_small = s.recovery_of_small[best_small];
  return s;
}

}  // namespace granseg
