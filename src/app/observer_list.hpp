#pragma once
// The observers of a run, built once from its output config: each writes NAME.csv in the
// run directory and keeps its sums in the checkpoint's block NAME.
#include <memory>
#include <vector>

#include "measure/observer.hpp"
#include "scenario/config.hpp"
#include "scenario/run_plan.hpp"

namespace granseg {

template <int D>
using ObserverList = std::vector<std::unique_ptr<Observer<D>>>;

// series, profiles, flow, trajectories, and outlets when the config has any.
template <int D>
ObserverList<D> make_observers(const Config& cfg, const RunPlan& plan);

// Steps between the samples that profiles and flow average: ten per cycle.
std::int64_t sample_period(const RunPlan& plan);

extern template ObserverList<2> make_observers<2>(const Config&, const RunPlan&);
extern template ObserverList<3> make_observers<3>(const Config&, const RunPlan&);

}  // namespace granseg
