#pragma once
// The parallel parts of a step. A part is a body that every thread of the current team
// runs; inside it, OpenMP worksharing (`omp for`) and threads_barrier() work as in any
// parallel region. With one thread no region is opened at all: libgomp's one-thread
// team still makes a futex system call at each barrier.
#include <omp.h>

#include <algorithm>
#include <cstddef>

#include "engine/team.hpp"

namespace granseg {

// Threads a part runs on (OpenMP's setting, at least one).
inline std::size_t thread_count() { return static_cast<std::size_t>(std::max(1, omp_get_max_threads())); }

// Runs body on every thread: the team's (engine/team.hpp) inside one, else a new
// region, or directly on this thread when only one is asked for.
template <class Body>
void on_threads(Body&& body) {
  if (Team* team = Team::current()) {
    team->run(body);
  } else if (omp_get_max_threads() > 1) {
#pragma omp parallel
    body();
  } else {
    body();
  }
}

// A barrier among the threads running a part.
inline void threads_barrier() {
  if (Team* team = Team::current()) {
    team->barrier();
  } else {
#pragma omp barrier
  }
}

}  // namespace granseg
