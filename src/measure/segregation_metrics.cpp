#include "measure/segregation_metrics.hpp"

#include <algorithm>
#include <cmath>


namespace granseg {

const std::vector<std::string>& metric_names() {
  static const std::vector<std::string> names{"direction", "extent", "rate", "purity", "purity_small"};
  return names;
}

std::vector<double> metric_values(const SegregationMetrics& m) {
  return {m.direction, m.extent, m.rate, m.purity, m.purity_small};
}

namespace {

// First index of the final samples: those at or after t_end - kFinalFraction * span.
std::size_t final_start(const std::vector<double>& cycle) {
  const double from = cycle.back() - kFinalFraction * (cycle.back() - cycle.front());
  std::size_t i = cycle.size() - 1;
  while (i > 0 && cycle[i - 1] >= from) --i;
  return i;
}

double sign_of(double v) {
  if (std::isnan(v)) return NAN;
  return v > 0 ? 1.0 : (v < 0 ? -1.0 : 0.0);
}

bool valid(const ComHistory& h) {
  return !h.cycle.empty() && h.large.size() == h.cycle.size() && h.small.size() == h.cycle.size();
}

}  // namespace

double final_mean(const std::vector<double>& cycle, const std::vector<double>& v) {
  if (cycle.empty() || v.size() != cycle.size()) return NAN;
  const std::size_t start = final_start(cycle);
  double sum = 0;
  for (std::size_t i = start; i < v.size(); ++i) sum += v[i];
  return sum / static_cast<double>(v.size() - start);
}

double segregation_direction(const ComHistory& h) {
  if (!valid(h)) return NAN;
  std::vector<double> diff(h.cycle.size());
  for (std::size_t i = 0; i < diff.size(); ++i) diff[i] = h.large[i] - h.small[i];
  return sign_of(final_mean(h.cycle, diff));
}

double large_volume_fraction(const std::vector<GrainSample>& grains, int dimension) {
  double large = 0, all = 0;
  for (const auto& g : grains) {
    const double v = dimension == 2 ? g.d * g.d : g.d * g.d * g.d;
    all += v;
    if (g.large) large += v;
  }
  return all > 0 ? large / all : NAN;
}

double packed_limit(const MetricGeometry& g, double f, double direction) {
  if (!g.walls || !(direction == 1.0 || direction == -1.0) || !std::isfinite(f)) return NAN;
  if (!g.radial) {
    const double slab = f * (g.hi - g.lo);
    return direction > 0 ? g.hi - 0.5 * slab : g.lo + 0.5 * slab;
  }
  const double R = g.hi;
  if (direction < 0) return 2.0 / 3.0 * R * std::sqrt(f);  // mean r over a disc of area f pi R^2
  const double ri = R * std::sqrt(1.0 - f);
  if (R - ri <= 0) return R;
  // Mean r over the annulus ri < r < R (uniform in area).
  return 2.0 / 3.0 * (R * R * R - ri * ri * ri) / (R * R - ri * ri);
}

double segregation_extent(const ComHistory& h, double limit) {
  if (!valid(h) || !std::isfinite(limit)) return NAN;
  const double c0 = h.large.front();
  const double possible = limit - c0;
  if (possible == 0) return NAN;
  return (final_mean(h.cycle, h.large) - c0) / possible;
}

double half_shift_cycles(const ComHistory& h) {
  if (!valid(h)) return NAN;
  const std::size_t n = h.cycle.size();
  const double c0 = h.large.front();
  const double shift = final_mean(h.cycle, h.large) - c0;
  if (!std::isfinite(shift) || shift == 0) return NAN;
  // Centred moving average from prefix sums, the window narrowed symmetrically at the
  // ends so that the first sample (shift 0) is kept as it is.
  std::vector<double> prefix(n + 1, 0.0);
  for (std::size_t i = 0; i < n; ++i) prefix[i + 1] = prefix[i] + (h.large[i] - c0);
  const auto k = static_cast<std::size_t>(kSmoothFraction * static_cast<double>(n - 1));
  auto smooth = [&](std::size_t i) {
    const std::size_t w = std::min({k, i, n - 1 - i});
    return (prefix[i + w + 1] - prefix[i - w]) / static_cast<double>(2 * w + 1);
  };
  const double s = shift > 0 ? 1.0 : -1.0;
  const double half = 0.5 * std::abs(shift);
  double prev = s * smooth(0);
  if (prev >= half) return 0.0;
  for (std::size_t i = 1; i < n; ++i) {
    const double cur = s * smooth(i);
    if (cur >= half) {
      const double a = (half - prev) / (cur - prev);
      return h.cycle[i - 1] + a * (h.cycle[i] - h.cycle[i - 1]) - h.cycle.front();
    }
    prev = cur;
  }
  return NAN;
}

OutletPurity outlet_purity(const std::vector<GrainSample>& grains, const MetricGeometry& g,
                           double direction) {
  OutletPurity out;
  if (!g.walls || !(direction == 1.0 || direction == -1.0)) return out;
  const double strip = kCornerWidth * (g.hi - g.lo);
  auto near_hi = [&](const GrainSample& s) { return s.u >= g.hi - strip; };
  auto near_lo = [&](const GrainSample& s) { return s.u <= g.lo + strip; };
  // Fraction of `want` grains among those of the strip in its upper (or lower) third.
  auto corner = [&](bool at_hi, bool upper, bool want_large) {
    double zb = INFINITY, zt = -INFINITY;
    for (const auto& s : grains)
      if (at_hi ? near_hi(s) : near_lo(s)) {
        zb = std::min(zb, s.z - 0.5 * s.d);
        zt = std::max(zt, s.z + 0.5 * s.d);
      }
    if (!(zt > zb)) return static_cast<double>(NAN);
    const double cut = upper ? zb + 2.0 / 3.0 * (zt - zb) : zb + 1.0 / 3.0 * (zt - zb);
    std::size_t in = 0, wanted = 0;
    for (const auto& s : grains) {
      if (!(at_hi ? near_hi(s) : near_lo(s))) continue;
      if (upper ? s.z < cut : s.z > cut) continue;
      ++in;
      if (s.large == want_large) ++wanted;
    }
    return in ? static_cast<double>(wanted) / static_cast<double>(in) : static_cast<double>(NAN);
  };
  const bool large_at_hi = direction > 0;
  out.large = corner(large_at_hi, true, true);
  out.small = corner(!large_at_hi, false, false);
  return out;
}

SegregationMetrics compute_metrics(const ComHistory& h, const std::vector<GrainSample>& final_grains,
                                   const MetricGeometry& g) {
  SegregationMetrics m;
  if (!g.walls) return m;
  m.direction = segregation_direction(h);
  m.extent = segregation_extent(h, packed_limit(g, large_volume_fraction(final_grains, g.dimension), m.direction));
  m.rate = half_shift_cycles(h);
  const OutletPurity p = outlet_purity(final_grains, g, m.direction);
  m.purity = p.large;
  m.purity_small = p.small;
  return m;
}

}  // namespace granseg
