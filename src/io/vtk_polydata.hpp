#pragma once
// VTK XML PolyData files (.vtp) and collections (.pvd), as VTK's XML readers (ParaView)
// expect them.
//
// binary: every array in one appended block of raw bytes, each array zlib-compressed
// (VTKFile compressor="vtkZLibDataCompressor", header_type="UInt64": per array a header of
// UInt64 block count, block size, size of the last partial block (0: the last block is
// full) and the compressed size of each block, then the compressed blocks).
// ascii: every value as text in its DataArray, numbers in shortest round-trip form.
#include <cstdint>
#include <string>
#include <utility>
#include <variant>
#include <vector>

namespace granseg {

enum class VtkFormat { binary, ascii };

class VtkPolyData {
 public:
  // One value for the whole file (FieldData, Float64), e.g. TimeValue.
  void field(std::string name, double value);
  // Point coordinates, 3 per point. single: stored as Float32 (else Float64).
  void points(std::vector<double> xyz, bool single);
  // Per-point data of `components` values per point.
  void point_data(std::string name, int components, std::vector<double> values, bool single);
  void point_data(std::string name, int components, std::vector<std::int32_t> values);
  void point_data(std::string name, int components, std::vector<std::uint64_t> values);
  // One vertex cell per point.
  void vertex_per_point();
  // Polygons: the point indices of every polygon one after another, and where each ends.
  void polygons(std::vector<std::int64_t> connectivity, std::vector<std::int64_t> offsets);
  // The names of the point data that ParaView takes as the active scalars and vectors.
  void active(std::string scalars, std::string vectors);

  std::size_t point_count() const;
  std::string format(VtkFormat kind) const;

 private:
  using Values = std::variant<std::vector<double>, std::vector<float>, std::vector<std::int32_t>,
                              std::vector<std::int64_t>, std::vector<std::uint64_t>>;
  struct Array {
    std::string name;
    int components = 1;
    Values values;
  };
  std::vector<std::pair<std::string, double>> fields_;
  Array points_{"Points", 3, std::vector<double>{}};
  std::vector<Array> point_data_;
  std::vector<Array> verts_, polys_;  // connectivity and offsets, or empty
  std::string scalars_, vectors_;
};

// A .pvd collection: one DataSet per entry, `file` relative to the collection's folder,
// its timestep the entry's time.
struct PvdEntry {
  double time;
  std::string file;
};
std::string format_pvd(const std::vector<PvdEntry>& entries);

}  // namespace granseg
