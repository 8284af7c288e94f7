#pragma once
// The typed run configuration. Every field's default reproduces the paper's Fig. 2
// system (Rapaport, "A new mechanism for granular segregation"). Parsing and
// validation live in config_parse.cpp; nothing else reads TOML.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "scenario/base_shape.hpp"
#include "scenario/contact_law.hpp"

namespace granseg {

enum class Geometry { box, cylinder };
enum class Sides { walls, periodic };
enum class Grooves { linear, circular };
enum class OutletWall { left, right, floor };
enum class VtpFormat { binary, ascii };

struct SystemConfig {
  int dimension = 2;
  Geometry geometry = Geometry::box;
  double width = 180.0;   // box width, or cylinder diameter
  double depth = 10.0;    // 3D box only: extent along y (periodic, along the grooves)
  double height = 100.0;  // container height above z = 0; a grain reaching it is an error
  Sides sides = Sides::walls;
  bool operator==(const SystemConfig&) const = default;
};

struct SpeciesConfig {
  double diameter = 1.0;  // nominal (largest) diameter; sizes drawn down to (1 - spread) x this
  bool operator==(const SpeciesConfig&) const = default;
};

struct GrainsConfig {
  double layers = 8.0;    // nominal layer count: N = layers * width / d_mean (2D)
  double spread = 0.1;
  double density = 1.0;   // mass = density * d^2 (2D discs) or density * d^3 (3D)
  SpeciesConfig small{1.0};
  SpeciesConfig large{1.2};
  double fraction = 0.15;  // number fraction of large grains
  bool operator==(const GrainsConfig&) const = default;
};

struct ContactConfig {
  ContactLaw law = ContactLaw::wca;
  double epsilon = 1.0;     // WCA energy scale
  double stiffness = 100.0; // linear / hertz spring constant
  double gamma_n = 5.0;
  double gamma_s = 5.0;
  double mu = 0.5;
  bool transverse = true;
  bool operator==(const ContactConfig&) const = default;
};

struct BaseConfig {
  BaseShape shape = BaseShape::sawtooth;
  int teeth = 20;
  double tooth_width = 0.0;      // 0: width / teeth (box) or radius / teeth (cylinder)
  double tooth_height = 2.0;
  double steep_fraction = 0.0;   // horizontal share of a tooth taken by its steep edge
  double grain_diameter = 0.33;
  double grain_spacing = 0.17;
  double amplitude = 1.0;
  double frequency = 0.4;
  Grooves grooves = Grooves::linear;  // 3D only; a cylinder always has circular grooves
  bool operator==(const BaseConfig&) const = default;
};

struct GravityConfig {
  double g = 5.0;
  bool operator==(const GravityConfig&) const = default;
};

struct RunConfig {
  double cycles = 16000.0;
  double dt = 0.005;
  std::uint64_t seed = 1;
  double settle_cycles = 20.0;  // settling with the base at rest, before vibration starts
  int threads = 0;              // 0: all the machine's cores
  double skin = 0.3;            // neighbour-list skin (speed only: results do not depend on it)
  double settle_drag = 0.0;     // viscous drag rate (force -drag m v) while settling; 0: none
  bool operator==(const RunConfig&) const = default;
};

struct OutputConfig {
  double series_every = 10.0;
  double profile_every = 500.0;
  int profile_bins = 36;
  double flow_every = 500.0;
  double flow_bin = 1.0;        // height bin of flow.csv
  double snapshot_every = 1000.0;
  double trajectory_fraction = 0.02;
  double trajectory_every = 100.0;
  double checkpoint_every = 500.0;
  VtpFormat vtp_format = VtpFormat::binary;  // of the .vtp files: compressed binary, or text
  bool operator==(const OutputConfig&) const = default;
};

struct InitialConfig {
  std::string file;  // optional extended XYZ initial state; empty: generate one
  bool operator==(const InitialConfig&) const = default;
};

struct FeedConfig {
  bool enabled = false;
  double x0 = 85.0, x1 = 95.0;
  std::optional<double> z;   // entry height; unset: a little above the layer's surface
  double rate = 1.0;         // grains per cycle
  double fraction = 0.15;
  SpeciesConfig small{1.0};
  SpeciesConfig large{1.2};
  double speed = 0.0;        // downward entry speed
  bool operator==(const FeedConfig&) const = default;
};

struct OutletConfig {
  OutletWall wall = OutletWall::left;
  double lo = 0.0, hi = 0.0;  // z range on a side wall, x range on the floor
  bool operator==(const OutletConfig&) const = default;
};

struct Config {
  SystemConfig system;
  GrainsConfig grains;
  ContactConfig contact;
  BaseConfig base;
  GravityConfig gravity;
  RunConfig run;
  OutputConfig output;
  InitialConfig initial;
  FeedConfig feed;
  std::vector<OutletConfig> outlets;
  bool operator==(const Config&) const = default;
};

}  // namespace granseg
