#include "io/vtp.hpp"

#include <array>
#include <iterator>

#include <fmt/format.h>

namespace granseg {
namespace {

using V3 = std::array<double, 3>;
using Out = std::back_insert_iterator<std::string>;

V3 to3(const Vec2& a) { return {a[0], 0.0, a[1]}; }
V3 to3(const Vec3& a) { return {a[0], a[1], a[2]}; }
// Same convention as the XYZ writer: counter-clockwise in the x-z plane (x right,
// z up) is a rotation about -y in right-handed x, y, z.
V3 omega3(double w) { return {0.0, -w, 0.0}; }
V3 omega3(const Vec3& w) { return to3(w); }

template <class F>
void array(Out it, const char* type, const char* name, int components, std::size_t n, F value) {
  fmt::format_to(it, "        <DataArray type=\"{}\" Name=\"{}\" NumberOfComponents=\"{}\" format=\"ascii\">\n",
                 type, name, components);
  for (std::size_t i = 0; i < n; ++i) {
    fmt::format_to(it, "          ");
    value(it, i);
    fmt::format_to(it, "\n");
  }
  fmt::format_to(it, "        </DataArray>\n");
}

void triple(Out it, const V3& v) { fmt::format_to(it, "{} {} {}", v[0], v[1], v[2]); }

}  // namespace

template <int D>
std::string format_vtp(const State<D>& state, double cycle) {
  const std::size_t n = state.size();
  std::string out;
  out.reserve(1024 + n * 250);
  Out it(out);
  fmt::format_to(it,
                 "<?xml version=\"1.0\"?>\n"
                 "<VTKFile type=\"PolyData\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n"
                 "  <PolyData>\n"
                 "    <FieldData>\n"
                 "      <DataArray type=\"Float64\" Name=\"TimeValue\" NumberOfTuples=\"1\" format=\"ascii\">{}</DataArray>\n"
                 "    </FieldData>\n"
                 "    <Piece NumberOfPoints=\"{}\" NumberOfVerts=\"{}\" NumberOfLines=\"0\" NumberOfStrips=\"0\" NumberOfPolys=\"0\">\n"
                 "      <PointData Scalars=\"radius\" Vectors=\"velocity\">\n",
                 cycle, n, n);
  array(it, "Float64", "radius", 1, n, [&](Out o, std::size_t i) { fmt::format_to(o, "{}", state.diameter[i] / 2); });
  array(it, "Float64", "diameter", 1, n, [&](Out o, std::size_t i) { fmt::format_to(o, "{}", state.diameter[i]); });
  array(it, "Int32", "species", 1, n, [&](Out o, std::size_t i) {
    fmt::format_to(o, "{}", state.species[i] == Species::large ? 1 : 0);
  });
  array(it, "UInt64", "id", 1, n, [&](Out o, std::size_t i) { fmt::format_to(o, "{}", state.id[i]); });
  array(it, "Float64", "velocity", 3, n, [&](Out o, std::size_t i) { triple(o, to3(state.vel[i])); });
  array(it, "Float64", "omega", 3, n, [&](Out o, std::size_t i) { triple(o, omega3(state.spin[i])); });
  fmt::format_to(it, "      </PointData>\n      <Points>\n");
  array(it, "Float64", "position", 3, n, [&](Out o, std::size_t i) { triple(o, to3(state.pos[i])); });
  fmt::format_to(it, "      </Points>\n      <Verts>\n");
  array(it, "Int64", "connectivity", 1, n, [&](Out o, std::size_t i) { fmt::format_to(o, "{}", i); });
  array(it, "Int64", "offsets", 1, n, [&](Out o, std::size_t i) { fmt::format_to(o, "{}", i + 1); });
  fmt::format_to(it, "      </Verts>\n    </Piece>\n  </PolyData>\n</VTKFile>\n");
  return out;
}

template std::string format_vtp<2>(const State<2>&, double);
template std::string format_vtp<3>(const State<3>&, double);

}  // namespace granseg
