#include "scenario/config_keys.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <utility>

namespace granseg {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// ---- Reading single values ----

// An allowed interval for a number; infinite bounds are open by nature.
struct Range {
  double lo = -kInf, hi = kInf;
  bool lo_open = false, hi_open = false;
  const char* text = nullptr;  // wording that replaces the interval, e.g. "2 or 3"

  bool contains(double v) const {
    if (!std::isfinite(v)) return false;
    return (lo_open ? v > lo : v >= lo) && (hi_open ? v < hi : v <= hi);
  }
  std::string describe() const {
    if (text) return text;
    if (lo == -kInf && hi == kInf) return "a finite number";
    if (hi == kInf) return fmt::format("{} {}", lo_open ? ">" : ">=", lo);
    return fmt::format("in {}{}, {}{}", lo_open ? "(" : "[", lo, hi, hi_open ? ")" : "]");
  }
};

constexpr Range kPositive{0.0, kInf, true, false};
constexpr Range kNonNegative{0.0, kInf, false, false};
constexpr Range kUnit{0.0, 1.0, false, false};
constexpr Range kUnitOpen{0.0, 1.0, false, true};
constexpr Range kAtLeastOne{1.0, kInf, false, false};
constexpr Range kDimension{2.0, 3.0, false, false, "2 or 3"};

double read_double(const ConfigValue& n, std::string_view key, const Range& range) {
  double v = 0.0;
  if (const auto* i = n.as_integer()) {
    v = static_cast<double>(*i);
  } else if (const auto* f = n.as_floating()) {
    v = *f;
  } else {
    config_fail("{} must be a number, got {}", key, describe(n));
  }
  if (!range.contains(v)) config_fail("{} must be {}, got {}", key, range.describe(), toml_text(n));
  return v;
}

std::int64_t read_integer(const ConfigValue& n, std::string_view key, const Range& range) {
  std::int64_t v = 0;
  if (const auto* i = n.as_integer()) {
    v = *i;
  } else if (const auto* f = n.as_floating(); f && std::isfinite(*f) && *f == std::trunc(*f) && std::abs(*f) < 9e15) {
    v = static_cast<std::int64_t>(*f);  // an integral float, e.g. 40.0
  } else {
    config_fail("{} must be an integer, got {}", key, describe(n));
  }
  if (!range.contains(static_cast<double>(v))) config_fail("{} must be {}, got {}", key, range.describe(), v);
  return v;
}

template <class T>
T read_integer_as(const ConfigValue& n, std::string_view key, const Range& range) {
  const std::int64_t v = read_integer(n, key, range);
  if (!std::in_range<T>(v)) config_fail("{} is too large, got {}", key, v);
  return static_cast<T>(v);
}

// ---- Field makers: `ref` is a generic lambda giving the field's member in a Config ----

template <class Ref>
ConfigField real(std::string key, Ref ref, Range range, std::string meaning) {
  return {std::move(key),
          [ref, range](const ConfigValue& n, std::string_view k, Config& c) { ref(c) = read_double(n, k, range); },
          [ref](const Config& c) -> std::optional<std::string> { return format_toml_double(ref(c)); },
          "", std::move(meaning), range.describe()};
}

template <class Ref>
ConfigField integer(std::string key, Ref ref, Range range, std::string meaning) {
  return {std::move(key),
          [ref, range](const ConfigValue& n, std::string_view k, Config& c) {
            using T = std::remove_reference_t<decltype(ref(c))>;
            ref(c) = read_integer_as<T>(n, k, range);
          },
          [ref](const Config& c) -> std::optional<std::string> { return fmt::format("{}", ref(c)); },
          "", std::move(meaning), std::string("an integer ").append(range.describe())};
}

template <class Ref, class E>
ConfigField choice(std::string key, Ref ref, const Names<E>& names, std::string meaning) {
  return {std::move(key),
          [ref, &names](const ConfigValue& n, std::string_view k, Config& c) { ref(c) = read_choice(n, k, names); },
          [ref, &names](const Config& c) -> std::optional<std::string> {
            std::string quoted(1, '"');
            quoted.append(name_of(ref(c), names)).push_back('"');
            return quoted;
          },
          "", std::move(meaning), list_names(names)};
}

template <class Ref>
ConfigField boolean(std::string key, Ref ref, std::string meaning) {
  return {std::move(key),
          [ref](const ConfigValue& n, std::string_view k, Config& c) {
            const auto* b = n.as_boolean();
            if (!b) config_fail("{} must be true or false, got {}", k, describe(n));
            ref(c) = *b;
          },
          [ref](const Config& c) -> std::optional<std::string> { return ref(c) ? "true" : "false"; },
          "", std::move(meaning), "true or false"};
}

template <class Ref>
ConfigField text(std::string key, Ref ref, std::string meaning) {
  return {std::move(key),
          [ref](const ConfigValue& n, std::string_view k, Config& c) {
            const auto* s = n.as_string();
            if (!s) config_fail("{} must be a string, got {}", k, describe(n));
            ref(c) = *s;
          },
          [ref](const Config& c) -> std::optional<std::string> { return toml_text(ConfigValue::string(ref(c))); },
          "", std::move(meaning), "a file name"};
}

// [feed] keys are written only when the feed is in use.
ConfigField feed_only(ConfigField f) {
  f.write = [w = std::move(f.write)](const Config& c) -> std::optional<std::string> {
    return c.feed.enabled ? w(c) : std::nullopt;
  };
  return f;
}

ConfigField feed_x() {
  return feed_only({"feed.x",
                    [](const ConfigValue& n, std::string_view k, Config& c) {
                      std::tie(c.feed.x0, c.feed.x1) = read_pair(n, k);
                    },
                    [](const Config& c) -> std::optional<std::string> { return pair_text(c.feed.x0, c.feed.x1); },
                    "", "where grains enter: [x0, x1] (length)", "0 <= x0 < x1 <= system.width"});
}

ConfigField feed_z() {
  return feed_only({"feed.z",
                    [](const ConfigValue& n, std::string_view k, Config& c) { c.feed.z = read_double(n, k, kPositive); },
                    [](const Config& c) -> std::optional<std::string> {
                      if (!c.feed.z) return std::nullopt;
                      return format_toml_double(*c.feed.z);
                    },
                    "", "entry height (length); unset: two large diameters above the layer's surface",
                    "above the vibrating base, below system.height"});
}

#define GS_REF(member) [](auto& c) -> auto& { return c.member; }

void system_and_grain_fields(std::vector<ConfigField>& f) {
  f.push_back(integer("system.dimension", GS_REF(system.dimension), kDimension,
                      "2: discs in the x-z plane; 3: spheres in x-y-z"));
  f.push_back(choice("system.geometry", GS_REF(system.geometry), kGeometryNames,
                     "\"box\", or \"cylinder\" (3D: a cylinder around the z axis over concentric grooves)"));
  f.push_back(real("system.width", GS_REF(system.width), kPositive, "box width, or cylinder diameter (length)"));
  f.push_back(real("system.depth", GS_REF(system.depth), kPositive,
                   "3D box only: extent along y, periodic, along the grooves (length)"));
  f.push_back(real("system.height", GS_REF(system.height), kPositive,
                   "container height above z = 0; a grain reaching it is an error (length)"));
  f.push_back(choice("system.sides", GS_REF(system.sides), kSidesNames,
                     "side walls that reflect grain centres, or periodic sides along x (box only)"));

  f.push_back(real("grains.layers", GS_REF(grains.layers), kPositive,
                   "nominal layer count: N = layers x width / d_mean (2D), layers x floor area / d_mean^2 (3D)"));
  f.push_back(real("grains.spread", GS_REF(grains.spread), kUnitOpen,
                   "size spread: each diameter uniform in [(1 - spread) d, d] for nominal d"));
  f.push_back(real("grains.density", GS_REF(grains.density), kPositive,
                   "mass = density d^2 (2D discs) or density d^3 (3D spheres)"));
  f.push_back(real("grains.small.diameter", GS_REF(grains.small.diameter), kPositive,
                   "nominal (largest) diameter of the small grains (length)"));
  f.push_back(real("grains.large.diameter", GS_REF(grains.large.diameter), kPositive,
                   "nominal (largest) diameter of the large grains (length)"));
  f.push_back(real("grains.large.fraction", GS_REF(grains.fraction), kUnit, "number fraction of large grains"));
  f.back().alias = "grains.fraction";
}

void contact_and_base_fields(std::vector<ConfigField>& f) {
  f.push_back(choice("contact.law", GS_REF(contact.law), kLawNames,
                     "normal repulsion: WCA (truncated Lennard-Jones), linear spring or Hertzian"));
  f.push_back(real("contact.epsilon", GS_REF(contact.epsilon), kPositive, "WCA energy scale (energy)"));
  f.push_back(real("contact.stiffness", GS_REF(contact.stiffness), kPositive,
                   "linear: k in F = k x; hertz: k in F = k x^1.5 (x the overlap)"));
  f.push_back(real("contact.gamma_n", GS_REF(contact.gamma_n), kNonNegative, "normal damping (mass / time)"));
  f.push_back(real("contact.gamma_s", GS_REF(contact.gamma_s), kNonNegative, "transverse damping (mass / time)"));
  f.push_back(real("contact.mu", GS_REF(contact.mu), kNonNegative,
                   "cap of the transverse force as a share of the normal force"));
  f.push_back(boolean("contact.transverse", GS_REF(contact.transverse),
                      "the transverse (frictional) force and grain rotation on or off"));

  f.push_back(choice("base.shape", GS_REF(base.shape), kShapeNames, "sawtooth teeth, or a flat base"));
  f.push_back(integer("base.teeth", GS_REF(base.teeth), kAtLeastOne,
                      "teeth across the width (box) or the radius (cylinder); base.tooth_width overrides it"));
  f.push_back(real("base.tooth_width", GS_REF(base.tooth_width), kNonNegative,
                   "width of one tooth (length); 0: width / teeth (box) or radius / teeth (cylinder)"));
  f.push_back(real("base.tooth_height", GS_REF(base.tooth_height), kNonNegative, "height of a tooth (length)"));
  f.push_back(real("base.steep_fraction", GS_REF(base.steep_fraction), kUnitOpen,
                   "horizontal share of a tooth taken by its steep edge; 0: vertical"));
  f.push_back(real("base.grain_diameter", GS_REF(base.grain_diameter), kPositive,
                   "diameter of the base grains that make up the profile (length)"));
  f.push_back(real("base.grain_spacing", GS_REF(base.grain_spacing), kPositive,
                   "spacing of the base grains along the profile (length)"));
  f.push_back(real("base.amplitude", GS_REF(base.amplitude), kNonNegative,
                   "A in z_b(t) = A (1 - cos 2 pi f t) (length)"));
  f.push_back(real("base.frequency", GS_REF(base.frequency), kPositive, "f, vibration cycles per unit time"));
  f.push_back(choice("base.grooves", GS_REF(base.grooves), kGroovesNames,
                     "3D grooves: linear (a box; the profile extruded along y) or circular (a cylinder; "
                     "concentric tori); default: the geometry's"));
  f.push_back(real("gravity.g", GS_REF(gravity.g), kNonNegative, "gravitational acceleration, along -z"));
}

void run_and_output_fields(std::vector<ConfigField>& f) {
  f.push_back(real("run.cycles", GS_REF(run.cycles), kNonNegative, "vibration cycles to run"));
  f.push_back(real("run.dt", GS_REF(run.dt), kPositive,
                   "time step; below a tenth of the contact time of two smallest grains"));
  f.push_back(integer("run.seed", GS_REF(run.seed), kNonNegative,
                      "random seed of the initial state, the tracked grains and the feed"));
  f.push_back(real("run.settle_cycles", GS_REF(run.settle_cycles), kNonNegative,
                   "cycles of settling with the base at rest before vibration starts (time and cycle < 0)"));
  f.push_back(integer("run.threads", GS_REF(run.threads), kNonNegative, "threads; 0: all the machine's cores"));
  f.push_back(real("run.skin", GS_REF(run.skin), kPositive,
                   "neighbour-list skin (length); speed only, the results do not depend on it"));
  f.push_back(real("run.settle_drag", GS_REF(run.settle_drag), kNonNegative,
                   "viscous drag rate while settling (force -drag m v); 0: none"));

  f.push_back(real("output.series_every", GS_REF(output.series_every), kPositive,
                   "cycles between rows of series.csv (and outlets.csv)"));
  f.push_back(real("output.profile_every", GS_REF(output.profile_every), kPositive,
                   "cycles per block of profiles.csv (averaged over 10 samples per cycle)"));
  f.push_back(integer("output.profile_bins", GS_REF(output.profile_bins), kAtLeastOne,
                      "bins across the width (radius) in profiles.csv"));
  f.push_back(real("output.flow_every", GS_REF(output.flow_every), kPositive,
                   "cycles per block of flow.csv (averaged over 10 samples per cycle)"));
  f.push_back(real("output.flow_bin", GS_REF(output.flow_bin), kPositive, "height of a bin of flow.csv (length)"));
  f.push_back(real("output.snapshot_every", GS_REF(output.snapshot_every), kPositive,
                   "cycles between snapshots (snapshots/NNNNNNNN.xyz and .vtp); a whole number"));
  f.push_back(real("output.trajectory_fraction", GS_REF(output.trajectory_fraction), kUnit,
                   "share of the grains tracked in trajectories.csv"));
  f.push_back(real("output.trajectory_every", GS_REF(output.trajectory_every), kPositive,
                   "cycles between rows of trajectories.csv"));
  f.push_back(real("output.checkpoint_every", GS_REF(output.checkpoint_every), kPositive,
                   "cycles between checkpoints (checkpoint/state.bin)"));
  f.push_back(choice("output.vtp_format", GS_REF(output.vtp_format), kVtpFormatNames,
                     "the .vtp files (snapshots and geometry): compressed binary (Float32) or text (Float64)"));

  f.push_back(text("initial.file", GS_REF(initial.file),
                   "extended XYZ file of the initial grains (as granseg writes them); empty: generated. "
                   "Relative to the config file"));
}

void feed_fields(std::vector<ConfigField>& f) {
  f.push_back(feed_x());
  f.push_back(feed_z());
  f.push_back(feed_only(real("feed.rate", GS_REF(feed.rate), kPositive, "grains fed per cycle")));
  f.push_back(feed_only(real("feed.fraction", GS_REF(feed.fraction), kUnit,
                             "number fraction of large grains in the feed; default grains.large.fraction")));
  f.push_back(feed_only(real("feed.speed", GS_REF(feed.speed), kNonNegative, "downward entry speed")));
  f.push_back(feed_only(real("feed.small.diameter", GS_REF(feed.small.diameter), kPositive,
                             "nominal diameter of fed small grains; default grains.small.diameter")));
  f.push_back(feed_only(real("feed.large.diameter", GS_REF(feed.large.diameter), kPositive,
                             "nominal diameter of fed large grains; default grains.large.diameter")));
}

#undef GS_REF

std::vector<ConfigField> make_fields() {
  std::vector<ConfigField> f;
  system_and_grain_fields(f);
  contact_and_base_fields(f);
  run_and_output_fields(f);
  feed_fields(f);
  return f;
}

std::size_t edit_distance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diag = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0u : 1u)});
      diag = up;
    }
  }
  return row[b.size()];
}

std::string_view leaf_of(std::string_view key) {
  const auto dot = key.rfind('.');
  return dot == std::string_view::npos ? key : key.substr(dot + 1);
}

// Nearest candidate by edit distance; a key whose last part matches a candidate's (right
// name, wrong section) counts as one edit away; ties go to the smaller true edit
// distance (grains.larg.diameter -> grains.large.diameter).
std::optional<std::string> nearest(std::string_view key, const std::vector<std::string>& candidates) {
  const std::string_view leaf = leaf_of(key);
  std::optional<std::string> best;
  std::pair<std::size_t, std::size_t> best_score{std::max<std::size_t>(2, key.size() / 3) + 1, 0};
  for (const auto& c : candidates) {
    const std::size_t edits = edit_distance(key, c);
    std::size_t score = edits;
    if (score > 1 && leaf_of(c) == leaf) score = 1;
    if (std::pair{score, edits} < best_score) {
      best_score = {score, edits};
      best = c;
    }
  }
  return best;
}

}  // namespace

const Names<Geometry> kGeometryNames{{"box", Geometry::box}, {"cylinder", Geometry::cylinder}};
const Names<Sides> kSidesNames{{"walls", Sides::walls}, {"periodic", Sides::periodic}};
const Names<Grooves> kGroovesNames{{"linear", Grooves::linear}, {"circular", Grooves::circular}};
const Names<OutletWall> kWallNames{
    {"left", OutletWall::left}, {"right", OutletWall::right}, {"floor", OutletWall::floor}};
const Names<VtpFormat> kVtpFormatNames{{"binary", VtpFormat::binary}, {"ascii", VtpFormat::ascii}};

const std::vector<ConfigField>& config_fields() {
  static const std::vector<ConfigField> all = make_fields();
  return all;
}

const std::vector<std::string>& known_keys() {
  static const std::vector<std::string> keys = [] {
    std::vector<std::string> k;
    for (const auto& f : config_fields()) {
      k.push_back(f.key);
      if (!f.alias.empty()) k.push_back(f.alias);
    }
    return k;
  }();
  return keys;
}

const std::vector<std::string>& outlet_keys() {
  static const std::vector<std::string> keys{"wall", "z", "x"};
  return keys;
}

bool is_section(std::string_view name) {
  for (const auto& k : known_keys())
    if (k.size() > name.size() && k.starts_with(name) && k[name.size()] == '.') return true;
  return false;
}

void fail_unknown(std::string_view shown, std::string_view key, const std::vector<std::string>& candidates,
                  std::string_view shown_prefix) {
  const auto near = nearest(key, candidates);
  if (near) config_fail("unknown key '{}' (did you mean '{}{}'?)", shown, shown_prefix, *near);
  config_fail("unknown key '{}'", shown);
}

std::string describe(const ConfigValue& n) {
  switch (n.kind()) {
    case ConfigValue::Kind::string: return "string " + toml_text(n);
    case ConfigValue::Kind::integer: return "integer " + toml_text(n);
    case ConfigValue::Kind::floating: return "float " + toml_text(n);
    case ConfigValue::Kind::boolean: return "boolean " + toml_text(n);
    case ConfigValue::Kind::array: return "array " + toml_text(n);
    case ConfigValue::Kind::table: return "table";
    case ConfigValue::Kind::date_time: break;
  }
  return "date/time " + toml_text(n);
}

std::pair<double, double> read_pair(const ConfigValue& n, std::string_view key) {
  if (!n.is_array() || n.items().size() != 2 || !n.items()[0].is_number() || !n.items()[1].is_number())
    config_fail("{} must be an array of two numbers [lo, hi], got {}", key, describe(n));
  const Range finite{};
  return {read_double(n.items()[0], key, finite), read_double(n.items()[1], key, finite)};
}

std::string pair_text(double lo, double hi) {
  return fmt::format("[{}, {}]", format_toml_double(lo), format_toml_double(hi));
}

}  // namespace granseg
