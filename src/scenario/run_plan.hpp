#pragma once
// The numbers a run derives from its config, worked out once (make_run_plan) and read by
// everything else: the scenario builders, the run driver, `granseg check`, the benches.
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "scenario/config.hpp"

namespace granseg {

struct RunPlan {
  // Geometry.
  int dimension = 2;
  bool cylinder = false;        // 3D cylinder around the z axis (circular grooves)
  bool periodic_sides = false;  // a box with periodic sides along x
  double width = 0, depth = 0, height = 0;
  double base_span = 0;    // the horizontal extent the teeth are laid over: box width, cylinder radius
  double tooth_width = 0;  // base.tooth_width, or base_span / teeth
  double bed_area = 0;     // 2D: the width; 3D: the floor area (what the layer count multiplies)
  // Below the base's lowest reach: a grain under it has fallen through the base.
  static constexpr double kFloorZ = -1.5;

  // Grains.
  double mean_diameter = 0;      // sizes uniform in [(1 - spread) d, d] per species
  double largest_diameter = 0;   // any grain, feed included (the lists must serve it)
  double smallest_diameter = 0;  // any grain, feed included (the time-step check)
  double grain_estimate = 0;  // layers x bed area / d_mean^(D-1), before rounding
  std::size_t grains = 0, large = 0, small = 0;

  // Time.
  double dt = 0, frequency = 0;
  double steps_per_cycle = 0;  // 1 / (f dt)
  std::int64_t settle_steps = 0, run_steps = 0;
  double gamma = 0;           // (2 pi f)^2 A / g
  double contact_time = 0;    // of two smallest grains: pi / sqrt(k_eff / m_eff)

  // Steps from the start of vibration to `cycles` cycles (rounded to whole steps).
  std::int64_t steps_for(double cycles) const { return std::llround(cycles / (frequency * dt)); }
  // Steps between events of something done every `cycles` cycles (at least 1).
  std::int64_t period_steps(double cycles) const {
    const std::int64_t n = steps_for(cycles);
    return n > 1 ? n : 1;
  }
  double cycle_of(std::int64_t step) const { return static_cast<double>(step) / steps_per_cycle; }
  double time_of(std::int64_t step) const { return static_cast<double>(step) * dt; }
};

// Needs only the config's numbers, not a valid base: the parser's checks use it too.
RunPlan make_run_plan(const Config& cfg);

// The effective contact stiffness of two grains of diameter d under the config's law
// (each law's own stiffness()), and the mass of a grain of diameter d.
double contact_stiffness(const Config& cfg, double d);
double grain_mass(const Config& cfg, double d);

}  // namespace granseg
