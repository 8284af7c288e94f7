#include "io/render3d.hpp"

#include <cairo.h>
#include <gtest/gtest.h>
#include <stdlib.h>
#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <numbers>
#include <optional>
#include <random>
#include <stdexcept>
#include <string>

#include "app/commands.hpp"
#include "core/errors.hpp"

namespace fs = std::filesystem;
using namespace granseg;

namespace {

constexpr const char* kPovray = "/usr/bin/povray";

fs::path scratch_dir(const std::string& tag) {
  std::random_device rd;
  fs::path d = fs::temp_directory_path() / ("granseg-render3d-" + tag + "-" + std::to_string(rd()));
  fs::create_directories(d);
  return d;
}

bool have_povray() { return ::access(kPovray, X_OK) == 0; }

// Counts of dark (large-grain) and light (small-grain or background) pixels.
struct Tally {
  int width = 0, height = 0;
  long dark = 0, light = 0, orange = 0;
};

Tally tally(const fs::path& png) {
  std::unique_ptr<cairo_surface_t, decltype(&cairo_surface_destroy)> s(
      cairo_image_surface_create_from_png(png.c_str()), &cairo_surface_destroy);
  Tally t;
  if (cairo_surface_status(s.get()) != CAIRO_STATUS_SUCCESS) return t;
  cairo_surface_flush(s.get());
  t.width = cairo_image_surface_get_width(s.get());
  t.height = cairo_image_surface_get_height(s.get());
  const int stride = cairo_image_surface_get_stride(s.get());
  const unsigned char* data = cairo_image_surface_get_data(s.get());
  for (int y = 0; y < t.height; ++y)
    for (int x = 0; x < t.width; ++x) {
      std::uint32_t px;
      std::memcpy(&px, data + y * stride + 4 * x, 4);
      const int r = (px >> 16) & 255, g = (px >> 8) & 255, b = px & 255;
      const int lum = (r + g + b) / 3;
      if (lum < 70) ++t.dark;
      else if (lum > 170 && std::abs(r - b) < 60) ++t.light;
      if (r > 120 && r - b > 70) ++t.orange;
    }
  return t;
}

// A cylinder of radius 8 with a few hundred grains on a two-tooth torus base: the
// inner half of the bed small grains, the outer half large.
RenderScene3D small_scene() {
  RenderScene3D s;
  s.radius = 8.0;
  s.title = "test";
  for (double R = 0.0; R <= 8.0; R += 0.17) {
    const double tooth = std::fmod(R, 4.0);
    s.base_rings.push_back({R, 2.0 * tooth / 4.0, 0.33});
  }
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int k = 0; k < 600; ++k) {
    const double r = 7.5 * std::sqrt(u(rng)), a = 2.0 * std::numbers::pi * u(rng);
    const bool large = r > 4.5;
    s.spheres.push_back({r * std::cos(a), r * std::sin(a), 2.5 + 4.0 * u(rng), large ? 1.5 : 1.0});
    s.kind.push_back(large ? 1 : 0);
  }
  s.z_min = -0.5;
  s.z_max = 7.5;
  return s;
}

}  // namespace

TEST(Render3D, SceneCutsTheWedge) {
  RenderScene3D s = small_scene();
  const std::string all = povray_scene_3d(s, 400, 300);
  EXPECT_NE(all.find("torus{"), std::string::npos);
  EXPECT_NE(all.find("T_large"), std::string::npos);
  EXPECT_NE(all.find("difference"), std::string::npos);
  // A sphere straight in front of the axis (towards the camera, -y) is cut away;
  // one behind it is kept.
  s.spheres = {{0.0, -5.0, 3.0, 1.0}, {0.0, 5.0, 3.0, 1.0}};
  s.kind = {0, 1};
  const std::string two = povray_scene_3d(s, 400, 300);
  EXPECT_EQ(two.find("<0.0000,-5.0000,"), std::string::npos);
  EXPECT_NE(two.find("<0.0000,5.0000,"), std::string::npos);
  s.wedge_degrees = 0;
  EXPECT_NE(povray_scene_3d(s, 400, 300).find("<0.0000,-5.0000,"), std::string::npos);
}

TEST(Render3D, HeightFollowsTheView) {
  const RenderScene3D s = small_scene();
  const int h = render_height_3d(s, 800);
  EXPECT_GT(h, 200);
  EXPECT_LT(h, 800);
  RenderScene3D bad = s;
  bad.z_max = bad.z_min;
  EXPECT_THROW(render_height_3d(bad, 800), std::invalid_argument);
  EXPECT_THROW(render_height_3d(s, 10), std::invalid_argument);
}

TEST(Render3D, PictureHasDarkAndLightGrains) {
  if (!have_povray()) GTEST_SKIP() << kPovray << " not installed";
  const fs::path dir = scratch_dir("png");
  const RenderScene3D s = small_scene();
  const fs::path png = dir / "cyl.png";
  render_png_3d(s, png, 480);
  ASSERT_TRUE(fs::exists(png));
  const Tally t = tally(png);
  EXPECT_EQ(t.width, 480);
  EXPECT_EQ(t.height, render_height_3d(s, 480));
  const long all = static_cast<long>(t.width) * t.height;
  EXPECT_GT(t.dark, all / 100) << "large grains should show dark";
  EXPECT_GT(t.light, all / 4) << "small grains and the background should be light";
  EXPECT_GT(t.orange, 20) << "the base should show in the cut faces";
  // Nothing but the picture is left behind.
  int files = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir)) ++files;
  EXPECT_EQ(files, 1);

  // A box with linear grooves renders the same way.
  RenderScene3D box;
  box.radius = 6.0;
  box.depth = 8.0;
  for (double x = 0.0; x <= 12.0; x += 0.17) box.base_rods.push_back({x, std::fmod(x, 4.0) / 2.0, 0.33});
  for (int i = 0; i < 10; ++i)
    for (int j = 0; j < 7; ++j) {
      box.spheres.push_back({0.6 + 1.2 * i, 0.6 + 1.1 * j, 3.0, i < 5 ? 1.0 : 1.4});
      box.kind.push_back(i < 5 ? 0 : 1);
    }
  box.z_min = -0.5;
  box.z_max = 4.0;
  render_png_3d(box, dir / "box.png", 320);
  const Tally tb = tally(dir / "box.png");
  EXPECT_EQ(tb.width, 320);
  EXPECT_GT(tb.dark, 100);
  fs::remove_all(dir);
}

TEST(Render3D, MissingPovrayIsAnOutputError) {
  const fs::path dir = scratch_dir("missing");
  ::setenv("GRANSEG_POVRAY", (dir / "no-povray").c_str(), 1);
  try {
    render_png_3d(small_scene(), dir / "x.png", 200);
    ADD_FAILURE() << "expected OutputError";
  } catch (const OutputError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("x.png"), std::string::npos) << msg;
    EXPECT_NE(msg.find("apt-get install povray"), std::string::npos) << msg;
  }
  // A POV-Ray that fails is reported the same way.
  ::setenv("GRANSEG_POVRAY", "/bin/false", 1);
  try {
    render_png_3d(small_scene(), dir / "x.png", 200);
    ADD_FAILURE() << "expected OutputError";
  } catch (const OutputError& e) {
    EXPECT_NE(std::string(e.what()).find("failed with status 1"), std::string::npos) << e.what();
  }
  ::unsetenv("GRANSEG_POVRAY");
  EXPECT_FALSE(fs::exists(dir / "x.png"));
  int files = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir)) ++files;
  EXPECT_EQ(files, 0) << "temporary files left behind";
  fs::remove_all(dir);
}

TEST(Render3D, RendersARealCylinderRun) {
  if (!have_povray()) GTEST_SKIP() << kPovray << " not installed";
  const fs::path dir = scratch_dir("run");
  const std::string run = std::string("'") + GRANSEG_BINARY +
                          "' run --set system.dimension=3 --set system.geometry=cylinder"
                          " --set system.width=12 --set base.teeth=2 --set grains.layers=3"
                          " --set run.cycles=2 --set run.settle_cycles=2 --set output.snapshot_every=1"
                          " --quiet --out '" + (dir / "cyl").string() + "'";
  ASSERT_EQ(std::system(run.c_str()), 0) << run;
  const fs::path png = render_run(dir / "cyl", std::nullopt, {});
  ASSERT_TRUE(fs::exists(png)) << png;
  EXPECT_EQ(png.parent_path(), dir / "cyl" / "figures");
  const Tally t = tally(png);
  EXPECT_EQ(t.width, 1600);
  EXPECT_GT(t.dark, 1000);
  EXPECT_GT(t.light, 1000);
  // The binary's render command draws the same picture where --out says.
  const std::string render = std::string("'") + GRANSEG_BINARY + "' render '" + (dir / "cyl").string() +
                             "' --out '" + (dir / "r.png").string() + "' > /dev/null";
  ASSERT_EQ(std::system(render.c_str()), 0) << render;
  EXPECT_EQ(tally(dir / "r.png").width, 1600);
  fs::remove_all(dir);
}
