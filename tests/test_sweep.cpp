// `granseg sweep`: the segregation metrics on hand-made histories and snapshots, and a
// tiny 2 x 2 grid whose summary.csv stays bit-identical when run dirs are deleted or
// marked unfinished, when the sweep is SIGKILLed midway and rerun, and under mpirun.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <numbers>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "app/commands.hpp"
#include "app/process_pool.hpp"
#include "io/atomic_file.hpp"
#include "core/errors.hpp"
#include "io/xyz.hpp"
#include "app/run_metrics.hpp"
#include "scenario/config_parse.hpp"
#include "support/test_support.hpp"

namespace fs = std::filesystem;
using namespace granseg;

namespace {

using granseg::testing::slurp;
using granseg::testing::start_granseg;
using granseg::testing::TempDir;
using granseg::testing::wait_status;
using granseg::testing::wait_until;

// ---- metrics on hand-made data ----

ComHistory history(int samples, double dt, double c0, const std::function<double(double)>& shift) {
  ComHistory h;
  for (int i = 0; i < samples; ++i) {
    const double t = i * dt;
    h.cycle.push_back(t);
    h.large.push_back(c0 + shift(t));
    h.small.push_back(c0 - 0.2 * shift(t));
  }
  return h;
}

// The time left in a pool of runs: the runs to go, `jobs` at a time, at the mean whole
// wall time of the finished ones (a stopped or failed run counts as ended, not as pace).
TEST(PoolPace, RunsToGoAtThePaceOfTheFinishedOnes) {
  PoolPace pace(6, 2);
  EXPECT_EQ(pace.ended(false, 50), "") << "no pace before a run has finished";
  EXPECT_EQ(pace.ended(true, 600), "; 4 to go, about 20 min left");   // 2 rounds x 600 s
  EXPECT_EQ(pace.ended(true, 1800), "; 3 to go, about 40 min left");  // 2 rounds x 1200 s
  EXPECT_EQ(pace.ended(true, 14700), "; 2 to go, about 1.6 h left");  // 1 round x 5700 s
  EXPECT_EQ(pace.ended(true, 0), "; 1 to go, about 71 min left");      // 1 round x 4275 s
  EXPECT_EQ(pace.ended(true, 100), "");
  PoolPace quick(3, 1);
  EXPECT_EQ(quick.ended(true, 10), "; 2 to go, under a minute left");
}

TEST(SegregationMetrics, DirectionIsTheSignOfTheFinalSeparation) {
  const auto right = history(101, 1.0, 10.0, [](double t) { return 0.03 * t; });
  EXPECT_EQ(segregation_direction(right), 1.0);
  const auto left = history(101, 1.0, 10.0, [](double t) { return -0.03 * t; });
  EXPECT_EQ(segregation_direction(left), -1.0);
  // Only the final 5% count: an early excursion the other way does not decide it.
  const auto back = history(101, 1.0, 10.0, [](double t) { return t < 50 ? -2.0 : 1.0; });
  EXPECT_EQ(segregation_direction(back), 1.0);
  EXPECT_EQ(segregation_direction(history(11, 1.0, 10.0, [](double) { return 0.0; })), 0.0);
}

TEST(SegregationMetrics, FinalMeanAveragesTheLastFivePercentOfTheCycles) {
  std::vector<double> c, v;
  for (int i = 0; i <= 100; ++i) { c.push_back(i); v.push_back(i); }
  EXPECT_DOUBLE_EQ(final_mean(c, v), (95.0 + 96 + 97 + 98 + 99 + 100) / 6.0);
  EXPECT_DOUBLE_EQ(final_mean({0.0, 1.0}, {3.0, 7.0}), 7.0);
}

TEST(SegregationMetrics, ExtentRelativeToTheLargeGrainsPackedAgainstTheWall) {
  // Width 20; large grains hold 40% of the area: a slab 8 wide, its centre at 16 (right).
  MetricGeometry g;
  g.lo = 0;
  g.hi = 20;
  std::vector<GrainSample> grains;
  for (int i = 0; i < 2; ++i) grains.push_back({1.0 + i, 1.0, 2.0, true});       // 2 x 4 = 8
  for (int i = 0; i < 12; ++i) grains.push_back({3.0 + i, 1.0, 1.0, false});     // 12 x 1
  EXPECT_DOUBLE_EQ(large_volume_fraction(grains, 2), 0.4);
  EXPECT_DOUBLE_EQ(packed_limit(g, 0.4, 1.0), 16.0);
  EXPECT_DOUBLE_EQ(packed_limit(g, 0.4, -1.0), 4.0);
  // 10 -> 13 of a possible 10 -> 16: half way.
  const auto h = history(201, 1.0, 10.0, [](double t) { return t < 100 ? 0.03 * t : 3.0; });
  EXPECT_NEAR(segregation_extent(h, packed_limit(g, 0.4, 1.0)), 0.5, 1e-12);
  // Towards the left wall by 3 of a possible 6 (10 -> 4).
  const auto l = history(201, 1.0, 10.0, [](double t) { return t < 100 ? -0.03 * t : -3.0; });
  EXPECT_NEAR(segregation_extent(l, packed_limit(g, 0.4, -1.0)), 0.5, 1e-12);
  // In 3D volumes count: d^3.
  EXPECT_DOUBLE_EQ(large_volume_fraction(grains, 3), 16.0 / 28.0);
}

TEST(SegregationMetrics, CylinderLimitsAreMeanRadiiOfAnAnnulusOrACore) {
  MetricGeometry g;
  g.dimension = 3;
  g.radial = true;
  g.hi = 10;
  // f = 0.36: core radius 6, mean radius 4; annulus from 8 to 10, mean 2/3 (1000-512)/(100-64).
  EXPECT_NEAR(packed_limit(g, 0.36, -1.0), 4.0, 1e-12);
  EXPECT_NEAR(packed_limit(g, 0.36, 1.0), 2.0 / 3.0 * 488.0 / 36.0, 1e-12);
  // Check the annulus mean by sampling rings uniformly in area.
  double sum = 0, w = 0;
  for (int i = 0; i < 100000; ++i) {
    const double r = 8.0 + (i + 0.5) * 2.0 / 100000;
    sum += r * r;
    w += r;
  }
  EXPECT_NEAR(packed_limit(g, 0.36, 1.0), sum / w, 1e-6);
  g.walls = true;
  EXPECT_TRUE(std::isnan(packed_limit(g, 0.36, 0.0)));
}

TEST(SegregationMetrics, RateIsTheCyclesToHalfTheFinalShift) {
  // Linear approach to a plateau: half of the shift 4 is reached at cycle 300 exactly
  // (the centred average is exact on a straight line).
  const auto ramp = history(2001, 1.0, 10.0, [](double t) { return t < 600 ? 4.0 * t / 600 : 4.0; });
  EXPECT_NEAR(half_shift_cycles(ramp), 300.0, 1e-9);
  // Exponential approach with time constant 100: tau ln 2, up to the smoothing's bias
  // (about 1% for a window of +-20 cycles).
  const auto expo = history(2001, 1.0, 10.0, [](double t) { return -3.0 * (1.0 - std::exp(-t / 100.0)); });
  EXPECT_NEAR(half_shift_cycles(expo), 100.0 * std::numbers::ln2, 0.02 * 100.0 * std::numbers::ln2);
  // Coarse samples interpolate between them.
  const auto coarse = history(11, 10.0, 10.0, [](double t) { return t < 40 ? t / 40 : 1.0; });
  EXPECT_NEAR(half_shift_cycles(coarse), 20.0, 1e-12);
  EXPECT_TRUE(std::isnan(half_shift_cycles(history(11, 1.0, 10.0, [](double) { return 0.0; }))));
}

// A hand-made final state of a box 20 wide: large grains heaped at the right wall.
//   right strip (x >= 17): bed z 0..6; upper third z >= 4: 3 large + 1 small
//   left strip (x <= 3):   bed z 0..6; lower third z <= 2: 4 small + 1 large
std::vector<GrainSample> corner_state() {
  std::vector<GrainSample> g;
  auto add = [&](double u, double z, bool large) { g.push_back({u, z, 1.0, large}); };
  add(18, 0.5, false); add(19, 5.5, true); add(18, 4.5, true); add(19.5, 4.2, true); add(17.5, 5.0, false);
  add(18.5, 2.5, false);  // middle third: in no outlet
  add(1, 0.5, false); add(2, 0.5, false); add(1.5, 1.5, false); add(2.5, 1.9, false); add(0.5, 1.0, true);
  add(1, 5.5, true);      // upper third on the small side
  add(10, 3, true); add(10, 0.5, false);  // outside both strips
  return g;
}

TEST(SegregationMetrics, PurityCountsTheSpeciesInTheOutletCorners) {
  MetricGeometry g;
  g.hi = 20;
  const auto grains = corner_state();
  const OutletPurity p = outlet_purity(grains, g, 1.0);
  EXPECT_DOUBLE_EQ(p.large, 3.0 / 4.0);
  EXPECT_DOUBLE_EQ(p.small, 4.0 / 5.0);
  // Large grains said to go left: the outlets swap.
  const OutletPurity q = outlet_purity(grains, g, -1.0);
  EXPECT_DOUBLE_EQ(q.large, 1.0 / 1.0);  // left strip, z >= 4: the one large grain at 5.5
  EXPECT_DOUBLE_EQ(q.small, 1.0 / 1.0);  // right strip, z <= 2: the small grain at 0.5
  EXPECT_TRUE(std::isnan(outlet_purity(grains, g, 0.0).large));
  MetricGeometry periodic = g;
  periodic.walls = false;
  EXPECT_TRUE(std::isnan(compute_metrics(history(3, 1, 10, [](double t) { return t; }), grains, periodic).direction));
}

// A run directory written by hand: config.toml, series.csv and two snapshots (the
// metrics must read the last one).
TEST(SegregationMetrics, MeasureRunReadsTheRunDirectory) {
  TempDir dir;
  Config cfg = default_config();
  cfg.system.width = 20;
  write_file_atomic(dir / "config.toml", to_toml(cfg));
  std::string series = "cycle,time,com_large_x,com_small_x,com_large_z,com_small_z,kinetic_energy,max_overlap,grains\n";
  for (int c = 0; c <= 100; ++c) {
    const double large = 10.0 + (c < 50 ? 0.06 * c : 3.0);
    series += fmt::format("{},{},{},{},1,1,0.1,0.01,14\n", c, c * 2.5, large, 10.0 - 0.1 * (large - 10.0));
  }
  write_file_atomic(dir / "series.csv", series);
  fs::create_directories(dir / "snapshots");
  auto state_of = [](const std::vector<GrainSample>& grains) {
    State<2> s;
    for (const auto& g : grains) s.add(g.large ? Species::large : Species::small, g.d, Vec2{{g.u, g.z}}, 1.0);
    return s;
  };
  // The last snapshot: the corner state plus nothing else; its large share of the area
  // is 6 of 14 grains of equal size.
  const auto grains = corner_state();
  write_file_atomic(dir / "snapshots" / "00000100.xyz", format_xyz<2>(state_of(grains), 100, 250, 20, 1, 100, false));
  // An earlier snapshot with every grain in the middle: not the one to read.
  std::vector<GrainSample> early = grains;
  for (auto& g : early) g.u = 10;
  write_file_atomic(dir / "snapshots" / "00000000.xyz", format_xyz<2>(state_of(early), 0, 0, 20, 1, 100, false));

  const SegregationMetrics m = measure_run(dir.path());
  EXPECT_EQ(m.direction, 1.0);
  const double f = 6.0 / 14.0, limit = 20.0 - 0.5 * f * 20.0;
  EXPECT_NEAR(m.extent, 3.0 / (limit - 10.0), 1e-12);
  EXPECT_NEAR(m.rate, 25.0, 1e-9);
  EXPECT_DOUBLE_EQ(m.purity, 0.75);
  EXPECT_DOUBLE_EQ(m.purity_small, 0.8);
  EXPECT_EQ(metric_names().size(), metric_values(m).size());
}

// ---- the tiny sweep ----

const char* kSweep = R"(runs = 2
[set]
"system.width" = 20
"base.teeth" = 2
"grains.layers" = 3
"run.cycles" = 4
"run.settle_cycles" = 2
"output.series_every" = 1
"output.profile_every" = 1
"output.flow_every" = 1
"output.snapshot_every" = 1
"output.trajectory_every" = 1
"output.checkpoint_every" = 1
[axes]
"base.amplitude" = [0.8, 1.0]
"grains.large.diameter" = { from = 1.2, to = 1.4, step = 0.2 }
)";

const std::vector<std::string> kPoints = {
    "base.amplitude=0.8__grains.large.diameter=1.2", "base.amplitude=0.8__grains.large.diameter=1.4",
    "base.amplitude=1.0__grains.large.diameter=1.2", "base.amplitude=1.0__grains.large.diameter=1.4"};

class TinySweep : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    // The runs are `granseg run`, not this test runner.
    ::setenv("GRANSEG_RUN_BINARY", GRANSEG_BINARY, 1);
  }

  // The summary of a clean, undisturbed sweep, computed once.
  static const std::string& reference() {
    static const std::string text = [] {
      TempDir d;
      write_file_atomic(d / "sweep.toml", kSweep);
      run_sweep((d / "sweep.toml").string(), d / "out", 2);
      return slurp(d / "out" / "summary.csv");
    }();
    return text;
  }

  void SetUp() override { write_file_atomic(dir_ / "sweep.toml", kSweep); }
  std::string sweep_file() const { return (dir_ / "sweep.toml").string(); }
  fs::path out() const { return dir_ / "out"; }
  fs::path run_dir(int point, int run) const {
    return out() / "points" / kPoints[static_cast<std::size_t>(point)] / fmt::format("run-{:02}", run);
  }
  // How many of the 8 runs' run.json say `status`.
  int runs_with(const std::string& status) const {
    int n = 0;
    for (int p = 0; p < 4; ++p)
      for (int k = 1; k <= 2; ++k)
        if (slurp(run_dir(p, k) / "run.json").find("\"" + status + "\"") != std::string::npos) ++n;
    return n;
  }

  // How many processes have this sweep's output folder in their command line (its runs).
  int processes_writing_here() const {
    int n = 0;
    const std::string mine = out().string();
    for (const auto& e : fs::directory_iterator("/proc")) {
      const std::string name = e.path().filename().string();
      if (name.find_first_not_of("0123456789") != std::string::npos) continue;
      std::string cmdline = slurp(e.path() / "cmdline");
      if (cmdline.find(mine) != std::string::npos) ++n;
    }
    return n;
  }

  TempDir dir_;
};

TEST_F(TinySweep, LayoutAndSummary) {
  run_sweep(sweep_file(), out(), 2);
  for (int p = 0; p < 4; ++p) {
    const fs::path pd = out() / "points" / kPoints[static_cast<std::size_t>(p)];
    EXPECT_TRUE(fs::exists(pd / "config.toml")) << pd;
    EXPECT_TRUE(fs::exists(pd / "mean" / "series.csv")) << pd;
    for (int k = 1; k <= 2; ++k) EXPECT_NE(slurp(run_dir(p, k) / "run.json").find("\"finished\""), std::string::npos);
  }
  // Seeds base + k, and the point's own values.
  EXPECT_NE(slurp(run_dir(1, 2) / "config.toml").find("seed = 2"), std::string::npos);
  EXPECT_NE(slurp(run_dir(1, 2) / "config.toml").find("diameter = 1.4"), std::string::npos);
  const std::string summary = slurp(out() / "summary.csv");
  std::istringstream in(summary);
  std::string line;
  std::vector<std::string> lines;
  while (std::getline(in, line)) lines.push_back(line);
  ASSERT_EQ(lines.size(), 5u) << summary;
  EXPECT_EQ(lines[0],
            "base.amplitude,grains.large.diameter,direction_mean,direction_se,extent_mean,extent_se,"
            "rate_mean,rate_se,purity_mean,purity_se,purity_small_mean,purity_small_se,runs");
  EXPECT_EQ(lines[1].rfind("0.8,1.2,", 0), 0u) << lines[1];
  EXPECT_EQ(lines[4].rfind("1.0,1.4,", 0), 0u) << lines[4];
  EXPECT_EQ(lines[4].substr(lines[4].size() - 2), ",2");
  EXPECT_EQ(summary, reference());
}

// `granseg plot DIR` on a sweep draws its phase diagram.
TEST_F(TinySweep, PlotDrawsThePhaseDiagram) {
  if (std::system("/usr/bin/python3 -c 'import matplotlib' >/dev/null 2>&1") != 0)
    GTEST_SKIP() << "no matplotlib for /usr/bin/python3 (scripts/install-deps.sh installs it)";
  run_sweep(sweep_file(), out(), 2);
  plot_runs({out()}, {});
  EXPECT_EQ(slurp(out() / "figures" / "sweep.png").substr(0, 4), "\x89PNG");
}

TEST_F(TinySweep, RerunRedoesOnlyTheUnfinishedRunsAndGivesTheSameSummary) {
  run_sweep(sweep_file(), out(), 2);
  const std::string first = slurp(out() / "summary.csv");
  EXPECT_EQ(first, reference());
  const std::string untouched = slurp(run_dir(0, 1) / "run.json");
  fs::remove_all(run_dir(1, 2));
  fs::remove_all(run_dir(0, 2) / "snapshots");  // finished, but nothing to measure
  std::string json = slurp(run_dir(2, 1) / "run.json");
  json.replace(json.find("\"finished\""), 10, "\"running\"");
  write_file_atomic(run_dir(2, 1) / "run.json", json);
  // A stale run: its config is not this point's any more.
  write_file_atomic(run_dir(3, 2) / "config.toml", slurp(run_dir(3, 1) / "config.toml"));
  fs::remove(out() / "summary.csv");

  run_sweep(sweep_file(), out(), 2);
  EXPECT_EQ(slurp(out() / "summary.csv"), first);
  EXPECT_EQ(slurp(run_dir(0, 1) / "run.json"), untouched);  // not run again
  EXPECT_TRUE(fs::exists(run_dir(0, 2) / "snapshots"));
  EXPECT_TRUE(fs::exists(run_dir(1, 2) / "run.json"));
  EXPECT_NE(slurp(run_dir(3, 2) / "config.toml").find("seed = 2"), std::string::npos);
}

TEST_F(TinySweep, KilledMidwayThenRerunGivesTheSameSummary) {
  const std::string ref = reference();
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    ::setpgid(0, 0);
    const int null = ::open("/dev/null", O_WRONLY);
    ::dup2(null, 2);
    try {
      run_sweep(sweep_file(), out(), 2);
    } catch (...) {
      ::_exit(1);
    }
    ::_exit(0);
  }
  ::setpgid(pid, pid);
  // Kill the whole process group once some runs are done and others are not.
  auto finished = [&] {
    int n = 0;
    for (int p = 0; p < 4; ++p)
      for (int k = 1; k <= 2; ++k) {
        std::error_code ec;
        if (fs::exists(run_dir(p, k) / "run.json", ec) &&
            slurp(run_dir(p, k) / "run.json").find("\"finished\"") != std::string::npos)
          ++n;
      }
    return n;
  };
  // The kill comes while a run is going, after at least three have finished: the sweep
  // cannot have ended, however fast the machine.
  const bool midway = wait_until([&] { return finished() >= 3 && runs_with("running") > 0; });
  ::kill(-pid, SIGKILL);
  int st = 0;
  ::waitpid(pid, &st, 0);
  const int done = finished();
  std::cout << "[   path   ] SIGKILL after " << done << " runs finished\n";
  ASSERT_TRUE(midway) << "no moment with 3 runs finished and one going";
  EXPECT_FALSE(fs::exists(out() / "summary.csv")) << "the sweep ended before the kill; " << done << " runs done";

  run_sweep(sweep_file(), out(), 2);
  EXPECT_EQ(slurp(out() / "summary.csv"), ref);
}

TEST_F(TinySweep, SigtermStopsItAtTheRunsCheckpointsAndTheSameCommandResumesThem) {
  const std::string ref = reference();
  const fs::path err = dir_ / "sweep.err";
  const pid_t pid = start_granseg({"sweep", sweep_file(), "--out", out().string(), "--jobs", "1"}, err);
  ASSERT_GE(pid, 0);
  ASSERT_TRUE(wait_until([&] { return runs_with("running") > 0; })) << "no run started";
  ::kill(pid, SIGTERM);
  const int st = wait_status(pid);
  // It ends by the signal, after saying where it stands, and summarises nothing.
  EXPECT_TRUE(WIFSIGNALED(st) && WTERMSIG(st) == SIGTERM) << slurp(err);
  EXPECT_NE(slurp(err).find("stopped by signal 15"), std::string::npos) << slurp(err);
  EXPECT_NE(slurp(err).find("Run the same command again"), std::string::npos) << slurp(err);
  EXPECT_FALSE(fs::exists(out() / "summary.csv"));
  EXPECT_EQ(runs_with("running"), 0) << "every run going was stopped at its checkpoint";
  const int stopped = runs_with("stopped");
  EXPECT_GE(stopped, 1) << "the signal came while a run was going";

  ::testing::internal::CaptureStderr();
  run_sweep(sweep_file(), out(), 2);
  const std::string log = ::testing::internal::GetCapturedStderr();
  EXPECT_NE(log.find(fmt::format("({} resumed from their checkpoints)", stopped)), std::string::npos) << log;
  EXPECT_EQ(slurp(out() / "summary.csv"), ref);
}

TEST_F(TinySweep, RunsOfAKilledSweepStopAtTheirCheckpointsInsteadOfRunningOn) {
  const std::string ref = reference();
  const pid_t pid = start_granseg({"sweep", sweep_file(), "--out", out().string(), "--jobs", "2"});
  ASSERT_GE(pid, 0);
  ASSERT_TRUE(wait_until([&] { return runs_with("running") > 0; })) << "no run started";
  // The sweep alone is killed (no handler can run); its runs are told by the kernel
  // (SIGTERM on their parent's death) and checkpoint, rather than write on unseen.
  ::kill(pid, SIGKILL);
  wait_status(pid);
  ASSERT_TRUE(wait_until([&] { return runs_with("running") == 0; }, std::chrono::seconds(30)))
      << "the runs of the killed sweep did not stop";
  // A run the kernel told while it was still starting writes its run.json only as it
  // stops: the runs are gone once no process writes here.
  ASSERT_TRUE(wait_until([&] { return processes_writing_here() == 0; }, std::chrono::seconds(30)))
      << "the runs of the killed sweep are still going";
  EXPECT_GE(runs_with("stopped"), 1);
  run_sweep(sweep_file(), out(), 2);
  EXPECT_EQ(slurp(out() / "summary.csv"), ref);
}

TEST_F(TinySweep, FailedRunsLeaveTheirPointEmptyAndAreRetried) {
  // Amplitude 3 throws grains against the lid (exit code 3); amplitude 0.5 runs.
  write_file_atomic(dir_ / "sweep.toml", R"(runs = 1
[set]
"system.width" = 20
"system.height" = 12
"base.teeth" = 2
"base.frequency" = 1
"grains.layers" = 3
"run.cycles" = 4
"run.settle_cycles" = 2
[axes]
"base.amplitude" = [0.5, 3.0]
)");
  EXPECT_THROW(run_sweep(sweep_file(), out(), 2), OutputError);
  const std::string summary = slurp(out() / "summary.csv");
  EXPECT_NE(summary.find("\n0.5,1,"), std::string::npos) << summary;
  EXPECT_NE(summary.find("\n3.0,nan,nan,nan,nan,nan,nan,nan,nan,nan,nan,0\n"), std::string::npos) << summary;
  const std::string good = slurp(out() / "points" / "base.amplitude=0.5" / "run-01" / "run.json");
  EXPECT_THROW(run_sweep(sweep_file(), out(), 2), OutputError);  // retried, fails again
  EXPECT_EQ(slurp(out() / "summary.csv"), summary);
  EXPECT_EQ(slurp(out() / "points" / "base.amplitude=0.5" / "run-01" / "run.json"), good);
}

TEST_F(TinySweep, AnInvalidPointIsRefusedBeforeAnyRun) {
  write_file_atomic(dir_ / "sweep.toml", "runs = 1\n[axes]\n\"grains.layers\" = [3, -1]\n");
  try {
    run_sweep(sweep_file(), out(), 1);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("point grains.layers=-1"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(out() / "points"));
}

TEST(SweepPlot, DrawsMapsCurvesAndBars) {
  if (std::system("/usr/bin/python3 -c 'import matplotlib' >/dev/null 2>&1") != 0)
    GTEST_SKIP() << "no matplotlib for /usr/bin/python3";
  TempDir dir;
  const std::string cols =
      "direction_mean,direction_se,extent_mean,extent_se,rate_mean,rate_se,purity_mean,purity_se,"
      "purity_small_mean,purity_small_se,runs\n";
  const std::string vals = "1,0,0.4,0.05,120,10,0.8,0.05,0.9,nan,2\n";
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"two", "base.teeth,grains.large.diameter," + cols + "10,1.2," + vals + "10,1.4," + vals + "20,1.2," +
                  "-1,0,0.2,0.1,300,nan,nan,nan,0.7,0.1,1\n" + "20,1.4," + vals},
      {"one", "contact.law," + cols + "wca," + vals + "linear," + vals},
      {"none", cols + vals}};
  for (const auto& [name, text] : cases) {
    fs::create_directories(dir / name);
    write_file_atomic(dir / name / "summary.csv", text);
    const fs::path png = dir / (name + ".png");
    const std::string cmd = "/usr/bin/python3 '" + std::string(GRANSEG_SOURCE_DIR) + "/scripts/sweep_plot.py' '" +
                            (dir / name).string() + "' --out '" + png.string() + "' >/dev/null 2>&1";
    EXPECT_EQ(std::system(cmd.c_str()), 0) << name;
    EXPECT_EQ(slurp(png).substr(0, 4), "\x89PNG") << name;
  }
}

#ifdef GRANSEG_HAVE_MPI
bool on_path(const std::string& program) {
  const char* path = std::getenv("PATH");
  std::istringstream in(path ? path : "");
  std::string dir;
  while (std::getline(in, dir, ':'))
    if (!dir.empty() && ::access((fs::path(dir) / program).c_str(), X_OK) == 0) return true;
  return false;
}

// Whether `granseg --help` lists a sweep subcommand (CLI11 prints "  sweep   ...").
bool has_sweep_subcommand() {
  std::FILE* p = ::popen((std::string("'") + GRANSEG_BINARY + "' --help 2>/dev/null").c_str(), "r");
  if (p == nullptr) return false;
  std::string text;
  char buf[4096];
  for (std::size_t n; (n = std::fread(buf, 1, sizeof buf, p)) > 0;) text.append(buf, n);
  ::pclose(p);
  return text.find("\n  sweep ") != std::string::npos;
}
#endif

TEST_F(TinySweep, UnderMpirunTheSummaryIsTheSame) {
#ifndef GRANSEG_HAVE_MPI
  GTEST_SKIP() << "built without MPI";
#else
  if (!on_path("mpirun")) GTEST_SKIP() << "no mpirun on PATH";
  ASSERT_TRUE(has_sweep_subcommand()) << "granseg --help lists no sweep subcommand";
  const std::string ref = reference();
  const std::string cmd = std::string("mpirun --oversubscribe --allow-run-as-root -np 3 '") + GRANSEG_BINARY +
                          "' sweep '" + sweep_file() + "' --out '" + out().string() + "' > '" +
                          (dir_ / "mpi.log").string() + "' 2>&1";
  const int st = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(st) && WEXITSTATUS(st) == 0) << slurp(dir_ / "mpi.log");
  EXPECT_EQ(slurp(out() / "summary.csv"), ref) << slurp(dir_ / "mpi.log");
  // Rerun after losing a run: only it is redone, by whichever rank.
  fs::remove_all(run_dir(2, 2));
  fs::remove(out() / "summary.csv");
  const int st2 = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(st2) && WEXITSTATUS(st2) == 0) << slurp(dir_ / "mpi.log");
  EXPECT_EQ(slurp(out() / "summary.csv"), ref);
#endif
}

}  // namespace
