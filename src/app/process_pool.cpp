#include "app/process_pool.hpp"

#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>

#include <cerrno>
#include <chrono>
#include <map>

#include "app/commands.hpp"
#include "app/stop_signal.hpp"

namespace granseg {

int run_process_pool(const std::vector<std::vector<std::string>>& commands, int jobs,
                     const std::function<bool(std::size_t, const ChildExit&)>& on_exit) {
  using Clock = std::chrono::steady_clock;
  StopSignalGuard guard;
  std::map<pid_t, std::pair<std::size_t, Clock::time_point>> running;
  std::size_t next = 0;
  int stop = 0;
  bool passed_on = false;
  while (true) {
    if (stop == 0) stop = stop_signal();
    if (stop != 0 && !passed_on) {
      for (const auto& [pid, started] : running) ::kill(pid, stop);
      passed_on = true;
    }
    while (stop == 0 && next < commands.size() && static_cast<int>(running.size()) < jobs) {
      running[spawn_process(commands[next])] = {next, Clock::now()};
      ++next;
    }
    if (running.empty()) return stop;
    int status = 0;
    rusage ru{};
    const pid_t pid = wait4(-1, &status, 0, &ru);
    if (pid < 0) {
      if (errno == EINTR) continue;  // a signal: passed on at the top of the loop
      return stop;
    }
    const auto it = running.find(pid);
    if (it == running.end()) continue;
    ChildExit e;
    e.code = WIFEXITED(status) ? WEXITSTATUS(status) : WIFSIGNALED(status) ? 128 + WTERMSIG(status) : 1;
    e.wall = std::chrono::duration<double>(Clock::now() - it->second.second).count();
    e.cpu = static_cast<double>(ru.ru_utime.tv_sec + ru.ru_stime.tv_sec) +
            1e-6 * static_cast<double>(ru.ru_utime.tv_usec + ru.ru_stime.tv_usec);
    const std::size_t k = it->second.first;
    running.erase(it);
    if (on_exit(k, e) && stop == 0) stop = SIGTERM;
  }
}

}  // namespace granseg
