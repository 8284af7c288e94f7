#pragma once
// How a grain meets the base profile. The base is a set of points in a 2D profile plane
// (s, z); a map takes a grain's position to its own profile point and lifts a separation
// in that plane back into the grains' space:
//   PlanarMap: s = x (base discs in 2D, rods along y in a 3D box), optionally periodic in s;
//   RadialMap: s = distance from the z axis (tori around the axis of a cylinder).
// Every grain-base contact is then the 2D contact geometry of the profile plane.
#include <cmath>

#include "model/vec.hpp"

namespace granseg {

enum class BaseMapping {
  planar,  // s = x
  radial   // s = distance from the z axis
};

template <int D>
struct PlanarMap {
  double period;  // > 0: periodic in s
  // The grain's profile point, the base being zb above its rest position.
  Vec<2> profile(const Vec<D>& r, double zb) const {
    double s = r[0];
    if (period > 0) s -= period * std::floor(s / period);
    return Vec<2>{{s, r[D - 1] - zb}};
  }
  // The separation d of the profile plane in the grains' space (q: the grain's own
  // profile point).
  Vec<D> lift(const Vec<D>& /*r*/, const Vec<2>& /*q*/, const Vec<2>& d) const {
    Vec<D> out{};
    out[0] = d[0];
    out[D - 1] = d[1];
    return out;
  }
  double ds(double s_grain, double s_base) const {
    double d = s_grain - s_base;
    if (period > 0) d -= period * std::nearbyint(d / period);
    return d;
  }
};

template <int D>
struct RadialMap {
  Vec<2> profile(const Vec<D>& r, double zb) const {
    return Vec<2>{{std::hypot(r[0], r[1]), r[D - 1] - zb}};
  }
  Vec<D> lift(const Vec<D>& r, const Vec<2>& q, const Vec<2>& d) const {
    Vec<D> out{};
    const double rho = q[0];  // the grain's distance from the axis, computed once per grain
    // On the axis every direction of the ring is equally near: by symmetry the ring
    // pushes only vertically, so the horizontal part is dropped.
    if (rho > 1e-12) {
      out[0] = d[0] * r[0] / rho;
      out[1] = d[0] * r[1] / rho;
    }
    out[D - 1] = d[1];
    return out;
  }
  double ds(double s_grain, double s_base) const { return s_grain - s_base; }
};

// The separation from base point (s_k, z_k) to a grain at r_i with profile point q_i,
// lifted into the grains' space, and in r2 its squared length (for a torus: in the
// profile plane).
template <int D, class Map>
[[gnu::always_inline]] inline Vec<D> base_separation(const Map& map, const Vec<D>& r_i, const Vec<2>& q_i, double s_k,
                                                     double z_k, double& r2) {
  const Vec<2> dq{{map.ds(q_i[0], s_k), q_i[1] - z_k}};
  r2 = norm2(dq);
  return map.lift(r_i, q_i, dq);
}

// Calls f with the map `mapping` names (PlanarMap with `period`, or RadialMap), so that
// loops over contacts are compiled for each.
template <int D, class F>
void with_base_map(BaseMapping mapping, double period, F&& f) {
  if (mapping == BaseMapping::radial) f(RadialMap<D>{});
  else f(PlanarMap<D>{period});
}

}  // namespace granseg
