#pragma once
// One system spread over the ranks of an MPI job (`mpirun -np N granseg run`): slabs of
// whole cell columns along x, balanced by grain count at the start, each rank stepping an
// Engine over the grains it owns plus ghost copies of the grains in the columns next to
// its slab (app/slab_split.cpp says how the results stay the bits of one process).
// Rank 0 runs the run driver and tells the other ranks, which wait in follow(), how many
// steps to take; after each stretch the whole state is gathered on rank 0 in the order
// one process would hold it, and the outputs are written there only.
#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "engine/engine.hpp"

namespace granseg {

namespace sweep_detail {
// Defined in cmd_sweep.cpp: the launcher's rank count and this process's rank (1 and 0
// when not launched by mpirun, Hydra or srun).
int launched_ranks();
int launched_rank();
}  // namespace sweep_detail

// MPI initialised (threads funnelled through the main one) for a scope, and finalised
// at its end unless it was initialised before. Without MPI in the build: InputError.
class MpiScope {
 public:
  MpiScope();
  ~MpiScope();
  MpiScope(const MpiScope&) = delete;
  MpiScope& operator=(const MpiScope&) = delete;

 private:
  bool owns_ = false;
};

// Ends every rank of the job at once with `code` (after a message on this rank).
[[noreturn]] void abort_job(int code);

// Communication of a run's ranks, summed over the steps this rank took.
struct CommTally {
  double bytes = 0;    // sent by this rank (ghosts and migrations)
  double seconds = 0;  // spent in ghost exchange, migrations and the per-step reduction
  std::int64_t steps = 0, migrations = 0;
};

template <int D>
class SlabSplit {
 public:
  // Collective: every rank passes the same parameters and the same whole state (in the
  // one-process order). forces_valid as for Engine. InputError when the box has fewer
  // cell columns along x than there are ranks, or the container has openings.
  SlabSplit(EngineParams<D> params, const State<D>& whole, bool forces_valid);
  // What the constructor refuses, from the parameters alone (the same on every rank).
  static void check(const EngineParams<D>& params, int ranks);
  ~SlabSplit();
  SlabSplit(const SlabSplit&) = delete;
  SlabSplit& operator=(const SlabSplit&) = delete;

  // Rank 0: `steps` steps on every rank (the others in follow()), then the whole state
  // gathered here.
  void advance(std::int64_t steps);
  // Rank 0: lets the other ranks' follow() return.
  void finish();
  // The other ranks: steps as rank 0 asks, until its finish().
  void follow();

  // Rank 0: the whole state as one process would hold it after the last advance.
  const State<D>& whole() const;
  // The largest overlap of the last step, over every rank (rank 0).
  double max_overlap() const;
  // This rank's engine (its slab's grains and the ghosts).
  Engine<D>& local();
  const Engine<D>& local() const;
  int rank() const;
  int ranks() const;
  // Cell columns along x, their width, and the first column of each rank's slab.
  int columns() const;
  double column_width() const;
  const std::vector<int>& slab_starts() const;
  CommTally comm() const;
  void reset_comm();
  // Collective: the bytes and steps summed over the ranks, the seconds the slowest's.
  CommTally comm_over_ranks() const;
  // Collective: the largest of every rank's x.
  double max_over_ranks(double x) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

extern template class SlabSplit<2>;
extern template class SlabSplit<3>;

}  // namespace granseg
