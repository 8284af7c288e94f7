#include "app/stop_signal.hpp"

#include <signal.h>

#include <atomic>

namespace granseg {
namespace {

std::atomic<int> g_stop_signal{0};
struct sigaction g_old_int, g_old_term;

extern "C" void on_stop_signal(int sig) { g_stop_signal.store(sig); }

}  // namespace

StopSignalGuard::StopSignalGuard() {
  g_stop_signal.store(0);
  struct sigaction sa{};
  sa.sa_handler = on_stop_signal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = 0;  // no SA_RESTART: a parent blocked in waitpid wakes up to pass it on
  sigaction(SIGINT, &sa, &g_old_int);
  sigaction(SIGTERM, &sa, &g_old_term);
}

StopSignalGuard::~StopSignalGuard() {
  sigaction(SIGINT, &g_old_int, nullptr);
  sigaction(SIGTERM, &g_old_term, nullptr);
}

int stop_signal() { return g_stop_signal.load(); }

}  // namespace granseg
