#pragma once
// The moving grains, as one array per quantity (structure of arrays). Grains can be
// added (feed) and removed (outlets) during a run; `id` is a grain's permanent name
// and is never reused, while its index in the arrays changes when the state is
// spatially sorted or compacted.
#include <cstdint>
#include <vector>

#include "model/vec.hpp"

namespace granseg {

enum class Species : std::uint8_t { small = 0, large = 1 };

// A grain that left through one of the container's openings (the separator's outlets).
struct GrainExit {
  int opening;
  Species species;
  std::uint64_t id;
};

template <int D>
struct State {
  static constexpr int kDimension = D;
  std::vector<Vec<D>> pos, vel, force;
  std::vector<Spin<D>> spin, torque;
  std::vector<double> diameter, inv_mass, inv_inertia;
  std::vector<Species> species;
  std::vector<std::uint64_t> id;

  double time = 0.0;           // time since vibration started (negative while settling)
  std::int64_t step = 0;       // steps since vibration started (negative while settling)
  std::uint64_t next_id = 0;   // the id the next added grain gets

  std::size_t size() const { return pos.size(); }

  // Appends a grain at rest; mass and inertia follow from its diameter and density.
  void add(Species s, double d, const Vec<D>& r, double density) {
    const double m = D == 2 ? density * d * d : density * d * d * d;
    const double inertia = m * d * d / (D == 2 ? 8.0 : 10.0);
    pos.push_back(r);
    vel.push_back({});
    force.push_back({});
    spin.push_back({});
    torque.push_back({});
    diameter.push_back(d);
    inv_mass.push_back(1.0 / m);
    inv_inertia.push_back(1.0 / inertia);
    species.push_back(s);
    id.push_back(next_id++);
  }

  double mass(std::size_t i) const { return 1.0 / inv_mass[i]; }

  // Reorders every array by `order` (new index k holds old grain order[k]).
  void permute(const std::vector<std::uint32_t>& order) {
    apply(pos, order); apply(vel, order); apply(force, order);
    apply(spin, order); apply(torque, order);
    apply(diameter, order); apply(inv_mass, order); apply(inv_inertia, order);
    apply(species, order); apply(id, order);
  }

  // Removes the grains whose flag is set, keeping the others in order.
  void remove_if(const std::vector<char>& gone) {
    std::vector<std::uint32_t> keep;
    keep.reserve(size());
    for (std::size_t i = 0; i < size(); ++i)
      if (!gone[i]) keep.push_back(static_cast<std::uint32_t>(i));
    permute(keep);
  }

 private:
  template <class T>
  static void apply(std::vector<T>& v, const std::vector<std::uint32_t>& order) {
    std::vector<T> out(order.size());
    for (std::size_t k = 0; k < order.size(); ++k) out[k] = v[order[k]];
    v.swap(out);
  }
};

}  // namespace granseg
