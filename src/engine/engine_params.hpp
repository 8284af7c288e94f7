#pragma once
// What the engine is given: the contact law and damping, gravity, the time step, the
// neighbour lists' skin, the container and the base.
#include "geometry/base_map.hpp"
#include "geometry/base_profile.hpp"
#include "geometry/container.hpp"
#include "model/contact.hpp"
#include "model/normal_laws.hpp"

namespace granseg {

template <int D>
struct EngineParams {
  AnyLaw law = WcaLaw{};
  DampingParams damping;
  double g = 5.0;
  double dt = 0.005;
  double skin = 0.3;          // Verlet skin: lists hold pairs within range + skin
  double settle_drag = 0.0;   // while settling (time < 0): extra force -settle_drag m v
  int sort_every = 2000;      // steps between spatial sorts of the grain arrays
  double max_overlap = 0.9;   // a contact overlapping more than this share of sigma is fatal
  Container<D> container;
  BaseProfile base;           // empty: no base
  BaseMapping mapping = BaseMapping::planar;
  double base_period = 0.0;   // > 0: the profile is periodic in s with this period
  double max_diameter = 1.0;  // largest grain the lists must serve (feed included)
};

}  // namespace granseg
