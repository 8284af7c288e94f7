#pragma once
// Pictures of 2D snapshots (discs in the x-z plane) drawn with Cairo into PNG files,
// styled after the paper's Fig. 1: large grains dark, small grains light, and the
// base grains in their own colour so the sawtooth profile stands out.
#include <array>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

namespace granseg {

inline constexpr int kRenderSmall = 0;
inline constexpr int kRenderLarge = 1;
inline constexpr int kRenderBase = 2;

struct RenderDisc {
  double x, z, diameter;
  int kind;  // kRenderSmall, kRenderLarge or kRenderBase; anything else draws as small
};

struct RenderScene2D {
  double width = 0.0;               // the container spans x in [0, width]
  double z_min = 0.0, z_max = 0.0;  // vertical extent shown
  std::vector<RenderDisc> discs;
  bool walls = true;                // draw the side walls at x = 0 and x = width
  std::string title;                // e.g. "cycle 4000", top-left; empty: none
  std::vector<std::pair<double, double>> feed_x;  // feed entry ranges [x0, x1]
  std::vector<std::array<double, 3>> outlets;     // (wall code 0 left, 1 right, 2 floor, lo, hi)
};

// Where world coordinates land in the picture of one scene (pixels, y down).
struct RenderLayout2D {
  int width_px = 0, height_px = 0;
  double scale = 0.0;      // pixels per world length unit
  double left_px = 0.0;    // pixel column of x = 0
  double bottom_px = 0.0;  // pixel row of z = z_min
  double z_min = 0.0;
  double px(double x) const { return left_px + scale * x; }
  double py(double z) const { return bottom_px - scale * (z - z_min); }
};

// The layout render_png_2d uses for `scene` at `pixel_width`; throws
// std::invalid_argument for an empty extent or a picture too small or too large.
RenderLayout2D render_layout_2d(const RenderScene2D& scene, int pixel_width = 1800);

// Draws `scene` into `png` (written to a temporary file, then renamed over `png`,
// so a reader never sees half a picture). Throws OutputError (a std::runtime_error)
// naming the path when the file cannot be written.
void render_png_2d(const RenderScene2D& scene, const std::filesystem::path& png,
                   int pixel_width = 1800);

// Several scenes stacked top to bottom in one picture (the paper's Fig. 1 series),
// each laid out as render_png_2d would, separated by a thin rule.
void render_png_2d_strip(const std::vector<RenderScene2D>& scenes,
                         const std::filesystem::path& png, int pixel_width = 1800);

}  // namespace granseg
