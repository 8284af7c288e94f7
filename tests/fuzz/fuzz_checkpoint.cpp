// libFuzzer target: see fuzz_entries.hpp and run.sh.
#include "fuzz_entries.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return granseg::fuzz::checkpoint(data, size);
}
