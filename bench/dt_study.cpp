// The time-step convergence study behind the default run.dt (README, "Time step").
// 1. Head-on collision of two unit discs under the paper's WCA law with gamma_n = 5:
//    the restitution coefficient against dt (its dt -> 0 limit is the exact value).
// 2. The paper's bed (a 36-wide slice of the Fig. 2 system): the time-averaged kinetic
//    energy per grain and the mean height of the grains over cycles 10..40, against dt.
#include <fmt/format.h>

#include <cmath>

#include "engine/engine.hpp"
#include "measure/species_summary.hpp"
#include "scenario/config_parse.hpp"
#include "app/run_setup.hpp"

using namespace granseg;

namespace {

double restitution(double dt, double speed) {
  EngineParams<2> p;
  p.law = WcaLaw{1.0};
  p.damping = {5.0, 5.0, 0.5, true};
  p.g = 0;
  p.dt = dt;
  p.sort_every = 0;
  auto& box = p.container;
  box.lo[0] = -10; box.hi[0] = 10; box.kind[0] = Boundary::open;
  box.lo[1] = -10; box.hi[1] = 10; box.kind[1] = Boundary::open;
  State<2> s;
  s.add(Species::small, 1.0, Vec2{{-0.6, 0.0}}, 1.0);
  s.add(Species::small, 1.0, Vec2{{0.6, 0.0}}, 1.0);
  s.vel[0][0] = 0.5 * speed;
  s.vel[1][0] = -0.5 * speed;
  Engine<2> e(p, s);
  const auto steps = static_cast<std::int64_t>(std::ceil(2.0 / dt));
  e.advance(steps);
  return (e.state().vel[1][0] - e.state().vel[0][0]) / speed;
}

struct BedStats { double ke, height, seconds; };

BedStats bed(double dt) {
  Config c = default_config();
  c.system.width = 36;
  c.base.teeth = 4;
  c.run.dt = dt;
  c.run.settle_cycles = 10;
  RunSetup<2> setup = make_run_setup<2>(c);
  Engine<2> e(std::move(setup.params), std::move(setup.initial));
  const auto spc = static_cast<std::int64_t>(std::llround(1.0 / (c.base.frequency * dt)));
  e.advance(-e.state().step + 10 * spc);  // settle, then 10 cycles of vibration
  double ke = 0, h = 0;
  int n = 0;
  for (int k = 0; k < 30 * 20; ++k) {  // 20 samples a cycle for 30 cycles
    e.advance(spc / 20);
    const auto m = summarise(e.state());
    ke += m.kinetic_energy;
    h += (m.com_large_z * static_cast<double>(m.large) + m.com_small_z * static_cast<double>(m.small)) /
         static_cast<double>(m.large + m.small);
    ++n;
  }
  return {ke / n, h / n, 0};
}

}  // namespace

int main() {
  fmt::print("# WCA head-on collision of unit discs, gamma_n = 5, impact speed 2.5\n");
  fmt::print("{:>10} {:>12} {:>12}\n", "dt", "e", "e - e(1e-5)");
  const double exact = restitution(1e-5, 2.5);
  for (double dt : {0.01, 0.005, 0.0025, 0.001, 0.0005}) {
    const double e = restitution(dt, 2.5);
    fmt::print("{:>10} {:>12.6f} {:>12.2e}\n", dt, e, e - exact);
  }
  fmt::print("\n# bed of the Fig. 2 system (width 36, 4 teeth), mean over cycles 10..40\n");
  fmt::print("{:>10} {:>14} {:>14}\n", "dt", "KE per grain", "mean height");
  for (double dt : {0.01, 0.005, 0.0025, 0.00125}) {
    const BedStats b = bed(dt);
    fmt::print("{:>10} {:>14.5f} {:>14.5f}\n", dt, b.ke, b.height);
  }
}
