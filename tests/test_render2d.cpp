#include "io/render2d.hpp"

#include <cairo.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <random>
#include <stdexcept>
#include <string>

namespace fs = std::filesystem;
using namespace granseg;

namespace {

fs::path scratch_dir(const std::string& tag) {
  std::random_device rd;
  fs::path d = fs::temp_directory_path() /
               ("granseg-render-" + tag + "-" + std::to_string(rd()));
  fs::create_directories(d);
  return d;
}

struct Pixel {
  int r, g, b;
};

// A PNG read back through Cairo, so the test sees exactly what a viewer would.
class Png {
 public:
  explicit Png(const fs::path& p)
      : s_(cairo_image_surface_create_from_png(p.c_str()), &cairo_surface_destroy) {}
  bool ok() const { return cairo_surface_status(s_.get()) == CAIRO_STATUS_SUCCESS; }
  int width() const { return cairo_image_surface_get_width(s_.get()); }
  int height() const { return cairo_image_surface_get_height(s_.get()); }
  Pixel at(double x, double y) const {
    const int ix = static_cast<int>(std::floor(x)), iy = static_cast<int>(std::floor(y));
    const unsigned char* row =
        cairo_image_surface_get_data(s_.get()) + iy * cairo_image_surface_get_stride(s_.get());
    std::uint32_t v;
    std::memcpy(&v, row + 4 * ix, sizeof v);  // native-endian 0x??RRGGBB
    return {static_cast<int>((v >> 16) & 0xff), static_cast<int>((v >> 8) & 0xff),
            static_cast<int>(v & 0xff)};
  }

 private:
  std::unique_ptr<cairo_surface_t, decltype(&cairo_surface_destroy)> s_;
};

// A short sawtooth of base grains with two grains of each kind resting on it.
RenderScene2D small_scene() {
  RenderScene2D s;
  s.width = 20.0;
  s.z_min = -1.0;
  s.z_max = 6.0;
  s.title = "cycle 1000";
  for (double x = 0.2; x < 19.9; x += 0.17) {
    const double tooth = std::fmod(x, 5.0);  // 4 teeth, height 1, steep right edge
    s.discs.push_back({x, 0.2 * tooth, 0.33, kRenderBase});
  }
  s.discs.push_back({3.0, 2.0, 1.0, kRenderSmall});
  s.discs.push_back({6.0, 2.5, 0.95, kRenderSmall});
  s.discs.push_back({11.0, 2.5, 1.4, kRenderLarge});
  s.discs.push_back({15.0, 2.8, 1.3, kRenderLarge});
  s.feed_x.push_back({9.0, 11.0});
  s.outlets.push_back({0.0, 1.0, 3.0});
  s.outlets.push_back({2.0, 16.0, 18.0});
  return s;
}

bool is_dark(const Pixel& p) { return p.r < 60 && p.g < 60 && p.b < 60; }
bool is_light(const Pixel& p) {
  return p.r > 150 && p.g > 150 && p.b > 150 && !(p.r == 255 && p.g == 255 && p.b == 255);
}
bool is_white(const Pixel& p) { return p.r == 255 && p.g == 255 && p.b == 255; }
// The base colour: orange-brown, red well above blue.
bool is_base(const Pixel& p) { return p.r > 150 && p.r - p.b > 100 && p.g > 70 && p.g < 150; }

}  // namespace

TEST(Render2D, ColoursAndSize) {
  const fs::path dir = scratch_dir("scene");
  const fs::path png = dir / "figures" / "scene.png";
  const RenderScene2D scene = small_scene();
  const int w = 400;
  render_png_2d(scene, png, w);
  ASSERT_TRUE(fs::exists(png));

  Png img(png);
  ASSERT_TRUE(img.ok());
  EXPECT_EQ(img.width(), w);
  const double world_h = (scene.z_max - scene.z_min) * w / scene.width;
  EXPECT_GT(img.height(), 0.8 * world_h);
  EXPECT_LT(img.height(), 1.3 * world_h + 60);

  const RenderLayout2D L = render_layout_2d(scene, w);
  EXPECT_EQ(L.width_px, img.width());
  EXPECT_EQ(L.height_px, img.height());
  auto at = [&](double x, double z) { return img.at(L.px(x), L.py(z)); };

  const Pixel large = at(11.0, 2.5), small = at(3.0, 2.0);
  EXPECT_TRUE(is_dark(large)) << large.r << "," << large.g << "," << large.b;
  EXPECT_TRUE(is_light(small)) << small.r << "," << small.g << "," << small.b;
  EXPECT_GT(small.b, small.r);  // the small grains' grey-blue tint
  const Pixel base = at(0.2 + 0.17 * 10, 0.2 * std::fmod(0.2 + 0.17 * 10, 5.0));
  EXPECT_TRUE(is_base(base)) << base.r << "," << base.g << "," << base.b;
  const Pixel empty = at(8.0, 4.0);
  EXPECT_TRUE(is_white(empty)) << empty.r << "," << empty.g << "," << empty.b;
  // Walls are drawn: the pixel on x = width halfway up is dark.
  EXPECT_TRUE(is_dark(at(scene.width, 4.5)));

  // Nothing but the picture is left behind (the temporary file was renamed).
  int files = 0;
  for (const auto& e : fs::directory_iterator(png.parent_path())) {
    (void)e;
    ++files;
  }
  EXPECT_EQ(files, 1);
  fs::remove_all(dir);
}

TEST(Render2D, NoWallsLeavesEdgesWhite) {
  const fs::path dir = scratch_dir("nowall");
  RenderScene2D scene = small_scene();
  scene.walls = false;
  scene.outlets.clear();
  render_png_2d(scene, dir / "a.png", 400);
  Png img(dir / "a.png");
  ASSERT_TRUE(img.ok());
  const RenderLayout2D L = render_layout_2d(scene, 400);
  EXPECT_TRUE(is_white(img.at(L.px(scene.width), L.py(4.5))));
  fs::remove_all(dir);
}

TEST(Render2D, StripStacksScenes) {
  const fs::path dir = scratch_dir("strip");
  std::vector<RenderScene2D> scenes(3, small_scene());
  scenes[1].title = "cycle 2000";
  scenes[2].title = "cycle 4000";
  const int w = 300;
  render_png_2d_strip(scenes, dir / "strip.png", w);
  Png img(dir / "strip.png");
  ASSERT_TRUE(img.ok());
  EXPECT_EQ(img.width(), w);
  const int one = render_layout_2d(scenes[0], w).height_px;
  EXPECT_GE(img.height(), 3 * one);
  EXPECT_LE(img.height(), 3 * one + 20);
  // The large grain of the last scene lies in the bottom third.
  const RenderLayout2D L = render_layout_2d(scenes[2], w);
  const double offset = img.height() - L.height_px;
  EXPECT_TRUE(is_dark(img.at(L.px(11.0), offset + L.py(2.5))));
  fs::remove_all(dir);
}

TEST(Render2D, ErrorsNameThePath) {
  const fs::path dir = scratch_dir("err");
  {
    std::ofstream(dir / "plain-file") << "x";
  }
  const fs::path bad = dir / "plain-file" / "out.png";
  try {
    render_png_2d(small_scene(), bad, 200);
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(bad.string()), std::string::npos) << e.what();
  }
  RenderScene2D empty = small_scene();
  empty.z_max = empty.z_min;
  EXPECT_THROW(render_png_2d(empty, dir / "e.png", 200), std::invalid_argument);
  EXPECT_THROW(render_png_2d_strip({}, dir / "e.png", 200), std::invalid_argument);
  fs::remove_all(dir);
}
