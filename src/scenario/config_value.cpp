#include "scenario/config_value.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>

namespace granseg {

std::size_t ConfigValue::lower_bound(std::string_view key) const {
  return static_cast<std::size_t>(std::lower_bound(keys_.begin(), keys_.end(), key) - keys_.begin());
}

const ConfigValue* ConfigValue::get(std::string_view key) const {
  if (!is_table()) return nullptr;
  const std::size_t k = lower_bound(key);
  return k < keys_.size() && keys_[k] == key ? &values_[k] : nullptr;
}

ConfigValue* ConfigValue::get(std::string_view key) {
  return const_cast<ConfigValue*>(static_cast<const ConfigValue&>(*this).get(key));
}

ConfigValue& ConfigValue::set(std::string_view key, ConfigValue value) {
  const std::size_t k = lower_bound(key);
  if (k < keys_.size() && keys_[k] == key) return values_[k] = std::move(value);
  keys_.insert(keys_.begin() + static_cast<std::ptrdiff_t>(k), std::string(key));
  return *values_.insert(values_.begin() + static_cast<std::ptrdiff_t>(k), std::move(value));
}

void ConfigValue::erase(std::string_view key) {
  const std::size_t k = lower_bound(key);
  if (k >= keys_.size() || keys_[k] != key) return;
  keys_.erase(keys_.begin() + static_cast<std::ptrdiff_t>(k));
  values_.erase(values_.begin() + static_cast<std::ptrdiff_t>(k));
}

const ConfigValue* ConfigValue::find(std::string_view dotted) const {
  const ConfigValue* cur = this;
  while (true) {
    const auto dot = dotted.find('.');
    const ConfigValue* next = cur->get(dotted.substr(0, dot));
    if (dot == std::string_view::npos || next == nullptr) return next;
    if (!next->is_table()) return nullptr;
    cur = next;
    dotted.remove_prefix(dot + 1);
  }
}

namespace {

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

std::string format_toml_double(double v) {
  std::string s = fmt::format("{}", v);  // shortest text that reads back exactly
  if (s.find_first_of(".eEn") == std::string::npos) s += ".0";  // 'n': inf, nan
  return s;
}

std::string toml_text(const ConfigValue& v) {
  switch (v.kind()) {
    case ConfigValue::Kind::string: {
      std::string out;
      quote_into(out, *v.as_string());
      return out;
    }
    case ConfigValue::Kind::integer: return fmt::format("{}", *v.as_integer());
    case ConfigValue::Kind::floating: return format_toml_double(*v.as_floating());
    case ConfigValue::Kind::boolean: return *v.as_boolean() ? "true" : "false";
    case ConfigValue::Kind::date_time: return v.date_time_text();
    case ConfigValue::Kind::array: {
      std::string out = "[";
      for (std::size_t i = 0; i < v.items().size(); ++i) out += (i ? ", " : "") + toml_text(v.items()[i]);
      return out + "]";
    }
    case ConfigValue::Kind::table: break;
  }
  std::string out = "{";
  for (std::size_t i = 0; i < v.keys().size(); ++i)
    out += (out.size() > 1 ? ", " : " ") + key_text(v.keys()[i]) + " = " + toml_text(v.values()[i]);
  return out + " }";
}

}  // namespace granseg
