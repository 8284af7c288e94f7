#pragma once
// TOML text into a ConfigValue tree. The only place that uses the TOML library.
#include <optional>
#include <string>
#include <string_view>

#include "scenario/config_value.hpp"

namespace granseg {

// A whole document; a syntax error is an InputError "SOURCE:LINE:COLUMN: TOML syntax
// error: what".
ConfigValue parse_toml(std::string_view text, const std::string& source_name);

// One value written as TOML ("40", "[80, 100]", "\"linear\""), or nothing when the text
// is not a single TOML value.
std::optional<ConfigValue> parse_toml_value(std::string_view text);

}  // namespace granseg
