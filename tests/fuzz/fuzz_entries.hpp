#pragma once
// The fuzz targets' entry points, shared by the libFuzzer binaries (tests/fuzz/*.cpp,
// built by tests/fuzz/run.sh) and the GoogleTest that replays every kept input
// (tests/test_fuzz_regressions.cpp). Each takes arbitrary bytes and either returns or
// throws FuzzFailure / any exception other than the documented InputError: those are
// the findings (libFuzzer reports an uncaught exception as a crash).
#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "io/checkpoint.hpp"
#include "core/errors.hpp"
#include "io/xyz.hpp"
#include "scenario/config_parse.hpp"

namespace granseg::fuzz {

// A property the input broke (a round trip that does not come back, ...).
struct FuzzFailure : std::logic_error {
  using std::logic_error::logic_error;
};

inline void require(bool ok, const char* what) {
  if (!ok) throw FuzzFailure(what);
}

// --- config: TOML text, then --set overrides, separated by NUL bytes ---
inline int config(const std::uint8_t* data, std::size_t size) {
  const std::string_view all(reinterpret_cast<const char*>(data), size);
  const auto nul = all.find('\0');
  const std::string_view text = all.substr(0, nul);
  std::vector<std::string> sets;
  if (nul != std::string_view::npos) {
    std::string_view rest = all.substr(nul + 1);
    while (!rest.empty() && sets.size() < 8) {
      const auto end = rest.find('\0');
      sets.emplace_back(rest.substr(0, end));
      rest = end == std::string_view::npos ? std::string_view{} : rest.substr(end + 1);
    }
  }
  Config c;
  try {
    c = parse_config_string(text, sets, "<fuzz>");
  } catch (const InputError&) {
    return 0;
  }
  // A valid config writes out to TOML that reads back as the same config.
  const std::string toml = to_toml(c);
  Config back;
  try {
    back = parse_config_string(toml, {}, "<fuzz:to_toml>");
  } catch (const InputError& e) {
    throw FuzzFailure(std::string("to_toml output does not parse: ") + e.what());
  }
  require(back == c, "to_toml does not round-trip the config");
  require(to_toml(back) == toml, "to_toml is not stable");
  return 0;
}

// --- XYZ reader: the bytes as a file, read as 2D and as 3D ---
inline const std::filesystem::path& xyz_scratch() {
  static const std::filesystem::path p = [] {
    const char* dir = std::getenv("TMPDIR");
    return std::filesystem::path(dir && *dir ? dir : "/tmp") /
           ("granseg-fuzz-" + std::to_string(::getpid()) + ".xyz");
  }();
  return p;
}

template <int D>
void xyz_one(const std::filesystem::path& file) {
  State<D> s;
  try {
    s = read_xyz<D>(file, 1.0);
  } catch (const InputError&) {
    return;
  }
  require(s.pos.size() == s.id.size() && s.vel.size() == s.id.size() && s.diameter.size() == s.id.size() &&
              s.species.size() == s.id.size() && s.spin.size() == s.id.size(),
          "read_xyz: arrays of different lengths");
  for (std::size_t i = 0; i < s.size(); ++i) {
    require(s.diameter[i] > 0 && std::isfinite(s.diameter[i]), "read_xyz: a diameter is not positive");
    require(s.species[i] == Species::small || s.species[i] == Species::large, "read_xyz: bad species");
    require(s.id[i] < s.next_id || s.id[i] == UINT64_MAX, "read_xyz: next_id not above an id");
  }
  // What format_xyz writes reads back as the same grains.
  const std::string text = format_xyz<D>(s, 0.0, 0.0, 10.0, 10.0, 10.0, false, false);
  const auto again = file.string() + ".again";
  {
    std::FILE* f = std::fopen(again.c_str(), "wb");
    require(f != nullptr, "cannot write scratch file");
    std::fwrite(text.data(), 1, text.size(), f);
    std::fclose(f);
  }
  State<D> t;
  try {
    t = read_xyz<D>(again, 1.0);
  } catch (const InputError& e) {
    std::remove(again.c_str());
    throw FuzzFailure(std::string("format_xyz output does not read back: ") + e.what());
  }
  std::remove(again.c_str());
  require(t.size() == s.size(), "xyz round trip: grain count");
  for (std::size_t i = 0; i < s.size(); ++i) {
    require(t.pos[i] == s.pos[i] && t.vel[i] == s.vel[i], "xyz round trip: position or velocity");
    require(t.diameter[i] == s.diameter[i] && t.species[i] == s.species[i] && t.id[i] == s.id[i],
            "xyz round trip: diameter, species or id");
  }
}

inline int xyz_file(const std::filesystem::path& file) {
  xyz_one<2>(file);
  xyz_one<3>(file);
  return 0;
}

inline int xyz(const std::uint8_t* data, std::size_t size) {
  const auto& file = xyz_scratch();
  std::FILE* f = std::fopen(file.c_str(), "wb");
  require(f != nullptr, "cannot write scratch file");
  if (size > 0) std::fwrite(data, 1, size, f);
  std::fclose(f);
  const int r = xyz_file(file);
  std::remove(file.c_str());
  return r;
}

// --- checkpoint decoder ---
template <int D>
void checkpoint_one(std::string_view bytes) {
  Checkpoint<D> c;
  try {
    c = decode_checkpoint<D>(bytes, "<fuzz>");
  } catch (const InputError&) {
    return;
  }
  const auto n = c.state.size();
  require(c.state.vel.size() == n && c.state.force.size() == n && c.state.spin.size() == n &&
              c.state.torque.size() == n && c.state.diameter.size() == n && c.state.inv_mass.size() == n &&
              c.state.inv_inertia.size() == n && c.state.species.size() == n && c.state.id.size() == n,
          "decode_checkpoint: arrays of different lengths");
  // Encoding what was decoded gives a file that decodes to the same encoding.
  const std::string again = encode_checkpoint(c);
  require(checkpoint_dimension(again, "<fuzz:again>") == D, "re-encoded dimension");
  require(encode_checkpoint(decode_checkpoint<D>(again, "<fuzz:again>")) == again, "checkpoint round trip");
}

inline int checkpoint(const std::uint8_t* data, std::size_t size) {
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  int dim = 0;
  try {
    dim = checkpoint_dimension(bytes, "<fuzz>");
  } catch (const InputError&) {
  }
  require(dim == 0 || dim == 2 || dim == 3, "checkpoint_dimension out of range");
  // Both decoders on every input: the wrong dimension must be an InputError too.
  checkpoint_one<2>(bytes);
  checkpoint_one<3>(bytes);
  return 0;
}

// A valid header (magic, version, dimension, size, FNV-1a checksum) around `payload`,
// so the fuzzer's mutations reach the decoder's inner parsing.
inline std::string with_header(int dim, std::string_view payload) {
  std::string out("GRSGCKPT", 8);
  const std::uint32_t version = kCheckpointVersion, d = static_cast<std::uint32_t>(dim);
  const std::uint64_t n = payload.size(), sum = fnv1a64(payload);
  out.append(reinterpret_cast<const char*>(&version), 4);
  out.append(reinterpret_cast<const char*>(&d), 4);
  out.append(reinterpret_cast<const char*>(&n), 8);
  out.append(reinterpret_cast<const char*>(&sum), 8);
  out.append(payload);
  return out;
}

// Input: one byte choosing the dimension (even: 2, odd: 3), then the payload.
inline int checkpoint_payload(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::string_view payload(reinterpret_cast<const char*>(data) + 1, size - 1);
  const std::string bytes = with_header(data[0] % 2 ? 3 : 2, payload);
  return checkpoint(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size());
}

}  // namespace granseg::fuzz
