#include "app/view_frames.hpp"

#include <bit>
#include <cstdint>
#include <cstring>

#include "io/xyz.hpp"
#include "scenario/config_parse.hpp"
#include "scenario/run_plan.hpp"
#include "scenario/scenario.hpp"

namespace granseg {
namespace fs = std::filesystem;

static_assert(std::endian::native == std::endian::little, "frames are written in the machine's byte order");

namespace {

template <class T>
void put(std::string& out, std::size_t& at, T v) {
  std::memcpy(out.data() + at, &v, sizeof v);
  at += sizeof v;
}

template <int D>
std::string encode(const ViewGeometry& g, const fs::path& xyz, double cycle) {
  const State<D> s = read_xyz<D>(xyz, g.density);
  const std::size_t n = s.size();
  std::string out(24 + n * 17, '\0');
  std::size_t at = 0;
  std::memcpy(out.data(), "GSF1", 4);
  at = 4;
  put(out, at, static_cast<std::uint32_t>(n));
  put(out, at, cycle);
  put(out, at, static_cast<float>(g.base.offset(cycle / g.frequency)));
  put(out, at, std::uint32_t{0});
  for (std::size_t i = 0; i < n; ++i) {
    const auto& p = s.pos[i];
    put(out, at, static_cast<float>(p[0]));
    put(out, at, static_cast<float>(D == 3 ? p[1] : 0.0));
    put(out, at, static_cast<float>(p[D - 1]));
    put(out, at, static_cast<float>(0.5 * s.diameter[i]));
  }
  for (std::size_t i = 0; i < n; ++i) out[at++] = s.species[i] == Species::large ? 1 : 0;
  return out;
}

template <int D>
void fill_base(const Config& cfg, const RunPlan& plan, ViewGeometry& g) {
  const EngineParams<D> p = make_engine_params<D>(cfg, plan);
  g.base = p.base;
}

}  // namespace

ViewGeometry read_view_geometry(const fs::path& config_toml) {
  const Config cfg = parse_config_file(config_toml.string());
  const RunPlan plan = make_run_plan(cfg);
  ViewGeometry g;
  g.dimension = plan.dimension;
  g.cylinder = plan.cylinder;
  g.walls = !plan.periodic_sides;
  g.width = plan.width;
  g.depth = plan.depth;
  g.height = plan.height;
  g.frequency = cfg.base.frequency;
  g.density = cfg.grains.density;
  if (g.dimension == 3) fill_base<3>(cfg, plan, g);
  else fill_base<2>(cfg, plan, g);
  return g;
}

nlohmann::json geometry_json(const ViewGeometry& g) {
  return {{"dimension", g.dimension}, {"cylinder", g.cylinder}, {"walls", g.walls},
          {"width", g.width},         {"depth", g.depth},       {"height", g.height},
          {"base_s", g.base.s},       {"base_z", g.base.z},     {"base_diameter", g.base.diameter}};
}

std::string encode_frame(const ViewGeometry& g, const fs::path& xyz, double cycle) {
  return g.dimension == 3 ? encode<3>(g, xyz, cycle) : encode<2>(g, xyz, cycle);
}

}  // namespace granseg
