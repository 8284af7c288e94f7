#pragma once
// What the engine's threading offers outside it: whether a team of threads suits this
// process, and what handing a part to it costs (engine/team.hpp).
#include <vector>

namespace granseg {

// A team of `threads` suits: more than one thread, each with a processor of its own, and
// OMP_WAIT_POLICY not passive.
bool team_suits(int threads);

// The median time, in seconds, a team of `threads` takes to run an empty part, over
// `parts` parts: the cost of sharing any part beyond its work, at this moment.
double team_hand_off_seconds(int threads, int parts);

// Every one of those times.
std::vector<double> team_hand_off_samples(int threads, int parts);

}  // namespace granseg
