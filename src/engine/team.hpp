#pragma once
// One OpenMP region kept open across many steps, its threads handed each parallel part
// in turn: opening a region and libgomp's barriers cost microseconds, a sizeable share
// of a step of a few thousand grains, while a hand-off through one flag per thread costs
// a fraction of that (`granseg bench` times it: team hand-off).
// The leader (thread 0) runs the stepping code; each parallel part it reaches is run on
// every thread of the team, with the same thread numbers and the same OpenMP worksharing
// (the region is the team's), so the results are the bits of one region per part.
#include <omp.h>
#include <strings.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <cstdlib>
#include <exception>
#include <thread>
#include <vector>

namespace granseg {

class Team {
 public:
  // Whether a team of `threads` suits this process: more than one thread, each with a
  // processor of its own (a team that waits by spinning must not share them), and
  // OMP_WAIT_POLICY not passive (the user asked for threads that sleep while they wait).
  static bool suits(int threads) {
    if (threads < 2 || threads > omp_get_num_procs()) return false;
    const char* policy = std::getenv("OMP_WAIT_POLICY");
    return policy == nullptr || strcasecmp(policy, "passive") != 0;
  }

  // The times a team of `threads` takes to run `parts` empty parts, one by one: the
  // leader's hand-off and the wait to see it done, the price of sharing any part beyond
  // its work. On a virtual machine it moves with the host's load.
  static std::vector<double> hand_off_samples(int threads, int parts) {
    std::vector<double> took(static_cast<std::size_t>(std::max(1, parts)));
    with_team(threads, [&] {
      auto empty = [] {};
      for (double& t : took) {
        const auto t0 = std::chrono::steady_clock::now();
        current()->run(empty);
        t = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      }
    });
    return took;
  }
  // Their median, in seconds.
  static double hand_off_seconds(int threads, int parts) {
    std::vector<double> took = hand_off_samples(threads, parts);
    const auto mid = took.begin() + static_cast<std::ptrdiff_t>(took.size() / 2);
    std::nth_element(took.begin(), mid, took.end());
    return *mid;
  }

  // The team the calling thread leads or serves, or nullptr outside one.
  static Team* current() { return current_; }

  // Opens a region of `threads` threads, runs lead() on thread 0 and, on the others, each
  // part lead() hands over with run(); returns (or throws what lead threw) when lead does.
  template <class Lead>
  static void with_team(int threads, Lead&& lead) {
    Team team(threads);
    std::exception_ptr error;
#pragma omp parallel num_threads(threads)
    {
      current_ = &team;
      if (omp_get_thread_num() == 0) {
        try {
          lead();
        } catch (...) {
          error = std::current_exception();
        }
        team.dismiss();
      } else {
        team.serve(omp_get_thread_num());
      }
      current_ = nullptr;
    }
    if (error) std::rethrow_exception(error);
  }

  // Leader only: runs part() on every thread of the team (here as thread 0) and returns
  // when all have finished it. part must not throw (as in any OpenMP region).
  template <class Part>
  void run(Part& part) {
    start_.job = [](void* p) { (*static_cast<Part*>(p))(); };
    start_.arg = &part;
    const std::uint64_t e = ++start_.handed;
    start_.v.store(e, std::memory_order_release);
    part();
    const int n = omp_get_num_threads();
    for (int t = 1; t < n; ++t) wait_until(flags_[static_cast<std::size_t>(t)].done, e);
  }

  // Every thread of the team, inside a part: returns when all have reached it.
  void barrier() {
    const auto me = static_cast<std::size_t>(omp_get_thread_num());
    const int n = omp_get_num_threads();
    const std::uint64_t e = flags_[me].arrived.load(std::memory_order_relaxed) + 1;
    flags_[me].arrived.store(e, std::memory_order_release);
    for (int t = 0; t < n; ++t)
      if (static_cast<std::size_t>(t) != me) wait_until(flags_[static_cast<std::size_t>(t)].arrived, e);
  }

  // Spins (4096 pauses, longer than a step's serial part), then yields between looks: a
  // CPU shared with other work (another run, say) goes to it, and an idle one comes
  // straight back. The pause instruction keeps the spinning core from starving its
  // sibling and from flooding the memory system with loads.
  // (Public: engine threads wait on flags of their own with it.)
  static void wait_until(const std::atomic<std::uint64_t>& a, std::uint64_t at_least) {
    for (unsigned spins = 0; a.load(std::memory_order_acquire) < at_least; ++spins) {
      if (spins < (1u << 12)) {
#if defined(__x86_64__) || defined(__i386__)
        __builtin_ia32_pause();
#endif
      } else {
        std::this_thread::yield();
      }
    }
  }

 private:
  explicit Team(int threads) : flags_(static_cast<std::size_t>(threads)) {}

  void serve(int me) {
    for (std::uint64_t e = 1;; ++e) {
      wait_until(start_.v, e);
      if (start_.stopping) return;
      start_.job(start_.arg);
      flags_[static_cast<std::size_t>(me)].done.store(e, std::memory_order_release);
    }
  }

  void dismiss() {
    start_.stopping = true;
    start_.v.store(++start_.handed, std::memory_order_release);
  }

  // Each counter on its own cache line: a thread spins on one that only another writes.
  // The part to run shares the start counter's line, so a thread that sees the counter
  // move has the part too (one transfer between cores, not two). So does the leader's
  // own count, so that nothing the leader writes at each part sits on the line of
  // flags_, which the others read at each part's end.
  struct alignas(64) Start {
    std::atomic<std::uint64_t> v{0};
    void (*job)(void*) = nullptr;  // these written before v is raised, read after
    void* arg = nullptr;
    bool stopping = false;
    std::uint64_t handed = 0;  // the leader's count of parts handed out
  };
  struct alignas(64) Flags {
    std::atomic<std::uint64_t> done{0};
    alignas(64) std::atomic<std::uint64_t> arrived{0};
  };
  Start start_;
  std::vector<Flags> flags_;
  static inline thread_local Team* current_ = nullptr;
};

}  // namespace granseg
