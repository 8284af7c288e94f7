#include "io/vtk_polydata.hpp"

#include <zlib.h>

#include <bit>
#include <cstring>
#include <iterator>
#include <type_traits>

#include <fmt/format.h>

#include "core/errors.hpp"

namespace granseg {
namespace {

static_assert(std::endian::native == std::endian::little, "the VTP files are written LittleEndian");

using Out = std::back_insert_iterator<std::string>;

// VTK's own block size for compressed arrays.
constexpr std::size_t kBlock = 32768;

template <class T>
const char* type_name() {
  if constexpr (std::is_same_v<T, double>) return "Float64";
  else if constexpr (std::is_same_v<T, float>) return "Float32";
  else if constexpr (std::is_same_v<T, std::int32_t>) return "Int32";
  else if constexpr (std::is_same_v<T, std::int64_t>) return "Int64";
  else return "UInt64";
}

void put_u64(std::string& out, std::uint64_t v) { out.append(reinterpret_cast<const char*>(&v), sizeof v); }

// The array's bytes as vtkZLibDataCompressor frames them: the UInt64 header, then the blocks.
std::string compressed(const char* data, std::size_t size) {
  const std::size_t blocks = (size + kBlock - 1) / kBlock;
  std::vector<std::string> packed(blocks);
  for (std::size_t b = 0; b < blocks; ++b) {
    const std::size_t n = std::min(kBlock, size - b * kBlock);
    uLongf len = compressBound(static_cast<uLong>(n));
    packed[b].resize(len);
    const int rc = compress2(reinterpret_cast<Bytef*>(packed[b].data()), &len,
                             reinterpret_cast<const Bytef*>(data + b * kBlock), static_cast<uLong>(n),
                             Z_DEFAULT_COMPRESSION);
    if (rc != Z_OK) throw OutputError(fmt::format("zlib could not compress a VTK array (error {})", rc));
    packed[b].resize(len);
  }
  std::string out;
  put_u64(out, blocks);
  put_u64(out, kBlock);
  put_u64(out, size % kBlock);
  for (const auto& p : packed) put_u64(out, p.size());
  for (const auto& p : packed) out += p;
  return out;
}

struct Writer {
  VtkFormat kind;
  Out it;
  std::string appended;  // binary: the appended block

  template <class T>
  void array(const std::string& name, int components, const std::vector<T>& v, const char* indent) {
    if (kind == VtkFormat::binary) {
      fmt::format_to(it,
                     "{}<DataArray type=\"{}\" Name=\"{}\" NumberOfComponents=\"{}\" format=\"appended\" "
                     "offset=\"{}\"/>\n",
                     indent, type_name<T>(), name, components, appended.size());
      appended += compressed(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T));
      return;
    }
    fmt::format_to(it, "{}<DataArray type=\"{}\" Name=\"{}\" NumberOfComponents=\"{}\" format=\"ascii\">\n", indent,
                   type_name<T>(), name, components);
    const std::size_t c = static_cast<std::size_t>(components);
    for (std::size_t i = 0; i < v.size(); i += c) {
      fmt::format_to(it, "{}  ", indent);
      for (std::size_t k = 0; k < c && i + k < v.size(); ++k) fmt::format_to(it, "{}{}", k ? " " : "", v[i + k]);
      fmt::format_to(it, "\n");
    }
    fmt::format_to(it, "{}</DataArray>\n", indent);
  }
};

template <class T>
std::vector<float> to_float(const std::vector<T>& v) {
  return std::vector<float>(v.begin(), v.end());
}

}  // namespace

void VtkPolyData::field(std::string name, double value) { fields_.emplace_back(std::move(name), value); }

void VtkPolyData::points(std::vector<double> xyz, bool single) {
  if (single) points_.values = to_float(xyz);
  else points_.values = std::move(xyz);
}

void VtkPolyData::point_data(std::string name, int components, std::vector<double> values, bool single) {
  if (single) point_data_.push_back({std::move(name), components, to_float(values)});
  else point_data_.push_back({std::move(name), components, std::move(values)});
}

void VtkPolyData::point_data(std::string name, int components, std::vector<std::int32_t> values) {
  point_data_.push_back({std::move(name), components, std::move(values)});
}

void VtkPolyData::point_data(std::string name, int components, std::vector<std::uint64_t> values) {
  point_data_.push_back({std::move(name), components, std::move(values)});
}

void VtkPolyData::vertex_per_point() {
  const std::size_t n = point_count();
  std::vector<std::int64_t> conn(n), off(n);
  for (std::size_t i = 0; i < n; ++i) {
    conn[i] = static_cast<std::int64_t>(i);
    off[i] = static_cast<std::int64_t>(i + 1);
  }
  verts_ = {{"connectivity", 1, std::move(conn)}, {"offsets", 1, std::move(off)}};
}

void VtkPolyData::polygons(std::vector<std::int64_t> connectivity, std::vector<std::int64_t> offsets) {
  polys_ = {{"connectivity", 1, std::move(connectivity)}, {"offsets", 1, std::move(offsets)}};
}

void VtkPolyData::active(std::string scalars, std::string vectors) {
  scalars_ = std::move(scalars);
  vectors_ = std::move(vectors);
}

std::size_t VtkPolyData::point_count() const {
  return std::visit([](const auto& v) { return v.size(); }, points_.values) / 3;
}

std::string VtkPolyData::format(VtkFormat kind) const {
  std::string out;
  Writer w{kind, Out(out), {}};
  auto cells = [](const std::vector<Array>& a) {
    return a.empty() ? std::size_t{0} : std::get<std::vector<std::int64_t>>(a[1].values).size();
  };
  auto write = [&](const Array& a, const char* indent) {
    std::visit([&](const auto& v) { w.array(a.name, a.components, v, indent); }, a.values);
  };
  fmt::format_to(w.it, "<?xml version=\"1.0\"?>\n<VTKFile type=\"PolyData\" version=\"1.0\" byte_order=\"LittleEndian\" "
                       "header_type=\"UInt64\"{}>\n  <PolyData>\n",
                 kind == VtkFormat::binary ? " compressor=\"vtkZLibDataCompressor\"" : "");
  if (!fields_.empty()) {
    // Field data stays readable as text in both formats: a few numbers per file.
    fmt::format_to(w.it, "    <FieldData>\n");
    for (const auto& [name, value] : fields_)
      fmt::format_to(w.it,
                     "      <DataArray type=\"Float64\" Name=\"{}\" NumberOfTuples=\"1\" format=\"ascii\">{}</DataArray>\n",
                     name, value);
    fmt::format_to(w.it, "    </FieldData>\n");
  }
  fmt::format_to(w.it,
                 "    <Piece NumberOfPoints=\"{}\" NumberOfVerts=\"{}\" NumberOfLines=\"0\" NumberOfStrips=\"0\" "
                 "NumberOfPolys=\"{}\">\n",
                 point_count(), cells(verts_), cells(polys_));
  fmt::format_to(w.it, "      <PointData");
  if (!scalars_.empty()) fmt::format_to(w.it, " Scalars=\"{}\"", scalars_);
  if (!vectors_.empty()) fmt::format_to(w.it, " Vectors=\"{}\"", vectors_);
  fmt::format_to(w.it, ">\n");
  for (const Array& a : point_data_) write(a, "        ");
  fmt::format_to(w.it, "      </PointData>\n      <Points>\n");
  write(points_, "        ");
  fmt::format_to(w.it, "      </Points>\n");
  for (const auto& [tag, arrays] : {std::pair{"Verts", &verts_}, std::pair{"Polys", &polys_}}) {
    if (arrays->empty()) continue;
    fmt::format_to(w.it, "      <{}>\n", tag);
    for (const Array& a : *arrays) write(a, "        ");
    fmt::format_to(w.it, "      </{}>\n", tag);
  }
  fmt::format_to(w.it, "    </Piece>\n  </PolyData>\n");
  if (kind == VtkFormat::binary) {
    fmt::format_to(w.it, "  <AppendedData encoding=\"raw\">\n   _");
    out += w.appended;
    fmt::format_to(w.it, "\n  </AppendedData>\n");
  }
  fmt::format_to(w.it, "</VTKFile>\n");
  return out;
}

std::string format_pvd(const std::vector<PvdEntry>& entries) {
  std::string out =
      "<?xml version=\"1.0\"?>\n"
      "<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
      "  <Collection>\n";
  for (const auto& e : entries)
    fmt::format_to(std::back_inserter(out), "    <DataSet timestep=\"{}\" group=\"\" part=\"0\" file=\"{}\"/>\n", e.time,
                   e.file);
  out += "  </Collection>\n</VTKFile>\n";
  return out;
}

}  // namespace granseg
