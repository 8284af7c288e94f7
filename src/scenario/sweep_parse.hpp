#pragma once
// Reading a sweep file (CONTRACT.md, "Sweep file"): a grid of ensembles over config keys.
//   runs = 6
//   config = "base.toml"                 # relative to the sweep file
//   [set]
//   "system.width" = 90
//   [axes]
//   "base.teeth" = [10, 20, 40, 80]
//   "grains.large.diameter" = { from = 1.1, to = 1.5, step = 0.1 }
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace granseg {

struct SweepSpec {
  int runs = 1;                    // independent runs per grid point
  std::string config_path;         // base config, resolved against the sweep file; empty: defaults
  std::vector<std::string> sets;   // "key=value" overrides for every point, in file order
  // The grid, first axis slowest: each key with its values as --set value text
  // ("20", "1.2", "\"linear\"", "[80.0, 100.0]").
  std::vector<std::pair<std::string, std::vector<std::string>>> axes;
};

// Parses sweep TOML; a relative `config` is joined to `base_dir`. Every [set] and
// [axes] key must be a config key (InputError naming it otherwise).
SweepSpec parse_sweep_string(std::string_view toml_text, const std::string& base_dir = ".",
                             const std::string& source_name = "<sweep>");

// As parse_sweep_string, reading `path`; a missing or unreadable file is an InputError.
SweepSpec parse_sweep_file(const std::string& path);

// Values of a {from, to, step} axis, `to` included when the steps land on it within a
// small tolerance (1.1 to 1.5 by 0.1 gives five values).
std::vector<double> range_values(double from, double to, double step, std::string_view key);

// Number of grid points: the product of the axis lengths (1 without axes).
std::size_t sweep_point_count(const SweepSpec& spec);

// Every grid point's complete --set list: spec.sets first, then one "key=value" per axis,
// so a later axis value overrides a [set] of the same key. First axis slowest.
std::vector<std::vector<std::string>> sweep_points(const SweepSpec& spec);

}  // namespace granseg
