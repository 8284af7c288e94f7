#pragma once
// Segregation metrics of one finished run, the numbers `granseg sweep` averages per
// grid point (summary.csv: METRIC_mean, METRIC_se).
//
// The coordinate u is x in a box (walls at x = 0 and x = W) and r = hypot(x, y) in a
// 3D cylinder (the axis at r = 0, the wall at r = R = W / 2). The series are the
// species' centres of mass c_L(t), c_S(t) from series.csv (com_large_x / com_small_x,
// or com_large_r / com_small_r), sampled from cycle t0 (the start of vibration) to
// t_end. "Final" values are means over the samples of the last 5% of the run's cycles
// (at least the last sample), so one noisy sample does not decide them.
//
// direction  +1 if the large grains end on the right (outside, in a cylinder), -1 if on
//            the left (at the axis): the sign of final (c_L - c_S); 0 if it is exactly 0.
// extent     final shift of the large grains' centre of mass as a fraction of the
//            possible shift: (c_L(end) - c_L(t0)) / (u_lim - c_L(t0)). u_lim is where
//            c_L would be with every large grain packed against the wall `direction`
//            points to, at the bed's own packing and height: the large grains then fill
//            a slab whose share of the bed equals their share f of the grains' total
//            area (2D, sum of d^2) or volume (3D, sum of d^3) in the final snapshot.
//            Box: a slab of width f W, u_lim = W - f W / 2 (right) or f W / 2 (left).
//            Cylinder: an annulus R sqrt(1 - f) < r < R, u_lim = 2/3 (R^3 - Ri^3) /
//            (R^2 - Ri^2); or a core r < Rc = R sqrt(f), u_lim = 2/3 Rc. 1 = fully
//            packed, 0 = no net motion, < 0 = the large grains moved away from that wall.
// rate       cycles from t0 until the large grains' shift first reaches half its final
//            value: c_L(t) - c_L(t0) is smoothed by a centred moving average over 2% of
//            the samples (narrowed symmetrically at the ends, so the first sample stays
//            exact) and the crossing is interpolated linearly between samples. Smaller
//            is faster; NaN when there is no shift.
// purity     in the final snapshot, the fraction of large grains among the grains whose
//            centres lie in the large outlet a separator would use: the upper corner on
//            the large side. A corner is the strip within 15% of the width of its wall
//            (box: of W from x = 0 or x = W; cylinder: of R from the wall or the axis);
//            the strip's bed runs from its lowest grain bottom (z - d/2) to its highest
//            grain top (z + d/2); "upper" is its top third, "lower" its bottom third.
// purity_small  likewise the fraction of small grains in the small outlet: the lower
//            corner on the small side.
// With periodic sides (no walls) all of them are NaN; extent and the purities are NaN
// when direction is 0 or undefined, and a purity is NaN when its corner holds no grain.
#include <cmath>
#include <string>
#include <vector>


namespace granseg {

inline constexpr double kFinalFraction = 0.05;   // share of the run's cycles that is "final"
inline constexpr double kSmoothFraction = 0.01;  // moving-average half-width, share of samples
inline constexpr double kCornerWidth = 0.15;     // outlet strip, share of the width (or radius)

struct SegregationMetrics {
  double direction = NAN, extent = NAN, rate = NAN, purity = NAN, purity_small = NAN;
};

// Metric names in summary order, and a run's values in the same order.
const std::vector<std::string>& metric_names();
std::vector<double> metric_values(const SegregationMetrics& m);

// The container as the metrics see it.
struct MetricGeometry {
  int dimension = 2;
  bool radial = false;  // 3D cylinder: u = r in [0, R]
  bool walls = true;    // false with periodic sides
  double lo = 0, hi = 0;
};

// Centre-of-mass history in the coordinate u.
struct ComHistory {
  std::vector<double> cycle, large, small;
};

// One grain of a snapshot: coordinate u, height z, diameter d.
struct GrainSample {
  double u = 0, z = 0, d = 0;
  bool large = false;
};

// Mean of v over the final samples (the last kFinalFraction of the cycles).
double final_mean(const std::vector<double>& cycle, const std::vector<double>& v);

double segregation_direction(const ComHistory& h);

// The large grains' share of the total area (2D) or volume (3D).
double large_volume_fraction(const std::vector<GrainSample>& grains, int dimension);

// u_lim for large grains of volume share f packed against the wall `direction` names.
double packed_limit(const MetricGeometry& g, double f, double direction);

double segregation_extent(const ComHistory& h, double limit);
double half_shift_cycles(const ComHistory& h);

struct OutletPurity {
  double large = NAN, small = NAN;
};
OutletPurity outlet_purity(const std::vector<GrainSample>& grains, const MetricGeometry& g,
                           double direction);

SegregationMetrics compute_metrics(const ComHistory& h, const std::vector<GrainSample>& final_grains,
                                   const MetricGeometry& g);

}  // namespace granseg
