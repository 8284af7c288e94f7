#pragma once
// `granseg run` and `granseg resume`: drives the engine through settling and the
// vibrated run, feeds the observers and writers on their schedules, checkpoints,
// shows progress and keeps run.json truthful.
#include <filesystem>
#include <optional>

#include "scenario/config.hpp"

namespace granseg {

struct RunOptions {
  std::filesystem::path out = "runs/latest";
  int threads = 0;        // 0: the config's run.threads (0 there: all cores)
  bool quiet = false;
  bool progress = true;   // shown only on a terminal anyway
};

// Runs a fresh simulation into options.out. Throws InputError, InstabilityError,
// OutputError (the app maps them to exit codes).
void run_simulation(const Config& cfg, const RunOptions& options);

// Continues the run in `dir` from its last checkpoint: to its planned end, or for
// `more_cycles` cycles past the checkpoint.
void resume_simulation(const std::filesystem::path& dir, std::optional<double> more_cycles,
                       const RunOptions& options);

// Sets the OpenMP thread count (0: all cores) and returns what was set.
int set_threads(int requested);

}  // namespace granseg
