#include "scenario/sweep_parse.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>

#include <fmt/format.h>

#include "core/errors.hpp"
#include "scenario/config_parse.hpp"
#include "scenario/toml_reader.hpp"

namespace granseg {
namespace {

constexpr double kStepTolerance = 1e-6;     // in steps: 1.1 + 4 * 0.1 still counts as 1.5
constexpr std::size_t kMaxPoints = 1000000;  // a grid this large is a typo, not a plan

template <class... Args>
[[noreturn]] void fail(fmt::format_string<Args...> f, Args&&... args) {
  throw InputError("sweep: " + fmt::format(f, std::forward<Args>(args)...));
}

// The config parser's unknown-key error, relabelled with the sweep section it came from.
void check_key(const std::string& key, std::string_view section) {
  try {
    check_config_key(key);
  } catch (const InputError& e) {
    std::string_view msg = e.what();
    if (msg.starts_with("config: ")) msg.remove_prefix(8);
    fail("[{}] {}", section, msg);
  }
}

std::string join_key(const std::string& prefix, std::string_view key) {
  return prefix.empty() ? std::string(key) : prefix + "." + std::string(key);
}

double number(const ConfigValue& n, const std::string& what) {
  if (const auto* i = n.as_integer()) return static_cast<double>(*i);
  if (const auto* f = n.as_floating(); f && std::isfinite(*f)) return *f;
  fail("{} must be a number, got {}", what, toml_text(n));
}

bool is_range_table(const ConfigValue& t) { return t.contains("from") || t.contains("to") || t.contains("step"); }

// Range values as --set text: integers when from, to and step all are, else floats
// rounded to 12 digits so 1.1 + 2 * 0.1 reads "1.3", not "1.3000000000000003".
std::vector<std::string> range_axis(const ConfigValue& t, const std::string& key) {
  for (const auto& k : t.keys())
    if (k != "from" && k != "to" && k != "step")
      fail("[axes] {}: unknown range key '{}' (expected from, to, step)", key, k);
  for (const char* part : {"from", "to", "step"})
    if (!t.contains(part)) fail("[axes] {}: a range needs from, to and step; '{}' is missing", key, part);
  const double from = number(*t.get("from"), "[axes] " + key + ".from");
  const double to = number(*t.get("to"), "[axes] " + key + ".to");
  const double step = number(*t.get("step"), "[axes] " + key + ".step");
  const bool integral = t.get("from")->is_integer() && t.get("to")->is_integer() && t.get("step")->is_integer();
  std::vector<std::string> out;
  for (const double v : range_values(from, to, step, key)) {
    if (integral) {
      out.push_back(fmt::format("{}", std::llround(v)));
    } else {
      std::string s = fmt::format("{:.12g}", v);
      if (s.find_first_of(".e") == std::string::npos) s += ".0";
      out.push_back(s);
    }
  }
  return out;
}

std::vector<std::string> list_axis(const ConfigValue& a, const std::string& key) {
  if (a.items().empty()) fail("[axes] {} is an empty list", key);
  std::vector<std::string> out;
  for (const auto& v : a.items()) out.push_back(toml_text(v));
  return out;
}

// [set]: quoted dotted keys, or nested tables when the keys were written unquoted.
void read_sets(const ConfigValue& t, const std::string& prefix, std::vector<std::string>& out) {
  for (std::size_t i = 0; i < t.keys().size(); ++i) {
    const ConfigValue& v = t.values()[i];
    const std::string key = join_key(prefix, t.keys()[i]);
    if (v.is_table() && !is_config_key(key)) {
      read_sets(v, key, out);
      continue;
    }
    check_key(key, "set");
    out.push_back(key + "=" + toml_text(v));
  }
}

using Axes = std::vector<std::pair<std::string, std::vector<std::string>>>;

void read_axes(const ConfigValue& t, const std::string& prefix, Axes& out) {
  for (std::size_t i = 0; i < t.keys().size(); ++i) {
    const ConfigValue& v = t.values()[i];
    const std::string key = join_key(prefix, t.keys()[i]);
    if (v.is_table() && !is_range_table(v) && !is_config_key(key)) {
      read_axes(v, key, out);
      continue;
    }
    check_key(key, "axes");
    if (std::any_of(out.begin(), out.end(), [&](const auto& axis) { return axis.first == key; }))
      fail("[axes] {} is given twice", key);
    if (v.is_array())
      out.emplace_back(key, list_axis(v, key));
    else if (v.is_table())
      out.emplace_back(key, range_axis(v, key));
    else
      fail("[axes] {} must be a list or {{from, to, step}}, got {}", key, toml_text(v));
  }
}

int read_runs(const ConfigValue* n) {
  if (!n) return 1;
  const auto* i = n->as_integer();
  if (!i || *i < 1 || *i > 1000000) fail("runs must be an integer in [1, 1000000], got {}", toml_text(*n));
  return static_cast<int>(*i);
}

std::string read_config_path(const ConfigValue* n, const std::string& base_dir) {
  if (!n) return {};
  const auto* s = n->as_string();
  if (!s || s->empty()) fail("config must be a file name, got {}", toml_text(*n));
  const std::filesystem::path p(*s);
  if (p.is_absolute() || base_dir.empty()) return p.string();
  return (std::filesystem::path(base_dir) / p).lexically_normal().string();
}

const ConfigValue* section(const ConfigValue& t, std::string_view name) {
  const ConfigValue* n = t.get(name);
  if (n && !n->is_table()) fail("{} must be a table, got {}", name, toml_text(*n));
  return n;
}

}  // namespace

std::vector<double> range_values(double from, double to, double step, std::string_view key) {
  if (step == 0.0) fail("[axes] {}: step must not be 0", key);
  const double steps = (to - from) / step;
  if (steps < -kStepTolerance)
    fail("[axes] {}: step {} never reaches 'to' = {} from 'from' = {}", key, step, to, from);
  const double n = std::floor(std::max(steps, 0.0) + kStepTolerance) + 1.0;
  if (n > static_cast<double>(kMaxPoints)) fail("[axes] {}: {:.3g} values is too many", key, n);
  std::vector<double> out;
  for (std::size_t i = 0; i < static_cast<std::size_t>(n); ++i)
    out.push_back(from + static_cast<double>(i) * step);
  return out;
}

SweepSpec parse_sweep_string(std::string_view text, const std::string& base_dir,
                             const std::string& source_name) {
  const ConfigValue t = parse_toml(text, source_name);
  for (const auto& k : t.keys())
    if (k != "runs" && k != "config" && k != "set" && k != "axes")
      fail("unknown key '{}' (expected runs, config, [set], [axes])", k);
  SweepSpec spec;
  spec.runs = read_runs(t.get("runs"));
  spec.config_path = read_config_path(t.get("config"), base_dir);
  if (const auto* s = section(t, "set")) read_sets(*s, "", spec.sets);
  if (const auto* a = section(t, "axes")) read_axes(*a, "", spec.axes);
  if (sweep_point_count(spec) > kMaxPoints) fail("the grid has more than {} points", kMaxPoints);
  return spec;
}

SweepSpec parse_sweep_file(const std::string& path) {
  const std::string dir = std::filesystem::path(path).parent_path().string();
  return parse_sweep_string(read_input_file(path, "sweep file"), dir, path);
}

std::size_t sweep_point_count(const SweepSpec& spec) {
  std::size_t n = 1;
  for (const auto& [key, values] : spec.axes) {
    n *= values.size();
    if (n > kMaxPoints) return n;  // stop before the product can overflow
  }
  return n;
}

std::vector<std::vector<std::string>> sweep_points(const SweepSpec& spec) {
  const std::size_t count = sweep_point_count(spec);
  std::vector<std::vector<std::string>> points;
  points.reserve(count);
  for (std::size_t p = 0; p < count; ++p) {
    std::vector<std::string> sets = spec.sets;
    std::size_t rest = p, stride = count;
    for (const auto& [key, values] : spec.axes) {  // mixed radix, first axis most significant
      stride /= values.size();
      sets.push_back(key + "=" + values[rest / stride]);
      rest %= stride;
    }
    points.push_back(std::move(sets));
  }
  return points;
}

}  // namespace granseg
