#include "io/scene_geometry.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <iterator>
#include <numbers>
#include <vector>

#include <fmt/format.h>

namespace granseg {
namespace {

using P2 = std::array<double, 2>;  // (s, z) in the profile plane
constexpr int kAround = 64;        // segments of a revolved surface

// The profile in order of s, cut where a gap (a floor outlet) breaks it; a periodic
// profile gets its first point again one period on, so that its surface closes.
std::vector<std::vector<P2>> profile_runs(const BaseProfile& b, double period) {
  std::vector<P2> pts;
  for (std::size_t k = 0; k < b.size(); ++k) pts.push_back({b.s[k], b.z[k]});
  if (pts.empty()) return {};
  if (period > 0) pts.push_back({pts.front()[0] + period, pts.front()[1]});
  std::vector<double> step;
  for (std::size_t k = 1; k < pts.size(); ++k) step.push_back(std::hypot(pts[k][0] - pts[k - 1][0], pts[k][1] - pts[k - 1][1]));
  double typical = b.diameter;
  if (!step.empty()) {
    std::vector<double> sorted = step;
    std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
    typical = sorted[sorted.size() / 2];
  }
  const double gap = 3.0 * typical + b.diameter;
  std::vector<std::vector<P2>> runs{{pts[0]}};
  for (std::size_t k = 1; k < pts.size(); ++k) {
    if (step[k - 1] > gap) runs.emplace_back();
    runs.back().push_back(pts[k]);
  }
  return runs;
}

// A run's points pushed out along the profile's normal by the base grains' radius: the
// surface a grain touches.
std::vector<P2> envelope(const std::vector<P2>& run, double radius) {
  std::vector<P2> out;
  const std::size_t m = run.size();
  for (std::size_t k = 0; k < m; ++k) {
    if (m == 1) {
      out.push_back({run[k][0], run[k][1] + radius});
      continue;
    }
    const P2& a = run[k == 0 ? 0 : k - 1];
    const P2& b = run[k + 1 == m ? m - 1 : k + 1];
    const double ts = b[0] - a[0], tz = b[1] - a[1];
    const double len = std::hypot(ts, tz);
    if (len <= 0.0) {
      out.push_back({run[k][0], run[k][1] + radius});
      continue;
    }
    // The left normal of a profile walked toward +s points up, out of the base.
    out.push_back({run[k][0] - radius * tz / len, run[k][1] + radius * ts / len});
  }
  return out;
}

struct Mesh {
  std::vector<double> xyz;
  std::vector<std::int64_t> conn, offsets;

  std::int64_t point(double x, double y, double z) {
    xyz.insert(xyz.end(), {x, y, z});
    return static_cast<std::int64_t>(xyz.size() / 3 - 1);
  }
  void quad(std::int64_t a, std::int64_t b, std::int64_t c, std::int64_t d) {
    conn.insert(conn.end(), {a, b, c, d});
    offsets.push_back(static_cast<std::int64_t>(conn.size()));
  }
  // A curve (x, z) swept along y from y0 to y1.
  void extrude(const std::vector<P2>& curve, double y0, double y1) {
    std::int64_t prev0 = -1, prev1 = -1;
    for (const P2& q : curve) {
      const std::int64_t p0 = point(q[0], y0, q[1]), p1 = point(q[0], y1, q[1]);
      if (prev0 >= 0) quad(prev0, p0, p1, prev1);
      prev0 = p0;
      prev1 = p1;
    }
  }
  // The faces y = y0 and y = y1 of the solid under a curve (x, z), down to z = floor: what
  // a view along y (a 2D run's) sees of an extruded base.
  void caps(const std::vector<P2>& curve, double y0, double y1, double floor) {
    for (double y : {y0, y1})
      for (std::size_t k = 1; k < curve.size(); ++k) {
        const P2 &a = curve[k - 1], &b = curve[k];
        quad(point(a[0], y, a[1]), point(b[0], y, b[1]), point(b[0], y, floor), point(a[0], y, floor));
      }
  }
  // A curve (rho, z) revolved about the z axis.
  void revolve(const std::vector<P2>& curve) {
    const std::int64_t first = static_cast<std::int64_t>(xyz.size() / 3);
    for (const P2& q : curve)
      for (int j = 0; j < kAround; ++j) {
        const double phi = 2.0 * std::numbers::pi * j / kAround;
        point(std::max(0.0, q[0]) * std::cos(phi), std::max(0.0, q[0]) * std::sin(phi), q[1]);
      }
    for (std::size_t k = 1; k < curve.size(); ++k)
      for (int j = 0; j < kAround; ++j) {
        const std::int64_t a = first + static_cast<std::int64_t>(k - 1) * kAround, b = a + kAround;
        const int jn = (j + 1) % kAround;
        quad(a + j, a + jn, b + jn, b + j);
      }
  }
  VtkPolyData polydata() && {
    VtkPolyData p;
    p.points(std::move(xyz), false);
    p.polygons(std::move(conn), std::move(offsets));
    return p;
  }
};

// The y extent of a 2D scene: a slab a large grain thick about y = 0.
template <int D>
std::pair<double, double> depth_range(const EngineParams<D>& p) {
  if constexpr (D == 3) return {p.container.lo[1], p.container.hi[1]};
  else return {-0.5 * p.max_diameter, 0.5 * p.max_diameter};
}

// The z intervals of side wall `where` (0: x = lo, 1: x = hi) between the floor and the
// top, its openings left out.
template <int D>
std::vector<P2> wall_spans(const Container<D>& box, int where) {
  std::vector<P2> spans{{box.lo[D - 1], box.hi[D - 1]}};
  for (const auto& o : box.openings) {
    if (o.where != where) continue;
    std::vector<P2> next;
    for (const P2& s : spans) {
      if (o.lo > s[0]) next.push_back({s[0], std::min(s[1], o.lo)});
      if (o.hi < s[1]) next.push_back({std::max(s[0], o.hi), s[1]});
    }
    spans = std::move(next);
  }
  return spans;
}

void put_grain(std::string& out, double x, double y, double z, double r) {
  fmt::format_to(std::back_inserter(out), "Ba {} {} {} {}\n", x, y, z, r);
}

}  // namespace

template <int D>
VtkPolyData base_surface(const EngineParams<D>& p) {
  Mesh m;
  const auto [y0, y1] = depth_range(p);
  for (const auto& run : profile_runs(p.base, p.base_period)) {
    const std::vector<P2> top = envelope(run, 0.5 * p.base.diameter);
    if (p.mapping == BaseMapping::radial) {
      m.revolve(top);
    } else {
      m.extrude(top, y0, y1);
      m.caps(top, y0, y1, p.container.lo[D - 1]);
    }
  }
  return std::move(m).polydata();
}

template <int D>
VtkPolyData wall_surfaces(const EngineParams<D>& p) {
  Mesh m;
  const Container<D>& box = p.container;
  const double z0 = box.lo[D - 1], z1 = box.hi[D - 1];
  if (box.cylinder) {
    m.revolve({{box.radius, z0}, {box.radius, z1}});
  } else if (box.kind[0] == Boundary::walls) {
    const auto [y0, y1] = depth_range(p);
    for (int where = 0; where < 2; ++where) {
      const double x = where == 0 ? box.lo[0] : box.hi[0];
      for (const P2& span : wall_spans(box, where)) {
        const std::int64_t a = m.point(x, y0, span[0]), b = m.point(x, y1, span[0]);
        const std::int64_t c = m.point(x, y1, span[1]), d = m.point(x, y0, span[1]);
        m.quad(a, b, c, d);
      }
    }
  }
  return std::move(m).polydata();
}

template <int D>
std::string format_base_grains_xyz(const EngineParams<D>& p, std::string_view lattice_keys) {
  const BaseProfile& b = p.base;
  const double r = 0.5 * b.diameter;
  std::string rows;
  std::size_t n = 0;
  for (std::size_t k = 0; k < b.size(); ++k) {
    const double s = b.s[k], z = b.z[k];
    if constexpr (D == 2) {
      put_grain(rows, s, 0.0, z, r);
      ++n;
    } else if (p.mapping == BaseMapping::radial) {
      // A torus of radius s as spheres a diameter apart around it (one on the axis).
      const int around = std::max(1, static_cast<int>(std::lround(2.0 * std::numbers::pi * s / b.diameter)));
      for (int j = 0; j < around; ++j) {
        const double phi = 2.0 * std::numbers::pi * j / around;
        put_grain(rows, s * std::cos(phi), s * std::sin(phi), z, r);
      }
      n += static_cast<std::size_t>(around);
    } else {
      // A rod along y as spheres a diameter apart over the depth.
      const double y0 = p.container.lo[1], depth = p.container.length(1);
      const int along = std::max(1, static_cast<int>(std::lround(depth / b.diameter)));
      for (int j = 0; j < along; ++j) put_grain(rows, s, y0 + (j + 0.5) * depth / along, z, r);
      n += static_cast<std::size_t>(along);
    }
  }
  return fmt::format("{}\n{} Properties=species:S:1:pos:R:3:radius:R:1\n{}", n, lattice_keys, rows);
}

template VtkPolyData base_surface<2>(const EngineParams<2>&);
template VtkPolyData base_surface<3>(const EngineParams<3>&);
template VtkPolyData wall_surfaces<2>(const EngineParams<2>&);
template VtkPolyData wall_surfaces<3>(const EngineParams<3>&);
template std::string format_base_grains_xyz<2>(const EngineParams<2>&, std::string_view);
template std::string format_base_grains_xyz<3>(const EngineParams<3>&, std::string_view);

}  // namespace granseg
