#pragma once
// The config's key table: one entry per key, with how to read it from a ConfigValue
// (checking its type and range) and how to write it back, in the order the resolved
// config.toml lists them. The parser (config_parse.cpp) and `granseg check` read it;
// docs/config.md is checked against it by the tests.
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <fmt/format.h>

#include "core/errors.hpp"
#include "scenario/config.hpp"
#include "scenario/config_value.hpp"

namespace granseg {

template <class... Args>
[[noreturn]] void config_fail(fmt::format_string<Args...> f, Args&&... args) {
  throw InputError("config: " + fmt::format(f, std::forward<Args>(args)...));
}

struct ConfigField {
  using Reader = std::function<void(const ConfigValue&, std::string_view key, Config&)>;
  using Writer = std::function<std::optional<std::string>(const Config&)>;  // nullopt: omit
  std::string key;
  Reader read;
  Writer write;
  std::string alias = {};  // a second accepted spelling, never written
  std::string meaning = {};  // what the key sets, with its unit
  std::string allowed = {};  // its allowed values, as the error messages state them
};

// Every key, in the order to_toml writes them.
const std::vector<ConfigField>& config_fields();

// Every dotted key a table or --set may give, aliases included.
const std::vector<std::string>& known_keys();

// The keys of one [[outlets]] entry.
const std::vector<std::string>& outlet_keys();

// The tables keys live in: "system", "grains", "grains.small", ...
bool is_section(std::string_view name);

// The unknown-key error, with the nearest known key as a suggestion.
[[noreturn]] void fail_unknown(std::string_view shown, std::string_view key, const std::vector<std::string>& candidates,
                               std::string_view shown_prefix = "");

// A value described for an error message: "string \"x\"", "integer 3", "table", ...
std::string describe(const ConfigValue& v);

// Names of an enumeration's values, as the config writes them.
template <class E>
using Names = std::vector<std::pair<std::string, E>>;
extern const Names<Geometry> kGeometryNames;
extern const Names<Sides> kSidesNames;
extern const Names<Grooves> kGroovesNames;
extern const Names<OutletWall> kWallNames;
extern const Names<VtpFormat> kVtpFormatNames;

template <class E>
std::string list_names(const Names<E>& names) {
  std::string s;
  for (const auto& [name, value] : names) {
    s.append(s.empty() ? "\"" : ", \"");
    s.append(name);
    s.push_back('"');
  }
  return s;
}

template <class E>
std::string name_of(E value, const Names<E>& names) {
  for (const auto& [name, v] : names)
    if (v == value) return name;
  return "?";
}

template <class E>
E read_choice(const ConfigValue& n, std::string_view key, const Names<E>& names) {
  const auto* s = n.as_string();
  if (!s) config_fail("{} must be a string, one of {}, got {}", key, list_names(names), describe(n));
  for (const auto& [name, value] : names)
    if (name == *s) return value;
  config_fail("{} must be one of {}, got {}", key, list_names(names), toml_text(n));
}

// A two-number range [lo, hi], as feed.x and an outlet's z or x.
std::pair<double, double> read_pair(const ConfigValue& n, std::string_view key);
std::string pair_text(double lo, double hi);

}  // namespace granseg
