#pragma once
// SIGINT and SIGTERM as a request to stop cleanly. A run finishes its step, writes a
// checkpoint and says "stopped" in run.json; a command that runs child processes
// (paper, ensemble) passes the signal on to them, waits for their checkpoints and
// stops without drawing anything from half-finished runs.

namespace granseg {

// While one exists, SIGINT and SIGTERM are recorded (stop_signal) instead of ending
// the process; the previous handlers come back when it goes. The handlers are set
// without SA_RESTART, so a blocking waitpid returns (EINTR) when a signal arrives.
class StopSignalGuard {
 public:
  StopSignalGuard();
  ~StopSignalGuard();
  StopSignalGuard(const StopSignalGuard&) = delete;
  StopSignalGuard& operator=(const StopSignalGuard&) = delete;
};

// The last SIGINT or SIGTERM received since the newest guard was made; 0 if none.
int stop_signal();

}  // namespace granseg
