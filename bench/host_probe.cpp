// What the machine lets two threads of one process do, apart from any simulation: the
// figures that cap how much faster two threads can run a step than one. On a shared
// virtual machine the speed-up of two threads moves with the host's state; this program
// measures that state, so that a speed-up can be read against it. It needs two CPUs.
// Three measurements:
// 1. the team hand-off (engine/team.hpp): the round trip of an empty part, median, mean
//    and 99th percentile (a step pays it at least once);
// 2. stalls: a thread on each CPU reads the clock in a loop, both at once; the time lost
//    in gaps of over 2 us (interrupts, the host running something else) is a share of
//    each CPU's time. A team waits for the stalls of every CPU it runs on, one thread
//    only for its own;
// 3. running together: a loop over 32 KiB of its own (no data shared) timed on one CPU
//    while the other sleeps and while the other runs the same loop, alternately; the
//    median ratio. Above 1, two busy CPUs each run slower than one alone.
// Usage: granseg_host_probe [seconds of stall metering, default 1]
#include <fmt/format.h>
#include <pthread.h>
#include <sched.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdlib>
#include <thread>
#include <vector>

#include "engine/team.hpp"

namespace {

using Clock = std::chrono::steady_clock;

// Keeps the calling thread on `cpu`; a machine that does not let it (a process held to
// other CPUs) cannot be measured this way.
void pin_to(int cpu) {
  cpu_set_t set;
  CPU_ZERO(&set);
  CPU_SET(cpu, &set);
  if (pthread_setaffinity_np(pthread_self(), sizeof set, &set) != 0) {
    fmt::print(stderr, "granseg_host_probe: cannot run a thread on CPU {} (is the process held to other CPUs?)\n", cpu);
    std::exit(2);
  }
}

void hand_off() {
  std::vector<double> t = granseg::Team::hand_off_samples(2, 20000);
  double sum = 0;
  for (double x : t) sum += x;
  std::sort(t.begin(), t.end());
  fmt::print("team hand-off, {} empty parts: median {:.0f} ns, mean {:.0f} ns, 99th percentile {:.0f} ns\n", t.size(),
             1e9 * t[t.size() / 2], 1e9 * sum / static_cast<double>(t.size()), 1e9 * t[t.size() * 99 / 100]);
}

struct Stalls {
  double lost = 0, longest = 0;  // seconds
  long gaps = 0;
};

// Reads the clock for `seconds`, adding up the gaps between two reads longer than `gap`.
Stalls meter(double seconds, double gap) {
  Stalls s;
  const auto t0 = Clock::now();
  for (auto prev = t0;;) {
    const auto now = Clock::now();
    const double d = std::chrono::duration<double>(now - prev).count();
    if (d > gap) {
      s.lost += d;
      s.longest = std::max(s.longest, d);
      ++s.gaps;
    }
    prev = now;
    if (now - t0 > std::chrono::duration<double>(seconds)) return s;
  }
}

void stalls(double seconds) {
  Stalls s[2];
  std::atomic<int> ready{0};
  auto on = [&](int cpu) {
    pin_to(cpu);
    ready.fetch_add(1);
    while (ready.load() < 2) {
    }
    s[cpu] = meter(seconds, 2e-6);
  };
  std::thread other(on, 0);
  on(1);
  other.join();
  fmt::print("stalls, both CPUs metering for {} s:", seconds);
  for (int c = 0; c < 2; ++c)
    fmt::print(" CPU {} lost {:.2f}% in {} gaps over 2 us (longest {:.0f} us){}", c, 100 * s[c].lost / seconds,
               s[c].gaps, 1e6 * s[c].longest, c == 0 ? ";" : "\n");
}

// A loop that loads and stores a 32 KiB array of the thread's own (the size of a Zen 3
// core's first-level data cache), a fraction of a millisecond long.
double own_loop(std::vector<double>& a) {
  double x = 1.0;
  const std::size_t n = a.size();
  for (int pass = 0; pass < 160; ++pass)
    for (std::size_t i = 0; i < n; ++i) {
      a[i] = a[i] * 0.999 + x;
      x += a[(i + 64) & (n - 1)] * 1e-9;
    }
  return x;
}

void together(int rounds) {
  // The other thread (pinned to CPU 0) runs the loop twice over each time `go` is raised,
  // saying so as it starts, and otherwise blocks in the kernel, so that its CPU is idle.
  // CPU 1 times one loop: alone, then once the other is running (twice over, so that it
  // runs all through the timed loop).
  std::atomic<int> go{0}, running{0}, done{0};
  std::atomic<bool> stop{false};
  volatile double sink = 0;
  std::thread other([&] {
    pin_to(0);
    std::vector<double> a(4096, 1.0);
    for (;;) {
      go.wait(0);
      if (stop.load()) return;
      running.store(1);
      sink = own_loop(a);
      sink = own_loop(a);
      go.store(0);
      done.fetch_add(1);
      done.notify_one();
    }
  });
  pin_to(1);
  std::vector<double> a(4096, 1.0), alone, both;
  sink = own_loop(a);  // warm
  auto timed = [&] {
    const auto t0 = Clock::now();
    sink = own_loop(a);
    return std::chrono::duration<double>(Clock::now() - t0).count();
  };
  for (int r = 0; r < rounds; ++r) {
    alone.push_back(timed());
    const int before = done.load();
    running.store(0);
    go.store(1);
    go.notify_one();
    while (running.load() == 0) {
    }
    both.push_back(timed());
    done.wait(before);
  }
  stop.store(true);
  go.store(1);
  go.notify_one();
  other.join();
  std::vector<double> ratio(alone.size());
  for (std::size_t k = 0; k < ratio.size(); ++k) ratio[k] = both[k] / alone[k];
  std::sort(ratio.begin(), ratio.end());
  std::sort(alone.begin(), alone.end());
  fmt::print("running together: a loop over 32 KiB of its own took {:.3f}x as long on CPU 1 while CPU 0 ran it too "
             "as while CPU 0 was idle (median of {} alternations; {:.2f} ms alone)\n",
             ratio[ratio.size() / 2], ratio.size(), 1e3 * alone[alone.size() / 2]);
}

}  // namespace

int main(int argc, char** argv) {
  const double seconds = argc > 1 ? std::atof(argv[1]) : 1.0;
  cpu_set_t mine;
  if (sched_getaffinity(0, sizeof mine, &mine) != 0 || CPU_COUNT(&mine) < 2 || !CPU_ISSET(0, &mine) ||
      !CPU_ISSET(1, &mine) || !(seconds > 0)) {
    fmt::print(stderr, "granseg_host_probe: needs CPUs 0 and 1 to run on and a positive metering time\n");
    return 2;
  }
  hand_off();
  stalls(seconds);
  together(20);
}
