#include "io/render2d.hpp"

#include <cairo.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <memory>
#include <numbers>
#include <stdexcept>
#include <system_error>

#include "core/errors.hpp"

namespace granseg {
namespace {

struct Rgb {
  double r, g, b;
};

// Light grey-blue small grains and near-black large grains, as in the paper's
// screen images; the base in burnt orange, a colour no grain has.
constexpr Rgb kSmallFill{0.74, 0.81, 0.90};
constexpr Rgb kSmallEdge{0.22, 0.27, 0.36};
constexpr Rgb kLargeFill{0.12, 0.12, 0.15};
constexpr Rgb kLargeEdge{0.0, 0.0, 0.0};
constexpr Rgb kBaseFill{0.80, 0.42, 0.10};
constexpr Rgb kWall{0.15, 0.15, 0.15};
constexpr Rgb kFeed{0.10, 0.60, 0.25};
constexpr Rgb kOutlet{0.85, 0.10, 0.20};
constexpr Rgb kTitle{0.10, 0.10, 0.10};
constexpr Rgb kRule{0.55, 0.55, 0.55};

// Cairo cannot make image surfaces beyond this size.
constexpr int kMaxPixels = 32767;
constexpr int kStripRule = 3;

void set(cairo_t* cr, const Rgb& c) { cairo_set_source_rgb(cr, c.r, c.g, c.b); }

int margin_px(int pixel_width) {
  return std::max(6, static_cast<int>(std::lround(0.012 * pixel_width)));
}

double font_px(int pixel_width) { return std::max(11.0, pixel_width / 70.0); }

using Surface = std::unique_ptr<cairo_surface_t, decltype(&cairo_surface_destroy)>;
using Context = std::unique_ptr<cairo_t, decltype(&cairo_destroy)>;

void draw_scene(cairo_t* cr, const RenderScene2D& s, const RenderLayout2D& L) {
  cairo_save(cr);
  cairo_rectangle(cr, 0, 0, L.width_px, L.height_px);
  cairo_clip(cr);

  const double wall_w = std::clamp(0.15 * L.scale, 1.5, 4.0);
  const double edge_w = std::clamp(0.06 * L.scale, 0.4, 1.5);
  const double z_top = s.z_max;

  // Base grains first so free grains resting in the teeth are drawn over them.
  for (int pass : {kRenderBase, kRenderSmall, kRenderLarge}) {
    for (const RenderDisc& d : s.discs) {
      const int kind = (d.kind == kRenderLarge || d.kind == kRenderBase) ? d.kind : kRenderSmall;
      if (kind != pass) continue;
      const double rpx = 0.5 * d.diameter * L.scale;
      cairo_new_path(cr);
      cairo_arc(cr, L.px(d.x), L.py(d.z), rpx, 0.0, 2.0 * std::numbers::pi);
      if (kind == kRenderBase) {
        set(cr, kBaseFill);
        cairo_fill(cr);
        continue;
      }
      set(cr, kind == kRenderLarge ? kLargeFill : kSmallFill);
      cairo_fill_preserve(cr);
      // An outline wider than a fifth of the disc would swamp its fill.
      cairo_set_line_width(cr, std::min(edge_w, 0.2 * rpx));
      set(cr, kind == kRenderLarge ? kLargeEdge : kSmallEdge);
      cairo_stroke(cr);
    }
  }

  cairo_set_line_cap(cr, CAIRO_LINE_CAP_BUTT);
  if (s.walls) {
    set(cr, kWall);
    cairo_set_line_width(cr, wall_w);
    for (double x : {0.0, s.width}) {
      cairo_move_to(cr, L.px(x), L.py(s.z_min));
      cairo_line_to(cr, L.px(x), L.py(z_top));
    }
    cairo_stroke(cr);
  }

  // Outlets: the wall is cut away (white) and the opening marked in colour.
  for (const auto& o : s.outlets) {
    const int wall = static_cast<int>(std::lround(o[0]));
    const double lo = std::min(o[1], o[2]), hi = std::max(o[1], o[2]);
    double x0, y0, x1, y1;
    if (wall == 2) {
      const double y = L.py(s.z_min) - 1.5 * wall_w;
      x0 = L.px(lo); x1 = L.px(hi); y0 = y1 = y;
    } else {
      const double x = L.px(wall == 1 ? s.width : 0.0);
      x0 = x1 = x; y0 = L.py(lo); y1 = L.py(hi);
    }
    cairo_set_source_rgb(cr, 1.0, 1.0, 1.0);
    cairo_set_line_width(cr, 1.6 * wall_w);
    cairo_move_to(cr, x0, y0);
    cairo_line_to(cr, x1, y1);
    cairo_stroke(cr);
    set(cr, kOutlet);
    cairo_set_line_width(cr, 2.5 * wall_w);
    const double dash[] = {3.0 * wall_w, 2.0 * wall_w};
    cairo_set_dash(cr, dash, 2, 0.0);
    cairo_move_to(cr, x0, y0);
    cairo_line_to(cr, x1, y1);
    cairo_stroke(cr);
    cairo_set_dash(cr, nullptr, 0, 0.0);
  }

  // Feed: a bar at the top of the scene over each entry range, with arrows down.
  for (const auto& [a, b] : s.feed_x) {
    const double x0 = L.px(std::min(a, b)), x1 = L.px(std::max(a, b));
    const double bar = std::max(3.0, 0.35 * L.scale);
    const double y = L.py(z_top);
    set(cr, kFeed);
    cairo_rectangle(cr, x0, y, x1 - x0, bar);
    cairo_fill(cr);
    const double head = std::max(5.0, 0.8 * L.scale);
    const int arrows = std::max(1, static_cast<int>((x1 - x0) / (3.0 * head)));
    for (int k = 0; k < arrows; ++k) {
      const double xc = x0 + (x1 - x0) * (k + 0.5) / arrows;
      cairo_move_to(cr, xc - 0.5 * head, y + bar);
      cairo_line_to(cr, xc + 0.5 * head, y + bar);
      cairo_line_to(cr, xc, y + bar + head);
      cairo_close_path(cr);
    }
    cairo_fill(cr);
  }

  if (!s.title.empty()) {
    const double f = font_px(L.width_px);
    cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
    cairo_set_font_size(cr, f);
    set(cr, kTitle);
    cairo_move_to(cr, margin_px(L.width_px), 1.2 * f);
    cairo_show_text(cr, s.title.c_str());
  }
  cairo_restore(cr);
}

// Writes the surface next to its destination, then renames it into place.
void write_atomically(cairo_surface_t* surface, const std::filesystem::path& png) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (png.has_parent_path()) fs::create_directories(png.parent_path(), ec);
  if (ec)
    throw OutputError(png.string() + ": cannot create directory: " + ec.message());
  static std::atomic<unsigned> counter{0};
  fs::path tmp = png;
  tmp += ".tmp." + std::to_string(::getpid()) + "." + std::to_string(counter++);
  const cairo_status_t st = cairo_surface_write_to_png(surface, tmp.c_str());
  if (st != CAIRO_STATUS_SUCCESS) {
    fs::remove(tmp, ec);
    throw OutputError(png.string() + ": cannot write PNG: " + cairo_status_to_string(st));
  }
  fs::rename(tmp, png, ec);
  if (ec) {
    std::error_code ignored;
    fs::remove(tmp, ignored);
    throw OutputError(png.string() + ": cannot write PNG: " + ec.message());
  }
}

Surface make_surface(int w, int h) {
  Surface s(cairo_image_surface_create(CAIRO_FORMAT_RGB24, w, h), &cairo_surface_destroy);
  if (cairo_surface_status(s.get()) != CAIRO_STATUS_SUCCESS)
    throw std::runtime_error("render: cannot create a " + std::to_string(w) + "x" +
                             std::to_string(h) + " image");
  return s;
}

}  // namespace

RenderLayout2D render_layout_2d(const RenderScene2D& s, int pixel_width) {
  if (!(s.width > 0.0) || !(s.z_max > s.z_min) || !std::isfinite(s.width) ||
      !std::isfinite(s.z_max - s.z_min))
    throw std::invalid_argument("render: the scene needs width > 0 and z_max > z_min");
  if (pixel_width < 32 || pixel_width > kMaxPixels)
    throw std::invalid_argument("render: pixel width " + std::to_string(pixel_width) +
                                " is outside [32, " + std::to_string(kMaxPixels) + "]");
  RenderLayout2D L;
  const int m = margin_px(pixel_width);
  const double top = s.title.empty() ? m : std::ceil(1.7 * font_px(pixel_width));
  L.width_px = pixel_width;
  L.scale = (pixel_width - 2.0 * m) / s.width;
  L.left_px = m;
  L.z_min = s.z_min;
  const double scene_h = (s.z_max - s.z_min) * L.scale;
  L.bottom_px = top + scene_h;
  const double h = std::ceil(L.bottom_px + m);
  if (h > kMaxPixels)
    throw std::invalid_argument("render: the picture would be " + std::to_string(h) +
                                " pixels high; lower pixel_width or the z range");
  L.height_px = static_cast<int>(h);
  return L;
}

void render_png_2d(const RenderScene2D& scene, const std::filesystem::path& png,
                   int pixel_width) {
  render_png_2d_strip({scene}, png, pixel_width);
}

void render_png_2d_strip(const std::vector<RenderScene2D>& scenes,
                         const std::filesystem::path& png, int pixel_width) {
  if (scenes.empty()) throw std::invalid_argument("render: no scenes to draw");
  std::vector<RenderLayout2D> layouts;
  long total = 0;
  for (const RenderScene2D& s : scenes) {
    layouts.push_back(render_layout_2d(s, pixel_width));
    total += layouts.back().height_px;
  }
  total += static_cast<long>(scenes.size() - 1) * kStripRule;
  if (total > kMaxPixels)
    throw std::invalid_argument("render: the strip would be " + std::to_string(total) +
                                " pixels high; lower pixel_width or draw fewer scenes");

  Surface surface = make_surface(pixel_width, static_cast<int>(total));
  Context cr(cairo_create(surface.get()), &cairo_destroy);
  cairo_set_source_rgb(cr.get(), 1.0, 1.0, 1.0);
  cairo_paint(cr.get());
  double y = 0.0;
  for (std::size_t i = 0; i < scenes.size(); ++i) {
    if (i > 0) {
      set(cr.get(), kRule);
      cairo_rectangle(cr.get(), 0.0, y, pixel_width, kStripRule);
      cairo_fill(cr.get());
      y += kStripRule;
    }
    cairo_save(cr.get());
    cairo_translate(cr.get(), 0.0, y);
    draw_scene(cr.get(), scenes[i], layouts[i]);
    cairo_restore(cr.get());
    y += layouts[i].height_px;
  }
  cairo_surface_flush(surface.get());
  if (cairo_status(cr.get()) != CAIRO_STATUS_SUCCESS)
    throw OutputError(png.string() + ": drawing failed: " + cairo_status_to_string(cairo_status(cr.get())));
  write_atomically(surface.get(), png);
}

}  // namespace granseg
