#include "scenario/toml_reader.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <sstream>

#include <toml++/toml.h>  // Debian 12 ships toml++ v3 as toml.h only

#include "core/errors.hpp"

namespace granseg {
namespace {

ConfigValue convert(const toml::node& n) {
  if (const auto* s = n.as_string()) return ConfigValue::string(s->get());
  if (const auto* i = n.as_integer()) return ConfigValue::integer(i->get());
  if (const auto* f = n.as_floating_point()) return ConfigValue::floating(f->get());
  if (const auto* b = n.as_boolean()) return ConfigValue::boolean(b->get());
  if (const auto* a = n.as_array()) {
    ConfigValue out = ConfigValue::array();
    for (const auto& item : *a) out.push_back(convert(item));
    return out;
  }
  if (const auto* t = n.as_table()) {
    ConfigValue out = ConfigValue::table();
    for (auto&& [k, v] : *t) out.set(k.str(), convert(v));
    return out;
  }
  std::ostringstream os;  // dates and times
  if (const auto* d = n.as_date()) os << *d;
  if (const auto* tm = n.as_time()) os << *tm;
  if (const auto* dt = n.as_date_time()) os << *dt;
  return ConfigValue::date_time(os.str());
}

}  // namespace

ConfigValue parse_toml(std::string_view text, const std::string& source_name) {
  try {
    return convert(toml::parse(text, source_name));
  } catch (const toml::parse_error& e) {
    std::string what(e.description());
    std::replace(what.begin(), what.end(), '\n', ' ');
    throw InputError(fmt::format("{}:{}:{}: TOML syntax error: {}", source_name, e.source().begin.line,
                                 e.source().begin.column, what));
  }
}

std::optional<ConfigValue> parse_toml_value(std::string_view text) {
  try {
    toml::table t = toml::parse("v = " + std::string(text));
    if (toml::node* n = t.get("v"); n && t.size() == 1) return convert(*n);
  } catch (const toml::parse_error&) {
  }
  return std::nullopt;
}

}  // namespace granseg
