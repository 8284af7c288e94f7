#pragma once
// VTK XML PolyData snapshots (snapshots/NNNNNNNN.vtp) for ParaView.
#include <string>

#include "engine/state.hpp"

namespace granseg {

// One frame as ASCII PolyData: a point and a vertex cell per grain (2D grains at
// (x, 0, z)), point data radius, diameter, species (0 small, 1 large), id, velocity
// and omega (3 components; a 2D spin w is (0, -w, 0), as in the XYZ files), and the
// cycle as field data (TimeValue, which ParaView shows as the frame's time).
template <int D>
std::string format_vtp(const State<D>& state, double cycle);

extern template std::string format_vtp<2>(const State<2>&, double);
extern template std::string format_vtp<3>(const State<3>&, double);

}  // namespace granseg
