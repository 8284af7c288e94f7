#pragma once
// Pictures of 3D snapshots, styled after the paper's Fig. 5: spheres seen obliquely
// from above and in front, with a wedge facing the camera cut away so the two cut
// faces show the layer's inside and the base profile; the container is not drawn;
// large grains dark, small grains light. Ray traced by POV-Ray (/usr/bin/povray,
// Debian package `povray`) from a scene file written next to the picture.
#include <array>
#include <filesystem>
#include <string>
#include <vector>

namespace granseg {

struct RenderScene3D {
  // Cylinder of this radius about the z axis (x = y = 0). For a box (depth > 0) the
  // grains span x in [0, 2 radius], y in [0, depth] and the wedge is cut about the
  // box's centre line.
  double radius = 0.0;
  double z_min = 0.0, z_max = 0.0;                // vertical extent shown
  std::vector<std::array<double, 4>> spheres;      // x, y, z, diameter
  std::vector<int> kind;                           // per sphere: 0 small, 1 large
  std::vector<std::array<double, 3>> base_rings;   // cylinder: tori R_k, z_k, tube diameter
  double wedge_degrees = 90.0;                     // removed sector, centred on the camera
  std::string title;                               // top-left; empty: none
  double depth = 0.0;                              // > 0: a box with linear grooves
  std::vector<std::array<double, 3>> base_rods;    // box: rods along y at x_k, z_k, diameter
};

// The POV-Ray scene for `scene` at width_px x height_px (exposed for tests).
std::string povray_scene_3d(const RenderScene3D& scene, int width_px, int height_px);

// The picture height render_png_3d uses for a given width (the scene's projected
// aspect ratio plus margins).
int render_height_3d(const RenderScene3D& scene, int width_px);

// Renders `scene` into `png`: the .pov goes to a temporary file beside the PNG (kept
// as `png` with extension .pov when the environment variable GRANSEG_KEEP_POV is
// set; GRANSEG_POVRAY names another POV-Ray executable), POV-Ray writes a temporary
// PNG, the title is drawn on it and the result is renamed over `png`, so a reader
// never sees half a picture. Throws OutputError naming the file when POV-Ray is
// missing, fails or times out, or the file cannot be written; std::invalid_argument
// for an empty scene or a width outside [64, 16384].
void render_png_3d(const RenderScene3D& scene, const std::filesystem::path& png, int width_px = 1600);

}  // namespace granseg
