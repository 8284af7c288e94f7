// The checks that involve several config keys (config_parse.cpp runs them after each
// key has been read and range-checked on its own).
#include "scenario/config_validate.hpp"

#include <algorithm>
#include <cmath>

#include "scenario/config_keys.hpp"
#include "scenario/run_plan.hpp"

namespace granseg {
namespace {

constexpr double kMaxGrains = 5e7;  // beyond this the state alone would exhaust memory

void validate_geometry(const Config& c) {
  if (c.system.geometry == Geometry::cylinder && c.system.dimension != 3)
    config_fail("system.geometry = \"cylinder\" requires system.dimension = 3, got {}", c.system.dimension);
  if (c.system.geometry == Geometry::cylinder && c.system.sides == Sides::periodic)
    config_fail("system.sides = \"periodic\" requires system.geometry = \"box\"");
  // The grooves follow the geometry: a cylinder's are circular, a box's linear.
  const bool cylinder = c.system.geometry == Geometry::cylinder;
  if (c.base.grooves == Grooves::circular && !cylinder)
    config_fail("base.grooves = \"circular\" requires system.geometry = \"cylinder\" (a box's grooves are linear)");
  if (c.base.grooves == Grooves::linear && cylinder)
    config_fail("base.grooves = \"linear\" requires system.geometry = \"box\" (a cylinder's grooves are circular)");
}

void validate_base(const Config& c, const RunPlan& plan) {
  const double reach = c.base.tooth_height + 2.0 * c.base.amplitude;
  if (reach >= c.system.height)
    config_fail("base.tooth_height + 2 * base.amplitude = {} must be below system.height = {}", reach,
                c.system.height);
  const double fill = reach + c.grains.layers * std::max(c.grains.small.diameter, c.grains.large.diameter);
  if (fill >= c.system.height)
    config_fail("system.height = {} leaves no room for grains.layers = {} above the base (needs more than {})",
                c.system.height, c.grains.layers, fill);
  const double w = plan.tooth_width;
  if (c.base.shape == BaseShape::sawtooth && w <= c.base.grain_diameter)
    config_fail("{} = {} makes teeth narrower than a base grain (tooth width {} <= base.grain_diameter {})",
                c.base.tooth_width > 0.0 ? "base.tooth_width" : "base.teeth",
                c.base.tooth_width > 0.0 ? c.base.tooth_width : c.base.teeth, w, c.base.grain_diameter);
  if (c.base.grain_spacing > c.base.grain_diameter)
    config_fail("base.grain_spacing = {} exceeds base.grain_diameter = {}: free grains would fall through "
                "the base", c.base.grain_spacing, c.base.grain_diameter);
}

void validate_size(const Config& c, const RunPlan& plan) {
  if (plan.grain_estimate > kMaxGrains)
    config_fail("grains.layers = {} over system.width = {} makes about {:.3g} grains, more than {:.0e}; "
                "reduce grains.layers or system.width", c.grains.layers, c.system.width, plan.grain_estimate,
                kMaxGrains);
}

void validate_dt(const Config& c, const RunPlan& plan) {
  const double t = plan.contact_time;
  if (c.run.dt >= t / 10.0)
    config_fail("run.dt = {} is too large for contact.law = \"{}\": a contact lasts about {:.3g}, so run.dt "
                "must be below {:.3g}", c.run.dt, name_of(c.contact.law, kLawNames), t, t / 10.0);
}

void validate_feed(const Config& c) {
  if (!c.feed.enabled) return;
  if (!(0.0 <= c.feed.x0 && c.feed.x0 < c.feed.x1 && c.feed.x1 <= c.system.width))
    config_fail("feed.x = {} must satisfy 0 <= x0 < x1 <= system.width = {}", pair_text(c.feed.x0, c.feed.x1),
                c.system.width);
  if (c.feed.z && *c.feed.z >= c.system.height)
    config_fail("feed.z = {} must be below system.height = {}", *c.feed.z, c.system.height);
  // Grains enter above the highest reach of the vibrating base, or they would be born inside it.
  const double base_top = c.base.tooth_height + 2.0 * c.base.amplitude + 0.5 * c.base.grain_diameter;
  const double dmax = std::max(c.feed.small.diameter, c.feed.large.diameter);
  if (c.feed.z && *c.feed.z < base_top + 0.5 * dmax)
    config_fail("feed.z = {} is below the vibrating base, which reaches z = {}: grains must enter above {}",
                *c.feed.z, base_top, base_top + 0.5 * dmax);
  if (c.feed.x1 - c.feed.x0 < dmax)
    config_fail("feed.x = {} is narrower than a feed grain (diameter {})", pair_text(c.feed.x0, c.feed.x1), dmax);
  // At most one grain can enter per time step, and one per grain-sized slot per cycle.
  const double per_cycle_max =
      std::min(1.0 / (c.base.frequency * c.run.dt), 20.0 * (c.feed.x1 - c.feed.x0) / dmax);
  if (c.feed.rate > per_cycle_max)
    config_fail("feed.rate = {} grains per cycle cannot be inserted into feed.x = {}: at most {:.4g} per cycle",
                c.feed.rate, pair_text(c.feed.x0, c.feed.x1), per_cycle_max);
}

void validate_outlets(const Config& c) {
  for (std::size_t i = 0; i < c.outlets.size(); ++i) {
    const OutletConfig& o = c.outlets[i];
    const bool floor = o.wall == OutletWall::floor;
    const std::string key = fmt::format("outlets[{}].{}", i, floor ? "x" : "z");
    const double top = floor ? c.system.width : c.system.height;
    if (!(0.0 <= o.lo && o.lo < o.hi && o.hi <= top))
      config_fail("{} = {} must satisfy 0 <= lo < hi <= system.{} = {}", key, pair_text(o.lo, o.hi),
                  floor ? "width" : "height", top);
    if (!floor && c.system.sides == Sides::periodic)
      config_fail("outlets[{}].wall = \"{}\" needs side walls, but system.sides = \"periodic\"", i,
                  name_of(o.wall, kWallNames));
  }
}

// Snapshot files are named by their whole cycle (snapshots/NNNNNNNN.xyz): a fractional
// interval would write several snapshots under one name.
void validate_output(const Config& c) {
  const double e = c.output.snapshot_every;
  if (e < c.run.cycles && std::abs(e - std::round(e)) > 1e-9)
    config_fail("output.snapshot_every = {} must be a whole number of cycles (snapshot files are named by cycle)", e);
}

}  // namespace

void validate_config(const Config& c) {
  validate_geometry(c);
  validate_output(c);
  const RunPlan plan = make_run_plan(c);
  validate_size(c, plan);  // first: an absurd size also trips the height check
  validate_base(c, plan);
  validate_dt(c, plan);
  validate_feed(c);
  validate_outlets(c);
}

}  // namespace granseg
