#pragma once
// Reading, checking and writing the TOML run configuration (CONTRACT.md, "Config").
// Every failure is an InputError whose one-line message names the key, e.g.
//   config: unknown key 'base.teth' (did you mean 'base.teeth'?)
//   config: base.teeth must be an integer, got string "x"
//   config: grains.large.fraction must be in [0, 1], got 1.5
#include <string>
#include <string_view>
#include <vector>

#include <toml++/toml.h>  // Debian 12 ships toml++ v3 as toml.h only

#include "scenario/config.hpp"

namespace granseg {

// Parses TOML text, applies the `--set KEY=VALUE` overrides in order, checks every key
// and value, and returns the resolved config. `source_name` labels TOML syntax errors.
Config parse_config_string(std::string_view toml_text, const std::vector<std::string>& sets = {},
                           const std::string& source_name = "<config>");

// As parse_config_string, reading `path`; a missing or unreadable file is an InputError
// naming it. A relative [initial] file in it is taken relative to the config file's
// folder; one from text or --set, relative to the working directory. Either way the
// resolved config holds it as an absolute path.
Config parse_config_file(const std::string& path, const std::vector<std::string>& sets = {});

// The paper's Fig. 2 system: the parse of an empty config.
Config default_config();

// Applies one `--set` override ("base.teeth=40", "contact.law=linear", "feed.x=[80,100]")
// to a parsed TOML table. The value is read as a TOML value, or as a bare string when it
// is not one. Keys are checked later, by the parse, like any other key.
void apply_set(toml::table& table, const std::string& key_eq_value);

// The fully resolved config as TOML, every section and key included; parsing it back
// gives an identical Config. [feed] and [[outlets]] appear only when in use.
std::string to_toml(const Config& config);

// Whether the config a run wrote (its config.toml) is `expected`: read with today's
// parser, so a key added since the run was made counts with its default (and a finished
// run is not thrown away for it); false if the file is missing or no longer parses.
bool config_file_matches(const std::string& path, const Config& expected);

// Whether `dotted_key` (e.g. "base.teeth") names a config key that --set can give;
// the keys of [[outlets]] entries are not among them.
bool is_config_key(std::string_view dotted_key);

// Throws the unknown-key InputError (with its suggestion) unless `dotted_key` is a key.
void check_config_key(std::string_view dotted_key);

// --- Derived numbers, shared with `granseg check` and the scenario builders ---

// Mean grain diameter when sizes are uniform in [(1 - spread) d, d] for each species
// and a number `fraction` of grains is large.
double mean_diameter(const SpeciesConfig& small, const SpeciesConfig& large, double fraction,
                     double spread);

// Smallest grain diameter anywhere in the system (grains and feed).
double smallest_diameter(const Config& config);

// Grain mass for diameter d: density d^2 (2D discs) or density d^3 (3D spheres).
double grain_mass(const Config& config, double d);

// Horizontal area of the container floor (3D) or its width (2D): the measure the
// layer count multiplies.
double floor_measure(const Config& config);

// Estimated number of free grains the generator makes: layers * width / d_mean (2D),
// layers * floor area / d_mean^2 (3D).
double estimated_grain_count(const Config& config);

// Effective contact stiffness of two smallest grains under the config's contact law:
// the spring constant (linear), the tangent stiffness at 10% overlap (Hertz), or the
// WCA curvature at contact, 456 epsilon / sigma^2.
double effective_stiffness(const Config& config);

// Duration of a contact between two smallest grains, pi / sqrt(k_eff / m_eff) with
// m_eff half the smallest grain's mass. run.dt must stay below a tenth of it.
double contact_time(const Config& config);

// Horizontal extent over which the base's teeth are laid: the box width, or the
// cylinder's radius.
double base_span(const Config& config);

// Width of one tooth: base.tooth_width when set, else base_span / teeth.
double tooth_width(const Config& config);

// --- TOML text helpers, shared with the sweep parser ---

// Shortest text that reads back as the same double, always with a '.' or exponent so
// TOML reads it as a float ("180.0", "0.005", "1e+20").
std::string format_toml_double(double v);

// A TOML value as the text that appears after "key = " (strings quoted and escaped).
std::string toml_value_text(const toml::node& node);

// Reads a whole text file; failure is an InputError "cannot read WHAT 'path': reason".
std::string read_input_file(const std::string& path, std::string_view what);

}  // namespace granseg
