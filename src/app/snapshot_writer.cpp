#include "app/snapshot_writer.hpp"

#include <fmt/format.h>

#include <cmath>

#include "io/atomic_file.hpp"
#include "io/vtp.hpp"
#include "io/xyz.hpp"

namespace granseg {

template <int D>
SnapshotWriter<D>::SnapshotWriter(const Config& cfg, const RunPlan& plan, std::filesystem::path run_dir)
    : dir_(std::move(run_dir) / "snapshots"),
      width_(cfg.system.width),
      depth_(cfg.system.depth),
      height_(cfg.system.height),
      periodic_x_(plan.periodic_sides),
      periodic_y_(D == 3 && !plan.cylinder) {}

template <int D>
void SnapshotWriter<D>::write(const State<D>& s, double cycle) const {
  const auto name = fmt::format("{:08}", std::llround(cycle));
  write_file_atomic(dir_ / (name + ".xyz"),
                    format_xyz<D>(s, cycle, s.time, width_, depth_, height_, periodic_x_, periodic_y_));
  write_file_atomic(dir_ / (name + ".vtp"), format_vtp<D>(s, cycle));
}

template class SnapshotWriter<2>;
template class SnapshotWriter<3>;

}  // namespace granseg
