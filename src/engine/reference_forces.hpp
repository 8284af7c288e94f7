#pragma once
// The reference path: the same forces as the force sweep from a plain O(N^2) loop over
// all pairs and all base grains, with no lists, no threads and no staging. It is the
// oracle the tests hold the optimised path to.
#include "engine/engine_params.hpp"
#include "engine/state.hpp"

namespace granseg {

// Writes every grain's force and torque at the state's time; returns the largest overlap
// as a share of the pair's mean diameter.
template <int D>
double reference_forces(State<D>& s, const EngineParams<D>& p);

extern template double reference_forces<2>(State<2>&, const EngineParams<2>&);
extern template double reference_forces<3>(State<3>&, const EngineParams<3>&);

}  // namespace granseg
