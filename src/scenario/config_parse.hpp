#pragma once
// Reading, checking and writing the TOML run configuration. Every failure is an
// InputError whose one-line message names the key, e.g.
//   config: unknown key 'base.teth' (did you mean 'base.teeth'?)
//   config: base.teeth must be an integer, got string "x"
//   config: grains.large.fraction must be in [0, 1], got 1.5
#include <string>
#include <string_view>
#include <vector>

#include "scenario/config.hpp"
#include "scenario/config_value.hpp"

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
// to a parsed document. The value is read as a TOML value, or as a bare string when it
// is not one. Keys are checked later, by the parse, like any other key.
void apply_set(ConfigValue& document, const std::string& key_eq_value);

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

// One row per config key, in config.toml's order: the dotted key, what it sets, its
// allowed values and its default as config.toml writes it ([feed]'s: with a [feed]
// table; empty for a key unset by default, feed.z).
struct ConfigKeyInfo {
  std::string key, meaning, allowed, default_value;
};
std::vector<ConfigKeyInfo> config_key_table();

// Reads a whole text file; failure is an InputError "cannot read WHAT 'path': reason".
std::string read_input_file(const std::string& path, std::string_view what);

}  // namespace granseg
