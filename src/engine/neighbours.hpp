#pragma once
// The neighbour lists and when to rebuild them. The grain lists (engine/grain_lists.hpp)
// are rebuilt when some pair may have come a skin closer since their build, bounded by
// twice the largest displacement from a guess of the bed's common motion (extrapolated
// from the last two steps' displacement boxes; 0 right after a build) and by the diagonal
// of the displacements' bounding box, so that a bed thrown up as a whole costs nothing.
// When that bound passes the skin, the lists are kept if no fast grain (more than half a
// skin from the guess) is in range of a partner its lists lack. The base lists
// (engine/base_lists.hpp) are rebuilt when a grain has moved its own slack in the base
// frame. Every sort_every steps the grain arrays are reordered cell by cell, which keeps
// neighbours close in memory. The forces never depend on when the lists are rebuilt.
#include <cstddef>
#include <span>

#include "engine/base_lists.hpp"
#include "engine/drift_tally.hpp"
#include "engine/engine_params.hpp"
#include "engine/grain_lists.hpp"
#include "engine/state.hpp"
#include "engine/step_timings.hpp"
#include "engine/thread_blocks.hpp"

namespace granseg {

template <int D>
class Neighbours {
 public:
  explicit Neighbours(const EngineParams<D>& p);

  // Both lists built from scratch, the base at height zb.
  void build(const State<D>& s, const EngineParams<D>& p, double zb, StepTimings& t);

  // Before a drift: the guess of the common motion, and what the drift measures from.
  DriftRefs<D> drift_refs(const EngineParams<D>& p);
  // After a drift whose combined tally is `all`: the bounds on how far pairs and grains
  // have moved since the builds.
  void note_drift(const DriftTally& all);
  bool bounds_finite() const;

  // At each step, the base at zb: the spatial sort when due (the state reordered), then
  // the rebuilds the bounds ask for; `fast` are the last drift's fast grains.
  void refresh(State<D>& s, const EngineParams<D>& p, double zb, std::span<const FastList> fast,
               std::size_t fast_count, StepTimings& t);

  // Grains were added or removed, or the arrays reordered: rebuild at the next refresh.
  void invalidate() { valid_ = false; }

  const GrainLists<D>& grains() const { return grains_; }
  const BaseLists<D>& base() const { return base_; }
  ThreadBlocks& blocks() { return blocks_; }
  const ThreadBlocks& blocks() const { return blocks_; }

 private:
  void rebuild_grains(const State<D>& s, const EngineParams<D>& p, StepTimings& t);
  void rebuild_base(const State<D>& s, const EngineParams<D>& p, double zb, StepTimings& t);

  GrainLists<D> grains_;
  BaseLists<D> base_;
  ThreadBlocks blocks_;
  bool valid_ = false;
  double grain_drift_ = 0;     // bound on how much closer any pair has come since the build
  double max_disp2_base_ = 0;  // largest (base-frame displacement / slack)^2
  // Centres of the last two drifts' displacement boxes, and the guess made from them.
  double drift_centre_[3] = {0, 0, 0}, drift_centre_prev_[3] = {0, 0, 0};
  Vec<D> guess_{};
};

extern template class Neighbours<2>;
extern template class Neighbours<3>;

}  // namespace granseg
