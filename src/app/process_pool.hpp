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

struct Config;

// A run directory's state for a driver that starts runs again (paper, sweep): finished,
// or resumable (stopped by a signal or killed, with a checkpoint), and in both cases
// only if its config.toml is `expected` (see config_file_matches); otherwise none.
enum class RunDirState { none, finished, resumable };
RunDirState run_dir_state(const std::filesystem::path& dir, const Config& expected);

// A child that ended with `code` stopped at its checkpoint (run.json says "stopped").
bool stopped_at_checkpoint(const std::filesystem::path& dir, int code);

}  // namespace granseg
