#include "io/checkpoint.hpp"

#include <fmt/format.h>

#include <cstring>

#include "core/bytes.hpp"
#include "core/errors.hpp"

namespace granseg {
namespace {

constexpr char kMagic[8] = {'G', 'R', 'S', 'G', 'C', 'K', 'P', 'T'};
constexpr std::size_t kHeader = 8 + 4 + 4 + 8 + 8;  // magic, version, dimension, size, checksum

void check_header(std::string_view b, const std::string& src, std::uint32_t& dim) {
  auto fail = [&](const std::string& why) { throw InputError(fmt::format("checkpoint {}: {}", src, why)); };
  if (b.size() < kHeader || std::memcmp(b.data(), kMagic, 8) != 0) fail("not a granseg checkpoint");
  std::uint32_t version;
  std::uint64_t size, sum;
  std::memcpy(&version, b.data() + 8, 4);
  std::memcpy(&dim, b.data() + 12, 4);
  std::memcpy(&size, b.data() + 16, 8);
  std::memcpy(&sum, b.data() + 24, 8);
  if (version != kCheckpointVersion)
    fail(fmt::format("format version {} is not the supported version {}{}", version, kCheckpointVersion,
                     version < kCheckpointVersion ? " (written by an older granseg: finish the run with that version)"
                                                  : ""));
  if (dim != 2 && dim != 3) fail("corrupt header");
  if (size != b.size() - kHeader) fail("truncated (size does not match its header)");
  if (fnv1a64(b.substr(kHeader)) != sum) fail("checksum mismatch (corrupt file)");
}

}  // namespace

std::uint64_t fnv1a64(std::string_view bytes) {
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char c : bytes) {
    h ^= c;
    h *= 1099511628211ull;
  }
  return h;
}

int checkpoint_dimension(std::string_view bytes, const std::string& source) {
  std::uint32_t dim = 0;
  check_header(bytes, source, dim);
  return static_cast<int>(dim);
}

template <int D>
std::string encode_checkpoint(const Checkpoint<D>& c) {
  ByteWriter w;
  w.put_str(c.config_toml);
  const State<D>& s = c.state;
  w.put(s.time);
  w.put(s.step);
  w.put(s.next_id);
  w.put<std::uint64_t>(s.size());
  w.put_vec(s.pos);
  w.put_vec(s.vel);
  w.put_vec(s.force);
  w.put_vec(s.spin);
  w.put_vec(s.torque);
  w.put_vec(s.diameter);
  w.put_vec(s.inv_mass);
  w.put_vec(s.inv_inertia);
  w.put_vec(s.species);
  w.put_vec(s.id);
  w.put<std::uint64_t>(c.csv_bytes.size());
  for (const auto& [name, bytes] : c.csv_bytes) {
    w.put_str(name);
    w.put(bytes);
  }
  w.put_str(c.start_time);
  w.put<std::uint64_t>(c.blocks.size());
  for (const auto& [name, bytes] : c.blocks) {
    w.put_str(name);
    w.put_str(bytes);
  }
  const std::string payload = w.take();
  std::string out(kMagic, 8);
  const std::uint32_t version = kCheckpointVersion, dim = D;
  const std::uint64_t size = payload.size(), sum = fnv1a64(payload);
  out.append(reinterpret_cast<const char*>(&version), 4);
  out.append(reinterpret_cast<const char*>(&dim), 4);
  out.append(reinterpret_cast<const char*>(&size), 8);
  out.append(reinterpret_cast<const char*>(&sum), 8);
  out += payload;
  return out;
}

template <int D>
Checkpoint<D> decode_checkpoint(std::string_view bytes, const std::string& source) {
  std::uint32_t dim = 0;
  check_header(bytes, source, dim);
  ByteReader r(bytes.substr(kHeader), "checkpoint " + source);
  if (dim != D) r.fail(fmt::format("holds a {}D run, expected {}D", dim, D));
  Checkpoint<D> c;
  c.config_toml = r.get_str();
  State<D>& s = c.state;
  s.time = r.get<double>();
  s.step = r.get<std::int64_t>();
  s.next_id = r.get<std::uint64_t>();
  const auto n = r.get<std::uint64_t>();
  s.pos = r.get_vec<Vec<D>>(n);
  s.vel = r.get_vec<Vec<D>>(n);
  s.force = r.get_vec<Vec<D>>(n);
  s.spin = r.get_vec<Spin<D>>(n);
  s.torque = r.get_vec<Spin<D>>(n);
  s.diameter = r.get_vec<double>(n);
  s.inv_mass = r.get_vec<double>(n);
  s.inv_inertia = r.get_vec<double>(n);
  s.species = r.get_vec<Species>(n);
  s.id = r.get_vec<std::uint64_t>(n);
  const auto ncsv = r.get<std::uint64_t>();
  for (std::uint64_t k = 0; k < ncsv; ++k) {
    std::string name = r.get_str();
    c.csv_bytes.emplace_back(std::move(name), r.get<std::uint64_t>());
  }
  c.start_time = r.get_str();
  const auto nblocks = r.get<std::uint64_t>();
  for (std::uint64_t k = 0; k < nblocks; ++k) {
    std::string name = r.get_str();
    c.blocks.emplace_back(std::move(name), r.get_str());
  }
  if (!r.done()) r.fail("trailing bytes after the state");
  for (auto sp : s.species)
    if (sp != Species::small && sp != Species::large) r.fail("invalid species value");
  return c;
}

template std::string encode_checkpoint<2>(const Checkpoint<2>&);
template std::string encode_checkpoint<3>(const Checkpoint<3>&);
template Checkpoint<2> decode_checkpoint<2>(std::string_view, const std::string&);
template Checkpoint<3> decode_checkpoint<3>(std::string_view, const std::string&);

}  // namespace granseg
