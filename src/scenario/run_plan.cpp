#include "scenario/run_plan.hpp"

#include <algorithm>
#include <numbers>

#include "scenario/contact_law.hpp"

namespace granseg {

double grain_mass(const Config& c, double d) {
  return c.grains.density * (c.system.dimension == 2 ? d * d : d * d * d);
}

double contact_stiffness(const Config& c, double d) {
  return std::visit([&](const auto& law) { return law.contact_stiffness(d); }, make_law(c.contact));
}

RunPlan make_run_plan(const Config& c) {
  RunPlan p;
  p.dimension = c.system.dimension;
  p.cylinder = c.system.dimension == 3 && c.system.geometry == Geometry::cylinder;
  p.periodic_sides = !p.cylinder && c.system.sides == Sides::periodic;
  p.width = c.system.width;
  p.depth = c.system.depth;
  p.height = c.system.height;
  p.base_span = p.cylinder ? 0.5 * c.system.width : c.system.width;
  p.tooth_width = c.base.tooth_width > 0.0 ? c.base.tooth_width : p.base_span / c.base.teeth;
  if (p.dimension == 2) p.bed_area = c.system.width;
  else if (p.cylinder) p.bed_area = std::numbers::pi * 0.25 * c.system.width * c.system.width;
  else p.bed_area = c.system.width * c.system.depth;

  const GrainsConfig& g = c.grains;
  p.mean_diameter = (1.0 - 0.5 * g.spread) * ((1.0 - g.fraction) * g.small.diameter + g.fraction * g.large.diameter);
  double largest = std::max(g.small.diameter, g.large.diameter);
  double smallest = std::min(g.small.diameter, g.large.diameter);
  if (c.feed.enabled) {
    largest = std::max({largest, c.feed.small.diameter, c.feed.large.diameter});
    smallest = std::min({smallest, c.feed.small.diameter, c.feed.large.diameter});
  }
  p.largest_diameter = largest;
  p.smallest_diameter = (1.0 - g.spread) * smallest;
  const double per = p.dimension == 2 ? p.mean_diameter : p.mean_diameter * p.mean_diameter;
  const double count = g.layers * p.bed_area / per;
  p.grain_estimate = count;
  p.grains = count < 1e18 ? static_cast<std::size_t>(std::llround(count)) : 0;
  p.large = static_cast<std::size_t>(std::llround(g.fraction * static_cast<double>(p.grains)));
  p.small = p.grains - p.large;

  p.dt = c.run.dt;
  p.frequency = c.base.frequency;
  p.steps_per_cycle = 1.0 / (c.base.frequency * c.run.dt);
  p.settle_steps = p.steps_for(c.run.settle_cycles);
  p.run_steps = p.steps_for(c.run.cycles);
  const double w = 2.0 * std::numbers::pi * c.base.frequency;
  p.gamma = c.gravity.g > 0 ? w * w * c.base.amplitude / c.gravity.g : INFINITY;
  const double m_eff = 0.5 * grain_mass(c, p.smallest_diameter);
  p.contact_time = std::numbers::pi / std::sqrt(contact_stiffness(c, p.smallest_diameter) / m_eff);
  return p;
}

}  // namespace granseg
