#pragma once
// The checks of a parsed config that involve several keys; InputError naming them.
#include "scenario/config.hpp"

namespace granseg {

void validate_config(const Config& config);

}  // namespace granseg
