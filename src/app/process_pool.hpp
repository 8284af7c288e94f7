#pragma once
// Runs child processes (the runs of `paper` and `ensemble`) a few at a time, and stops
// them cleanly on SIGINT / SIGTERM: no new one starts, the signal is passed on to those
// going (a run finishes its step and checkpoints), and the pool returns when they are gone.
#include <cstddef>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace granseg {

struct ChildExit {
  int code = -1;      // exit code, or 128 + signal
  double wall = 0;    // seconds from start to exit
  double cpu = 0;     // user + system seconds of the child
};

// Runs commands[k] for every k, `jobs` at a time. on_exit(k, exit) is called as each one
// ends; returning true asks the pool to stop as if SIGTERM had come (a run that was
// stopped by a signal sent to it alone stops the others too). Returns the signal that
// stopped the pool, 0 if every command ran to its end.
int run_process_pool(const std::vector<std::vector<std::string>>& commands, int jobs,
                     const std::function<bool(std::size_t, const ChildExit&)>& on_exit);

// How long the runs still to go take at the pace of those finished so far, `jobs` at a
// time; the ones going count as not started, so it errs long by at most one run.
class PoolPace {
 public:
  PoolPace(std::size_t runs, int jobs) : to_go_(runs), jobs_(jobs < 1 ? 1 : jobs) {}
  // One run ended; `wall` is its whole wall time when it finished (for a resumed run,
  // summed over its invocations). Returns "; N to go, about T left", or "" when nothing
  // is left or no run has finished yet.
  std::string ended(bool finished, double wall);

 private:
  std::size_t to_go_;
  int jobs_;
  std::size_t finished_ = 0;
  double finished_wall_ = 0;
};

struct Config;

// A run directory's state for a driver that starts runs again (paper, sweep): finished,
// or resumable (stopped by a signal or killed, with a checkpoint), and in both cases
// only if its config.toml is `expected` (see config_file_matches); otherwise none.
enum class RunDirState { none, finished, resumable };
RunDirState run_dir_state(const std::filesystem::path& dir, const Config& expected);

// A child that ended with `code` stopped at its checkpoint (run.json says "stopped").
bool stopped_at_checkpoint(const std::filesystem::path& dir, int code);

}  // namespace granseg
