#pragma once
// The table of the paper's experiments (Rapaport, "A new mechanism for granular
// segregation") behind `granseg paper FIG`: for each figure, the runs it needs as
// --set overrides of the default (Fig. 2) config, at the paper's size, at a reduced
// size that finishes in minutes (--quick), and at a size of seconds for the tests.
#include <string>
#include <vector>

namespace granseg {

enum class PaperScale {
  full,   // the paper's sizes: width 180, 16000+ cycles, 6 runs per ensemble
  quick,  // `--quick`: width 90 with the paper's tooth widths, ~1000 cycles, 2 runs
  tiny,   // GRANSEG_PAPER_SCALE=tiny: seconds, to exercise the machinery in tests
};

// What the figure step draws from the finished runs.
enum class PaperFigure {
  strip,         // fig1: stacked snapshots of one run
  profiles,      // fig2: concentration profiles of an ensemble mean
  com,           // fig3, laws: centre of mass of the large grains, several ensembles
  trajectories,  // fig4: the last trajectory points of several runs, one panel each
  flow,          // flow: mean horizontal velocity against height
  cylinder,      // fig5: rendering of the last snapshot and radial centres of mass
  separator,     // separator: purity maps of the operating sweep, the best point drawn
};

struct PaperVariant {
  std::string name;               // folder under OUT (and the label in figures)
  std::vector<std::string> sets;  // --set KEY=VALUE overrides of the default config
  int runs = 1;                   // > 1: an ensemble in name/run-NN, averaged into name/mean
};

struct PaperExperiment {
  std::string name;     // fig1 ... fig5, flow, laws, separator
  std::string caption;  // what the paper's figure shows
  PaperFigure figure = PaperFigure::com;
  PaperScale scale = PaperScale::full;
  double width = 180;   // container width (cylinder: diameter) at this scale
  double cycles = 0;    // vibration cycles of every run
  std::vector<PaperVariant> variants;
  std::vector<double> strip_cycles;  // fig1: the snapshots stacked in the strip
};

// fig1, fig2, fig3, fig4, fig5, flow, laws, separator.
const std::vector<std::string>& paper_experiment_names();

// The experiment called `name` at `scale`; an unknown name is an InputError that
// lists the known ones.
PaperExperiment paper_experiment(const std::string& name, PaperScale scale);

const char* scale_name(PaperScale scale);

}  // namespace granseg
