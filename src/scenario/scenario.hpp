#pragma once
// Config -> initial state and engine parameters: builds the grains, the base and the
// container the paper describes. Derived numbers (grain counts, Gamma, steps per
// cycle) are computed here once, for `granseg check` and the run directory.
#include <cstdint>
#include <string>

#include "engine/engine.hpp"
#include "engine/state.hpp"
#include "scenario/config.hpp"

namespace granseg {

struct Derived {
  double gamma = 0;            // (2 pi f)^2 A / g
  double steps_per_cycle = 0;  // 1 / (f dt)
  std::int64_t settle_steps = 0, run_steps = 0;
  std::size_t grains = 0, large = 0, small = 0, base_grains = 0;
  double mean_diameter = 0;
  double tooth_width = 0;
  double bed_area = 0;         // 2D: width; 3D: base area (for the layer count)
};

Derived derive(const Config& cfg);

// Steps from the start of vibration to `cycles` cycles (rounded to whole steps).
std::int64_t steps_for_cycles(const Config& cfg, double cycles);

template <int D>
EngineParams<D> make_engine_params(const Config& cfg);

// The generated (or, with [initial] file, the read) initial state, positioned for
// the settling period: its step counter starts at -settle_steps.
template <int D>
State<D> make_initial_state(const Config& cfg, const EngineParams<D>& params);

}  // namespace granseg
