#include "app/snapshot_writer.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>

#include "io/atomic_file.hpp"
#include "io/scene_geometry.hpp"
#include "io/vtp.hpp"
#include "io/xyz.hpp"

namespace granseg {
namespace fs = std::filesystem;

namespace {

// The cycle a snapshot .vtp records (its TimeValue, text in both formats), if it is one.
std::optional<double> recorded_cycle(const fs::path& file) {
  const std::string name = file.filename().string();
  if (name.size() != 12 || name.substr(8) != ".vtp" ||
      !std::all_of(name.begin(), name.begin() + 8, [](char c) { return c >= '0' && c <= '9'; }))
    return std::nullopt;
  std::string head(1024, '\0');
  std::ifstream in(file, std::ios::binary);
  in.read(head.data(), static_cast<std::streamsize>(head.size()));
  head.resize(static_cast<std::size_t>(in.gcount()));
  const std::string key = "Name=\"TimeValue\" NumberOfTuples=\"1\" format=\"ascii\">";
  const auto at = head.find(key);
  if (at == std::string::npos) return std::nullopt;
  const char* first = head.data() + at + key.size();
  double cycle = 0;
  const auto [end, ec] = std::from_chars(first, head.data() + head.size(), cycle);
  if (ec != std::errc{} || end == first) return std::nullopt;
  return cycle;
}

}  // namespace

template <int D>
SnapshotWriter<D>::SnapshotWriter(const Config& cfg, const RunPlan& plan, const EngineParams<D>& params,
                                  fs::path run_dir, std::optional<double> resumed_at)
    : dir_(run_dir / "snapshots"),
      geometry_dir_(run_dir / "geometry"),
      width_(cfg.system.width),
      depth_(plan.cylinder ? cfg.system.width : cfg.system.depth),  // the box around the container
      height_(cfg.system.height),
      periodic_x_(plan.periodic_sides),
      periodic_y_(D == 3 && !plan.cylinder),
      cylinder_(plan.cylinder),
      format_(cfg.output.vtp_format == VtpFormat::ascii ? VtkFormat::ascii : VtkFormat::binary),
      base_(params.base) {
  if (resumed_at) {
    std::error_code ec;
    for (fs::directory_iterator it(dir_, ec), end; !ec && it != end; it.increment(ec)) {
      const auto cycle = recorded_cycle(it->path());
      if (cycle && *cycle <= *resumed_at) collection_.push_back({*cycle, it->path().filename().string()});
    }
    std::sort(collection_.begin(), collection_.end(), [](const auto& a, const auto& b) { return a.time < b.time; });
    write_file_atomic(dir_ / "snapshots.pvd", format_pvd(collection_));
  }
  write_geometry(params);
}

template <int D>
std::string SnapshotWriter<D>::lattice_keys() const {
  const double x0 = cylinder_ ? -0.5 * width_ : 0.0;
  const double y0 = D == 2 ? -0.5 : x0;
  return fmt::format("Origin=\"{} {} 0\"", x0, y0);
}

template <int D>
void SnapshotWriter<D>::write_geometry(const EngineParams<D>& params) const {
  fs::create_directories(geometry_dir_);
  write_file_atomic(geometry_dir_ / "base.vtp", base_surface<D>(params).format(format_));
  const VtkPolyData walls = wall_surfaces<D>(params);
  if (walls.point_count() > 0) write_file_atomic(geometry_dir_ / "walls.vtp", walls.format(format_));
  const double depth = D == 2 ? 1.0 : depth_;
  const std::string keys =
      fmt::format("Lattice=\"{} 0 0 0 {} 0 0 0 {}\" {} pbc=\"{} {} F\"", width_, depth, height_, lattice_keys(),
                  periodic_x_ ? "T" : "F", periodic_y_ ? "T" : "F");
  write_file_atomic(geometry_dir_ / "base_grains.xyz", format_base_grains_xyz<D>(params, keys));
}

template <int D>
void SnapshotWriter<D>::write(const State<D>& s, double cycle) {
  const auto name = fmt::format("{:08}", std::llround(cycle));
  const double offset = base_.offset(s.time);
  write_file_atomic(dir_ / (name + ".xyz"),
                    format_xyz<D>(s, cycle, s.time, width_, depth_, height_, periodic_x_, periodic_y_,
                                  fmt::format("{} base_offset={}", lattice_keys(), offset)));
  write_file_atomic(dir_ / (name + ".vtp"), format_vtp<D>(s, SnapshotClock{cycle, s.time, offset}, format_));
  const std::string file = name + ".vtp";
  std::erase_if(collection_, [&](const PvdEntry& e) { return e.file == file; });
  collection_.push_back({cycle, file});
  write_file_atomic(dir_ / "snapshots.pvd", format_pvd(collection_));
}

template class SnapshotWriter<2>;
template class SnapshotWriter<3>;

}  // namespace granseg
