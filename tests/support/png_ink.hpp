#pragma once
// What a PNG shows, for tests of drawn figures: its size and how many of its pixels are
// coloured (far from any grey: plotted curves, grains, maps) or dark (lines, text).
#include <cairo.h>

#include <algorithm>
#include <cstdint>
#include <filesystem>

namespace granseg::testing {

struct PngInk {
  int width = 0, height = 0;
  long coloured = 0;  // max(r, g, b) - min(r, g, b) > 60
  long dark = 0;      // all of r, g, b below 100
  bool ok = false;    // the file was read as a PNG
};

inline PngInk png_ink(const std::filesystem::path& file) {
  PngInk ink;
  cairo_surface_t* s = cairo_image_surface_create_from_png(file.c_str());
  if (cairo_surface_status(s) != CAIRO_STATUS_SUCCESS) {
    cairo_surface_destroy(s);
    return ink;
  }
  cairo_surface_flush(s);
  ink.ok = true;
  ink.width = cairo_image_surface_get_width(s);
  ink.height = cairo_image_surface_get_height(s);
  const int stride = cairo_image_surface_get_stride(s);
  const unsigned char* data = cairo_image_surface_get_data(s);
  for (int y = 0; y < ink.height; ++y)
    for (int x = 0; x < ink.width; ++x) {
      std::uint32_t px;
      std::copy_n(data + y * stride + 4 * x, 4, reinterpret_cast<unsigned char*>(&px));
      const int r = (px >> 16) & 0xff, g = (px >> 8) & 0xff, b = px & 0xff;
      if (std::max({r, g, b}) - std::min({r, g, b}) > 60) ++ink.coloured;
      if (r < 100 && g < 100 && b < 100) ++ink.dark;
    }
  cairo_surface_destroy(s);
  return ink;
}

}  // namespace granseg::testing
