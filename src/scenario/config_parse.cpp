#include "scenario/config_parse.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <numbers>
#include <optional>
#include <sstream>
#include <utility>

#include <fmt/format.h>

#include "core/errors.hpp"

namespace granseg {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kMaxGrains = 5e7;  // beyond this the state alone would exhaust memory

template <class... Args>
[[noreturn]] void fail(fmt::format_string<Args...> f, Args&&... args) {
  throw InputError("config: " + fmt::format(f, std::forward<Args>(args)...));
}

std::vector<std::string> split(std::string_view s, char sep) {
  std::vector<std::string> parts;
  std::size_t start = 0;
  for (std::size_t i = 0; i <= s.size(); ++i) {
    if (i == s.size() || s[i] == sep) {
      parts.emplace_back(s.substr(start, i - start));
      start = i + 1;
    }
  }
  return parts;
}

std::string trim(std::string_view s) {
  const auto b = s.find_first_not_of(" \t\r\n");
  if (b == std::string_view::npos) return {};
  const auto e = s.find_last_not_of(" \t\r\n");
  return std::string(s.substr(b, e - b + 1));
}

// "a.b.c" -> {"a.b", "c"}; a key without a dot has an empty table part.
std::pair<std::string, std::string> split_last(std::string_view key) {
  const auto dot = key.rfind('.');
  if (dot == std::string_view::npos) return {"", std::string(key)};
  return {std::string(key.substr(0, dot)), std::string(key.substr(dot + 1))};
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

// Nearest candidate by edit distance; a key whose last part matches a candidate's
// (right name, wrong section) counts as one edit away.
std::optional<std::string> nearest(std::string_view key, const std::vector<std::string>& candidates) {
  const std::string leaf = split_last(key).second;
  std::optional<std::string> best;
  // A key with the right leaf in another section counts as one edit; ties go to the
  // smaller true edit distance (grains.larg.diameter -> grains.large.diameter).
  std::pair<std::size_t, std::size_t> best_score{std::max<std::size_t>(2, key.size() / 3) + 1, 0};
  for (const auto& c : candidates) {
    const std::size_t edits = edit_distance(key, c);
    std::size_t score = edits;
    if (score > 1 && split_last(c).second == leaf) score = 1;
    if (std::pair{score, edits} < best_score) {
      best_score = {score, edits};
      best = c;
    }
  }
  return best;
}

[[noreturn]] void fail_unknown(std::string_view shown, std::string_view key,
                               const std::vector<std::string>& candidates,
                               std::string_view shown_prefix = "") {
  const auto near = nearest(key, candidates);
  if (near) fail("unknown key '{}' (did you mean '{}{}'?)", shown, shown_prefix, *near);
  fail("unknown key '{}'", shown);
}

// ---- Reading single values ----

std::string describe(const toml::node& n) {
  if (n.is_string()) return "string " + toml_value_text(n);
  if (n.is_integer()) return "integer " + toml_value_text(n);
  if (n.is_floating_point()) return "float " + toml_value_text(n);
  if (n.is_boolean()) return "boolean " + toml_value_text(n);
  if (n.is_array()) return "array " + toml_value_text(n);
  if (n.is_table()) return "table";
  return "date/time " + toml_value_text(n);
}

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

double read_double(const toml::node& n, std::string_view key, const Range& range) {
  double v = 0.0;
  if (const auto* i = n.as_integer()) {
    v = static_cast<double>(i->get());
  } else if (const auto* f = n.as_floating_point()) {
    v = f->get();
  } else {
    fail("{} must be a number, got {}", key, describe(n));
  }
  if (!range.contains(v)) fail("{} must be {}, got {}", key, range.describe(), toml_value_text(n));
  return v;
}

std::int64_t read_integer(const toml::node& n, std::string_view key, const Range& range) {
  std::int64_t v = 0;
  if (const auto* i = n.as_integer()) {
    v = i->get();
  } else if (const auto* f = n.as_floating_point();
             f && std::isfinite(f->get()) && f->get() == std::trunc(f->get()) &&
             std::abs(f->get()) < 9e15) {
    v = static_cast<std::int64_t>(f->get());  // an integral float, e.g. 40.0
  } else {
    fail("{} must be an integer, got {}", key, describe(n));
  }
  if (!range.contains(static_cast<double>(v))) fail("{} must be {}, got {}", key, range.describe(), v);
  return v;
}

template <class T>
T read_integer_as(const toml::node& n, std::string_view key, const Range& range) {
  const std::int64_t v = read_integer(n, key, range);
  if (!std::in_range<T>(v)) fail("{} is too large, got {}", key, v);
  return static_cast<T>(v);
}

template <class E>
using Names = std::vector<std::pair<std::string, E>>;

template <class E>
std::string list_names(const Names<E>& names) {
  std::string s;
  for (const auto& [name, value] : names) s += (s.empty() ? "\"" : ", \"") + name + "\"";
  return s;
}

template <class E>
E read_choice(const toml::node& n, std::string_view key, const Names<E>& names) {
  const auto* s = n.as_string();
  if (!s) fail("{} must be a string, one of {}, got {}", key, list_names(names), describe(n));
  for (const auto& [name, value] : names)
    if (name == s->get()) return value;
  fail("{} must be one of {}, got {}", key, list_names(names), toml_value_text(n));
}

template <class E>
std::string name_of(E value, const Names<E>& names) {
  for (const auto& [name, v] : names)
    if (v == value) return name;
  return "?";
}

// A two-number range [lo, hi], as feed.x and an outlet's z or x.
std::pair<double, double> read_pair(const toml::node& n, std::string_view key) {
  const auto* a = n.as_array();
  if (!a || a->size() != 2 || !(*a)[0].is_number() || !(*a)[1].is_number())
    fail("{} must be an array of two numbers [lo, hi], got {}", key, describe(n));
  const Range finite{};
  return {read_double((*a)[0], key, finite), read_double((*a)[1], key, finite)};
}

std::string pair_text(double lo, double hi) {
  return fmt::format("[{}, {}]", format_toml_double(lo), format_toml_double(hi));
}

const Names<Geometry> kGeometries{{"box", Geometry::box}, {"cylinder", Geometry::cylinder}};
const Names<Sides> kSides{{"walls", Sides::walls}, {"periodic", Sides::periodic}};
const Names<ContactLaw> kLaws{
    {"wca", ContactLaw::wca}, {"linear", ContactLaw::linear}, {"hertz", ContactLaw::hertz}};
const Names<BaseShape> kShapes{{"sawtooth", BaseShape::sawtooth}, {"flat", BaseShape::flat}};
const Names<Grooves> kGrooves{{"linear", Grooves::linear}, {"circular", Grooves::circular}};
const Names<OutletWall> kWalls{
    {"left", OutletWall::left}, {"right", OutletWall::right}, {"floor", OutletWall::floor}};

// ---- The key table: one entry per config key, in the order to_toml writes them ----

using Reader = std::function<void(const toml::node&, std::string_view key, Config&)>;
using Writer = std::function<std::optional<std::string>(const Config&)>;  // nullopt: omit

struct Field {
  std::string key;
  Reader read;
  Writer write;
  std::string alias = {};  // a second accepted spelling, never written
};

// `ref` is a generic lambda giving the field's member in a (const or mutable) Config.
template <class Ref>
Field real(std::string key, Ref ref, Range range) {
  return {std::move(key),
          [ref, range](const toml::node& n, std::string_view k, Config& c) {
            ref(c) = read_double(n, k, range);
          },
          [ref](const Config& c) -> std::optional<std::string> { return format_toml_double(ref(c)); }};
}

template <class Ref>
Field integer(std::string key, Ref ref, Range range) {
  return {std::move(key),
          [ref, range](const toml::node& n, std::string_view k, Config& c) {
            using T = std::remove_reference_t<decltype(ref(c))>;
            ref(c) = read_integer_as<T>(n, k, range);
          },
          [ref](const Config& c) -> std::optional<std::string> { return fmt::format("{}", ref(c)); }};
}

template <class Ref, class E>
Field choice(std::string key, Ref ref, const Names<E>& names) {
  return {std::move(key),
          [ref, &names](const toml::node& n, std::string_view k, Config& c) {
            ref(c) = read_choice(n, k, names);
          },
          [ref, &names](const Config& c) -> std::optional<std::string> {
            return "\"" + name_of(ref(c), names) + "\"";
          }};
}

template <class Ref>
Field boolean(std::string key, Ref ref) {
  return {std::move(key),
          [ref](const toml::node& n, std::string_view k, Config& c) {
            const auto* b = n.as_boolean();
            if (!b) fail("{} must be true or false, got {}", k, describe(n));
            ref(c) = b->get();
          },
          [ref](const Config& c) -> std::optional<std::string> { return ref(c) ? "true" : "false"; }};
}

template <class Ref>
Field text(std::string key, Ref ref) {
  return {std::move(key),
          [ref](const toml::node& n, std::string_view k, Config& c) {
            const auto* s = n.as_string();
            if (!s) fail("{} must be a string, got {}", k, describe(n));
            ref(c) = s->get();
          },
          [ref](const Config& c) -> std::optional<std::string> {
            return toml_value_text(toml::value<std::string>(ref(c)));
          }};
}

// [feed] keys are written only when the feed is in use.
Field feed_only(Field f) {
  f.write = [w = std::move(f.write)](const Config& c) -> std::optional<std::string> {
    return c.feed.enabled ? w(c) : std::nullopt;
  };
  return f;
}

Field feed_x() {
  return feed_only({"feed.x",
                    [](const toml::node& n, std::string_view k, Config& c) {
                      std::tie(c.feed.x0, c.feed.x1) = read_pair(n, k);
                    },
                    [](const Config& c) -> std::optional<std::string> {
                      return pair_text(c.feed.x0, c.feed.x1);
                    }});
}

Field feed_z() {
  return feed_only({"feed.z",
                    [](const toml::node& n, std::string_view k, Config& c) {
                      c.feed.z = read_double(n, k, kPositive);
                    },
                    [](const Config& c) -> std::optional<std::string> {
                      if (!c.feed.z) return std::nullopt;
                      return format_toml_double(*c.feed.z);
                    }});
}

#define GS_REF(member) [](auto& c) -> auto& { return c.member; }

std::vector<Field> make_fields() {
  std::vector<Field> f;
  f.push_back(integer("system.dimension", GS_REF(system.dimension), kDimension));
  f.push_back(choice("system.geometry", GS_REF(system.geometry), kGeometries));
  f.push_back(real("system.width", GS_REF(system.width), kPositive));
  f.push_back(real("system.depth", GS_REF(system.depth), kPositive));
  f.push_back(real("system.height", GS_REF(system.height), kPositive));
  f.push_back(choice("system.sides", GS_REF(system.sides), kSides));

  f.push_back(real("grains.layers", GS_REF(grains.layers), kPositive));
  f.push_back(real("grains.spread", GS_REF(grains.spread), kUnitOpen));
  f.push_back(real("grains.density", GS_REF(grains.density), kPositive));
  f.push_back(real("grains.small.diameter", GS_REF(grains.small.diameter), kPositive));
  f.push_back(real("grains.large.diameter", GS_REF(grains.large.diameter), kPositive));
  f.push_back(real("grains.large.fraction", GS_REF(grains.fraction), kUnit));
  f.back().alias = "grains.fraction";

  f.push_back(choice("contact.law", GS_REF(contact.law), kLaws));
  f.push_back(real("contact.epsilon", GS_REF(contact.epsilon), kPositive));
  f.push_back(real("contact.stiffness", GS_REF(contact.stiffness), kPositive));
  f.push_back(real("contact.gamma_n", GS_REF(contact.gamma_n), kNonNegative));
  f.push_back(real("contact.gamma_s", GS_REF(contact.gamma_s), kNonNegative));
  f.push_back(real("contact.mu", GS_REF(contact.mu), kNonNegative));
  f.push_back(boolean("contact.transverse", GS_REF(contact.transverse)));

  f.push_back(choice("base.shape", GS_REF(base.shape), kShapes));
  f.push_back(integer("base.teeth", GS_REF(base.teeth), kAtLeastOne));
  f.push_back(real("base.tooth_width", GS_REF(base.tooth_width), kNonNegative));
  f.push_back(real("base.tooth_height", GS_REF(base.tooth_height), kNonNegative));
  f.push_back(real("base.steep_fraction", GS_REF(base.steep_fraction), kUnitOpen));
  f.push_back(real("base.grain_diameter", GS_REF(base.grain_diameter), kPositive));
  f.push_back(real("base.grain_spacing", GS_REF(base.grain_spacing), kPositive));
  f.push_back(real("base.amplitude", GS_REF(base.amplitude), kNonNegative));
  f.push_back(real("base.frequency", GS_REF(base.frequency), kPositive));
  f.push_back(choice("base.grooves", GS_REF(base.grooves), kGrooves));

  f.push_back(real("gravity.g", GS_REF(gravity.g), kNonNegative));

  f.push_back(real("run.cycles", GS_REF(run.cycles), kNonNegative));
  f.push_back(real("run.dt", GS_REF(run.dt), kPositive));
  f.push_back(integer("run.seed", GS_REF(run.seed), kNonNegative));
  f.push_back(real("run.settle_cycles", GS_REF(run.settle_cycles), kNonNegative));
  f.push_back(integer("run.threads", GS_REF(run.threads), kNonNegative));
  f.push_back(real("run.skin", GS_REF(run.skin), kPositive));
  f.push_back(real("run.settle_drag", GS_REF(run.settle_drag), kNonNegative));

  f.push_back(real("output.series_every", GS_REF(output.series_every), kPositive));
  f.push_back(real("output.profile_every", GS_REF(output.profile_every), kPositive));
  f.push_back(integer("output.profile_bins", GS_REF(output.profile_bins), kAtLeastOne));
  f.push_back(real("output.flow_every", GS_REF(output.flow_every), kPositive));
  f.push_back(real("output.flow_bin", GS_REF(output.flow_bin), kPositive));
  f.push_back(real("output.snapshot_every", GS_REF(output.snapshot_every), kPositive));
  f.push_back(real("output.trajectory_fraction", GS_REF(output.trajectory_fraction), kUnit));
  f.push_back(real("output.trajectory_every", GS_REF(output.trajectory_every), kPositive));
  f.push_back(real("output.checkpoint_every", GS_REF(output.checkpoint_every), kPositive));

  f.push_back(text("initial.file", GS_REF(initial.file)));

  f.push_back(feed_x());
  f.push_back(feed_z());
  f.push_back(feed_only(real("feed.rate", GS_REF(feed.rate), kPositive)));
  f.push_back(feed_only(real("feed.fraction", GS_REF(feed.fraction), kUnit)));
  f.push_back(feed_only(real("feed.speed", GS_REF(feed.speed), kNonNegative)));
  f.push_back(feed_only(real("feed.small.diameter", GS_REF(feed.small.diameter), kPositive)));
  f.push_back(feed_only(real("feed.large.diameter", GS_REF(feed.large.diameter), kPositive)));
  return f;
}

#undef GS_REF

const std::vector<Field>& fields() {
  static const std::vector<Field> all = make_fields();
  return all;
}

const std::vector<std::string> kOutletKeys{"wall", "z", "x"};

// Every dotted key a table or --set may give, aliases included: the suggestion pool.
// [[outlets]] entries have their own keys (kOutletKeys).
const std::vector<std::string>& known_keys() {
  static const std::vector<std::string> keys = [] {
    std::vector<std::string> k;
    for (const auto& f : fields()) {
      k.push_back(f.key);
      if (!f.alias.empty()) k.push_back(f.alias);
    }
    return k;
  }();
  return keys;
}

// The tables keys live in: "system", "grains", "grains.small", ...
bool is_section(std::string_view name) {
  for (const auto& k : known_keys())
    if (k.size() > name.size() && k.starts_with(name) && k[name.size()] == '.') return true;
  return false;
}

const toml::node* find(const toml::table& t, std::string_view dotted) {
  const toml::table* cur = &t;
  const auto parts = split(dotted, '.');
  for (std::size_t i = 0; i + 1 < parts.size(); ++i) {
    const toml::node* n = cur->get(parts[i]);
    if (!n || !n->is_table()) return nullptr;
    cur = n->as_table();
  }
  return cur->get(parts.back());
}

// Rejects every key the table holds that is not a config key (outlets: see read_outlets).
void check_keys(const toml::table& t, const std::string& prefix) {
  for (auto&& [k, node] : t) {
    const std::string_view key = k.str();
    const std::string name = prefix.empty() ? std::string(key) : prefix + "." + std::string(key);
    if (key.find('.') != std::string_view::npos)
      fail("unknown key '\"{}\"' (a quoted key with dots; write it unquoted: {})", name, name);
    const auto* sub = node.as_table();
    if (name == "outlets") continue;  // checked entry by entry in read_outlets
    if (is_section(name)) {
      if (!sub) fail("{} must be a table, got {}", name, describe(node));
      check_keys(*sub, name);
    } else if (sub && !sub->empty() && !is_config_key(name)) {
      check_keys(*sub, name);  // an unknown table: name its first key in full ("sytem.width")
    } else if (!is_config_key(name)) {
      fail_unknown(name, name, known_keys());
    }
  }
}

void read_fields(const toml::table& t, Config& c) {
  for (const auto& f : fields()) {
    const toml::node* n = find(t, f.key);
    const toml::node* a = f.alias.empty() ? nullptr : find(t, f.alias);
    if (n && a) fail("{} and {} are the same key; give only one", f.alias, f.key);
    if (n) f.read(*n, f.key, c);
    if (a) f.read(*a, f.alias, c);
  }
}

// A [feed] table switches the feed on; its grain sizes and mix default to [grains].
void resolve_feed(const toml::table& t, Config& c) {
  c.feed.enabled = t.contains("feed");
  if (!c.feed.enabled) return;
  if (!find(t, "feed.small.diameter")) c.feed.small = c.grains.small;
  if (!find(t, "feed.large.diameter")) c.feed.large = c.grains.large;
  if (!find(t, "feed.fraction")) c.feed.fraction = c.grains.fraction;
}

OutletConfig read_outlet(const toml::table& t, std::size_t index) {
  const std::string name = fmt::format("outlets[{}]", index);
  for (auto&& [k, node] : t) {
    const std::string key(k.str());
    if (std::find(kOutletKeys.begin(), kOutletKeys.end(), key) == kOutletKeys.end())
      fail_unknown(name + "." + key, key, kOutletKeys, name + ".");
  }
  const toml::node* wall = t.get("wall");
  if (!wall) fail("{}.wall is required (one of {})", name, list_names(kWalls));
  OutletConfig o;
  o.wall = read_choice(*wall, name + ".wall", kWalls);
  const bool floor = o.wall == OutletWall::floor;
  const std::string range_key = floor ? "x" : "z", other_key = floor ? "z" : "x";
  if (t.contains(other_key))
    fail("{}.{} does not apply to a {} outlet; give {}.{}", name, other_key, name_of(o.wall, kWalls),
         name, range_key);
  const toml::node* range = t.get(range_key);
  if (!range) fail("{}.{} is required for a {} outlet", name, range_key, name_of(o.wall, kWalls));
  std::tie(o.lo, o.hi) = read_pair(*range, name + "." + range_key);
  return o;
}

std::vector<OutletConfig> read_outlets(const toml::table& t) {
  const toml::node* n = t.get("outlets");
  if (!n) return {};
  const auto* list = n->as_array();
  if (!list) fail("outlets must be an array of tables ([[outlets]]), got {}", describe(*n));
  std::vector<OutletConfig> out;
  for (std::size_t i = 0; i < list->size(); ++i) {
    const auto* ot = (*list)[i].as_table();
    if (!ot) fail("outlets[{}] must be a table, got {}", i, describe((*list)[i]));
    out.push_back(read_outlet(*ot, i));
  }
  return out;
}

// ---- Checks that involve several keys ----

void validate_geometry(const Config& c) {
  if (c.system.geometry == Geometry::cylinder && c.system.dimension != 3)
    fail("system.geometry = \"cylinder\" requires system.dimension = 3, got {}", c.system.dimension);
  if (c.system.geometry == Geometry::cylinder && c.system.sides == Sides::periodic)
    fail("system.sides = \"periodic\" requires system.geometry = \"box\"");
}

void validate_base(const Config& c) {
  const double reach = c.base.tooth_height + 2.0 * c.base.amplitude;
  if (reach >= c.system.height)
    fail("base.tooth_height + 2 * base.amplitude = {} must be below system.height = {}", reach,
         c.system.height);
  const double fill = reach + c.grains.layers * std::max(c.grains.small.diameter, c.grains.large.diameter);
  if (fill >= c.system.height)
    fail("system.height = {} leaves no room for grains.layers = {} above the base (needs more than {})",
         c.system.height, c.grains.layers, fill);
  const double w = tooth_width(c);
  if (c.base.shape == BaseShape::sawtooth && w <= c.base.grain_diameter)
    fail("{} = {} makes teeth narrower than a base grain (tooth width {} <= base.grain_diameter {})",
         c.base.tooth_width > 0.0 ? "base.tooth_width" : "base.teeth",
         c.base.tooth_width > 0.0 ? c.base.tooth_width : c.base.teeth, w, c.base.grain_diameter);
  if (c.base.grain_spacing > c.base.grain_diameter)
    fail("base.grain_spacing = {} exceeds base.grain_diameter = {}: free grains would fall through "
         "the base", c.base.grain_spacing, c.base.grain_diameter);
}

void validate_size(const Config& c) {
  const double n = estimated_grain_count(c);
  if (n > kMaxGrains)
    fail("grains.layers = {} over system.width = {} makes about {:.3g} grains, more than {:.0e}; "
         "reduce grains.layers or system.width", c.grains.layers, c.system.width, n, kMaxGrains);
}

void validate_dt(const Config& c) {
  const double t = contact_time(c);
  if (c.run.dt >= t / 10.0)
    fail("run.dt = {} is too large for contact.law = \"{}\": a contact lasts about {:.3g}, so run.dt "
         "must be below {:.3g}", c.run.dt, name_of(c.contact.law, kLaws), t, t / 10.0);
}

void validate_feed(const Config& c) {
  if (!c.feed.enabled) return;
  if (!(0.0 <= c.feed.x0 && c.feed.x0 < c.feed.x1 && c.feed.x1 <= c.system.width))
    fail("feed.x = {} must satisfy 0 <= x0 < x1 <= system.width = {}", pair_text(c.feed.x0, c.feed.x1),
         c.system.width);
  if (c.feed.z && *c.feed.z >= c.system.height)
    fail("feed.z = {} must be below system.height = {}", *c.feed.z, c.system.height);
  // Grains enter above the highest reach of the vibrating base, or they would be born inside it.
  const double base_top = c.base.tooth_height + 2.0 * c.base.amplitude + 0.5 * c.base.grain_diameter;
  const double dmax = std::max(c.feed.small.diameter, c.feed.large.diameter);
  if (c.feed.z && *c.feed.z < base_top + 0.5 * dmax)
    fail("feed.z = {} is below the vibrating base, which reaches z = {}: grains must enter above {}", *c.feed.z,
         base_top, base_top + 0.5 * dmax);
  if (c.feed.x1 - c.feed.x0 < dmax)
    fail("feed.x = {} is narrower than a feed grain (diameter {})", pair_text(c.feed.x0, c.feed.x1), dmax);
  // At most one grain can enter per time step, and one per grain-sized slot per cycle.
  const double per_cycle_max = std::min(1.0 / (c.base.frequency * c.run.dt), 20.0 * (c.feed.x1 - c.feed.x0) / dmax);
  if (c.feed.rate > per_cycle_max)
    fail("feed.rate = {} grains per cycle cannot be inserted into feed.x = {}: at most {:.4g} per cycle", c.feed.rate,
         pair_text(c.feed.x0, c.feed.x1), per_cycle_max);
}

void validate_outlets(const Config& c) {
  for (std::size_t i = 0; i < c.outlets.size(); ++i) {
    const OutletConfig& o = c.outlets[i];
    const bool floor = o.wall == OutletWall::floor;
    const std::string key = fmt::format("outlets[{}].{}", i, floor ? "x" : "z");
    const double top = floor ? c.system.width : c.system.height;
    if (!(0.0 <= o.lo && o.lo < o.hi && o.hi <= top))
      fail("{} = {} must satisfy 0 <= lo < hi <= system.{} = {}", key, pair_text(o.lo, o.hi),
           floor ? "width" : "height", top);
    if (!floor && c.system.sides == Sides::periodic)
      fail("outlets[{}].wall = \"{}\" needs side walls, but system.sides = \"periodic\"", i,
           name_of(o.wall, kWalls));
  }
}

// Snapshot files are named by their whole cycle (snapshots/NNNNNNNN.xyz): a fractional
// interval would write several snapshots under one name.
void validate_output(const Config& c) {
  const double e = c.output.snapshot_every;
  if (e < c.run.cycles && std::abs(e - std::round(e)) > 1e-9)
    fail("output.snapshot_every = {} must be a whole number of cycles (snapshot files are named by cycle)", e);
}

void validate(const Config& c) {
  validate_geometry(c);
  validate_output(c);
  validate_size(c);  // first: an absurd size also trips the height check
  validate_base(c);
  validate_dt(c);
  validate_feed(c);
  validate_outlets(c);
}

Config build(const toml::table& t) {
  check_keys(t, "");
  Config c;
  read_fields(t, c);
  resolve_feed(t, c);
  c.outlets = read_outlets(t);
  validate(c);
  return c;
}

toml::table parse_table(std::string_view text, const std::string& source_name) {
  try {
    return toml::parse(text, source_name);
  } catch (const toml::parse_error& e) {
    std::string what(e.description());
    std::replace(what.begin(), what.end(), '\n', ' ');
    throw InputError(fmt::format("{}:{}:{}: TOML syntax error: {}", source_name, e.source().begin.line,
                                 e.source().begin.column, what));
  }
}

// Stores a "--set" value under `leaf`: a TOML value when it reads as one, else the bare
// text as a string (so contact.law=linear needs no quotes).
void assign_set_value(toml::table& dst, const std::string& leaf, const std::string& value) {
  try {
    toml::table t = toml::parse("v = " + value);
    if (toml::node* n = t.get("v"); n && t.size() == 1) {
      dst.insert_or_assign(leaf, std::move(*n));
      return;
    }
  } catch (const toml::parse_error&) {
  }
  dst.insert_or_assign(leaf, value);
}

void erase_path(toml::table& t, std::string_view dotted) {
  const auto [table, leaf] = split_last(dotted);
  toml::table* parent = table.empty() ? &t : t.at_path(table).as_table();
  if (parent) parent->erase(leaf);
}

// Makes a relative [initial] file absolute, against `base` or (empty) the working
// directory, so the written config.toml names the same file from wherever it is read.
void resolve_initial_file(toml::table& t, const std::filesystem::path& base) {
  auto* init = t["initial"]["file"].as_string();
  if (!init || init->get().empty()) return;
  const std::filesystem::path file(init->get());
  if (file.is_absolute()) return;
  std::error_code ec;
  const auto full = base.empty() ? std::filesystem::absolute(file, ec) : base / file;
  if (!ec) *init = full.lexically_normal().string();
}

void quote_into(std::string& out, std::string_view s) {
  out += '"';
  for (const char ch : s) {
    switch (ch) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '\t': out += "\\t"; break;
      case '\r': out += "\\r"; break;
      default:
        if (static_cast<unsigned char>(ch) < 0x20 || ch == 0x7f)
          out += fmt::format("\\u{:04X}", static_cast<unsigned>(static_cast<unsigned char>(ch)));
        else
          out += ch;
    }
  }
  out += '"';
}

std::string key_text(std::string_view key) {
  const bool bare = !key.empty() && std::all_of(key.begin(), key.end(), [](char ch) {
    return std::isalnum(static_cast<unsigned char>(ch)) || ch == '_' || ch == '-';
  });
  if (bare) return std::string(key);
  std::string out;
  quote_into(out, key);
  return out;
}

}  // namespace

// ---- Public API ----

Config parse_config_string(std::string_view toml_text, const std::vector<std::string>& sets,
                           const std::string& source_name) {
  toml::table t = parse_table(toml_text, source_name);
  for (const auto& s : sets) apply_set(t, s);
  resolve_initial_file(t, {});
  return build(t);
}

Config parse_config_file(const std::string& path, const std::vector<std::string>& sets) {
  toml::table t = parse_table(read_input_file(path, "config file"), path);
  std::error_code ec;
  resolve_initial_file(t, std::filesystem::absolute(path, ec).parent_path());  // beside the config
  for (const auto& s : sets) apply_set(t, s);
  resolve_initial_file(t, {});  // a --set one: from the working directory
  return build(t);
}

Config default_config() { return parse_config_string(""); }

void apply_set(toml::table& table, const std::string& key_eq_value) {
  const auto eq = key_eq_value.find('=');
  const std::string key = trim(std::string_view(key_eq_value).substr(0, eq));
  if (eq == std::string::npos || key.empty())
    throw InputError(fmt::format("--set '{}': expected KEY=VALUE, e.g. base.teeth=40", key_eq_value));
  const auto parts = split(key, '.');
  if (std::any_of(parts.begin(), parts.end(), [](const std::string& p) { return p.empty(); }))
    throw InputError(fmt::format("--set '{}': '{}' is not a dotted key", key_eq_value, key));
  // outlets.N.KEY sets KEY of the N-th [[outlets]] entry (N = their count adds one), so
  // that a sweep can move an outlet.
  if (parts.size() == 3 && parts[0] == "outlets" && !parts[1].empty() &&
      std::all_of(parts[1].begin(), parts[1].end(), [](char ch) { return ch >= '0' && ch <= '9'; })) {
    toml::node* n = table.get("outlets");
    if (!n) n = &table.insert("outlets", toml::array{}).first->second;
    toml::array* list = n->as_array();
    if (!list) throw InputError(fmt::format("--set '{}': outlets is not an array of tables", key_eq_value));
    const std::size_t index = parts[1].size() > 6 ? std::size_t(-1) : std::stoul(parts[1]);
    if (index > list->size())
      throw InputError(fmt::format("--set '{}': there are {} outlets; N in outlets.N.{} is 0 ... {}", key_eq_value,
                                   list->size(), parts[2], list->size()));
    if (index == list->size()) list->push_back(toml::table{});
    toml::table* entry = (*list)[index].as_table();
    if (!entry) throw InputError(fmt::format("--set '{}': outlets[{}] is not a table", key_eq_value, index));
    assign_set_value(*entry, parts[2], trim(std::string_view(key_eq_value).substr(eq + 1)));
    return;
  }
  toml::table* cur = &table;
  for (std::size_t i = 0; i + 1 < parts.size(); ++i) {
    toml::node* n = cur->get(parts[i]);
    if (!n) n = &cur->insert(parts[i], toml::table{}).first->second;
    if (!n->is_table()) {
      check_config_key(key);
      throw InputError(fmt::format("--set '{}': '{}' is not a table of keys", key_eq_value, parts[i]));
    }
    cur = n->as_table();
  }
  assign_set_value(*cur, parts.back(), trim(std::string_view(key_eq_value).substr(eq + 1)));
  // A --set replaces the key under either of its spellings.
  for (const auto& f : fields()) {
    if (f.alias.empty()) continue;
    if (key == f.alias) erase_path(table, f.key);
    if (key == f.key) erase_path(table, f.alias);
  }
}

std::string to_toml(const Config& config) {
  std::string out = "# granseg config, fully resolved (every key, defaults included)\n";
  std::string table;
  for (const auto& f : fields()) {
    const auto value = f.write(config);
    if (!value) continue;
    const auto [section, leaf] = split_last(f.key);
    if (section != table) {
      out += fmt::format("\n[{}]\n", section);
      table = section;
    }
    out += fmt::format("{} = {}\n", leaf, *value);
  }
  for (const auto& o : config.outlets) {
    const bool floor = o.wall == OutletWall::floor;
    out += fmt::format("\n[[outlets]]\nwall = \"{}\"\n{} = {}\n", name_of(o.wall, kWalls),
                       floor ? "x" : "z", pair_text(o.lo, o.hi));
  }
  return out;
}

bool is_config_key(std::string_view dotted_key) {
  const auto& k = known_keys();
  return std::find(k.begin(), k.end(), dotted_key) != k.end();
}

void check_config_key(std::string_view dotted_key) {
  if (!is_config_key(dotted_key)) fail_unknown(dotted_key, dotted_key, known_keys());
}

// ---- Derived numbers ----

double mean_diameter(const SpeciesConfig& small, const SpeciesConfig& large, double fraction,
                     double spread) {
  // Sizes uniform in [(1 - spread) d, d] have mean (1 - spread / 2) d.
  return (1.0 - 0.5 * spread) * ((1.0 - fraction) * small.diameter + fraction * large.diameter);
}

double smallest_diameter(const Config& c) {
  double d = std::min(c.grains.small.diameter, c.grains.large.diameter);
  if (c.feed.enabled) d = std::min({d, c.feed.small.diameter, c.feed.large.diameter});
  return (1.0 - c.grains.spread) * d;
}

double grain_mass(const Config& c, double d) {
  return c.grains.density * (c.system.dimension == 2 ? d * d : d * d * d);
}

double floor_measure(const Config& c) {
  if (c.system.dimension == 2) return c.system.width;
  if (c.system.geometry == Geometry::cylinder)
    return std::numbers::pi * 0.25 * c.system.width * c.system.width;
  return c.system.width * c.system.depth;
}

double estimated_grain_count(const Config& c) {
  const double d = mean_diameter(c.grains.small, c.grains.large, c.grains.fraction, c.grains.spread);
  return c.grains.layers * floor_measure(c) / std::pow(d, c.system.dimension - 1);
}

double effective_stiffness(const Config& c) {
  const double d = smallest_diameter(c);
  switch (c.contact.law) {
    case ContactLaw::linear: return c.contact.stiffness;
    case ContactLaw::hertz: return 1.5 * c.contact.stiffness * std::sqrt(0.1 * d);  // dF/d(overlap)
    case ContactLaw::wca: break;
  }
  return 456.0 * c.contact.epsilon / (d * d);  // second derivative of 4 eps [(s/r)^12 - (s/r)^6] at r = s
}

double contact_time(const Config& c) {
  const double m_eff = 0.5 * grain_mass(c, smallest_diameter(c));
  return std::numbers::pi / std::sqrt(effective_stiffness(c) / m_eff);
}

double base_span(const Config& c) {
  return c.system.geometry == Geometry::cylinder ? 0.5 * c.system.width : c.system.width;
}

double tooth_width(const Config& c) {
  return c.base.tooth_width > 0.0 ? c.base.tooth_width : base_span(c) / c.base.teeth;
}

// ---- TOML text helpers ----

std::string format_toml_double(double v) {
  std::string s = fmt::format("{}", v);  // shortest text that reads back exactly
  if (s.find_first_of(".eEn") == std::string::npos) s += ".0";  // 'n': inf, nan
  return s;
}

std::string toml_value_text(const toml::node& node) {
  if (const auto* s = node.as_string()) {
    std::string out;
    quote_into(out, s->get());
    return out;
  }
  if (const auto* i = node.as_integer()) return fmt::format("{}", i->get());
  if (const auto* f = node.as_floating_point()) return format_toml_double(f->get());
  if (const auto* b = node.as_boolean()) return b->get() ? "true" : "false";
  if (const auto* a = node.as_array()) {
    std::string out = "[";
    for (std::size_t i = 0; i < a->size(); ++i) out += (i ? ", " : "") + toml_value_text((*a)[i]);
    return out + "]";
  }
  if (const auto* t = node.as_table()) {
    std::string out = "{";
    for (auto&& [k, v] : *t) out += (out.size() > 1 ? ", " : " ") + key_text(k.str()) + " = " + toml_value_text(v);
    return out + " }";
  }
  std::ostringstream os;  // dates and times
  if (const auto* d = node.as_date()) os << *d;
  if (const auto* tm = node.as_time()) os << *tm;
  if (const auto* dt = node.as_date_time()) os << *dt;
  return os.str();
}

std::string read_input_file(const std::string& path, std::string_view what) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec))
    throw InputError(fmt::format("cannot read {} '{}': it is a directory", what, path));
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(fmt::format("cannot read {} '{}': {}", what, path, std::strerror(errno)));
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw InputError(fmt::format("cannot read {} '{}': read error", what, path));
  return text.str();
}

bool config_file_matches(const std::string& path, const Config& expected) {
  try {
    return to_toml(parse_config_file(path)) == to_toml(expected);
  } catch (const InputError&) {
    return false;
  }
}

}  // namespace granseg
