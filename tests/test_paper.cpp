// `granseg paper`: the experiment table, and every experiment end to end at the tiny
// scale (GRANSEG_PAPER_SCALE=tiny: seconds per experiment) through run_paper.
#include <gtest/gtest.h>
#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <map>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "app/commands.hpp"
#include "app/paper_experiments.hpp"
#include "core/errors.hpp"
#include "scenario/config_parse.hpp"
#include "scenario/run_plan.hpp"
#include "io/csv_reader.hpp"
#include "support/png_ink.hpp"
#include "support/test_support.hpp"

namespace fs = std::filesystem;
using namespace granseg;
using granseg::testing::slurp;
using granseg::testing::start_granseg;
using granseg::testing::wait_status;
using granseg::testing::wait_until;
using granseg::testing::png_ink;
using granseg::testing::PngInk;

namespace {

bool has_set(const PaperVariant& v, const std::string& kv) {
  for (const auto& s : v.sets)
    if (s == kv) return true;
  return false;
}

// The paper's sizes, as the issue lists them.
TEST(PaperTable, FullScaleMatchesThePaper) {
  const auto fig3 = paper_experiment("fig3", PaperScale::full);
  ASSERT_EQ(fig3.variants.size(), 8u);
  for (const auto& v : fig3.variants) EXPECT_EQ(v.runs, 6);
  EXPECT_TRUE(has_set(fig3.variants[0], "base.teeth=20"));
  EXPECT_TRUE(has_set(fig3.variants[7], "base.teeth=40"));
  EXPECT_TRUE(has_set(fig3.variants[7], "grains.large.diameter=1.5"));

  const auto fig1 = paper_experiment("fig1", PaperScale::full);
  EXPECT_EQ(fig1.strip_cycles, (std::vector<double>{0, 1000, 2000, 4000, 16000}));
  const Config c1 = parse_config_string("", fig1.variants[0].sets);
  EXPECT_DOUBLE_EQ(c1.grains.large.diameter, 1.4);
  EXPECT_DOUBLE_EQ(c1.system.width, 180);
  EXPECT_DOUBLE_EQ(c1.output.snapshot_every, 1000);

  const auto fig4 = paper_experiment("fig4", PaperScale::full);
  ASSERT_EQ(fig4.variants.size(), 3u);
  const Config c4 = parse_config_string("", fig4.variants[2].sets);
  EXPECT_EQ(c4.base.teeth, 80);
  EXPECT_DOUBLE_EQ(c4.run.cycles, 35000);
  EXPECT_DOUBLE_EQ(c4.output.trajectory_fraction, 0.02);

  const Config flow = parse_config_string("", paper_experiment("flow", PaperScale::full).variants[0].sets);
  EXPECT_EQ(flow.system.sides, Sides::periodic);
  EXPECT_DOUBLE_EQ(flow.system.width, 90);
  EXPECT_EQ(flow.base.teeth, 10);
  EXPECT_DOUBLE_EQ(flow.grains.fraction, 0);

  const Config cyl = parse_config_string("", paper_experiment("fig5", PaperScale::full).variants[0].sets);
  EXPECT_EQ(cyl.system.dimension, 3);
  EXPECT_EQ(cyl.system.geometry, Geometry::cylinder);
  EXPECT_EQ(cyl.base.teeth, 11);
  EXPECT_FALSE(cyl.contact.transverse);
  EXPECT_DOUBLE_EQ(cyl.grains.fraction, 0.33);

  // The separator: the paper's box and mixture, a feed near the centre, the large
  // outlet on the left wall above the small one on the right; 3 rates x 3 heights.
  const auto sep = paper_experiment("separator", PaperScale::full);
  ASSERT_EQ(sep.variants.size(), 9u);
  const Config cs = parse_config_string("", sep.variants[0].sets);
  EXPECT_DOUBLE_EQ(cs.system.width, 180);
  EXPECT_EQ(cs.base.teeth, 20);
  EXPECT_DOUBLE_EQ(cs.grains.large.diameter, 1.4);
  EXPECT_DOUBLE_EQ(cs.grains.fraction, 0.15);
  ASSERT_TRUE(cs.feed.enabled);
  EXPECT_LT(cs.feed.x0, 90.0);
  EXPECT_GT(cs.feed.x1, 90.0);
  ASSERT_EQ(cs.outlets.size(), 2u);
  EXPECT_EQ(cs.outlets[0].wall, OutletWall::left);
  EXPECT_EQ(cs.outlets[1].wall, OutletWall::right);
  EXPECT_GT(cs.outlets[0].lo, cs.outlets[1].lo);
}

// Every experiment's configs parse at every scale (dt accepted for the stiff laws too),
// and the reduced scales keep the paper's tooth width of 9 for its 20 teeth.
TEST(PaperTable, AllScalesParse) {
  for (auto scale : {PaperScale::full, PaperScale::quick, PaperScale::tiny})
    for (const auto& name : paper_experiment_names())
      for (const auto& v : paper_experiment(name, scale).variants)
        EXPECT_NO_THROW(parse_config_string("", v.sets)) << name << "/" << v.name << " at " << scale_name(scale);
  const Config q = parse_config_string("", paper_experiment("fig2", PaperScale::quick).variants[0].sets);
  EXPECT_DOUBLE_EQ(make_run_plan(q).tooth_width, 9.0);
  const Config laws = parse_config_string("", paper_experiment("laws", PaperScale::full).variants[1].sets);
  EXPECT_EQ(laws.contact.law, ContactLaw::linear);
}

TEST(PaperTable, UnknownFigureListsTheKnownOnes) {
  try {
    paper_experiment("fig9", PaperScale::quick);
    FAIL() << "no error";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("fig9"), std::string::npos);
    for (const auto& n : paper_experiment_names()) EXPECT_NE(m.find(n), std::string::npos) << m;
  }
  EXPECT_THROW(run_paper("nonsense", true, fs::temp_directory_path() / "granseg-paper-none", 1), InputError);
}

class PaperTiny : public ::testing::TestWithParam<std::string> {
 protected:
  void SetUp() override {
    setenv("GRANSEG_PAPER_SCALE", "tiny", 1);
    setenv("GRANSEG_EXE", GRANSEG_BINARY, 1);  // this test binary is not granseg
  }
  void TearDown() override { unsetenv("GRANSEG_PAPER_SCALE"); }
};

TEST_P(PaperTiny, RunsMeasuresAndDraws) {
  const std::string fig = GetParam();
  const fs::path out = fs::temp_directory_path() / ("granseg-paper-test-" + fig);
  fs::remove_all(out);
  ASSERT_NO_THROW(run_paper(fig, true, out, 2));
  const std::string readme = slurp(out / "README.md");
  EXPECT_NE(readme.find("wall time"), std::string::npos);
  EXPECT_NE(readme.find("granseg"), std::string::npos);
  EXPECT_NE(readme.find(" run "), std::string::npos) << "the run commands are listed";
  const auto e = paper_experiment(fig, PaperScale::tiny);
  for (const auto& v : e.variants) {
    if (v.runs > 1) {
      EXPECT_TRUE(fs::exists(out / v.name / "run-01" / "series.csv")) << v.name;
      EXPECT_TRUE(fs::exists(out / v.name / "mean" / "series.csv")) << v.name;
    } else {
      EXPECT_TRUE(fs::exists(out / v.name / "series.csv")) << v.name;
    }
  }
  if (fig == "fig5") {
    // The snapshot rendering of 3D may be unavailable; the radial plot is always drawn.
    EXPECT_TRUE(fs::exists(out / "figures" / "fig5-com.png"));
    EXPECT_TRUE(fs::exists(out / "figures" / "fig5.png") || readme.find("not drawn") != std::string::npos);
  } else if (fig == "separator") {
    // The map is always drawn; the picture needs a point in steady state.
    EXPECT_GT(fs::file_size(out / "figures" / "separator-map.png"), 1000u);
    EXPECT_NE(readme.find("| feed rate | large outlet z |"), std::string::npos) << readme;
    EXPECT_EQ(fs::exists(out / "figures" / "separator.png"), readme.find("best: none") == std::string::npos);
  } else {
    EXPECT_GT(fs::file_size(out / "figures" / (fig + ".png")), 1000u);
  }
  if (fig == "flow") {
    EXPECT_NE(readme.find("largest vx"), std::string::npos);
  }
  // The figures show something. A plot writes its lines' data beside it (NAME.lines.csv):
  // some line must hold a curve (at least 5 points, not constant), not only reference
  // lines. A picture (grains, maps) must have coloured pixels, not be blank.
  for (const auto& entry : fs::directory_iterator(out / "figures")) {
    if (entry.path().extension() != ".png") continue;
    const PngInk ink = png_ink(entry.path());
    ASSERT_TRUE(ink.ok) << entry.path();
    fs::path lines = entry.path();
    lines.replace_extension(".lines.csv");
    if (!fs::exists(lines)) {
      std::cout << "[   ink    ] " << fig << " " << entry.path().filename().string() << ": " << ink.coloured
                << " coloured pixels\n";
      EXPECT_GT(ink.coloured, 500) << entry.path() << " shows no grains or map";
      continue;
    }
    std::ifstream in(lines);
    std::string row;
    std::getline(in, row);
    EXPECT_EQ(row, "panel,line,label,x,y");
    std::map<std::string, std::vector<double>> ys;
    while (std::getline(in, row)) {
      const auto a = row.find(','), b = row.find(',', a + 1), c = row.find(',', b + 1), d = row.rfind(',');
      ys[row.substr(0, b)].push_back(std::stod(row.substr(d + 1)));
      (void)c;
    }
    std::size_t curves = 0;
    for (const auto& [line, y] : ys)
      if (y.size() >= 5 && *std::max_element(y.begin(), y.end()) > *std::min_element(y.begin(), y.end())) ++curves;
    std::cout << "[  lines   ] " << fig << " " << lines.filename().string() << ": " << ys.size() << " lines, "
              << curves << " curves\n";
    EXPECT_GE(curves, 1u) << lines << ": the figure draws no data";
  }
  // Where the paper's direction is robust at this size (large grains of 1.4 and 1.5 over
  // the paper's tooth width, 192 cycles), the large grains move to the left wall.
  for (const auto& v : e.variants) {
    if (v.name != "run" && v.name != "d1.4-teeth20" && v.name != "d1.5-teeth20") continue;
    if (fig != "fig1" && fig != "fig3") continue;
    const NumericTable t = read_numeric_csv(out / v.name / (v.runs > 1 ? "mean" : "") / "series.csv");
    const int cl = t.column("com_large_x"), cs = t.column("com_small_x");
    ASSERT_GE(cl, 0);
    ASSERT_GT(t.rows.size(), 20u);
    double end = 0;
    for (std::size_t r = t.rows.size() - 10; r < t.rows.size(); ++r)
      end += (t.rows[r][static_cast<std::size_t>(cl)] - t.rows[r][static_cast<std::size_t>(cs)]) / 10.0;
    const double start = t.rows[0][static_cast<std::size_t>(cl)] - t.rows[0][static_cast<std::size_t>(cs)];
    std::cout << "[ measured ] " << fig << " " << v.name << ": com_large_x - com_small_x from " << start << " to "
              << end << "\n";
    EXPECT_LT(end, -2.0) << fig << " " << v.name << ": the large grains did not go left";
    EXPECT_LT(end, start - 2.0) << fig << " " << v.name;
  }
  fs::remove_all(out);
}

// Repeating the command carries an experiment on: finished runs are reused untouched,
// a stopped one is resumed from its checkpoint (not restarted), a stale one (another
// config) is run again and, the seeds being the same, gives the same files.
TEST_F(PaperTiny, RepeatedCommandReusesResumesAndRedoes) {
  const fs::path out = fs::temp_directory_path() / "granseg-paper-test-repeat";
  fs::remove_all(out);
  ASSERT_NO_THROW(run_paper("fig2", true, out, 2));
  const fs::path r1 = out / "ensemble" / "run-01", r2 = out / "ensemble" / "run-02";
  const std::string series1 = slurp(r1 / "series.csv"), json1 = slurp(r1 / "run.json");
  const std::string series2 = slurp(r2 / "series.csv"), mean = slurp(out / "ensemble" / "mean" / "series.csv");
  ASSERT_FALSE(series2.empty());
  // times.csv: one row per run.
  const std::string times = slurp(out / "times.csv");
  EXPECT_NE(times.find("ensemble/run-01,"), std::string::npos) << times;
  EXPECT_NE(times.find("ensemble/run-02,"), std::string::npos) << times;

  // run-01 finished: reused, even though its config.toml lacks a key that has its
  // default (as if the key had been added to granseg since the run). run-02 "stopped"
  // with its checkpoint: resumed in place (the marker file survives). A stray
  // directory is removed.
  {
    std::string c = slurp(r1 / "config.toml");
    const auto key_at = c.find("settle_drag = 0.0\n");
    ASSERT_NE(key_at, std::string::npos) << c;
    c.erase(key_at, 18);
    std::ofstream(r1 / "config.toml") << c;
    std::string j = slurp(r2 / "run.json");
    const auto at = j.find("\"finished\"");
    ASSERT_NE(at, std::string::npos);
    j.replace(at, 10, "\"stopped\"");
    std::ofstream(r2 / "run.json") << j;
    std::ofstream(r2 / "marker") << "kept";
    fs::create_directories(out / "ensemble" / "run-07");
  }
  ASSERT_NO_THROW(run_paper("fig2", true, out, 2));
  EXPECT_EQ(slurp(r1 / "run.json"), json1) << "a finished run is not run again";
  EXPECT_EQ(slurp(r1 / "series.csv"), series1);
  EXPECT_TRUE(fs::exists(r2 / "marker")) << "a stopped run is resumed, not restarted";
  EXPECT_NE(slurp(r2 / "run.json").find("\"finished\""), std::string::npos);
  EXPECT_EQ(slurp(r2 / "series.csv"), series2);
  EXPECT_FALSE(fs::exists(out / "ensemble" / "run-07"));
  EXPECT_EQ(slurp(out / "ensemble" / "mean" / "series.csv"), mean);
  const std::string readme = slurp(out / "README.md");
  EXPECT_NE(readme.find("1 runs finished, 1 resumed"), std::string::npos) << readme;
  // The listed commands make each run from scratch, the resumed one too.
  EXPECT_NE(readme.find("run-02 --seed 2"), std::string::npos) << readme;
  EXPECT_EQ(readme.find(" resume " + out.string()), std::string::npos) << readme;

  // A run whose config is not this experiment's is stale: run afresh, same bits. (A
  // comment alone would not make it stale: the file is compared as a config.)
  {
    std::string c = slurp(r2 / "config.toml");
    const auto skin_at = c.find("skin = 0.3\n");
    ASSERT_NE(skin_at, std::string::npos) << c;
    c.replace(skin_at, 10, "skin = 0.31");
    std::ofstream(r2 / "config.toml") << c << "# edited\n";
  }
  ASSERT_NO_THROW(run_paper("fig2", true, out, 2));
  EXPECT_FALSE(fs::exists(r2 / "marker")) << "a stale run is removed and run again";
  EXPECT_EQ(slurp(r2 / "series.csv"), series2);
  EXPECT_EQ(slurp(r1 / "run.json"), json1);
  fs::remove_all(out);
}

// SIGTERM to `granseg paper` (as a batch system sends it) stops the experiment: the
// run going gets the signal and checkpoints, no new run starts, nothing is averaged or
// drawn (fig2's one ensemble is not complete), and it ends by the signal. The same command again finishes it
// with the bits of an uninterrupted experiment.
TEST_F(PaperTiny, SignalStopsTheExperimentAndTheSameCommandFinishesIt) {
  const fs::path ref = fs::temp_directory_path() / "granseg-paper-test-signal-ref";
  const fs::path out = fs::temp_directory_path() / "granseg-paper-test-signal";
  fs::remove_all(ref);
  fs::remove_all(out);
  ASSERT_NO_THROW(run_paper("fig2", true, ref, 1));

  const fs::path err = fs::temp_directory_path() / "granseg-paper-test-signal.err";
  const pid_t pid = start_granseg({"paper", "fig2", "--quick", "--jobs", "1", "--out", out.string()}, err);
  ASSERT_GE(pid, 0);
  // One run at a time: while the first one runs, the second has not started, so the
  // signal always finds the pool going.
  const fs::path first = out / "ensemble" / "run-01" / "run.json";
  ASSERT_TRUE(wait_until([&] { return slurp(first).find("\"running\"") != std::string::npos; })) << "no run started";
  ::kill(pid, SIGTERM);
  const int st = wait_status(pid);
  // It ends by the signal, but only after saying where the experiment stands.
  EXPECT_TRUE(WIFSIGNALED(st) && WTERMSIG(st) == SIGTERM) << slurp(err);
  EXPECT_NE(slurp(err).find("stopped by signal 15"), std::string::npos) << slurp(err);
  EXPECT_NE(slurp(err).find("run the same command again"), std::string::npos) << slurp(err);
  EXPECT_NE(slurp(out / "README.md").find("not finished"), std::string::npos) << slurp(out / "README.md");
  EXPECT_FALSE(fs::exists(out / "ensemble" / "mean")) << "nothing is averaged from half an experiment";
  EXPECT_FALSE(fs::exists(out / "figures" / "fig2.png")) << "nothing is drawn from half an experiment";
  EXPECT_FALSE(fs::exists(out / "ensemble" / "run-02" / "run.json")) << "no run starts after the signal";
  const std::string status = slurp(first);
  EXPECT_TRUE(status.find("\"stopped\"") != std::string::npos || status.find("\"finished\"") != std::string::npos)
      << status;

  ASSERT_NO_THROW(run_paper("fig2", true, out, 1));
  for (const char* f : {"run-01/series.csv", "run-02/series.csv", "mean/series.csv", "mean/profiles.csv"})
    EXPECT_EQ(slurp(out / "ensemble" / f), slurp(ref / "ensemble" / f)) << f;
  EXPECT_TRUE(fs::exists(out / "figures" / "fig2.png"));
  fs::remove_all(ref);
  fs::remove_all(out);
  fs::remove(err);
}

// A stopped centre-of-mass experiment draws the curves it has: the variants whose runs
// all finished, averaged, into figures/FIG-partial.png, named in the README; the
// finished experiment replaces it with the whole figure.
TEST_F(PaperTiny, AStoppedExperimentDrawsItsCompleteCurves) {
  const fs::path out = fs::temp_directory_path() / "granseg-paper-test-partial";
  fs::remove_all(out);
  const auto fig3 = paper_experiment("fig3", PaperScale::tiny);
  ASSERT_GE(fig3.variants.size(), 2u);
  const std::string first = fig3.variants[0].name, second = fig3.variants[1].name;
  const fs::path err = fs::temp_directory_path() / "granseg-paper-test-partial.err";
  const pid_t pid = start_granseg({"paper", "fig3", "--quick", "--jobs", "1", "--out", out.string()}, err);
  ASSERT_GE(pid, 0);
  // One run at a time: when the second variant's first run is going, the first
  // variant is complete and the second is not.
  const fs::path going = out / second / "run-01" / "run.json";
  ASSERT_TRUE(wait_until([&] { return slurp(going).find("\"running\"") != std::string::npos; })) << "no run started";
  ::kill(pid, SIGTERM);
  const int st = wait_status(pid);
  EXPECT_TRUE(WIFSIGNALED(st) && WTERMSIG(st) == SIGTERM) << slurp(err);
  const std::string readme = slurp(out / "README.md");
  EXPECT_NE(readme.find("not finished"), std::string::npos) << readme;
  EXPECT_TRUE(fs::exists(out / "figures" / "fig3-partial.png")) << readme << slurp(err);
  EXPECT_NE(readme.find("fig3-partial.png: the 1 of " + std::to_string(fig3.variants.size()) + " curves"),
            std::string::npos) << readme;
  EXPECT_NE(readme.find("(" + first + ")"), std::string::npos) << readme;
  EXPECT_TRUE(fs::exists(out / first / "mean" / "series.csv"));
  EXPECT_FALSE(fs::exists(out / second / "mean")) << "an incomplete variant is not averaged";
  EXPECT_FALSE(fs::exists(out / "figures" / "fig3.png"));
  // Each finished run's line says how much is left at the pace so far.
  EXPECT_NE(slurp(err).find(" to go, "), std::string::npos) << slurp(err);
  EXPECT_NE(slurp(err).find(" left\n"), std::string::npos) << slurp(err);

  ASSERT_NO_THROW(run_paper("fig3", true, out, 2));
  EXPECT_TRUE(fs::exists(out / "figures" / "fig3.png"));
  EXPECT_FALSE(fs::exists(out / "figures" / "fig3-partial.png")) << "the whole figure replaces the partial one";
  fs::remove_all(out);
  fs::remove(err);
}

INSTANTIATE_TEST_SUITE_P(AllFigures, PaperTiny, ::testing::ValuesIn(paper_experiment_names()),
                         [](const auto& tp) { return tp.param; });

}  // namespace
