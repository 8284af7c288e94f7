#pragma once
// Config -> the engine's parameters and the initial grains: the base, the container and
// the bed the paper describes.
#include <optional>
#include <string>

#include "engine/engine_params.hpp"
#include "engine/state.hpp"
#include "scenario/config.hpp"
#include "scenario/run_plan.hpp"

namespace granseg {

template <int D>
EngineParams<D> make_engine_params(const Config& cfg, const RunPlan& plan);

// The initial grains, positioned for the settling period (the step counter starts at
// -settle_steps): generated from the config, or `from_file` (the grains of an [initial]
// file, read by the caller) after checking that they lie in the container and do not
// overlap by more than a quarter of their size (InputError naming `file` otherwise).
template <int D>
State<D> make_initial_state(const Config& cfg, const RunPlan& plan, const EngineParams<D>& params,
                            std::optional<State<D>> from_file = std::nullopt);

extern template EngineParams<2> make_engine_params<2>(const Config&, const RunPlan&);
extern template EngineParams<3> make_engine_params<3>(const Config&, const RunPlan&);
extern template State<2> make_initial_state<2>(const Config&, const RunPlan&, const EngineParams<2>&,
                                               std::optional<State<2>>);
extern template State<3> make_initial_state<3>(const Config&, const RunPlan&, const EngineParams<3>&,
                                               std::optional<State<3>>);

}  // namespace granseg
