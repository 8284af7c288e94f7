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

// A run stopped by SIGINT or SIGTERM after writing its checkpoint (run.json says
// "stopped"; `granseg resume` carries on). Not a success: exit code 1.
struct StoppedError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

}  // namespace granseg
