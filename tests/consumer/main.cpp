// Steps a small 2D bed through its settling and a few cycles, and prints what it sees.
#include <granseg/granseg.hpp>

#include <cstdio>

int main() {
  try {
    granseg::Simulation sim({{"system.width", "24"}, {"base.teeth", "3"}, {"grains.layers", "4"},
                             {"run.settle_cycles", "2"}},
                            "", 3);
    sim.advance(2000);
    const auto r = sim.positions();
    std::printf("%s\ngrains %zu, step %lld, cycle %g, first grain at (%g, %g)\n", granseg::version().c_str(),
                sim.grains(), static_cast<long long>(sim.step()), sim.cycle(), r[0][0], r[0][1]);
    granseg::Simulation bad({{"base.teth", "3"}});
  } catch (const granseg::Error& e) {
    std::printf("error (%s): %s\n", e.kind() == granseg::ErrorKind::input ? "input" : "other", e.what());
    return e.kind() == granseg::ErrorKind::input ? 0 : 1;
  }
  return 1;  // the bad key was accepted
}
