#pragma once
// Helpers the neighbour lists share.
#include <algorithm>
#include <cstdint>

namespace granseg {

// Sorts a list row. Rows hold a few entries, for which an insertion sort inline beats a
// call to std::sort (the same result: the entries are distinct).
inline void sort_row(std::uint32_t* first, std::uint32_t* last) {
  if (last - first > 32) {
    std::sort(first, last);
    return;
  }
  for (std::uint32_t* p = first + (first != last); p < last; ++p) {
    const std::uint32_t x = *p;
    std::uint32_t* q = p;
    for (; q > first && q[-1] > x; --q) *q = q[-1];
    *q = x;
  }
}

}  // namespace granseg
