#pragma once
// The error classes that map to the contract's exit codes.
#include <stdexcept>
#include <string>

namespace granseg {

// Bad input: config, arguments, files. Exit code 2. The message is one line that
// names the key or file and says what is wrong.
struct InputError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// The simulation became unstable (NaN, excessive overlap, escape). Exit code 3.
struct InstabilityError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Output could not be written (disk full, unwritable directory). Exit code 1.
struct OutputError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Work stopped by SIGINT or SIGTERM after writing its checkpoints (run.json says
// "stopped"; `granseg resume` or the same `paper` command carries on). The app prints
// the message and then ends by that same signal, as a shell expects of a program that
// caught it to clean up: a script looping over runs stops at Ctrl-C instead of going on.
struct StoppedError : std::runtime_error {
  StoppedError(const std::string& what, int sig) : std::runtime_error(what), signal_number(sig) {}
  int signal_number;
};

}  // namespace granseg
