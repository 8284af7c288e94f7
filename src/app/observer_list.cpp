#include "app/observer_list.hpp"

#include <algorithm>
#include <cmath>

#include "measure/flow_observer.hpp"
#include "measure/outlet_observer.hpp"
#include "measure/profile_observer.hpp"
#include "measure/series_observer.hpp"
#include "measure/trajectory_observer.hpp"

namespace granseg {

std::int64_t sample_period(const RunPlan& plan) {
  return std::max<std::int64_t>(1, std::llround(plan.steps_per_cycle / 10.0));
}

template <int D>
ObserverList<D> make_observers(const Config& cfg, const RunPlan& plan) {
  const OutputConfig& o = cfg.output;
  const std::int64_t sample = sample_period(plan);
  const bool separator = cfg.feed.enabled || !cfg.outlets.empty();
  const Schedule series{0, plan.period_steps(o.series_every), true};
  ObserverList<D> list;
  list.push_back(std::make_unique<SeriesObserver<D>>(series, plan.cylinder, separator));
  const ProfileBins bins{o.profile_bins, 0.0, plan.base_span, D == 3 && !plan.cylinder ? cfg.system.depth : 1.0,
                         plan.cylinder};
  list.push_back(std::make_unique<ProfileObserver<D>>(Schedule{sample, plan.period_steps(o.profile_every), false}, bins));
  FlowBins flow{RunPlan::kFloorZ, o.flow_bin, 1, plan.cylinder};
  flow.bins = std::max(1, static_cast<int>(std::ceil((cfg.system.height - flow.z0) / flow.bin)));
  list.push_back(std::make_unique<FlowObserver<D>>(Schedule{sample, plan.period_steps(o.flow_every), false}, flow));
  list.push_back(std::make_unique<TrajectoryObserver<D>>(Schedule{0, plan.period_steps(o.trajectory_every), true},
                                                         cfg.run.seed, o.trajectory_fraction));
  if (!cfg.outlets.empty()) list.push_back(std::make_unique<OutletObserver<D>>(series, cfg.outlets.size()));
  return list;
}

template ObserverList<2> make_observers<2>(const Config&, const RunPlan&);
template ObserverList<3> make_observers<3>(const Config&, const RunPlan&);

}  // namespace granseg
