#pragma once
// What `granseg view` sends of a run: its container and base (JSON, from config.toml) and
// its snapshots as compact binary frames, so that a 166k-sphere frame is a few megabytes
// of floats rather than tens of megabytes of text.
//
// Frame layout (little-endian):
//   bytes 0-3    "GSF1"
//   bytes 4-7    uint32 n, the number of grains
//   bytes 8-15   float64 cycle
//   bytes 16-19  float32 the base's height offset at the snapshot's time
//   bytes 20-23  uint32 0
//   then n x 4 float32: x, y, z, radius (2D: y = 0, z vertical)
//   then n uint8 species: 0 small, 1 large
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "geometry/base_profile.hpp"

namespace granseg {

struct ViewGeometry {
  int dimension = 2;
  bool cylinder = false, walls = true;
  double width = 0, depth = 0, height = 0;  // the container (a cylinder: width is its diameter)
  // The base grains in the base's frame (2D: x, z; cylinder: ring radius, z; 3D box:
  // rod x, z) and its motion.
  BaseProfile base;
  double frequency = 1, density = 1;
};

// The geometry of the run whose resolved config is `config_toml` (InputError when it
// does not parse).
ViewGeometry read_view_geometry(const std::filesystem::path& config_toml);

nlohmann::json geometry_json(const ViewGeometry& g);

// The binary frame of snapshot `xyz` (cycle `cycle`); InputError when the file does not
// parse (for example, when it is not a snapshot of this run's dimension).
std::string encode_frame(const ViewGeometry& g, const std::filesystem::path& xyz, double cycle);

}  // namespace granseg
