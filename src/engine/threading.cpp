#include "engine/threading.hpp"

#include "engine/team.hpp"

namespace granseg {

bool team_suits(int threads) { return Team::suits(threads); }
double team_hand_off_seconds(int threads, int parts) { return Team::hand_off_seconds(threads, parts); }
std::vector<double> team_hand_off_samples(int threads, int parts) { return Team::hand_off_samples(threads, parts); }

}  // namespace granseg
