#pragma once
// Restart state: everything a run needs to continue bit for bit: the resolved config,
// the grains (forces included, since the first half kick after a restart uses them),
// the clock, the observers' running sums and the sizes of the CSV outputs.
// Binary, versioned and checksummed; written atomically.
#include <cstdint>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "engine/state.hpp"
#include "measure/observers.hpp"

namespace granseg {

template <int D>
struct Checkpoint {
  std::string config_toml;
  State<D> state;
  ProfileAccumulator profile;
  FlowAccumulator flow;
  std::vector<std::pair<std::string, std::uint64_t>> csv_bytes;  // file name -> size
  std::string start_time;
  std::vector<std::pair<std::string, double>> counters;          // named running totals
};

inline constexpr std::uint32_t kCheckpointVersion = 1;

template <int D>
std::string encode_checkpoint(const Checkpoint<D>& c);
// InputError (exit 2) naming `source` for a truncated, corrupt, foreign or
// wrong-dimension checkpoint.
template <int D>
Checkpoint<D> decode_checkpoint(std::string_view bytes, const std::string& source);

// The dimension stored in a checkpoint file, or InputError.
int checkpoint_dimension(std::string_view bytes, const std::string& source);

std::uint64_t fnv1a64(std::string_view bytes);

}  // namespace granseg
