#pragma once
// A row of a CSV output as the observers produce it: numbers (written in shortest
// round-trip form), grain ids, and words.
#include <cstdint>
#include <string>
#include <variant>
#include <vector>

namespace granseg {

using Cell = std::variant<double, std::uint64_t, std::string>;
using Row = std::vector<Cell>;

}  // namespace granseg
