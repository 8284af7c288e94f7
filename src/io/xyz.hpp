#pragma once
// Extended XYZ snapshots (snapshots/NNNNNNNN.xyz) and [initial] files.
//
// Layout, read by both ASE (ase.io.read(f, format="extxyz")) and OVITO:
//   N
//   Lattice="W 0 0 0 D 0 0 0 H" Properties=species:S:1:pos:R:3:id:I:1:radius:R:1:velo:R:3:omega:R:3 cycle=C time=T dimension=2 pbc="F F F"
//   Sm x y z id radius vx vy vz wx wy wz
// The species are written as chemical symbols because ASE refuses any other value in
// a `species` column: Sm for small grains and La for large (SMall / LArge).
// 2D grains are 3D points (x, 0, z); see xyz.cpp for the 2D spin's sign.
#include <filesystem>
#include <string>
#include <string_view>

#include "engine/state.hpp"

namespace granseg {

// One frame. The Lattice is a box enclosing the container: width x depth x height
// (depth 1 in 2D, where box_depth is not used); pbc says which sides are periodic.
// Numbers are written in shortest round-trip form, so read_xyz gives back the same bits.
// extra_keys: more key=value pairs, appended to the comment line as they are (snapshots:
// the Lattice's Origin and the base's offset).
template <int D>
std::string format_xyz(const State<D>& state, double cycle, double time, double box_width,
                       double box_depth, double box_height, bool periodic_x,
                       bool periodic_y = false, std::string_view extra_keys = {});

// Reads an [initial] file in the same layout. Columns are found by name in Properties:
// species (Sm/La, or small/large), radius (or diameter) and pos are required; velo and
// omega default to 0, id to 0, 1, 2, ... (next_id becomes the largest id + 1). Mass and
// inertia follow from `density`. The run clock (time, step) is left at zero. Malformed
// input throws InputError with one line `FILE:LINE: what is wrong`. Overlaps and
// containment are not checked here.
template <int D>
State<D> read_xyz(const std::filesystem::path& file, double density);

extern template std::string format_xyz<2>(const State<2>&, double, double, double, double, double, bool, bool,
                                          std::string_view);
extern template std::string format_xyz<3>(const State<3>&, double, double, double, double, double, bool, bool,
                                          std::string_view);
extern template State<2> read_xyz<2>(const std::filesystem::path&, double);
extern template State<3> read_xyz<3>(const std::filesystem::path&, double);

}  // namespace granseg
