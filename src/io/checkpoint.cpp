#include "io/checkpoint.hpp"

#include <fmt/format.h>

#include <cstring>
#include <type_traits>

#include "core/errors.hpp"

namespace granseg {
namespace {

constexpr char kMagic[8] = {'G', 'R', 'S', 'G', 'C', 'K', 'P', 'T'};
constexpr std::size_t kHeader = 8 + 4 + 4 + 8 + 8;  // magic, version, dimension, size, checksum

class Writer {
 public:
  template <class T>
  void put(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    out.append(reinterpret_cast<const char*>(&v), sizeof(T));
  }
  template <class T>
  void put_vec(const std::vector<T>& v) {
    put<std::uint64_t>(v.size());
    out.append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T));
  }
  void put_str(const std::string& s) {
    put<std::uint64_t>(s.size());
    out += s;
  }
  std::string out;
};

class Reader {
 public:
  Reader(std::string_view b, const std::string& src) : bytes(b), source(src) {}
  template <class T>
  T get() {
    T v;
    need(sizeof(T));
    std::memcpy(&v, bytes.data() + pos, sizeof(T));
    pos += sizeof(T);
    return v;
  }
  template <class T>
  std::vector<T> get_vec(std::uint64_t expect = UINT64_MAX) {
    const auto n = get<std::uint64_t>();
    if (expect != UINT64_MAX && n != expect) fail("array length does not match the grain count");
    if (n > (bytes.size() - pos) / sizeof(T)) fail("truncated");
    std::vector<T> v(n);
    if (n > 0) std::memcpy(v.data(), bytes.data() + pos, n * sizeof(T));  // an empty v's data() may be null
    pos += n * sizeof(T);
    return v;
  }
  std::string get_str() {
    const auto n = get<std::uint64_t>();
    need(n);
    std::string s(bytes.substr(pos, n));
    pos += n;
    return s;
  }
  bool done() const { return pos == bytes.size(); }
  [[noreturn]] void fail(const std::string& why) const {
    throw InputError(fmt::format("checkpoint {}: {}", source, why));
  }

 private:
  void need(std::uint64_t n) const {
    if (n > bytes.size() - pos) fail("truncated");
  }
  std::string_view bytes;
  std::size_t pos = 0;
  const std::string& source;
};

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
    fail(fmt::format("format version {} is not the supported version {}", version, kCheckpointVersion));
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
  Writer w;
  w.put_str(c.config_toml);
  const State<D>& s = c.state;
  w.put(s.time);
  w.put(s.step);
  w.put(s.next_id);
  w.put<std::uint64_t>(s.size());
  w.put_vec(s.pos); w.put_vec(s.vel); w.put_vec(s.force);
  w.put_vec(s.spin); w.put_vec(s.torque);
  w.put_vec(s.diameter); w.put_vec(s.inv_mass); w.put_vec(s.inv_inertia);
  w.put_vec(s.species); w.put_vec(s.id);
  const auto& p = c.profile;
  w.put(p.bins); w.put(p.lo); w.put(p.hi); w.put(p.depth); w.put<std::uint8_t>(p.radial); w.put(p.samples);
  w.put_vec(p.large); w.put_vec(p.small);
  const auto& f = c.flow;
  w.put(f.z0); w.put(f.bin); w.put(f.bins); w.put<std::uint8_t>(f.radial);
  w.put_vec(f.sum_v); w.put_vec(f.count);
  w.put<std::uint64_t>(c.csv_bytes.size());
  for (const auto& [name, bytes] : c.csv_bytes) { w.put_str(name); w.put(bytes); }
  w.put_str(c.start_time);
  w.put<std::uint64_t>(c.counters.size());
  for (const auto& [name, v] : c.counters) { w.put_str(name); w.put(v); }

  std::string out(kMagic, 8);
  const std::uint32_t version = kCheckpointVersion, dim = D;
  const std::uint64_t size = w.out.size(), sum = fnv1a64(w.out);
  out.append(reinterpret_cast<const char*>(&version), 4);
  out.append(reinterpret_cast<const char*>(&dim), 4);
  out.append(reinterpret_cast<const char*>(&size), 8);
  out.append(reinterpret_cast<const char*>(&sum), 8);
  out += w.out;
  return out;
}

template <int D>
Checkpoint<D> decode_checkpoint(std::string_view bytes, const std::string& source) {
  std::uint32_t dim = 0;
  check_header(bytes, source, dim);
  Reader r(bytes.substr(kHeader), source);
  if (dim != D) r.fail(fmt::format("holds a {}D run, expected {}D", dim, D));
  Checkpoint<D> c;
  c.config_toml = r.get_str();
  State<D>& s = c.state;
  s.time = r.get<double>();
  s.step = r.get<std::int64_t>();
  s.next_id = r.get<std::uint64_t>();
  const auto n = r.get<std::uint64_t>();
  s.pos = r.get_vec<Vec<D>>(n); s.vel = r.get_vec<Vec<D>>(n); s.force = r.get_vec<Vec<D>>(n);
  s.spin = r.get_vec<Spin<D>>(n); s.torque = r.get_vec<Spin<D>>(n);
  s.diameter = r.get_vec<double>(n); s.inv_mass = r.get_vec<double>(n);
  s.inv_inertia = r.get_vec<double>(n);
  s.species = r.get_vec<Species>(n); s.id = r.get_vec<std::uint64_t>(n);
  auto& p = c.profile;
  p.bins = r.get<int>(); p.lo = r.get<double>(); p.hi = r.get<double>(); p.depth = r.get<double>();
  p.radial = r.get<std::uint8_t>() != 0; p.samples = r.get<std::int64_t>();
  p.large = r.get_vec<double>(); p.small = r.get_vec<double>();
  auto& f = c.flow;
  f.z0 = r.get<double>(); f.bin = r.get<double>(); f.bins = r.get<int>(); f.radial = r.get<std::uint8_t>() != 0;
  f.sum_v = r.get_vec<double>(); f.count = r.get_vec<double>();
  const auto ncsv = r.get<std::uint64_t>();
  for (std::uint64_t k = 0; k < ncsv; ++k) {
    std::string name = r.get_str();
    c.csv_bytes.emplace_back(std::move(name), r.get<std::uint64_t>());
  }
  c.start_time = r.get_str();
  const auto ncnt = r.get<std::uint64_t>();
  for (std::uint64_t k = 0; k < ncnt; ++k) {
    std::string name = r.get_str();
    c.counters.emplace_back(std::move(name), r.get<double>());
  }
  if (!r.done()) r.fail("trailing bytes after the state");
  if (p.large.size() != static_cast<std::size_t>(p.bins) || p.small.size() != p.large.size() ||
      f.sum_v.size() != static_cast<std::size_t>(f.bins) || f.count.size() != f.sum_v.size())
    r.fail("observer arrays do not match their sizes");
  for (auto sp : s.species)
    if (sp != Species::small && sp != Species::large) r.fail("invalid species value");
  return c;
}

template std::string encode_checkpoint<2>(const Checkpoint<2>&);
template std::string encode_checkpoint<3>(const Checkpoint<3>&);
template Checkpoint<2> decode_checkpoint<2>(std::string_view, const std::string&);
template Checkpoint<3> decode_checkpoint<3>(std::string_view, const std::string&);

}  // namespace granseg
