#pragma once
// Restart state: everything a run needs to continue bit for bit: the resolved config,
// the grains (forces included, since the first half kick after a restart uses them),
// the clock, the sizes of the CSV outputs, and named blocks of bytes that the run's
// parts (each observer, the feed) saved and restore themselves.
// Binary, versioned and checksummed; written atomically.
#include <cstdint>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "engine/state.hpp"

namespace granseg {

template <int D>
struct Checkpoint {
  std::string config_toml;
  State<D> state;
  std::vector<std::pair<std::string, std::uint64_t>> csv_bytes;  // file name -> size
  std::string start_time;
  std::vector<std::pair<std::string, std::string>> blocks;       // name -> saved bytes

  // The block called `name`, or nullptr.
  const std::string* block(std::string_view name) const {
    for (const auto& [n, b] : blocks)
      if (n == name) return &b;
    return nullptr;
  }
};

inline constexpr std::uint32_t kCheckpointVersion = 2;

template <int D>
std::string encode_checkpoint(const Checkpoint<D>& c);
// InputError (exit 2) naming `source` for a truncated, corrupt, foreign, older-format or
// wrong-dimension checkpoint.
template <int D>
Checkpoint<D> decode_checkpoint(std::string_view bytes, const std::string& source);

// The dimension stored in a checkpoint file, or InputError.
int checkpoint_dimension(std::string_view bytes, const std::string& source);

std::uint64_t fnv1a64(std::string_view bytes);

}  // namespace granseg
