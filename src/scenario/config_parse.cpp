#include "scenario/config_parse.hpp"

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <fmt/format.h>

#include "core/errors.hpp"
#include "scenario/config_keys.hpp"
#include "scenario/config_validate.hpp"
#include "scenario/toml_reader.hpp"

namespace granseg {
namespace {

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

// Rejects every key the table holds that is not a config key (outlets: see read_outlets).
void check_keys(const ConfigValue& t, const std::string& prefix) {
  for (std::size_t k = 0; k < t.keys().size(); ++k) {
    const std::string& key = t.keys()[k];
    const ConfigValue& node = t.values()[k];
    const std::string name = prefix.empty() ? key : prefix + "." + key;
    if (key.find('.') != std::string::npos)
      config_fail("unknown key '\"{}\"' (a quoted key with dots; write it unquoted: {})", name, name);
    if (name == "outlets") continue;  // checked entry by entry in read_outlets
    if (is_section(name)) {
      if (!node.is_table()) config_fail("{} must be a table, got {}", name, describe(node));
      check_keys(node, name);
    } else if (node.is_table() && !node.empty() && !is_config_key(name)) {
      check_keys(node, name);  // an unknown table: name its first key in full ("sytem.width")
    } else if (!is_config_key(name)) {
      fail_unknown(name, name, known_keys());
    }
  }
}

void read_fields(const ConfigValue& t, Config& c) {
  for (const auto& f : config_fields()) {
    const ConfigValue* n = t.find(f.key);
    const ConfigValue* a = f.alias.empty() ? nullptr : t.find(f.alias);
    if (n && a) config_fail("{} and {} are the same key; give only one", f.alias, f.key);
    if (n) f.read(*n, f.key, c);
    if (a) f.read(*a, f.alias, c);
  }
}

// Defaults that follow other keys: a [feed] table switches the feed on, its grain sizes
// and mix default to [grains]; the grooves default to the geometry's.
void resolve_defaults(const ConfigValue& t, Config& c) {
  if (!t.find("base.grooves"))
    c.base.grooves = c.system.geometry == Geometry::cylinder ? Grooves::circular : Grooves::linear;
  c.feed.enabled = t.contains("feed");
  if (!c.feed.enabled) return;
  if (!t.find("feed.small.diameter")) c.feed.small = c.grains.small;
  if (!t.find("feed.large.diameter")) c.feed.large = c.grains.large;
  if (!t.find("feed.fraction")) c.feed.fraction = c.grains.fraction;
}

OutletConfig read_outlet(const ConfigValue& t, std::size_t index) {
  const std::string name = fmt::format("outlets[{}]", index);
  for (const auto& key : t.keys())
    if (std::find(outlet_keys().begin(), outlet_keys().end(), key) == outlet_keys().end())
      fail_unknown(name + "." + key, key, outlet_keys(), name + ".");
  const ConfigValue* wall = t.get("wall");
  if (!wall) config_fail("{}.wall is required (one of {})", name, list_names(kWallNames));
  OutletConfig o;
  o.wall = read_choice(*wall, name + ".wall", kWallNames);
  const bool floor = o.wall == OutletWall::floor;
  const std::string range_key = floor ? "x" : "z", other_key = floor ? "z" : "x";
  if (t.contains(other_key))
    config_fail("{}.{} does not apply to a {} outlet; give {}.{}", name, other_key, name_of(o.wall, kWallNames), name,
                range_key);
  const ConfigValue* range = t.get(range_key);
  if (!range) config_fail("{}.{} is required for a {} outlet", name, range_key, name_of(o.wall, kWallNames));
  std::tie(o.lo, o.hi) = read_pair(*range, name + "." + range_key);
  return o;
}

std::vector<OutletConfig> read_outlets(const ConfigValue& t) {
  const ConfigValue* n = t.get("outlets");
  if (!n) return {};
  if (!n->is_array()) config_fail("outlets must be an array of tables ([[outlets]]), got {}", describe(*n));
  std::vector<OutletConfig> out;
  for (std::size_t i = 0; i < n->items().size(); ++i) {
    const ConfigValue& entry = n->items()[i];
    if (!entry.is_table()) config_fail("outlets[{}] must be a table, got {}", i, describe(entry));
    out.push_back(read_outlet(entry, i));
  }
  return out;
}

Config build(const ConfigValue& t) {
  check_keys(t, "");
  Config c;
  read_fields(t, c);
  resolve_defaults(t, c);
  c.outlets = read_outlets(t);
  validate_config(c);
  return c;
}

// Stores a "--set" value under `leaf`: a TOML value when it reads as one, else the bare
// text as a string (so contact.law=linear needs no quotes).
void assign_set_value(ConfigValue& dst, const std::string& leaf, const std::string& value) {
  if (auto v = parse_toml_value(value)) dst.set(leaf, std::move(*v));
  else dst.set(leaf, ConfigValue::string(value));
}

void erase_path(ConfigValue& t, std::string_view dotted) {
  const auto [table, leaf] = split_last(dotted);
  ConfigValue* parent = &t;
  for (const auto& part : split(table, '.')) {
    if (table.empty()) break;
    parent = parent->get(part);
    if (!parent || !parent->is_table()) return;
  }
  parent->erase(leaf);
}

// Makes a relative [initial] file absolute, against `base` or (empty) the working
// directory, so the written config.toml names the same file from wherever it is read.
void resolve_initial_file(ConfigValue& t, const std::filesystem::path& base) {
  ConfigValue* init = t.get("initial");
  ConfigValue* file_node = init && init->is_table() ? init->get("file") : nullptr;
  if (!file_node || !file_node->as_string() || file_node->as_string()->empty()) return;
  const std::filesystem::path file(*file_node->as_string());
  if (file.is_absolute()) return;
  std::error_code ec;
  const auto full = base.empty() ? std::filesystem::absolute(file, ec) : base / file;
  if (!ec) *file_node = ConfigValue::string(full.lexically_normal().string());
}

// outlets.N.KEY sets KEY of the N-th [[outlets]] entry (N = their count adds one), so that
// a sweep can move an outlet.
void apply_outlet_set(ConfigValue& t, const std::string& key_eq_value, const std::vector<std::string>& parts,
                      const std::string& value) {
  ConfigValue* n = t.get("outlets");
  if (!n) n = &t.set("outlets", ConfigValue::array());
  if (!n->is_array()) throw InputError(fmt::format("--set '{}': outlets is not an array of tables", key_eq_value));
  auto& list = n->items();
  const std::size_t index = parts[1].size() > 6 ? std::size_t(-1) : std::stoul(parts[1]);
  if (index > list.size())
    throw InputError(fmt::format("--set '{}': there are {} outlets; N in outlets.N.{} is 0 ... {}", key_eq_value,
                                 list.size(), parts[2], list.size()));
  if (index == list.size()) list.push_back(ConfigValue::table());
  ConfigValue& entry = list[index];
  if (!entry.is_table()) throw InputError(fmt::format("--set '{}': outlets[{}] is not a table", key_eq_value, index));
  assign_set_value(entry, parts[2], value);
}

}  // namespace

Config parse_config_string(std::string_view text, const std::vector<std::string>& sets,
                           const std::string& source_name) {
  ConfigValue t = parse_toml(text, source_name);
  for (const auto& s : sets) apply_set(t, s);
  resolve_initial_file(t, {});
  return build(t);
}

Config parse_config_file(const std::string& path, const std::vector<std::string>& sets) {
  ConfigValue t = parse_toml(read_input_file(path, "config file"), path);
  std::error_code ec;
  resolve_initial_file(t, std::filesystem::absolute(path, ec).parent_path());  // beside the config
  for (const auto& s : sets) apply_set(t, s);
  resolve_initial_file(t, {});  // a --set one: from the working directory
  return build(t);
}

Config default_config() { return parse_config_string(""); }

void apply_set(ConfigValue& table, const std::string& key_eq_value) {
  const auto eq = key_eq_value.find('=');
  const std::string key = trim(std::string_view(key_eq_value).substr(0, eq));
  if (eq == std::string::npos || key.empty())
    throw InputError(fmt::format("--set '{}': expected KEY=VALUE, e.g. base.teeth=40", key_eq_value));
  const auto parts = split(key, '.');
  if (std::any_of(parts.begin(), parts.end(), [](const std::string& p) { return p.empty(); }))
    throw InputError(fmt::format("--set '{}': '{}' is not a dotted key", key_eq_value, key));
  const std::string value = trim(std::string_view(key_eq_value).substr(eq + 1));
  if (parts.size() == 3 && parts[0] == "outlets" &&
      std::all_of(parts[1].begin(), parts[1].end(), [](char ch) { return ch >= '0' && ch <= '9'; })) {
    apply_outlet_set(table, key_eq_value, parts, value);
    return;
  }
  ConfigValue* cur = &table;
  for (std::size_t i = 0; i + 1 < parts.size(); ++i) {
    ConfigValue* n = cur->get(parts[i]);
    if (!n) n = &cur->set(parts[i], ConfigValue::table());
    if (!n->is_table()) {
      check_config_key(key);
      throw InputError(fmt::format("--set '{}': '{}' is not a table of keys", key_eq_value, parts[i]));
    }
    cur = n;
  }
  assign_set_value(*cur, parts.back(), value);
  // A --set replaces the key under either of its spellings.
  for (const auto& f : config_fields()) {
    if (f.alias.empty()) continue;
    if (key == f.alias) erase_path(table, f.key);
    if (key == f.key) erase_path(table, f.alias);
  }
}

std::string to_toml(const Config& config) {
  std::string out = "# granseg config, fully resolved (every key, defaults included)\n";
  std::string table;
  for (const auto& f : config_fields()) {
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
    out += fmt::format("\n[[outlets]]\nwall = \"{}\"\n{} = {}\n", name_of(o.wall, kWallNames), floor ? "x" : "z",
                       pair_text(o.lo, o.hi));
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

std::vector<ConfigKeyInfo> config_key_table() {
  const Config defaults = default_config();
  const Config with_feed = parse_config_string("[feed]\n");  // [feed]'s keys are written only with a feed
  std::vector<ConfigKeyInfo> rows;
  for (const auto& f : config_fields())
    rows.push_back({f.key, f.meaning, f.allowed, f.write(defaults).value_or(f.write(with_feed).value_or(""))});
  return rows;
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
