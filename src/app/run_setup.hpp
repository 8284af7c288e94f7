#pragma once
// What a run is built from, given its config: the plan, the engine's parameters and the
// initial grains (an [initial] file is read here, with io, and checked by the scenario).
// The run driver, `granseg check`, the benches and the library all start from it.
#include "engine/engine_params.hpp"
#include "engine/state.hpp"
#include "scenario/config.hpp"
#include "scenario/run_plan.hpp"

namespace granseg {

template <int D>
struct RunSetup {
  RunPlan plan;
  EngineParams<D> params;
  State<D> initial;
};

// InputError for an [initial] file that is missing, malformed, or does not fit the container.
template <int D>
RunSetup<D> make_run_setup(const Config& cfg);

// Checks everything make_run_setup would refuse (the [initial] file included), for either
// dimension, without keeping the result.
void check_run_setup(const Config& cfg);

extern template RunSetup<2> make_run_setup<2>(const Config&);
extern template RunSetup<3> make_run_setup<3>(const Config&);

}  // namespace granseg
