#pragma once
// The container: per-axis boundaries of a box, or a cylinder around the z axis.
// Side walls reflect grain centres (a centre that crosses the wall is mirrored back
// and its normal velocity reversed; no wall friction).
#include <cmath>
#include <vector>

#include "model/vec.hpp"

namespace granseg {

enum class Boundary { open, walls, periodic };

template <int D>
struct Container {
  static constexpr int Z = D - 1;
  double lo[D]{}, hi[D]{};
  Boundary kind[D]{};      // for z: open = base below, escape above is an error
  bool cylinder = false;   // 3D only: reflecting wall at radius `radius` around x = y = 0
  double radius = 0.0;

  // Openings (the separator's outlets): a grain whose centre crosses a side wall
  // within an opening's z range, or falls below the floor level within its x range,
  // leaves the system through it instead of being reflected (or reported lost).
  struct Opening {
    int where;       // 0: the x = lo wall, 1: the x = hi wall, 2: the floor
    double lo, hi;   // z range on a side wall, x range on the floor
  };
  std::vector<Opening> openings;

  double length(int a) const { return hi[a] - lo[a]; }
  bool periodic(int a) const { return kind[a] == Boundary::periodic; }
  bool any_periodic() const {
    for (int a = 0; a < D; ++a)
      if (periodic(a)) return true;
    return false;
  }

  // Brings a grain back inside after a drift: periodic wrap or mirror reflection.
  // Returns the index of the opening the grain left through, or -1.
  int enforce(Vec<D>& r, Vec<D>& v) const {
    if (!openings.empty()) {
      const int k = exit_through(r);
      if (k >= 0) return k;
    }
    for (int a = 0; a < D; ++a) axis(a).enforce(r[a], v[a]);
    if constexpr (D == 3) {
      if (cylinder) reflect_radial(r, v);
    }
    return -1;
  }

  // One axis's boundary as plain numbers and selects, for loops over grains written
  // component by component so that the compiler vectorises them; enforce and separation
  // use it too.
  struct Axis {
    double lo, hi, L;
    bool periodic, walls;
    // A periodic wrap or a mirror reflection of one coordinate and its velocity. With
    // MayWrap false the axis must not be periodic: the wrap is left out at compile time
    // (the vector loops that call this compute every case and then select).
    template <bool MayWrap = true>
    [[gnu::always_inline]] void enforce(double& r, double& v) const {
      const bool below = r < lo, past_wall = r > hi;
      const double mirrored = below ? 2.0 * lo - r : (past_wall ? 2.0 * hi - r : r);
      v = walls && (below || past_wall) ? -v : v;
      if constexpr (MayWrap) {
        const double wrapped = below ? r + L : (r >= hi ? r - L : r);
        r = periodic ? wrapped : (walls ? mirrored : r);
      } else {
        r = walls ? mirrored : r;
      }
    }
    // The minimum image of a separation along this axis (separation uses it); with MayWrap
    // false, as for enforce, the axis must not be periodic and d is returned as it is.
    template <bool MayWrap = true>
    [[gnu::always_inline]] double minimum_image(double d) const {
      if (!MayWrap || !periodic) return d;
      if (d > 0.5 * L) return d - L;
      if (d < -0.5 * L) return d + L;
      return d;
    }
  };
  Axis axis(int a) const {
    return Axis{lo[a], hi[a], hi[a] - lo[a], kind[a] == Boundary::periodic, kind[a] == Boundary::walls};
  }

  int exit_through(const Vec<D>& r) const {
    for (std::size_t k = 0; k < openings.size(); ++k) {
      const Opening& o = openings[k];
      const double z = r[D - 1];
      if ((o.where == 0 && r[0] < lo[0] && z >= o.lo && z <= o.hi) ||
          (o.where == 1 && r[0] > hi[0] && z >= o.lo && z <= o.hi) ||
          (o.where == 2 && z < lo[D - 1] && r[0] >= o.lo && r[0] <= o.hi))
        return static_cast<int>(k);
    }
    return -1;
  }

  // Minimum-image separation along periodic axes (both points inside the box, so
  // one shift by the period is enough).
  [[gnu::always_inline]] Vec<D> separation(const Vec<D>& a, const Vec<D>& b) const {
    Vec<D> d = a - b;
    for (int k = 0; k < D; ++k) d[k] = axis(k).minimum_image(d[k]);
    return d;
  }

 private:
  void reflect_radial(Vec<D>& r, Vec<D>& v) const {
    const double rho2 = r[0] * r[0] + r[1] * r[1];
    if (rho2 <= radius * radius) return;
    const double rho = std::sqrt(rho2);
    const double ex = r[0] / rho, ey = r[1] / rho;
    const double scale = (2.0 * radius - rho) / rho;
    r[0] *= scale;
    r[1] *= scale;
    const double vr = v[0] * ex + v[1] * ey;
    v[0] -= 2.0 * vr * ex;
    v[1] -= 2.0 * vr * ey;
  }
};

// Grain-grain separation as the hot loops take it: the minimum image when some axis is
// periodic, else the plain difference (the same bits as Container::separation, without
// its per-axis tests).
template <int D, bool Periodic>
struct MinImage {
  static constexpr bool kPeriodic = Periodic;
  const Container<D>& box;
  [[gnu::always_inline]] Vec<D> operator()(const Vec<D>& a, const Vec<D>& b) const {
    if constexpr (Periodic) return box.separation(a, b);
    else return a - b;
  }
};

// Calls f with the MinImage that suits the box.
template <int D, class F>
void with_min_image(const Container<D>& box, F&& f) {
  if (box.any_periodic()) f(MinImage<D, true>{box});
  else f(MinImage<D, false>{box});
}

}  // namespace granseg
