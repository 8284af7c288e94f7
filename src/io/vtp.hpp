#pragma once
// VTK XML PolyData snapshots (snapshots/NNNNNNNN.vtp) for ParaView.
#include <string>

#include "engine/state.hpp"
#include "io/vtk_polydata.hpp"

namespace granseg {

// What a snapshot records besides its grains.
struct SnapshotClock {
  double cycle = 0;        // ParaView's TimeValue
  double time = 0;         // the simulation's time
  double base_offset = 0;  // z_b: how far the base stands above its rest position
};

// One frame: a point and a vertex cell per grain (2D grains at (x, 0, z)), point data
// radius, diameter, species (0 small, 1 large), id, velocity and omega (3 components; a
// 2D spin w is (0, -w, 0), as in the XYZ files), and as field data TimeValue (the cycle,
// which ParaView shows as the frame's time), time and base_offset.
// binary: compressed appended arrays, the real numbers as Float32 (about 7 significant
// digits: for viewing; the XYZ files keep every bit); ascii: Float64 text.
template <int D>
std::string format_vtp(const State<D>& state, const SnapshotClock& clock, VtkFormat format);

extern template std::string format_vtp<2>(const State<2>&, const SnapshotClock&, VtkFormat);
extern template std::string format_vtp<3>(const State<3>&, const SnapshotClock&, VtkFormat);

}  // namespace granseg
