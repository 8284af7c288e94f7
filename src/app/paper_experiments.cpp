#include "app/paper_experiments.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "core/errors.hpp"
#include "scenario/config_parse.hpp"

namespace granseg {

namespace {

// Sizes of one scale. The paper's box is 180 wide with 20 teeth (tooth width 9); the
// reduced scales keep the tooth widths and shrink the box, so the stratified flow that
// drives the segregation is unchanged and only the distance to travel is shorter.
struct Size {
  double width = 180;        // box of fig1-fig4 and laws
  double flow_width = 90;    // periodic box of the flow profile (90 wide, 10 teeth)
  double cylinder = 180;     // fig5 diameter
  double cyl_tooth = 0;      // fig5 tooth width (0: radius / 11, the paper's 11 grooves)
  double layers = 8;         // nominal layers
  double cyl_layers = 8;
  double cycles = 16000;       // fig1, laws
  double fig2_cycles = 16000;
  double fig3_cycles = 16000;
  double fig4_cycles = 35000;  // fig4: trajectories once segregation has ended
  double flow_cycles = 4000;
  double cyl_cycles = 2000;
  double sep_cycles = 6000;  // separator: each point of the operating sweep
  int runs = 6;              // runs per ensemble
  double settle = 20;        // run.settle_cycles
  double series_every = 10, profile_every = 500, flow_every = 500, snapshot_every = 1000;
  double trajectory_every = 100;
};

Size size_of(PaperScale scale) {
  switch (scale) {
    case PaperScale::full:
      return {};
    case PaperScale::quick:
      // Large grains of 1.4 (1.2) reach the wall of a width-90 box in about 800 (2000+)
      // cycles; fig3's 16 runs get the fewest cycles, as its curves have separated by 1000.
      return {.width = 90, .cylinder = 60, .cyl_tooth = 8.2, .cycles = 1600, .fig2_cycles = 2000,
              .fig3_cycles = 1000, .fig4_cycles = 1600, .flow_cycles = 600, .cyl_cycles = 300, .sep_cycles = 2500,
              .runs = 2, .profile_every = 250, .flow_every = 100, .snapshot_every = 400};
    case PaperScale::tiny:
      break;
  }
  // Seconds: a box 36 wide; six layers and 192 cycles where the tests check the direction of
  // the segregation (fig1, fig3), a few cycles elsewhere.
  return {.width = 36, .flow_width = 36, .cylinder = 16, .cyl_tooth = 4, .layers = 6, .cyl_layers = 3,
          .cycles = 192, .fig2_cycles = 16, .fig3_cycles = 192, .fig4_cycles = 16, .flow_cycles = 16,
          .cyl_cycles = 4, .sep_cycles = 16, .runs = 2, .settle = 4, .series_every = 1, .profile_every = 4,
          .flow_every = 4, .snapshot_every = 4, .trajectory_every = 2};
}

// The tooth count that keeps the paper's tooth width (paper_teeth teeth over
// paper_width) in a box `width` wide.
int scaled_teeth(int paper_teeth, double paper_width, double width) {
  return std::max(1, static_cast<int>(std::lround(paper_teeth * width / paper_width)));
}

std::string num(double v) { return format_toml_double(v); }

// Overrides every run of an experiment shares: size, layers, length and output intervals.
std::vector<std::string> common(const Size& s, double width, double layers, double cycles) {
  return {"system.width=" + num(width),
          "grains.layers=" + num(layers),
          "run.cycles=" + num(cycles),
          "run.settle_cycles=" + num(s.settle),
          "output.series_every=" + num(s.series_every),
          "output.profile_every=" + num(std::min(s.profile_every, cycles)),
          "output.flow_every=" + num(std::min(s.flow_every, cycles)),
          "output.snapshot_every=" + num(std::min(s.snapshot_every, cycles)),
          "output.checkpoint_every=" + num(std::min(500.0, cycles))};
}

std::vector<std::string> plus(std::vector<std::string> a, const std::vector<std::string>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

// Box experiments with a bidisperse mixture: large diameter d, fraction 15%, and the
// paper's `teeth` over 180 scaled to the box.
std::vector<std::string> mixture(const Size& s, double layers, double cycles, double d, int teeth) {
  return plus(common(s, s.width, layers, cycles),
              {"grains.large.diameter=" + num(d), "grains.large.fraction=0.15",
               fmt::format("base.teeth={}", scaled_teeth(teeth, 180, s.width))});
}

std::string dname(double d) { return fmt::format("{:.1f}", d); }

// ---- Each experiment's runs at a scale: its width and cycles, and its variants ----

void fig1(const Size& s, PaperScale, PaperExperiment& e) {
  auto sets = mixture(s, s.layers, s.cycles, 1.4, 20);
  sets.push_back("output.snapshot_every=" + num(s.cycles / 16));
  e.variants.push_back({"run", sets, 1});
  // The paper's stages 0, 1000, 2000, 4000, 16000 of 16000 cycles, scaled to the run.
  for (double f : {0.0, 1.0 / 16, 2.0 / 16, 4.0 / 16, 1.0}) e.strip_cycles.push_back(f * s.cycles);
}

void fig2(const Size& s, PaperScale, PaperExperiment& e) {
  e.cycles = s.fig2_cycles;
  e.variants.push_back({"ensemble", mixture(s, s.layers, s.fig2_cycles, 1.2, 20), s.runs});
}

void fig3(const Size& s, PaperScale, PaperExperiment& e) {
  e.cycles = s.fig3_cycles;
  for (int teeth : {20, 40})
    for (double d : {1.2, 1.3, 1.4, 1.5})
      e.variants.push_back(
          {fmt::format("d{}-teeth{}", dname(d), teeth), mixture(s, s.layers, s.fig3_cycles, d, teeth), s.runs});
}

void fig4(const Size& s, PaperScale scale, PaperExperiment& e) {
  e.cycles = s.fig4_cycles;
  // At reduced widths 2% of the grains is a handful of tracks; a larger share keeps the
  // panels as readable as the paper's.
  const double fraction = scale == PaperScale::full ? 0.02 : 0.06;
  for (auto [d, teeth] : {std::pair{1.4, 20}, std::pair{1.2, 20}, std::pair{1.2, 80}}) {
    auto sets = mixture(s, s.layers, s.fig4_cycles, d, teeth);
    sets.push_back("output.trajectory_fraction=" + num(fraction));
    sets.push_back("output.trajectory_every=" + num(s.trajectory_every));
    e.variants.push_back({fmt::format("d{}-teeth{}", dname(d), teeth), sets, 1});
  }
}

void flow(const Size& s, PaperScale, PaperExperiment& e) {
  e.width = s.flow_width;
  e.cycles = s.flow_cycles;
  auto sets = plus(common(s, s.flow_width, s.layers, s.flow_cycles),
                   {"grains.large.fraction=0", "system.sides=periodic",
                    fmt::format("base.teeth={}", scaled_teeth(10, 90, s.flow_width))});
  e.variants.push_back({"ensemble", sets, s.runs});
}

// Stiffnesses that give about the WCA overlap under the weight of the bed (~8 grains of
// weight 5, F ~ 40; WCA then sits at 0.97 sigma): linear F = k x gives 0.027, Hertz
// F = k x^1.5 gives 0.056. Both contacts then last about 0.05, ten steps of the default dt.
void laws(const Size& s, PaperScale, PaperExperiment& e) {
  const std::vector<std::pair<std::string, std::vector<std::string>>> laws{
      {"wca", {"contact.law=wca"}},
      {"linear", {"contact.law=linear", "contact.stiffness=1500.0"}},
      {"hertz", {"contact.law=hertz", "contact.stiffness=3000.0"}}};
  for (const auto& [law, extra] : laws)
    e.variants.push_back({law, plus(mixture(s, s.layers, s.cycles, 1.2, 20), extra), s.runs});
}

void fig5(const Size& s, PaperScale, PaperExperiment& e) {
  e.width = s.cylinder;
  e.cycles = s.cyl_cycles;
  auto sets = plus(common(s, s.cylinder, s.cyl_layers, s.cyl_cycles),
                   {"system.dimension=3", "system.geometry=cylinder", "grains.large.diameter=1.5",
                    "grains.large.fraction=0.33", "contact.transverse=false", "base.teeth=11"});
  if (s.cyl_tooth > 0) sets.push_back("base.tooth_width=" + num(s.cyl_tooth));
  // Checkpoints every 50 cycles keep a killed paper-size run's loss small (a signal
  // checkpoints at once).
  sets.push_back("output.checkpoint_every=" + num(std::min(50.0, s.cyl_cycles)));
  e.variants.push_back({"run", sets, 1});
}

// Rates per unit width as at the paper's width: 0.5, 1 and 2 grains per cycle over 180;
// the bed starts at the paper's 8 layers. Large-outlet windows 3 high from mid-bed to the
// top of the bed (surface near z = 10); the small outlet, 1.5 high, holds the bed up.
void separator(const Size& s, PaperScale scale, PaperExperiment& e) {
  e.cycles = s.sep_cycles;
  const double w = s.width;
  const double per = w / 180.0;
  const bool tiny = scale == PaperScale::tiny;
  const std::vector<double> rates = tiny ? std::vector<double>{2, 4} : std::vector<double>{0.5 * per, per, 2 * per};
  const std::vector<double> heights = tiny ? std::vector<double>{3, 5} : std::vector<double>{5, 8, 11};
  const double feed_half = std::max(2.0, w / 36.0);  // feed over the middle 1/18 of the box
  for (double rate : rates)
    for (double h : heights) {
      auto sets = plus(mixture(s, tiny ? 3.0 : 8.0, s.sep_cycles, 1.4, 20),
                       {fmt::format("feed.x=[{}, {}]", num(0.5 * w - feed_half), num(0.5 * w + feed_half)),
                        "feed.rate=" + num(rate), "outlets.0.wall=\"left\"",
                        fmt::format("outlets.0.z=[{}, {}]", num(h), num(h + 3.0)), "outlets.1.wall=\"right\"",
                        "outlets.1.z=[2.0, 3.5]",
                        "output.snapshot_every=" + num(std::max(1.0, std::round(s.sep_cycles / 50.0)))});
      e.variants.push_back({fmt::format("rate{}-z{}", num(rate), num(h)), sets, 1});
    }
}

// The experiments: name, what the paper's figure shows, how it is drawn, its runs.
struct ExperimentEntry {
  const char* name;
  const char* caption;
  PaperFigure figure;
  void (*runs)(const Size&, PaperScale, PaperExperiment&);
};

constexpr ExperimentEntry kExperiments[] = {
    {"fig1", "Fig. 1: snapshots of the segregation, 15% large grains of diameter 1.4, 20 teeth; large grains dark",
     PaperFigure::strip, fig1},
    {"fig2", "Fig. 2: concentration profiles of large (solid) and small (dashed) grains at several stages; large "
             "diameter 1.2, 15%, 20 teeth",
     PaperFigure::profiles, fig2},
    {"fig3", "Fig. 3: centre of mass of the large grains against time for large diameters 1.2-1.5, 20 (solid) and "
             "40 (dashed) teeth",
     PaperFigure::com, fig3},
    {"fig4", "Fig. 4: trajectories of 2% of the grains after segregation has ended, five points at 100-cycle "
             "intervals (large black), for (1.4, 20), (1.2, 20), (1.2, 80)",
     PaperFigure::trajectories, fig4},
    {"fig5", "Fig. 5: 3D cylinder with 11 concentric grooves, large grains 1.5 at 33%, no transverse damping; large "
             "grains should move outwards",
     PaperFigure::cylinder, fig5},
    {"flow", "Stratified flow: mean horizontal velocity against height for one grain size, periodic sides, width "
             "90, 10 teeth",
     PaperFigure::flow, flow},
    {"laws", "Contact laws: the Fig. 2 system with WCA, linear and Hertzian repulsion; centre of mass of the large "
             "grains against time",
     PaperFigure::com, laws},
    {"separator", "Separator: the device the paper proposes, fed continuously near the centre (15% large of "
                  "diameter 1.4, 20 teeth), large outlet high on the left wall, small outlet low on the right; an "
                  "operating sweep over feed rate and large-outlet height",
     PaperFigure::separator, separator},
};

}  // namespace

const char* scale_name(PaperScale scale) {
  switch (scale) {
    case PaperScale::full: return "full";
    case PaperScale::quick: return "quick";
    case PaperScale::tiny: return "tiny";
  }
  return "?";
}

const std::vector<std::string>& paper_experiment_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n;
    for (const auto& e : kExperiments) n.emplace_back(e.name);
    return n;
  }();
  return names;
}

PaperExperiment paper_experiment(const std::string& name, PaperScale scale) {
  for (const auto& entry : kExperiments) {
    if (name != entry.name) continue;
    const Size s = size_of(scale);
    PaperExperiment e;
    e.name = name;
    e.caption = entry.caption;
    e.figure = entry.figure;
    e.scale = scale;
    e.width = s.width;
    e.cycles = s.cycles;
    entry.runs(s, scale, e);
    return e;
  }
  std::string known;
  for (const auto& n : paper_experiment_names()) known += (known.empty() ? "" : ", ") + n;
  throw InputError(fmt::format("paper: unknown figure '{}' (known: {})", name, known));
}

}  // namespace granseg
