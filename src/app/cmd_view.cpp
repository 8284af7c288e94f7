// `granseg view DIR`: the page for a run (or a folder of runs) served over HTTP until
// SIGINT or SIGTERM.
#include <fmt/format.h>
#include <pthread.h>

#include <atomic>
#include <csignal>
#include <cstdio>
#include <ctime>
#include <thread>

#include "app/commands.hpp"
#include "app/view_files.hpp"
#include "app/view_server.hpp"
#include "core/errors.hpp"

namespace granseg {
namespace fs = std::filesystem;

void run_view(const fs::path& dir, const std::string& host, int port) {
  if (port < 0 || port > 65535) throw InputError(fmt::format("view: --port {} is not a port (0 to 65535)", port));
  ViewServer server(dir, view_page_dir());
  // The server's threads start with SIGINT and SIGTERM blocked; this thread waits for them.
  sigset_t stop_signals;
  sigemptyset(&stop_signals);
  sigaddset(&stop_signals, SIGINT);
  sigaddset(&stop_signals, SIGTERM);
  sigset_t before;
  pthread_sigmask(SIG_BLOCK, &stop_signals, &before);
  const int bound = server.bind(host, port);
  const bool ipv6 = host.find(':') != std::string::npos;
  fmt::print("granseg view: {} at http://{}:{}/ (Ctrl-C ends)\n", fs::absolute(dir).lexically_normal().string(),
             ipv6 ? "[" + host + "]" : host, bound);
  std::fflush(stdout);
  std::atomic<bool> ended{false};
  std::thread serving([&] {
    server.listen();
    ended = true;
  });
  const timespec tick{0, 200'000'000};
  while (!ended) {
    const int sig = sigtimedwait(&stop_signals, nullptr, &tick);
    if (sig == SIGINT || sig == SIGTERM) break;
  }
  server.stop();
  serving.join();
  pthread_sigmask(SIG_SETMASK, &before, nullptr);
  fmt::print("granseg view: stopped\n");
}

}  // namespace granseg
