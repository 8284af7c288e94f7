#include "app/process_pool.hpp"

#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <map>

#include <fmt/format.h>

#include "app/commands.hpp"
#include "app/stop_signal.hpp"
#include "io/run_json.hpp"
#include "scenario/config_parse.hpp"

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

std::string PoolPace::ended(bool finished, double wall) {
  if (to_go_ > 0) --to_go_;
  if (finished) {
    ++finished_;
    finished_wall_ += wall;
  }
  if (to_go_ == 0 || finished_ == 0) return "";
  const double rounds = std::ceil(static_cast<double>(to_go_) / jobs_);
  const double left = rounds * finished_wall_ / static_cast<double>(finished_);
  if (left < 60) return fmt::format("; {} to go, under a minute left", to_go_);
  if (left < 5400) return fmt::format("; {} to go, about {:.0f} min left", to_go_, left / 60);
  return fmt::format("; {} to go, about {:.1f} h left", to_go_, left / 3600);
}

RunDirState run_dir_state(const std::filesystem::path& dir, const Config& expected) {
  if (!config_file_matches((dir / "config.toml").string(), expected)) return RunDirState::none;
  const std::string status = read_run_status(dir / "run.json");
  if (status == "finished") return RunDirState::finished;
  // "running" (killed) or "stopped" (signal): its last checkpoint carries on exactly.
  std::error_code ec;
  if ((status == "running" || status == "stopped") &&
      std::filesystem::is_regular_file(dir / "checkpoint" / "state.bin", ec))
    return RunDirState::resumable;
  return RunDirState::none;
}

bool stopped_at_checkpoint(const std::filesystem::path& dir, int code) {
  return code != 0 && read_run_status(dir / "run.json") == "stopped";
}

}  // namespace granseg
