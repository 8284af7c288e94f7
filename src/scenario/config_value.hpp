#pragma once
// A parsed config document as plain data: tables, arrays and scalars, independent of
// the TOML library that read it (scenario/toml_reader.cpp is the only code that knows
// it). The config and sweep parsers, and `--set`, work on this tree.
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace granseg {

class ConfigValue {
 public:
  enum class Kind { table, array, string, integer, floating, boolean, date_time };

  ConfigValue() = default;  // an empty table
  static ConfigValue table() { return ConfigValue(); }
  static ConfigValue array() { return ConfigValue(Kind::array); }
  static ConfigValue string(std::string s) { ConfigValue v(Kind::string); v.text_ = std::move(s); return v; }
  static ConfigValue integer(std::int64_t i) { ConfigValue v(Kind::integer); v.integer_ = i; return v; }
  static ConfigValue floating(double f) { ConfigValue v(Kind::floating); v.floating_ = f; return v; }
  static ConfigValue boolean(bool b) { ConfigValue v(Kind::boolean); v.boolean_ = b; return v; }
  // A date, time or date-time, kept as its TOML text.
  static ConfigValue date_time(std::string text) { ConfigValue v(Kind::date_time); v.text_ = std::move(text); return v; }

  Kind kind() const { return kind_; }
  bool is_table() const { return kind_ == Kind::table; }
  bool is_array() const { return kind_ == Kind::array; }
  bool is_string() const { return kind_ == Kind::string; }
  bool is_integer() const { return kind_ == Kind::integer; }
  bool is_floating() const { return kind_ == Kind::floating; }
  bool is_number() const { return is_integer() || is_floating(); }
  bool is_boolean() const { return kind_ == Kind::boolean; }

  // The scalar, or nullptr when the value is of another kind.
  const std::string* as_string() const { return is_string() ? &text_ : nullptr; }
  const std::int64_t* as_integer() const { return is_integer() ? &integer_ : nullptr; }
  const double* as_floating() const { return is_floating() ? &floating_ : nullptr; }
  const bool* as_boolean() const { return is_boolean() ? &boolean_ : nullptr; }
  const std::string& date_time_text() const { return text_; }

  // Tables: keys in ascending order.
  const std::vector<std::string>& keys() const { return keys_; }
  const std::vector<ConfigValue>& values() const { return values_; }
  std::size_t size() const { return is_table() ? keys_.size() : values_.size(); }
  bool empty() const { return size() == 0; }
  const ConfigValue* get(std::string_view key) const;
  ConfigValue* get(std::string_view key);
  bool contains(std::string_view key) const { return get(key) != nullptr; }
  // Inserts or replaces `key`; returns the stored value.
  ConfigValue& set(std::string_view key, ConfigValue value);
  void erase(std::string_view key);
  // The value at a dotted path of tables ("base.teeth"), or nullptr.
  const ConfigValue* find(std::string_view dotted) const;

  // Arrays.
  const std::vector<ConfigValue>& items() const { return values_; }
  std::vector<ConfigValue>& items() { return values_; }
  void push_back(ConfigValue v) { values_.push_back(std::move(v)); }

 private:
  explicit ConfigValue(Kind k) : kind_(k) {}
  std::size_t lower_bound(std::string_view key) const;

  Kind kind_ = Kind::table;
  std::string text_;
  std::int64_t integer_ = 0;
  double floating_ = 0;
  bool boolean_ = false;
  std::vector<std::string> keys_;   // tables
  std::vector<ConfigValue> values_;  // a table's values (beside keys_), or an array's items
};

// The value as TOML text, as it would appear after "key = " (strings quoted and escaped,
// floats in shortest round-trip form with a '.' or exponent, tables inline).
std::string toml_text(const ConfigValue& value);

// Shortest text that reads back as the same double, always with a '.' or exponent so
// TOML reads it as a float ("180.0", "0.005", "1e+20").
std::string format_toml_double(double v);

}  // namespace granseg
