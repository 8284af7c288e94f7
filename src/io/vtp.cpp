#include "io/vtp.hpp"

#include <array>

namespace granseg {
namespace {

using V3 = std::array<double, 3>;

V3 to3(const Vec2& a) { return {a[0], 0.0, a[1]}; }
V3 to3(const Vec3& a) { return {a[0], a[1], a[2]}; }
// Same convention as the XYZ writer: counter-clockwise in the x-z plane (x right,
// z up) is a rotation about -y in right-handed x, y, z.
V3 omega3(double w) { return {0.0, -w, 0.0}; }
V3 omega3(const Vec3& w) { return to3(w); }

template <class T, class F>
std::vector<double> triples(const std::vector<T>& v, F to) {
  std::vector<double> out;
  out.reserve(3 * v.size());
  for (const auto& x : v)
    for (double c : to(x)) out.push_back(c);
  return out;
}

}  // namespace

template <int D>
std::string format_vtp(const State<D>& state, const SnapshotClock& clock, VtkFormat format) {
  const std::size_t n = state.size();
  const bool single = format == VtkFormat::binary;
  std::vector<double> radius(n), diameter(n);
  std::vector<std::int32_t> species(n);
  std::vector<std::uint64_t> id(n);
  for (std::size_t i = 0; i < n; ++i) {
    radius[i] = state.diameter[i] / 2;
    diameter[i] = state.diameter[i];
    species[i] = state.species[i] == Species::large ? 1 : 0;
    id[i] = state.id[i];
  }
  VtkPolyData p;
  p.field("TimeValue", clock.cycle);
  p.field("time", clock.time);
  p.field("base_offset", clock.base_offset);
  p.points(triples(state.pos, [](const Vec<D>& r) { return to3(r); }), single);
  p.active("radius", "velocity");
  p.point_data("radius", 1, std::move(radius), single);
  p.point_data("diameter", 1, std::move(diameter), single);
  p.point_data("species", 1, std::move(species));
  p.point_data("id", 1, std::move(id));
  p.point_data("velocity", 3, triples(state.vel, [](const Vec<D>& v) { return to3(v); }), single);
  p.point_data("omega", 3, triples(state.spin, [](const auto& w) { return omega3(w); }), single);
  p.vertex_per_point();
  return p.format(format);
}

template std::string format_vtp<2>(const State<2>&, const SnapshotClock&, VtkFormat);
template std::string format_vtp<3>(const State<3>&, const SnapshotClock&, VtkFormat);

}  // namespace granseg
