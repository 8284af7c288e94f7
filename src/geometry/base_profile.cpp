#include "geometry/base_profile.hpp"

#include <algorithm>
#include <cmath>

namespace granseg {

double BaseProfile::top() const {
  return z.empty() ? 0.0 : *std::max_element(z.begin(), z.end());
}

std::vector<std::pair<double, double>> sawtooth_corners(const SawtoothSpec& spec) {
  const double w = spec.tooth_width > 0.0 ? spec.tooth_width : spec.span / spec.teeth;
  const double steep = spec.steep_fraction * w;
  std::vector<std::pair<double, double>> c{{0.0, 0.0}};
  // Each tooth starts at height 0: the paper's tooth rises gently and drops at the
  // steep edge; the mirrored one (cylinder, steep faces toward the axis) climbs the
  // steep edge first and then falls gently.
  for (double s0 = 0.0; s0 < spec.span - 1e-9; s0 += w) {
    const double peak = spec.steep_first ? s0 + steep : s0 + w - steep;
    const double end = s0 + w;
    if (end <= spec.span + 1e-9) {
      c.emplace_back(peak, spec.height);
      c.emplace_back(end, 0.0);
      continue;
    }
    // A partial last tooth: cut the profile at s = span on its way.
    auto at = [&](double s) {
      return s <= peak ? spec.height * (peak > s0 ? (s - s0) / (peak - s0) : 1.0)
                       : spec.height * (end - s) / (end - peak);
    };
    if (peak < spec.span) c.emplace_back(peak, spec.height);
    c.emplace_back(spec.span, at(spec.span));
    break;
  }
  return c;
}

BaseProfile sample_polyline(const std::vector<std::pair<double, double>>& corners, double spacing,
                            bool periodic) {
  BaseProfile b;
  for (std::size_t k = 0; k + 1 < corners.size(); ++k) {
    const auto [s0, z0] = corners[k];
    const auto [s1, z1] = corners[k + 1];
    const double len = std::hypot(s1 - s0, z1 - z0);
    if (len <= 0.0) continue;
    const int n = std::max(1, static_cast<int>(std::lround(len / spacing)));
    for (int q = 0; q < n; ++q) {
      const double t = static_cast<double>(q) / n;
      b.s.push_back(s0 + t * (s1 - s0));
      b.z.push_back(z0 + t * (z1 - z0));
    }
  }
  if (!periodic && !corners.empty()) {
    b.s.push_back(corners.back().first);
    b.z.push_back(corners.back().second);
  }
  return b;
}

BaseProfile make_sawtooth(const SawtoothSpec& spec) {
  return sample_polyline(sawtooth_corners(spec), spec.spacing, spec.periodic);
}

BaseProfile make_flat(double span, double spacing, bool periodic) {
  return sample_polyline({{0.0, 0.0}, {span, 0.0}}, spacing, periodic);
}

}  // namespace granseg
