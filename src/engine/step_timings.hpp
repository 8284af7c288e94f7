#pragma once
// Where an engine's time went, and how often its lists were rebuilt.
#include <cstdint>

namespace granseg {

struct StepTimings {
  double forces = 0, neighbours = 0, integrate = 0;  // seconds
  std::int64_t grain_rebuilds = 0, base_rebuilds = 0, steps = 0;
  // Steps at which the drift bound asked for a rebuild but the fast grains' check
  // showed the lists still complete.
  std::int64_t grain_rebuilds_avoided = 0;
  std::int64_t team_steps = 0;  // steps run inside one region for many (engine/team.hpp)
};

}  // namespace granseg
