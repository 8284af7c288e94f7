#include "io/xyz.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <charconv>
#include <cmath>
#include <iterator>
#include <optional>
#include <string_view>
#include <unordered_map>
#include <utility>
#include <vector>

#include <fmt/format.h>

#include "io/atomic_file.hpp"
#include "core/errors.hpp"

namespace granseg {
namespace {

using V3 = std::array<double, 3>;

V3 to3(const Vec2& a) { return {a[0], 0.0, a[1]}; }
V3 to3(const Vec3& a) { return {a[0], a[1], a[2]}; }

// The 2D spin w is counter-clockwise positive seen with x to the right and z up. In
// right-handed x, y, z that view looks along +y, and x cross z = -y, so turning x
// toward z is a rotation about -y: the angular velocity vector is (0, -w, 0).
V3 omega3(double w) { return {0.0, -w, 0.0}; }
V3 omega3(const Vec3& w) { return to3(w); }

const char* symbol(Species s) { return s == Species::large ? "La" : "Sm"; }

bool iequals(std::string_view a, std::string_view b) {
  return std::equal(a.begin(), a.end(), b.begin(), b.end(), [](char x, char y) {
    return std::tolower(static_cast<unsigned char>(x)) == std::tolower(static_cast<unsigned char>(y));
  });
}

bool is_space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f'; }

std::vector<std::string_view> split_fields(std::string_view line) {
  std::vector<std::string_view> out;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && is_space(line[i])) ++i;
    const std::size_t start = i;
    while (i < line.size() && !is_space(line[i])) ++i;
    if (i > start) out.push_back(line.substr(start, i - start));
  }
  return out;
}

std::string_view trim(std::string_view s) {
  while (!s.empty() && is_space(s.front())) s.remove_prefix(1);
  while (!s.empty() && is_space(s.back())) s.remove_suffix(1);
  return s;
}

// Lines of a text with their 1-based numbers.
class Lines {
 public:
  explicit Lines(std::string_view text) : text_(text) {}
  std::optional<std::string_view> next() {
    if (pos_ >= text_.size()) return std::nullopt;
    const auto nl = text_.find('\n', pos_);
    const auto end = nl == std::string_view::npos ? text_.size() : nl;
    auto line = text_.substr(pos_, end - pos_);
    pos_ = end + 1;
    ++number_;
    return line;
  }
  std::size_t number() const { return number_; }  // of the line last returned

 private:
  std::string_view text_;
  std::size_t pos_ = 0;
  std::size_t number_ = 0;
};

struct Column {
  std::string name;
  char type = 'R';
  int count = 1;
  std::size_t first = 0;  // index of its first field in a grain line
};

class Reader {
 public:
  Reader(std::string file) : file_(std::move(file)) {}

  [[noreturn]] void fail(std::size_t line, std::string_view what) const {
    throw InputError(fmt::format("{}:{}: {}", file_, line, what));
  }

  // key=value pairs of the comment line; a value may be "quoted" (\" inside), and a
  // bare key stands for key=T as in ASE.
  std::vector<std::pair<std::string, std::string>> comment_pairs(std::string_view line) const {
    std::vector<std::pair<std::string, std::string>> out;
    std::size_t i = 0;
    while (true) {
      while (i < line.size() && is_space(line[i])) ++i;
      if (i >= line.size()) break;
      const std::size_t k0 = i;
      while (i < line.size() && !is_space(line[i]) && line[i] != '=') ++i;
      std::string key(line.substr(k0, i - k0));
      if (i >= line.size() || line[i] != '=') {
        out.emplace_back(std::move(key), "T");
        continue;
      }
      ++i;
      std::string value;
      if (i < line.size() && line[i] == '"') {
        ++i;
        bool closed = false;
        while (i < line.size()) {
          const char c = line[i++];
          if (c == '\\' && i < line.size()) {
            value += line[i++];
          } else if (c == '"') {
            closed = true;
            break;
          } else {
            value += c;
          }
        }
        if (!closed) fail(2, fmt::format("the quoted value of {} has no closing quote", key));
      } else {
        const std::size_t v0 = i;
        while (i < line.size() && !is_space(line[i])) ++i;
        value = line.substr(v0, i - v0);
      }
      out.emplace_back(std::move(key), std::move(value));
    }
    return out;
  }

  std::vector<Column> columns(std::string_view properties) const {
    std::vector<std::string_view> parts;
    std::size_t start = 0;
    while (true) {
      const auto colon = properties.find(':', start);
      parts.push_back(properties.substr(start, colon == std::string_view::npos ? colon : colon - start));
      if (colon == std::string_view::npos) break;
      start = colon + 1;
    }
    if (parts.size() % 3 != 0)
      fail(2, fmt::format("Properties={} is not a list of name:type:count", properties));
    std::vector<Column> out;
    std::size_t first = 0;
    for (std::size_t k = 0; k < parts.size(); k += 3) {
      Column c;
      c.name = parts[k];
      const auto type = parts[k + 1];
      if (type.size() != 1 || std::string_view("SRIL").find(type[0]) == std::string_view::npos)
        fail(2, fmt::format("Properties: column {} has type '{}' (expected S, R, I or L)", c.name, type));
      c.type = type[0];
      const auto count = parts[k + 2];
      const auto [p, ec] = std::from_chars(count.data(), count.data() + count.size(), c.count);
      if (ec != std::errc() || p != count.data() + count.size() || c.count < 1)
        fail(2, fmt::format("Properties: column {} has count '{}'", c.name, count));
      c.first = first;
      first += static_cast<std::size_t>(c.count);
      out.push_back(std::move(c));
    }
    return out;
  }

  double number(std::size_t line, std::string_view what, std::string_view field) const {
    std::string_view t = field;
    if (!t.empty() && t.front() == '+') t.remove_prefix(1);
    double v = 0;
    const auto [p, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
    if (ec == std::errc::result_out_of_range)
      fail(line, fmt::format("{} '{}' is out of range", what, field));
    if (ec != std::errc() || p != t.data() + t.size())
      fail(line, fmt::format("{} '{}' is not a number", what, field));
    if (!std::isfinite(v)) fail(line, fmt::format("{} '{}' is not finite", what, field));
    return v;
  }

 private:
  std::string file_;
};

const Column* find_column(const std::vector<Column>& cols, std::string_view name) {
  for (const auto& c : cols)
    if (iequals(c.name, name)) return &c;
  return nullptr;
}

}  // namespace

template <int D>
std::string format_xyz(const State<D>& state, double cycle, double time, double box_width,
                       double box_depth, double box_height, bool periodic_x, bool periodic_y,
                       std::string_view extra_keys) {
  std::string out;
  out.reserve(256 + state.size() * 200);
  auto it = std::back_inserter(out);
  const double depth = D == 2 ? 1.0 : box_depth;
  const char* px = periodic_x ? "T" : "F";
  const char* py = D == 3 && periodic_y ? "T" : "F";
  fmt::format_to(it, "{}\n", state.size());
  fmt::format_to(it,
                 "Lattice=\"{} 0 0 0 {} 0 0 0 {}\" "
                 "Properties=species:S:1:pos:R:3:id:I:1:radius:R:1:velo:R:3:omega:R:3 "
                 "cycle={} time={} dimension={} pbc=\"{} {} F\"{}{}\n",
                 box_width, depth, box_height, cycle, time, D, px, py, extra_keys.empty() ? "" : " ", extra_keys);
  for (std::size_t i = 0; i < state.size(); ++i) {
    const V3 r = to3(state.pos[i]);
    const V3 v = to3(state.vel[i]);
    const V3 w = omega3(state.spin[i]);
    fmt::format_to(it, "{} {} {} {} {} {} {} {} {} {} {} {}\n", symbol(state.species[i]),
                   r[0], r[1], r[2], state.id[i], state.diameter[i] / 2, v[0], v[1], v[2],
                   w[0], w[1], w[2]);
  }
  return out;
}

template <int D>
State<D> read_xyz(const std::filesystem::path& file, double density) {
  const std::string text = read_file(file);
  const Reader rd(file.string());
  Lines lines(text);

  const auto count_line = lines.next();
  if (!count_line) rd.fail(1, "the file is empty; expected the number of grains");
  std::uint64_t count = 0;
  {
    const auto t = trim(*count_line);
    const auto [p, ec] = std::from_chars(t.data(), t.data() + t.size(), count);
    if (t.empty() || ec != std::errc() || p != t.data() + t.size())
      rd.fail(1, fmt::format("expected the number of grains, found '{}'", t));
  }

  const auto comment = lines.next();
  if (!comment) rd.fail(2, "missing the comment line with Properties=");
  std::optional<std::string> properties;
  for (const auto& [key, value] : rd.comment_pairs(*comment)) {
    if (iequals(key, "Properties")) properties = value;
    if (iequals(key, "dimension") && value != std::to_string(D))
      rd.fail(2, fmt::format("dimension={} but this run is {}D", value, D));
  }
  if (!properties) rd.fail(2, "the comment line has no Properties=");
  const auto cols = rd.columns(*properties);
  const std::size_t nfields = cols.empty() ? 0 : cols.back().first + static_cast<std::size_t>(cols.back().count);

  auto need = [&](std::string_view name, char type, int n, bool required) -> const Column* {
    const Column* c = find_column(cols, name);
    if (c && (c->type != type || c->count != n))
      rd.fail(2, fmt::format("column {} is {}:{}, expected {}:{}", c->name, c->type, c->count, type, n));
    if (!c && required) rd.fail(2, fmt::format("Properties has no '{}' column", name));
    return c;
  };
  const Column* species = need("species", 'S', 1, true);
  const Column* pos = need("pos", 'R', 3, true);
  const Column* radius = need("radius", 'R', 1, false);
  const Column* diameter = need("diameter", 'R', 1, false);
  if (!radius && !diameter) rd.fail(2, "Properties has no 'radius' (or 'diameter') column");
  const Column* velo = need("velo", 'R', 3, false);
  const Column* omega = need("omega", 'R', 3, false);
  const Column* id = need("id", 'I', 1, false);

  State<D> state;
  std::unordered_map<std::uint64_t, std::size_t> id_line;
  for (std::uint64_t k = 0; k < count; ++k) {
    const auto line = lines.next();
    if (!line)
      rd.fail(lines.number() + 1, fmt::format("the file ends after {} of {} grains", k, count));
    const std::size_t ln = lines.number();
    const auto f = split_fields(*line);
    if (f.size() != nfields)
      rd.fail(ln, fmt::format("expected {} fields ({}), found {}", nfields, *properties, f.size()));

    const auto sp = f[species->first];
    Species s{};
    if (iequals(sp, "Sm") || iequals(sp, "small")) s = Species::small;
    else if (iequals(sp, "La") || iequals(sp, "large")) s = Species::large;
    else rd.fail(ln, fmt::format("species '{}' is neither Sm (small) nor La (large)", sp));

    double d = 0;
    if (radius) d = 2 * rd.number(ln, "radius", f[radius->first]);
    else d = rd.number(ln, "diameter", f[diameter->first]);
    if (!(d > 0))
      rd.fail(ln, fmt::format("{} {} must be positive", radius ? "radius" : "diameter",
                              radius ? d / 2 : d));

    auto vec3 = [&](const Column* c, std::string_view what) {
      V3 v{};
      if (c)
        for (int j = 0; j < 3; ++j) v[j] = rd.number(ln, what, f[c->first + static_cast<std::size_t>(j)]);
      return v;
    };
    const V3 r = vec3(pos, "position");
    const V3 v = vec3(velo, "velocity");
    const V3 w = vec3(omega, "angular velocity");

    Vec<D> rr{}, vv{};
    Spin<D> ww{};
    if constexpr (D == 2) {
      // 2D grains lie in the x-z plane; anything out of it means a 3D file.
      if (r[1] != 0.0) rd.fail(ln, fmt::format("a 2D grain must have y = 0, not {}", r[1]));
      if (v[1] != 0.0) rd.fail(ln, fmt::format("a 2D grain must have velocity y = 0, not {}", v[1]));
      if (w[0] != 0.0 || w[2] != 0.0)
        rd.fail(ln, "a 2D grain can only spin about y (omega x and z must be 0)");
      rr = Vec2{{r[0], r[2]}};
      vv = Vec2{{v[0], v[2]}};
      ww = -w[1];  // inverse of omega3(double)
    } else {
      rr = Vec3{{r[0], r[1], r[2]}};
      vv = Vec3{{v[0], v[1], v[2]}};
      ww = Vec3{{w[0], w[1], w[2]}};
    }
    state.add(s, d, rr, density);
    state.vel.back() = vv;
    state.spin.back() = ww;
    if (id) {
      const auto t = f[id->first];
      std::uint64_t value = 0;
      const auto [p, ec] = std::from_chars(t.data(), t.data() + t.size(), value);
      if (ec != std::errc() || p != t.data() + t.size())
        rd.fail(ln, fmt::format("id '{}' is not a non-negative integer", t));
      if (const auto [at, fresh] = id_line.emplace(value, ln); !fresh)
        rd.fail(ln, fmt::format("id {} repeats the one on line {}", value, at->second));
      state.id.back() = value;
      state.next_id = std::max(state.next_id, value + 1);
    }
  }
  // One frame only: a second frame, or stray text, would be silently dropped otherwise.
  while (const auto line = lines.next())
    if (!trim(*line).empty())
      rd.fail(lines.number(), fmt::format("more lines than the {} grains line 1 announces", count));
  return state;
}

template std::string format_xyz<2>(const State<2>&, double, double, double, double, double, bool, bool,
                                   std::string_view);
template std::string format_xyz<3>(const State<3>&, double, double, double, double, double, bool, bool,
                                   std::string_view);
template State<2> read_xyz<2>(const std::filesystem::path&, double);
template State<3> read_xyz<3>(const std::filesystem::path&, double);

}  // namespace granseg
