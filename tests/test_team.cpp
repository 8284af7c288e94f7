// The team that keeps one OpenMP region open across many steps (engine/team.hpp): each
// part reaches every thread with its own number, worksharing inside a part shares out
// the iterations as in a region of its own, the barrier orders the threads' phases, and
// what the leader throws comes out of with_team.
#include <gtest/gtest.h>
#include <omp.h>

#include <atomic>
#include <stdexcept>
#include <vector>

#include "engine/team.hpp"

namespace granseg {
namespace {

constexpr int kThreads = 2;

TEST(Team, EachPartRunsOnEveryThreadWithItsNumber) {
  EXPECT_EQ(Team::current(), nullptr);
  std::vector<int> runs(kThreads, 0);
  std::atomic<int> wrong_size{0};
  bool led = false;
  Team::with_team(kThreads, [&] {
    led = Team::current() != nullptr && omp_get_thread_num() == 0;
    for (int k = 0; k < 200; ++k) {
      auto part = [&] {
        if (omp_get_num_threads() != kThreads) ++wrong_size;
        ++runs[static_cast<std::size_t>(omp_get_thread_num())];  // each thread its own entry
      };
      Team::current()->run(part);
    }
  });
  EXPECT_TRUE(led);
  EXPECT_EQ(Team::current(), nullptr);
  EXPECT_EQ(wrong_size.load(), 0);
  for (int t = 0; t < kThreads; ++t) EXPECT_EQ(runs[static_cast<std::size_t>(t)], 200) << "thread " << t;
}

TEST(Team, WorksharingInsideAPartCoversEachIterationOnce) {
  const int n = 1000;
  std::vector<int> hits(n, 0);
  std::vector<int> by_thread(n, -1);
  Team::with_team(kThreads, [&] {
    for (int k = 0; k < 50; ++k) {
      auto part = [&] {
#pragma omp for schedule(static)
        for (int i = 0; i < n; ++i) {
          ++hits[static_cast<std::size_t>(i)];
          by_thread[static_cast<std::size_t>(i)] = omp_get_thread_num();
        }
      };
      Team::current()->run(part);
    }
  });
  for (int i = 0; i < n; ++i) ASSERT_EQ(hits[static_cast<std::size_t>(i)], 50) << "iteration " << i;
  // schedule(static): the first half on thread 0, the second on thread 1, as in any region.
  EXPECT_EQ(by_thread.front(), 0);
  EXPECT_EQ(by_thread.back(), kThreads - 1);
}

TEST(Team, BarrierOrdersThePhases) {
  const int rounds = 2000;
  std::vector<int> slot(kThreads, 0);
  std::atomic<int> stale{0};
  Team::with_team(kThreads, [&] {
    auto part = [&] {
      const auto me = static_cast<std::size_t>(omp_get_thread_num());
      for (int r = 1; r <= rounds; ++r) {
        slot[me] = r;  // plain writes: the barrier must publish them
        Team::current()->barrier();
        for (int t = 0; t < kThreads; ++t)
          if (slot[static_cast<std::size_t>(t)] != r) ++stale;
        Team::current()->barrier();  // nobody writes round r + 1 before all have read round r
      }
    };
    Team::current()->run(part);
    Team::current()->run(part);  // the barrier's counts carry on from one part to the next
  });
  EXPECT_EQ(stale.load(), 0);
}

TEST(Team, WhatTheLeaderThrowsComesOut) {
  EXPECT_THROW(Team::with_team(kThreads, [] { throw std::runtime_error("from the leader"); }), std::runtime_error);
  EXPECT_EQ(Team::current(), nullptr);
  int after = 0;  // and a team opens again afterwards
  Team::with_team(kThreads, [&] {
    auto part = [&] {
#pragma omp atomic
      ++after;
    };
    Team::current()->run(part);
  });
  EXPECT_EQ(after, kThreads);
}

// An empty part's round trip is timed on a team of its own, which is gone afterwards.
// How long it takes depends on the machine's load (a virtual machine's CPU can stall for
// milliseconds), so it is printed, not held to a bound.
TEST(Team, HandOffIsTheRoundTripOfAnEmptyPart) {
  const double seconds = Team::hand_off_seconds(kThreads, 200);
  std::cout << "[ measured ] team hand-off median " << 1e9 * seconds << " ns\n";
  EXPECT_GT(seconds, 0.0);
  EXPECT_EQ(Team::current(), nullptr);
  // One time per part, each of a part's whole round trip.
  const std::vector<double> each = Team::hand_off_samples(kThreads, 50);
  ASSERT_EQ(each.size(), 50u);
  for (double t : each) EXPECT_GT(t, 0.0);
}

TEST(Team, SuitsOnlySeveralThreadsWithAProcessorEach) {
  EXPECT_FALSE(Team::suits(1));
  EXPECT_FALSE(Team::suits(omp_get_num_procs() + 1));
}

}  // namespace
}  // namespace granseg
