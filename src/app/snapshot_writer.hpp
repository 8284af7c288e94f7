#pragma once
// The run's snapshots: at each snapshot cycle C, snapshots/CCCCCCCC.xyz (extended XYZ,
// for OVITO and ASE) and snapshots/CCCCCCCC.vtp (VTK PolyData, for ParaView), each
// written atomically, and snapshots/snapshots.pvd, the collection of this run's .vtp
// files with their cycles as times, rewritten (atomically) after each snapshot. At the
// start (and again on a resume) the fixed geometry goes to geometry/ (base.vtp, walls.vtp,
// base_grains.xyz; io/scene_geometry.hpp).
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "engine/engine_params.hpp"
#include "engine/state.hpp"
#include "io/vtk_polydata.hpp"
#include "scenario/config.hpp"
#include "scenario/run_plan.hpp"

namespace granseg {

template <int D>
class SnapshotWriter {
 public:
  // resumed_at: on a resume, the checkpoint's cycle: the collection starts with the
  // .vtp files already there up to that cycle (this run's, written before it), and is
  // written so at once.
  SnapshotWriter(const Config& cfg, const RunPlan& plan, const EngineParams<D>& params,
                 std::filesystem::path run_dir, std::optional<double> resumed_at);
  void write(const State<D>& s, double cycle);

 private:
  void write_geometry(const EngineParams<D>& params) const;
  std::string lattice_keys() const;  // Lattice, Origin and pbc of the XYZ files

  std::filesystem::path dir_, geometry_dir_;
  double width_, depth_, height_;
  bool periodic_x_, periodic_y_, cylinder_;
  VtkFormat format_;
  BaseProfile base_;
  std::vector<PvdEntry> collection_;
};

extern template class SnapshotWriter<2>;
extern template class SnapshotWriter<3>;

}  // namespace granseg
