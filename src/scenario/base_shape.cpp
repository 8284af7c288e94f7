#include "scenario/base_shape.hpp"

#include "scenario/config.hpp"
#include "scenario/run_plan.hpp"

namespace granseg {

const std::vector<std::pair<std::string, BaseShape>> kShapeNames{{"sawtooth", BaseShape::sawtooth},
                                                                 {"flat", BaseShape::flat}};

BaseProfile make_base(const Config& c, const RunPlan& plan) {
  const bool periodic = plan.periodic_sides;
  BaseProfile b;
  switch (c.base.shape) {
    case BaseShape::flat: b = make_flat(plan.base_span, c.base.grain_spacing, periodic); break;
    case BaseShape::sawtooth: {
      SawtoothSpec spec;
      spec.span = plan.base_span;
      spec.teeth = c.base.teeth;
      spec.tooth_width = c.base.tooth_width;
      spec.height = c.base.tooth_height;
      spec.steep_fraction = c.base.steep_fraction;
      spec.steep_first = plan.cylinder;  // steep faces toward the axis
      spec.spacing = c.base.grain_spacing;
      spec.periodic = periodic;
      b = make_sawtooth(spec);
      break;
    }
  }
  b.diameter = c.base.grain_diameter;
  b.amplitude = c.base.amplitude;
  b.frequency = c.base.frequency;
  return b;
}

}  // namespace granseg
