#pragma once
// The run's snapshots: at each snapshot cycle C, snapshots/CCCCCCCC.xyz (extended XYZ,
// for OVITO and ASE) and snapshots/CCCCCCCC.vtp (VTK PolyData, for ParaView), each
// written atomically.
#include <filesystem>

#include "engine/state.hpp"
#include "scenario/config.hpp"
#include "scenario/run_plan.hpp"

namespace granseg {

template <int D>
class SnapshotWriter {
 public:
  SnapshotWriter(const Config& cfg, const RunPlan& plan, std::filesystem::path run_dir);
  void write(const State<D>& s, double cycle) const;

 private:
  std::filesystem::path dir_;
  double width_, depth_, height_;
  bool periodic_x_, periodic_y_;
};

extern template class SnapshotWriter<2>;
extern template class SnapshotWriter<3>;

}  // namespace granseg
