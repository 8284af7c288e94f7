#pragma once
// The vibrating base: a profile of base-grain centres in the 2D "profile plane"
// (s, z), where s is x for a 2D box or a 3D box with linear grooves (each point is a
// base disc or a rod along y) and s is the distance from the axis for a cylinder
// (each point is a torus). All base grains move together: z_b(t) = A (1 - cos 2 pi f t)
// for t >= 0, at rest at z_b = 0 before (the settling period).
#include <cmath>
#include <numbers>
#include <vector>

namespace granseg {

struct BaseProfile {
  std::vector<double> s, z;   // centres in the base's own frame
  double diameter = 0.33;
  double amplitude = 1.0;
  double frequency = 0.4;

  std::size_t size() const { return s.size(); }
  double offset(double t) const {
    return t <= 0.0 ? 0.0 : amplitude * (1.0 - std::cos(2.0 * std::numbers::pi * frequency * t));
  }
  double velocity(double t) const {
    const double w = 2.0 * std::numbers::pi * frequency;
    return t <= 0.0 ? 0.0 : amplitude * w * std::sin(w * t);
  }
  double top() const;  // highest centre in the base frame
};

struct SawtoothSpec {
  double span = 180.0;          // s range [0, span]
  int teeth = 20;
  double tooth_width = 0.0;     // 0: span / teeth
  double height = 2.0;
  double steep_fraction = 0.0;  // horizontal share of the steep edge
  bool steep_first = false;     // mirrored profile: steep edge at each tooth's low-s side
  double spacing = 0.17;
  bool periodic = false;        // drop the end point that coincides with s = 0
};

// Polyline of the sawtooth, corners included once, then resampled at ~spacing.
std::vector<std::pair<double, double>> sawtooth_corners(const SawtoothSpec& spec);
BaseProfile sample_polyline(const std::vector<std::pair<double, double>>& corners, double spacing,
                            bool periodic);
BaseProfile make_sawtooth(const SawtoothSpec& spec);
BaseProfile make_flat(double span, double spacing, bool periodic);

}  // namespace granseg
