#pragma once
// The velocity-Verlet integrator's half kicks and drift, with the container enforced
// (walls mirror, periodic sides wrap, openings let grains out) and bad states detected
// (not finite, the top reached, fallen through the base). The drift also measures, for
// the neighbour lists, how far each grain has moved since their last build (DriftTally,
// FastList): that is one pass over the grains instead of two.
//
// The force sweep runs the drift of each chunk of grains as soon as their forces are
// complete (Drift::rows<true>: the closing half kick of one step, then the opening half
// kick and drift of the next); kick_and_drift() is the same as a pass of its own.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <span>
#include <utility>
#include <vector>

#include "engine/drift_tally.hpp"
#include "engine/state.hpp"
#include "geometry/container.hpp"

namespace granseg {

template <int D>
class Integrator {
 public:
  using Exit = GrainExit;

  // The half kicks and drift of grains, one step of length dt, towards a base at zb_next.
  // Sep: the separation (MinImage) for the displacements since the lists' build.
  template <class Sep>
  struct Drift {
    double h, dt, zb_next, ztop, zfloor;
    DriftRefs<D> refs;
    Sep sep;
    const Container<D>* box;
    Vec<D>* pos;
    Vec<D>* vel;
    Spin<D>* spin;
    const Vec<D>* force;
    const Spin<D>* torque;
    const double* inv_mass;
    const double* inv_inertia;
    int* exit_of;

    // Rows lo .. hi - 1, with the closing half kick of the step before first when
    // Closing. 2D without openings takes the vector loop (z is always open: a base
    // below, an escape above is an error); otherwise grain by grain.
    template <bool Closing>
    [[gnu::noinline]] void rows(std::uint32_t lo, std::uint32_t hi, DriftTally& t,
                                std::vector<std::uint32_t>& fast) const;

    // One grain from its velocity v and spin w before the opening half kick.
    [[gnu::always_inline]] inline void operator()(std::uint32_t i, Vec<D> v, Spin<D> w, const Vec<D>& f,
                                           const Spin<D>& tq, DriftTally& t, std::vector<std::uint32_t>& fast) const;

    // The same arithmetic as operator() for up to kRows 2D grains, component by component
    // with selects so that the compiler vectorises it. The rare cases are found after
    // the loop: a bad grain from a flag, the fast grains from their stored distances
    // (ascending, as the grain-by-grain form pushes them).
    static constexpr std::uint32_t kRows = 128;
    template <bool Closing, bool Refs>
    [[gnu::always_inline]] inline void rows_2d(std::uint32_t lo, std::uint32_t hi, DriftTally& t,
                                        std::vector<std::uint32_t>& fast) const;
  };

  Integrator(double dt, Container<D> box) : dt_(dt), box_(std::move(box)) {}

  // The drift of the state's grains for the step after the current one, the base then
  // at zb_next.
  template <class Sep>
  Drift<Sep> drift(State<D>& s, const DriftRefs<D>& refs, double zb_next, Sep sep) {
    return Drift<Sep>{0.5 * dt_, dt_, zb_next, box_.hi[D - 1], box_.lo[D - 1], refs, sep, &box_,
                      s.pos.data(), s.vel.data(), s.spin.data(), s.force.data(), s.torque.data(),
                      s.inv_mass.data(), s.inv_inertia.data(), exit_of_.data()};
  }

  // Before a drift: one tally and fast list per thread, and the exits cleared.
  void prepare(std::size_t grains, std::size_t threads);
  // A thread's entries blanked by itself as its part starts (the leader blanking them
  // would move their cache lines to its core and back); thread 0 also blanks those of
  // any threads beyond the team.
  void begin(std::size_t t, std::size_t team);
  DriftTally& tally(std::size_t t) { return tally_[t]; }
  FastList& fast(std::size_t t) { return fast_[t]; }

  // The opening half kick and the drift as a pass of their own (after prepare()).
  void kick_and_drift(State<D>& s, const DriftRefs<D>& refs, double zb_next);

  // All threads' tallies combined; the fast grains per thread and in all.
  DriftTally combined() const;
  std::span<const FastList> fast_lists() const { return fast_; }
  std::size_t fast_count() const;

  // After a drift whose combined tally is `all`: throws InstabilityError naming the first
  // grain in a bad state; removes the grains that left (true if any did).
  bool finish(State<D>& s, const DriftTally& all, bool bounds_finite);

  std::vector<Exit> take_exits() { return std::exchange(exits_, {}); }

 private:
  [[noreturn]] void report_bad_state(const State<D>& s) const;

  double dt_;
  Container<D> box_;
  std::vector<DriftTally> tally_;  // per thread
  std::vector<FastList> fast_;     // per thread
  std::vector<int> exit_of_;       // per grain: the opening it left through in this drift, or -1
  std::vector<Exit> exits_;
};

extern template class Integrator<2>;
extern template class Integrator<3>;

}  // namespace granseg

#include "engine/integrator_drift.hpp"
