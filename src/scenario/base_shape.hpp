#pragma once
// The base shapes a config can name (base.shape), and the profile each builds over the
// box width or the cylinder's radius. A new shape: its value here, its name and its
// profile in base_shape.cpp (from geometry/base_profile.hpp's polylines).
#include <string>
#include <utility>
#include <vector>

#include "geometry/base_profile.hpp"

namespace granseg {

enum class BaseShape { sawtooth, flat };

// Each shape's name in the config.
extern const std::vector<std::pair<std::string, BaseShape>> kShapeNames;

struct Config;
struct RunPlan;
// The base profile: sawtooth (its steep edges on the +x side of each tooth; in a cylinder
// mirrored, so that the steep faces look toward the axis and large grains go outward, as
// in the paper's Fig. 5) or flat, over plan.base_span.
BaseProfile make_base(const Config& cfg, const RunPlan& plan);

}  // namespace granseg
