#pragma once
// The run's fixed geometry as files for ParaView and OVITO (geometry/ in a run folder),
// all in the base's rest frame; each snapshot records how far the base stands above it
// (base_offset).
//   base.vtp: the surface the grains touch (the base grains' centres pushed out by their
//     radius): 2D the profile extruded a little along y; a 3D box the profile extruded
//     over the depth (the grooved surface); a cylinder the profile revolved about the axis.
//     An extruded base is closed at both ends of its y range by the faces of the solid
//     under it, down to the floor level, which a view along y sees.
//   walls.vtp: the side walls (2D and 3D box with walls: the planes x = 0 and x = width,
//     openings left out) or the cylinder's wall. Periodic sides have none.
//   base_grains.xyz: the base grains as extended-XYZ spheres (species Ba): the discs in
//     2D, spheres a diameter apart along each rod (box) or around each torus (cylinder).
#include <string>

#include "engine/engine_params.hpp"
#include "io/vtk_polydata.hpp"

namespace granseg {

template <int D>
VtkPolyData base_surface(const EngineParams<D>& p);

// Empty (no points) when the container has no walls.
template <int D>
VtkPolyData wall_surfaces(const EngineParams<D>& p);

template <int D>
std::string format_base_grains_xyz(const EngineParams<D>& p, std::string_view lattice_keys);

extern template VtkPolyData base_surface<2>(const EngineParams<2>&);
extern template VtkPolyData base_surface<3>(const EngineParams<3>&);
extern template VtkPolyData wall_surfaces<2>(const EngineParams<2>&);
extern template VtkPolyData wall_surfaces<3>(const EngineParams<3>&);
extern template std::string format_base_grains_xyz<2>(const EngineParams<2>&, std::string_view);
extern template std::string format_base_grains_xyz<3>(const EngineParams<3>&, std::string_view);

}  // namespace granseg
