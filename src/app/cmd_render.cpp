#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>

#include "app/commands.hpp"
#include "io/errors.hpp"
#include "io/render2d.hpp"
#include "io/render3d.hpp"
#include "io/xyz.hpp"
#include "scenario/config_parse.hpp"
#include "scenario/scenario.hpp"

namespace granseg {
namespace fs = std::filesystem;

namespace {

// Snapshot files by cycle.
std::map<long long, fs::path> list_snapshots(const fs::path& dir) {
  std::map<long long, fs::path> out;
  const fs::path snaps = dir / "snapshots";
  if (!fs::is_directory(snaps)) throw InputError(fmt::format("{}: no snapshots folder", snaps.string()));
  for (const auto& e : fs::directory_iterator(snaps)) {
    if (e.path().extension() != ".xyz") continue;
    try {
      out[std::stoll(e.path().stem().string())] = e.path();
    } catch (const std::exception&) {
    }
  }
  if (out.empty()) throw InputError(fmt::format("{}: no snapshots", snaps.string()));
  return out;
}

fs::path pick(const std::map<long long, fs::path>& snaps, std::optional<double> cycle) {
  if (!cycle) return snaps.rbegin()->second;
  auto best = snaps.begin();
  for (auto it = snaps.begin(); it != snaps.end(); ++it)
    if (std::abs(static_cast<double>(it->first) - *cycle) < std::abs(static_cast<double>(best->first) - *cycle)) best = it;
  return best->second;
}

RenderScene2D scene_of(const Config& cfg, const fs::path& snapshot, double cycle) {
  const State<2> s = read_xyz<2>(snapshot, cfg.grains.density);
  const EngineParams<2> p = make_engine_params<2>(cfg);
  RenderScene2D scene;
  scene.width = cfg.system.width;
  scene.walls = cfg.system.sides == Sides::walls;
  scene.title = fmt::format("cycle {:.0f}", cycle);
  const double zb = p.base.offset(cycle / cfg.base.frequency);
  double zmax = p.base.top() + zb + 1.0;
  for (std::size_t k = 0; k < p.base.size(); ++k)
    scene.discs.push_back({p.base.s[k], p.base.z[k] + zb, p.base.diameter, kRenderBase});
  for (std::size_t i = 0; i < s.size(); ++i) {
    scene.discs.push_back({s.pos[i][0], s.pos[i][1], s.diameter[i],
                           s.species[i] == Species::large ? kRenderLarge : kRenderSmall});
    zmax = std::max(zmax, s.pos[i][1] + s.diameter[i]);
  }
  scene.z_min = -0.5;
  scene.z_max = zmax + 0.5;
  if (cfg.feed.enabled) scene.feed_x.emplace_back(cfg.feed.x0, cfg.feed.x1);
  for (const auto& o : cfg.outlets)
    scene.outlets.push_back({static_cast<double>(static_cast<int>(o.wall)), o.lo, o.hi});
  return scene;
}

// A 3D snapshot for render_png_3d: a cylinder with its tori, or a box with its rods
// (the profile extruded along y), the base at its height at the snapshot's time.
RenderScene3D scene3d_of(const Config& cfg, const fs::path& snapshot, double cycle) {
  const State<3> s = read_xyz<3>(snapshot, cfg.grains.density);
  const EngineParams<3> p = make_engine_params<3>(cfg);
  const bool cylinder = cfg.system.geometry == Geometry::cylinder;
  RenderScene3D scene;
  scene.radius = 0.5 * cfg.system.width;
  scene.depth = cylinder ? 0.0 : cfg.system.depth;
  scene.title = fmt::format("cycle {:.0f}", cycle);
  const double zb = p.base.offset(cycle / cfg.base.frequency);
  double zmin = 0.0, zmax = p.base.top() + zb + 1.0;
  for (std::size_t k = 0; k < p.base.size(); ++k) {
    const std::array<double, 3> b{p.base.s[k], p.base.z[k] + zb, p.base.diameter};
    (cylinder ? scene.base_rings : scene.base_rods).push_back(b);
    zmin = std::min(zmin, b[1] - 0.5 * b[2]);
  }
  scene.spheres.reserve(s.size());
  scene.kind.reserve(s.size());
  for (std::size_t i = 0; i < s.size(); ++i) {
    scene.spheres.push_back({s.pos[i][0], s.pos[i][1], s.pos[i][2], s.diameter[i]});
    scene.kind.push_back(s.species[i] == Species::large ? 1 : 0);
    zmax = std::max(zmax, s.pos[i][2] + 0.5 * s.diameter[i]);
  }
  scene.z_min = zmin;
  scene.z_max = zmax;
  return scene;
}

Config run_config(const fs::path& dir) { return parse_config_file((dir / "config.toml").string()); }

}  // namespace

fs::path render_run(const fs::path& dir, std::optional<double> cycle, const fs::path& out) {
  const Config cfg = run_config(dir);
  const auto snaps = list_snapshots(dir);
  const fs::path snap = pick(snaps, cycle);
  const double c = static_cast<double>(std::stoll(snap.stem().string()));
  const fs::path png = out.empty() ? dir / "figures" / fmt::format("snapshot-{:08}.png", std::llround(c)) : out;
  if (png.has_parent_path()) fs::create_directories(png.parent_path());
  if (cfg.system.dimension == 3)
    render_png_3d(scene3d_of(cfg, snap, c), png);
  else
    render_png_2d(scene_of(cfg, snap, c), png);
  return png;
}

void render_run_strip(const fs::path& dir, const std::vector<double>& cycles, const fs::path& out) {
  const Config cfg = run_config(dir);
  if (cfg.system.dimension != 2)
    throw InputError(fmt::format("{}: a strip of snapshots is drawn for 2D runs only (render one 3D cycle at a time)",
                                 dir.string()));
  const auto snaps = list_snapshots(dir);
  std::vector<RenderScene2D> scenes;
  double zmax = 0;
  for (double c : cycles) {
    const fs::path snap = pick(snaps, c);
    scenes.push_back(scene_of(cfg, snap, static_cast<double>(std::stoll(snap.stem().string()))));
    zmax = std::max(zmax, scenes.back().z_max);
  }
  for (auto& s : scenes) s.z_max = zmax;  // one vertical scale for the whole strip
  if (out.has_parent_path()) fs::create_directories(out.parent_path());
  render_png_2d_strip(scenes, out);
}

}  // namespace granseg
