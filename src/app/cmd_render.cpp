#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <map>

#include "app/commands.hpp"
#include "core/errors.hpp"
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
  const EngineParams<2> p = make_engine_params<2>(cfg, make_run_plan(cfg));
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
  const RunPlan plan = make_run_plan(cfg);
  const EngineParams<3> p = make_engine_params<3>(cfg, plan);
  const bool cylinder = plan.cylinder;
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

// One vertical scale for several 2D frames (a strip, a movie), so that they line up.
void share_vertical_scale(std::vector<RenderScene2D>& scenes) {
  double zmax = 0;
  for (const auto& sc : scenes) zmax = std::max(zmax, sc.z_max);
  for (auto& sc : scenes) sc.z_max = zmax;
}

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
  for (double c : cycles) {
    const fs::path snap = pick(snaps, c);
    scenes.push_back(scene_of(cfg, snap, static_cast<double>(std::stoll(snap.stem().string()))));
  }
  share_vertical_scale(scenes);
  if (out.has_parent_path()) fs::create_directories(out.parent_path());
  render_png_2d_strip(scenes, out);
}

// Every snapshot rendered in cycle order into a scratch folder next to the output, then
// encoded by ffmpeg (H.264, yuv420p so that browsers and players take it) into a
// temporary file renamed into place: a reader never sees half a movie.
fs::path render_movie(const fs::path& dir, const fs::path& out, double fps) {
  if (!(fps > 0 && fps <= 120)) throw InputError(fmt::format("render: --fps = {} must be in (0, 120]", fps));
  const Config cfg = run_config(dir);
  const auto snaps = list_snapshots(dir);
  const fs::path mp4 = out.empty() ? dir / "figures" / "movie.mp4" : out;
  if (mp4.extension() != ".mp4") throw InputError(fmt::format("render: --movie writes MP4; {} does not end in .mp4", mp4.string()));
  if (::access("/usr/bin/ffmpeg", X_OK) != 0)
    throw InputError("render --movie needs ffmpeg (/usr/bin/ffmpeg): apt-get install ffmpeg (scripts/install-deps.sh does)");
  fs::create_directories(mp4.has_parent_path() ? mp4.parent_path() : fs::path("."));
  const fs::path frames = mp4.parent_path() / fmt::format(".{}.frames-{}", mp4.filename().string(), ::getpid());
  fs::remove_all(frames);
  fs::create_directories(frames);
  struct Cleanup {
    fs::path p;
    ~Cleanup() { std::error_code ec; fs::remove_all(p, ec); }
  } cleanup{frames};
  int k = 0;
  if (cfg.system.dimension == 3) {
    for (const auto& [c, snap] : snaps) render_png_3d(scene3d_of(cfg, snap, static_cast<double>(c)), frames / fmt::format("{:06}.png", k++));
  } else {
    std::vector<RenderScene2D> scenes;
    for (const auto& [c, snap] : snaps) scenes.push_back(scene_of(cfg, snap, static_cast<double>(c)));
    share_vertical_scale(scenes);
    for (const auto& sc : scenes) render_png_2d(sc, frames / fmt::format("{:06}.png", k++));
  }
  const fs::path tmp = mp4.parent_path() / fmt::format(".{}.tmp-{}.mp4", mp4.filename().string(), ::getpid());
  const std::vector<std::string> args{"/usr/bin/ffmpeg", "-loglevel", "error", "-y", "-framerate", fmt::format("{}", fps),
                                      "-i", (frames / "%06d.png").string(), "-vf", "pad=ceil(iw/2)*2:ceil(ih/2)*2",
                                      "-c:v", "libx264", "-pix_fmt", "yuv420p", tmp.string()};
  try {
    run_and_wait(args, fmt::format("render: ffmpeg encoding {} frames into {}", k, mp4.string()));
  } catch (...) {
    std::error_code ec;
    fs::remove(tmp, ec);
    throw;
  }
  fs::rename(tmp, mp4);
  return mp4;
}

}  // namespace granseg
