// The separator (issue: continuous feed, two outlets): overlap-free insertion, the exact
// mass balance by species at every sample, bad separator input, and the movie of a run.
// Kill-and-resume bit-identity with feed and outlets is in test_restart.cpp.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <string>
#include <vector>

#include "io/csv_reader.hpp"
#include "core/errors.hpp"
#include "io/xyz.hpp"
#include "measure/separator_summary.hpp"
#include "scenario/config_parse.hpp"
#include "scenario/feed.hpp"
#include "scenario/run_plan.hpp"
#include "scenario/scenario.hpp"
#include "support/test_support.hpp"

using namespace granseg;
using namespace granseg::testing;

namespace {

// A small walled box with a central feed, a high outlet on the left and a low one on
// the right: the device in miniature.
const std::vector<std::string> kSeparator = {
    "system.width=20",        "base.teeth=2",           "grains.layers=3",     "grains.large.diameter=1.4",
    "run.settle_cycles=2",    "run.cycles=30",          "output.series_every=0.5", "output.snapshot_every=5",
    "output.checkpoint_every=5", "feed.x=[8, 12]",      "feed.rate=3",         "outlets.0.wall=\"left\"",
    "outlets.0.z=[4, 9]",     "outlets.1.wall=\"right\"", "outlets.1.z=[1.5, 3.5]"};

std::vector<std::string> with_sets(std::vector<std::string> args, const std::vector<std::string>& sets) {
  for (const auto& s : sets) { args.push_back("--set"); args.push_back(s); }
  return args;
}

double json_number(const std::string& json, const std::string& key) {
  const auto at = json.find("\"" + key + "\":");
  if (at == std::string::npos) return std::nan("");
  return std::stod(json.substr(at + key.size() + 3));
}

}  // namespace

// Inserting into a box whose grains do not move: every grain the feeder places clears
// every other grain, every base grain and both walls, until the region is full; then
// the backlog is refused as bad input.
class Feed : public ::testing::TestWithParam<std::string> {};

TEST_P(Feed, InsertedGrainsNeverOverlapAndAFullRegionIsRefused) {
  std::vector<std::string> sets{"system.width=20", "base.teeth=2", "grains.layers=3", "feed.x=[6, 14]",
                                "feed.rate=50", "run.settle_cycles=0"};
  if (!GetParam().empty()) sets.push_back(GetParam());
  const Config cfg = parse_config_string("", sets);
  const EngineParams<2> params = make_engine_params<2>(cfg, make_run_plan(cfg));
  State<2> s = make_initial_state<2>(cfg, make_run_plan(cfg), params);
  Feeder<2> feeder(cfg, make_run_plan(cfg), params);
  const double base_offset = 0.3;
  const auto per_cycle = static_cast<std::int64_t>(std::lround(1.0 / (cfg.base.frequency * cfg.run.dt)));
  std::size_t inserted = 0;
  bool refused = false;
  for (std::int64_t step = 0; step < 20 * per_cycle && !refused; step += 5) {
    const std::size_t before = s.size();
    try {
      feeder.insert_due(s, step, base_offset);
    } catch (const InputError& e) {
      refused = true;
      EXPECT_NE(std::string(e.what()).find("feed.rate"), std::string::npos) << e.what();
    }
    for (std::size_t i = before; i < s.size(); ++i) {
      ++inserted;
      const auto& r = s.pos[i];
      const double d = s.diameter[i];
      ASSERT_GE(r[0] - 0.5 * d, 6.0 - 1e-12) << "outside feed.x";
      ASSERT_LE(r[0] + 0.5 * d, 14.0 + 1e-12);
      ASSERT_GE(r[0] - 0.5 * d, 0.0) << "overlaps the left wall";
      ASSERT_LE(r[0] + 0.5 * d, cfg.system.width) << "overlaps the right wall";
      for (std::size_t j = 0; j < s.size(); ++j) {
        if (j == i) continue;
        const double sigma = 0.5 * (d + s.diameter[j]);
        ASSERT_GE(norm2(s.pos[j] - r), sigma * sigma) << "grain " << s.id[i] << " overlaps grain " << s.id[j];
      }
      for (std::size_t k = 0; k < params.base.size(); ++k) {
        const double dx = params.base.s[k] - r[0], dz = params.base.z[k] + base_offset - r[1];
        const double sigma = 0.5 * (d + params.base.diameter);
        ASSERT_GE(dx * dx + dz * dz, sigma * sigma) << "grain " << s.id[i] << " overlaps base grain " << k;
      }
    }
  }
  EXPECT_GE(inserted, 4u);
  EXPECT_TRUE(refused) << "a feed at 50 grains per cycle into a region that cannot drain was accepted";
  EXPECT_EQ(feeder.counters.small + feeder.counters.large, inserted);
  // Ids are never reused: every grain's id is distinct.
  std::vector<std::uint64_t> ids(s.id.begin(), s.id.end());
  std::sort(ids.begin(), ids.end());
  EXPECT_EQ(std::adjacent_find(ids.begin(), ids.end()), ids.end());
}

// A fixed entry height, and the default: two large diameters above the layer's surface.
INSTANTIATE_TEST_SUITE_P(EntryHeights, Feed, ::testing::Values("feed.z=9", ""));

// The steady-state summary from hand-made outlets.csv rows: rows at or before the
// window's start are the previous interval's and do not count.
TEST(Separator, SummaryOfHandMadeOutletRows) {
  const std::vector<std::vector<double>> rows = {
      {10, 0, 50, 50}, {10, 1, 50, 50},   // before the window
      {20, 0, 2, 6},   {20, 1, 30, 0},    // outlet 2 never delivers
      {30, 0, 2, 10},  {30, 1, 36, 2}};
  const SeparatorSummary s = summarise_outlets(rows, 3, 10, 30, 80, 20);
  ASSERT_EQ(s.throughput.size(), 3u);
  EXPECT_DOUBLE_EQ(s.throughput[0], 20.0 / 20);
  EXPECT_DOUBLE_EQ(s.throughput[1], 68.0 / 20);
  EXPECT_DOUBLE_EQ(s.throughput[2], 0.0);
  EXPECT_DOUBLE_EQ(s.large_share[0], 16.0 / 20);
  EXPECT_DOUBLE_EQ(s.large_share[1], 2.0 / 68);
  EXPECT_TRUE(std::isnan(s.large_share[2])) << "an empty outlet has no composition";
  EXPECT_DOUBLE_EQ(s.recovery_of_large[0], 16.0 / 20);
  EXPECT_DOUBLE_EQ(s.recovery_of_small[1], 66.0 / 80);
  EXPECT_DOUBLE_EQ(s.recovery_large, 16.0 / 20);  // outlet 0 is the richest in large grains
  EXPECT_DOUBLE_EQ(s.recovery_small, 66.0 / 80);  // outlet 1 the richest in small ones
}

// fed = out + held - initial for each species at every sample; the out columns are the
// running sums of outlets.csv; the grains of the last snapshot are the held ones.
TEST(Separator, MassBalanceHoldsExactlyAtEverySample) {
  TempDir tmp("granseg-separator");
  const fs::path dir = tmp / "run";
  const Proc p = run_granseg(with_sets({"run", "--out", dir.string(), "--quiet"}, kSeparator));
  ASSERT_EQ(p.code, 0) << p.err;
  const std::string json = slurp(dir / "run.json");
  const double initial[2] = {json_number(json, "initial_small"), json_number(json, "initial_large")};
  ASSERT_GT(initial[0], 0) << json;
  ASSERT_GT(initial[1], 0) << json;

  const NumericTable series = read_numeric_csv(dir / "series.csv");
  const NumericTable outlets = read_numeric_csv(dir / "outlets.csv");
  const char* sp[2] = {"small", "large"};
  int c_fed[2], c_out[2], c_held[2];
  for (int k = 0; k < 2; ++k) {
    c_fed[k] = series.column(std::string("fed_") + sp[k]);
    c_out[k] = series.column(std::string("out_") + sp[k]);
    c_held[k] = series.column(std::string("held_") + sp[k]);
    ASSERT_GE(c_fed[k], 0);
    ASSERT_GE(c_out[k], 0);
    ASSERT_GE(c_held[k], 0);
  }
  const int c_cycle = series.column("cycle"), c_grains = series.column("grains");
  const int o_cycle = outlets.column("cycle"), o_small = outlets.column("small"), o_large = outlets.column("large");
  ASSERT_GT(series.rows.size(), 50u);
  // Outlet rows up to each sample, summed: outlets.csv counts per interval.
  std::size_t next = 0;
  double cum[2] = {0, 0};
  double settled_out[2] = {0, 0};  // grains that left while the bed settled, before cycle 0
  for (std::size_t r = 0; r < series.rows.size(); ++r) {
    const auto& row = series.rows[r];
    const double cycle = row[static_cast<std::size_t>(c_cycle)];
    while (next < outlets.rows.size() && outlets.rows[next][static_cast<std::size_t>(o_cycle)] <= cycle + 1e-9) {
      cum[0] += outlets.rows[next][static_cast<std::size_t>(o_small)];
      cum[1] += outlets.rows[next][static_cast<std::size_t>(o_large)];
      ++next;
    }
    double held_total = 0;
    for (int k = 0; k < 2; ++k) {
      const double fed = row[static_cast<std::size_t>(c_fed[k])], out = row[static_cast<std::size_t>(c_out[k])];
      const double held = row[static_cast<std::size_t>(c_held[k])];
      ASSERT_EQ(held, initial[k] + fed - out) << sp[k] << " at cycle " << cycle;
      if (r == 0) settled_out[k] = out - cum[k];
      ASSERT_EQ(out, cum[k] + settled_out[k]) << sp[k] << " at cycle " << cycle << ": outlets.csv disagrees";
      held_total += held;
    }
    ASSERT_EQ(row[static_cast<std::size_t>(c_grains)], held_total) << "at cycle " << cycle;
  }
  const auto& last = series.rows.back();
  EXPECT_GT(last[static_cast<std::size_t>(c_fed[0])], 50) << "the feed did not run";
  EXPECT_GT(last[static_cast<std::size_t>(c_out[0])] + last[static_cast<std::size_t>(c_out[1])], 20)
      << "nothing left through the outlets";
  // The final snapshot holds exactly the held grains of the last sample.
  const State<2> snap = read_xyz<2>(dir / "snapshots" / "00000030.xyz", 1.0);
  std::size_t n[2] = {0, 0};
  for (std::size_t i = 0; i < snap.size(); ++i) ++n[snap.species[i] == Species::large ? 1 : 0];
  EXPECT_EQ(static_cast<double>(n[0]), last[static_cast<std::size_t>(c_held[0])]);
  EXPECT_EQ(static_cast<double>(n[1]), last[static_cast<std::size_t>(c_held[1])]);
  // The steady-state summary is there.
  for (const char* key : {"outlet0_throughput", "outlet1_large_share", "recovery_large", "recovery_small",
                          "holdup_small"})
    EXPECT_FALSE(std::isnan(json_number(json, key))) << key << " missing from run.json";
  // So are the engine's rates for this invocation.
  EXPECT_GT(json_number(json, "engine_ns_per_grain_step"), 0.0);
  EXPECT_GE(json_number(json, "steps_per_list_rebuild"), 1.0);
  EXPECT_GE(json_number(json, "steps_per_base_list_rebuild"), 1.0);
  for (const char* key : {"engine_share_forces", "engine_share_neighbours"}) {
    EXPECT_GT(json_number(json, key), 0.0) << key;
    EXPECT_LT(json_number(json, key), 1.0) << key;
  }

  const Proc bad = run_granseg({"render", dir.string(), "--movie", "--out", (tmp / "movie.gif").string()});
  EXPECT_EQ(bad.code, 2) << bad.err;
}

// `render --movie` turns a run's snapshots into an MP4, the separator's feed and outlets
// marked in each frame.
TEST(Separator, MovieOfTheRun) {
  if (::access("/usr/bin/ffmpeg", X_OK) != 0) GTEST_SKIP() << "no /usr/bin/ffmpeg (scripts/install-deps.sh installs it)";
  TempDir tmp("granseg-separator");
  const fs::path dir = tmp / "run";
  const Proc p = run_granseg(with_sets({"run", "--out", dir.string(), "--quiet"}, kSeparator));
  ASSERT_EQ(p.code, 0) << p.err;
  const Proc m = run_granseg({"render", dir.string(), "--movie", "--fps", "4"});
  ASSERT_EQ(m.code, 0) << m.err;
  const std::string mp4 = slurp(dir / "figures" / "movie.mp4");
  ASSERT_GT(mp4.size(), 1000u);
  EXPECT_EQ(mp4.substr(4, 4), "ftyp") << "not an MP4";
  for (const auto& e : fs::directory_iterator(dir / "figures"))
    EXPECT_NE(e.path().filename().string()[0], '.') << "scratch left behind: " << e.path();
}

// Bad separator input: exit 2, one line naming the key, no run directory.
TEST(Separator, BadInputExitsTwoNamingTheKey) {
  TempDir tmp("granseg-separator");
  const fs::path out = tmp / "run";
  auto expect_bad = [&](const std::vector<std::string>& sets, const std::vector<std::string>& names) {
    std::vector<std::string> all = kSeparator;
    all.insert(all.end(), sets.begin(), sets.end());
    const Proc p = run_granseg(with_sets({"run", "--out", out.string(), "--quiet"}, all));
    EXPECT_EQ(p.code, 2) << p.err;
    EXPECT_EQ(std::count(p.err.begin(), p.err.end(), '\n'), 1) << p.err;
    for (const auto& n : names) EXPECT_NE(p.err.find(n), std::string::npos) << "does not name " << n << ": " << p.err;
    EXPECT_FALSE(fs::exists(out)) << "a run directory was made for bad input";
  };
  // Outlets outside the container.
  expect_bad({"outlets.0.z=[4, 500]"}, {"outlets[0].z", "system.height"});
  expect_bad({"outlets.2.wall=\"floor\"", "outlets.2.x=[18, 25]"}, {"outlets[2].x", "system.width"});
  expect_bad({"outlets.1.z=[-2, 1]"}, {"outlets[1].z"});
  // A feed below the vibrating base, or outside the box.
  expect_bad({"feed.z=1.0"}, {"feed.z", "base"});
  expect_bad({"feed.x=[15, 25]"}, {"feed.x"});
  // A rate that cannot be inserted.
  expect_bad({"feed.rate=1e6"}, {"feed.rate"});

  // A rate the region cannot take in practice is found while running: still exit 2.
  const Proc p = run_granseg(with_sets({"run", "--out", (tmp / "jam").string(), "--quiet"},
                                   [] {
                                     auto s = kSeparator;
                                     for (const char* x : {"feed.x=[9, 11]", "feed.z=5", "feed.rate=20"}) s.push_back(x);
                                     return s;
                                   }()));
  EXPECT_EQ(p.code, 2) << p.err;
  EXPECT_NE(p.err.find("feed.rate"), std::string::npos) << p.err;
  EXPECT_NE(slurp(tmp / "jam" / "run.json").find("\"failed\""), std::string::npos);
}
