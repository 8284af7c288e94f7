#pragma once
// The forces of the current state, from the neighbour lists, in one sweep per thread.
//
// Each grain's force is summed in one order whatever the thread count: gravity (and the
// settling drag), its lower partners in ascending order, its own row (its higher
// partners, ascending), then the base. Each thread owns a block of grains
// (engine/thread_blocks.hpp) and sweeps it in ascending order, adding each pair's force
// to both grains at once, so that a grain's sum is complete when the sweep has passed it.
// The pairs whose partner lies in a later block (crossing pairs) are computed first,
// into a buffer, and taken from there by both sides in their places. Pairs out of range
// add nothing: skipping them leaves the sums' bits as adding zeros would (a sum that
// starts at +0 never becomes -0).
//
// The sweep takes a chunk of rows at a time: the chunk's in-range contacts are staged
// (engine/staged_contacts.hpp: the chunk's pairs in list order, then its base contacts),
// their forces computed in one loop without a branch per contact (the compiler
// vectorises it), then added to the grains. Grain i's terms come from rows <= i only,
// so adding the chunk's pairs, then the rows' crossing pairs, then the base contacts
// keeps each grain's order. Once a chunk's sums are in, its grains are kicked (their
// higher partners, not yet kicked, read their velocities no more) and, inside
// Engine::advance, drifted into the next step (the same arithmetic as a pass of its own).
// Without the transverse force no contact makes a torque: only normal forces are
// computed and no torques summed.
#include <atomic>
#include <cstdint>
#include <vector>

#include "engine/drift_tally.hpp"
#include "engine/engine_params.hpp"
#include "engine/integrator.hpp"
#include "engine/neighbours.hpp"
#include "engine/staged_contacts.hpp"
#include "engine/state.hpp"

namespace granseg {

// What the sweep does with each chunk of grains once their forces are complete.
enum class SweepThen {
  nothing,        // forces only
  kick,           // the closing half kick
  kick_and_drift  // and the next step's opening half kick and drift
};

// The contact that overlapped most in a thread's part of a sweep (j: the partner; base:
// a base contact), for the message when it is too much.
struct alignas(64) WorstContact {
  double overlap = 0;
  std::uint32_t i = 0, j = 0;
  bool base = false;
};

// Per block: the last sweep whose crossing pairs into the block are in the buffer (the
// lower partner's thread waits for it before it sums or moves those grains).
struct alignas(64) SweepReady {
  std::atomic<std::uint64_t> sweep{0};
};

template <int D>
class ForceSweep {
 public:
  // The forces of the state's positions and velocities (the lists must be current),
  // zb and vb the base's height and velocity; with kick_and_drift the drift uses refs
  // and the integrator's per-thread tallies (prepared by the caller) towards zb_next.
  template <SweepThen Then>
  void run(State<D>& s, const EngineParams<D>& p, Neighbours<D>& nb, Integrator<D>& integrator,
           const DriftRefs<D>& refs, double zb, double vb, double zb_next);

  // The largest overlap of the last sweep, as a share of the pair's mean diameter.
  double max_overlap() const { return max_overlap_; }


 private:
  template <SweepThen Then, bool Tr, class Law, class Map, class Sep>
  void kernel(State<D>& s, const EngineParams<D>& p, Neighbours<D>& nb, Integrator<D>& integrator,
              const DriftRefs<D>& refs, double zb, double vb, double zb_next, const Law& law, Map map, Sep sep);
  [[noreturn]] void report_overlap(const State<D>& s, const WorstContact& w) const;

  std::vector<StagedContacts<D>> staged_;  // per thread
  std::vector<Vec<D>> pair_force_;         // the crossing pairs' forces (on the lower partner)
  std::vector<Spin<D>> pair_torque_;       // and torques per diameter
  std::vector<SweepReady> ready_;
  std::uint64_t epoch_ = 0;
  std::vector<WorstContact> worst_;  // per thread
  double max_overlap_ = 0;
};

extern template class ForceSweep<2>;
extern template class ForceSweep<3>;

}  // namespace granseg
