// The command line: help, exit codes for bad arguments and bad config values, and the
// contract's one clear stderr line naming the key or file.
#include <gtest/gtest.h>
#include <omp.h>

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "support/test_support.hpp"

namespace fs = std::filesystem;

namespace {

using granseg::testing::Proc;
using granseg::testing::slurp;
using granseg::testing::TempDir;

// A guard of 60 s keeps a wrongly accepted full run from hanging.
Proc granseg(const std::vector<std::string>& args) { return granseg::testing::run_granseg(args, 60); }

bool one_line(const std::string& s) {
  return s.size() > 1 && s.back() == '\n' && std::count(s.begin(), s.end(), '\n') == 1;
}

// A tiny system, so that a run that is (wrongly) accepted ends quickly.
std::vector<std::string> tiny(std::vector<std::string> args) {
  for (const char* kv : {"system.width=20", "base.teeth=2", "grains.layers=3", "run.settle_cycles=0.1",
                         "run.cycles=0.1"}) {
    args.push_back("--set");
    args.push_back(kv);
  }
  return args;
}

// `granseg run` with `args` must fail with exit 2 and one stderr line holding every
// string of `names`, and make no run directory.
void expect_bad_input(const std::vector<std::string>& args, const std::vector<std::string>& names,
                      const fs::path& out) {
  std::string shown;
  for (const auto& a : args) shown += " " + a;
  SCOPED_TRACE("granseg" + shown);
  std::vector<std::string> full = args;
  full.push_back("--out");
  full.push_back(out.string());
  full.push_back("--quiet");
  const Proc p = granseg(full);
  EXPECT_EQ(p.code, 2) << p.err;
  EXPECT_TRUE(one_line(p.err)) << "stderr is not one line: " << p.err;
  for (const auto& n : names) EXPECT_NE(p.err.find(n), std::string::npos) << "does not name " << n << ": " << p.err;
  EXPECT_FALSE(fs::exists(out)) << "a run directory was made for bad input";
}

TEST(Cli, Help) {
  for (const std::vector<std::string>& a : {std::vector<std::string>{"--help"}, {"-h"}, {"run", "--help"},
                                            {"resume", "--help"}}) {
    const Proc p = granseg(a);
    EXPECT_EQ(p.code, 0) << a[0] << ": " << p.err;
    EXPECT_NE(p.out.find("granseg"), std::string::npos) << p.out;
  }
  const Proc p = granseg({"--help"});
  for (const char* cmd : {"run", "resume", "check", "render", "plot", "ensemble"})
    EXPECT_NE(p.out.find(cmd), std::string::npos) << cmd << " missing from --help";
  const Proc v = granseg({"--version"});
  EXPECT_EQ(v.code, 0);
  // The version, the commit the build was made from (looked up at build time, not at the
  // last CMake configure; "-dirty" with uncommitted changes to tracked files), and the
  // x86-64 level of the kernels that run.
  EXPECT_TRUE(std::regex_search(
      v.out, std::regex(R"(^granseg \d+\.\d+\.\d+ \(([0-9a-f]{7,}(-dirty)?|unknown), kernels [^)]+\)+\s*$)")))
      << v.out;
}

TEST(Cli, BadArgumentsExit2WithOneLine) {
  const std::vector<std::vector<std::string>> cases{
      {},                                  // no subcommand
      {"frobnicate"},                      // unknown subcommand
      {"run", "--bogus"},                  // unknown option
      {"run", "--threads", "x"},           // not a number
      {"run", "--threads"},                // missing value
      {"run", "--seed", "abc"},
      {"run", "--set"},
      {"run", "--set", "no-equals-sign"},
      {"run", "/no/such/config.toml"},     // missing config file
      {"resume"},                          // missing DIR
      {"resume", "/no/such/run"},          // nothing to resume
      {"check", "/no/such/config.toml"},
      {"render"},
  };
  for (const auto& a : cases) {
    std::string shown;
    for (const auto& s : a) shown += " " + s;
    SCOPED_TRACE("granseg" + shown);
    const Proc p = granseg(a);
    EXPECT_EQ(p.code, 2) << p.err;
    EXPECT_TRUE(one_line(p.err)) << p.err;
  }
}

TEST(Cli, CheckWithDefaults) {
  const Proc p = granseg({"check"});
  EXPECT_EQ(p.code, 0) << p.err;
  EXPECT_TRUE(std::regex_search(p.out, std::regex("grains +=? *[0-9]+"))) << p.out;
  EXPECT_TRUE(std::regex_search(p.out, std::regex("Gamma +=? *[0-9.]+"))) << p.out;
  EXPECT_NE(p.out.find("dt"), std::string::npos);
  EXPECT_NE(p.out.find("[system]"), std::string::npos) << "no resolved config";
  // check --set with a bad value is bad input too.
  const Proc bad = granseg({"check", "--set", "base.teeth=-3"});
  EXPECT_EQ(bad.code, 2) << bad.err;
  EXPECT_TRUE(one_line(bad.err)) << bad.err;
  EXPECT_NE(bad.err.find("base.teeth"), std::string::npos) << bad.err;
}

TEST(Cli, BadConfigValues) {
  TempDir tmp;
  const fs::path out = tmp / "run";
  auto run = [](std::vector<std::string> sets) {
    std::vector<std::string> a{"run"};
    for (auto& s : sets) {
      a.push_back("--set");
      a.push_back(s);
    }
    return a;
  };
  // unknown key, with the nearest known key suggested
  expect_bad_input(run({"base.teth=3"}), {"base.teth", "base.teeth"}, out);
  expect_bad_input(run({"grains.larg.diameter=1.3"}), {"grains.larg.diameter", "did you mean"}, out);
  expect_bad_input(run({"nosuchsection.key=1"}), {"nosuchsection.key"}, out);
  // wrong type
  expect_bad_input(run({"base.teeth=x"}), {"base.teeth"}, out);
  expect_bad_input(run({"base.teeth=2.5"}), {"base.teeth"}, out);
  expect_bad_input(run({"system.width=\"wide\""}), {"system.width"}, out);
  expect_bad_input(run({"contact.transverse=3"}), {"contact.transverse"}, out);
  // negative or zero sizes
  expect_bad_input(run({"system.width=-5"}), {"system.width"}, out);
  expect_bad_input(run({"grains.small.diameter=0"}), {"grains.small.diameter"}, out);
  expect_bad_input(run({"grains.large.diameter=-1.2"}), {"grains.large.diameter"}, out);
  expect_bad_input(run({"system.height=-1"}), {"system.height"}, out);
  // fractions outside [0, 1]
  expect_bad_input(run({"grains.large.fraction=1.5"}), {"grains.large.fraction"}, out);
  expect_bad_input(run({"grains.large.fraction=-0.1"}), {"grains.large.fraction"}, out);
  expect_bad_input(run({"output.trajectory_fraction=2"}), {"output.trajectory_fraction"}, out);
  // enumerations and other ranges
  expect_bad_input(run({"contact.law=foo"}), {"contact.law"}, out);
  expect_bad_input(run({"system.dimension=4"}), {"system.dimension"}, out);
  expect_bad_input(run({"run.cycles=-1"}), {"run.cycles"}, out);
  expect_bad_input(run({"run.dt=0"}), {"run.dt"}, out);
  expect_bad_input(run({"output.snapshot_every=0.5"}), {"output.snapshot_every", "whole"}, out);
  // more grains than fit under the default height
  expect_bad_input(run({"grains.layers=500"}), {"grains.layers"}, out);
  // a TOML syntax error in a config file names the file
  const fs::path bad_toml = tmp / "bad.toml";
  { std::ofstream(bad_toml) << "[system]\nwidth = = 3\n"; }
  expect_bad_input({"run", bad_toml.string()}, {bad_toml.string()}, out);
  const fs::path unknown_toml = tmp / "unknown.toml";
  { std::ofstream(unknown_toml) << "[base]\nteth = 3\n"; }
  expect_bad_input({"run", unknown_toml.string()}, {"base.teth", "base.teeth"}, out);
}

// A key whose leaf matches a known key's counts as one edit away, and a tie goes to the
// smaller true edit distance: 'grains.larg.diameter' suggests 'grains.large.diameter',
// not 'grains.small.diameter'.
TEST(Cli, SuggestionIsTheNearestKey) {
  TempDir tmp;
  expect_bad_input({"run", "--set", "grains.larg.diameter=1.3"}, {"'grains.large.diameter'"}, tmp / "run");
}

// [initial] files: a valid one runs; malformed, overlapping or outside grains are
// bad input naming the file.
TEST(Cli, InitialFiles) {
  TempDir tmp;
  const std::string header =
      "Lattice=\"20 0 0 0 1 0 0 0 100\" Properties=species:S:1:pos:R:3:radius:R:1 dimension=2\n";
  auto write = [&](const std::string& name, const std::string& body) {
    const fs::path p = tmp / name;
    std::ofstream(p) << body;
    return p.string();
  };
  std::string rows;
  int n = 0;
  for (int i = 0; i < 8; ++i, ++n) rows += "Sm " + std::to_string(2 + 2 * i) + " 0 8 0.5\n";
  for (int i = 0; i < 4; ++i, ++n) rows += "La " + std::to_string(3 + 4 * i) + " 0 10 0.6\n";
  const std::string good = write("good.xyz", std::to_string(n) + "\n" + header + rows);
  auto with = [&](const std::string& file) { return tiny({"run", "--set", "initial.file=\"" + file + "\""}); };
  // `granseg check` refuses what `granseg run` refuses before its first step.
  auto check_refuses = [&](const std::string& file, const std::string& says) {
    const Proc c = granseg(tiny({"check", "--set", "initial.file=\"" + file + "\""}));
    EXPECT_EQ(c.code, 2) << "check accepted " << file << ": " << c.out.substr(0, 200);
    EXPECT_TRUE(one_line(c.err)) << c.err;
    EXPECT_NE(c.err.find(says), std::string::npos) << c.err;
  };

  {
    const Proc p = granseg([&] {
      auto a = with(good);
      a.push_back("--out");
      a.push_back((tmp / "good-run").string());
      a.push_back("--quiet");
      return a;
    }());
    EXPECT_EQ(p.code, 0) << p.err;
    EXPECT_NE(slurp(tmp / "good-run" / "run.json").find("\"finished\""), std::string::npos);
  }
  const fs::path out = tmp / "run";
  const std::vector<std::pair<std::string, std::string>> malformed{
      {"empty.xyz", ""},
      {"count.xyz", "twelve\n" + header + rows},
      {"short.xyz", std::to_string(n + 3) + "\n" + header + rows},
      {"long.xyz", std::to_string(n - 1) + "\n" + header + rows},
      {"noprops.xyz", std::to_string(n) + "\nLattice=\"20 0 0 0 1 0 0 0 100\"\n" + rows},
      {"number.xyz", "1\n" + header + "Sm 2 0 abc 0.5\n"},
      {"species.xyz", "1\n" + header + "Xx 2 0 8 0.5\n"},
      {"fields.xyz", "1\n" + header + "Sm 2 0 8\n"},
      {"radius.xyz", "1\n" + header + "Sm 2 0 8 -0.5\n"},
      {"nan.xyz", "1\n" + header + "Sm 2 0 nan 0.5\n"},
      {"dim3.xyz", "1\n" + std::regex_replace(header, std::regex("dimension=2"), "dimension=3") + "Sm 2 0 8 0.5\n"},
      {"y.xyz", "1\n" + header + "Sm 2 1 8 0.5\n"},
  };
  for (const auto& [name, body] : malformed) {
    const std::string f = write(name, body);
    expect_bad_input(with(f), {f}, out);
    check_refuses(f, f);
  }
  // Overlapping grains.
  const std::string overlap = write("overlap.xyz", "2\n" + header + "Sm 5 0 8 0.5\nSm 5.1 0 8 0.5\n");
  expect_bad_input(with(overlap), {overlap, "overlap"}, out);
  check_refuses(overlap, "overlap");
  // Grains outside the container: beyond the side wall, above the top, below the floor.
  for (const auto& [name, row] : std::vector<std::pair<std::string, std::string>>{
           {"right.xyz", "Sm 25 0 8 0.5\n"}, {"left.xyz", "Sm -3 0 8 0.5\n"},
           {"top.xyz", "Sm 5 0 150 0.5\n"}, {"below.xyz", "Sm 5 0 -4 0.5\n"}}) {
    const std::string f = write(name, "1\n" + header + row);
    expect_bad_input(with(f), {f, "outside"}, out);
    check_refuses(f, "outside");
  }
  // A missing file.
  expect_bad_input(with((tmp / "missing.xyz").string()), {"missing.xyz"}, out);
  check_refuses((tmp / "missing.xyz").string(), "missing.xyz");
  const Proc ok = granseg(tiny({"check", "--set", "initial.file=\"" + good + "\""}));
  EXPECT_EQ(ok.code, 0) << ok.err;

  // Bad input leaves an existing run directory as it was: its config, checkpoint and
  // outputs, so it can still be resumed.
  const fs::path prev = tmp / "good-run";
  const std::string config = slurp(prev / "config.toml"), ck = slurp(prev / "checkpoint" / "state.bin");
  const std::string series = slurp(prev / "series.csv");
  auto a = with(overlap);
  for (const std::string& s : std::vector<std::string>{"--set", "grains.layers=4", "--out", prev.string(), "--quiet"})
    a.push_back(s);
  const Proc p = granseg(a);
  EXPECT_EQ(p.code, 2) << p.err;
  EXPECT_EQ(slurp(prev / "config.toml"), config);
  EXPECT_FALSE(ck.empty());
  EXPECT_EQ(slurp(prev / "checkpoint" / "state.bin"), ck);
  EXPECT_EQ(slurp(prev / "series.csv"), series);
}


// bench --rounds: the thread counts take turns on one engine, each round's steps split
// evenly, and the round-by-round speed ratio is printed; no rounds at all is bad input.
TEST(Cli, BenchRoundsInterleaveTheThreadCounts) {
  const auto args = tiny({"bench", "--steps", "60", "--warmup", "40", "--threads", "1", "2", "--rounds", "3"});
  const Proc p = granseg(args);
  ASSERT_EQ(p.code, 0) << p.err;
  EXPECT_TRUE(std::regex_search(p.out, std::regex("saw2d +threads=1 grains=[0-9]+ steps=60: "))) << p.out;
  EXPECT_TRUE(std::regex_search(p.out, std::regex("saw2d +threads=2 grains=[0-9]+ steps=60: "))) << p.out;
  EXPECT_TRUE(std::regex_search(
      p.out, std::regex(R"(speed of 2 threads over 1 thread, round by round \(3 rounds\): median [0-9.]+x, range [0-9.]+x - [0-9.]+x)")))
      << p.out;
  auto zero = tiny({"bench", "--steps", "60", "--warmup", "40", "--threads", "1", "2", "--rounds", "0"});
  const Proc bad = granseg(zero);
  EXPECT_EQ(bad.code, 2) << bad.out << bad.err;
  EXPECT_TRUE(one_line(bad.err)) << bad.err;
  EXPECT_NE(bad.err.find("--rounds"), std::string::npos) << bad.err;
}

// Where two threads make a team (two CPUs; the tests' passive waiting lifted for this
// run), each two-thread run or round has its team hand-off timed first: it is printed,
// and the round-by-round ratios are split at its median.
TEST(Cli, BenchTimesTheTeamHandOff) {
  if (omp_get_num_procs() < 2) GTEST_SKIP() << "one CPU: no team";
  auto active = [](std::vector<std::string> args) {
    args = tiny(std::move(args));
    args.insert(args.begin(), {"OMP_WAIT_POLICY=active", GRANSEG_BINARY});
    return granseg::testing::run_process("/usr/bin/env", args, 60);
  };
  const Proc p = active({"bench", "--steps", "60", "--warmup", "40", "--threads", "1", "2", "--rounds", "3"});
  ASSERT_EQ(p.code, 0) << p.err;
  EXPECT_TRUE(std::regex_search(p.out, std::regex(R"(threads=2 .*; team hand-off [0-9]+ ns\n)"))) << p.out;
  EXPECT_FALSE(std::regex_search(p.out, std::regex(R"(threads=1 .*hand-off)"))) << p.out;
  EXPECT_TRUE(std::regex_search(p.out, std::regex(R"(; team hand-off [0-9]+ - [0-9]+ ns, median [0-9]+: median )"
                                                  R"(speed-up [0-9.]+x in the [0-9]+ rounds at or under it, )"
                                                  R"([0-9.]+x in the [0-9]+ over)")))
      << p.out;
  const Proc j = active({"bench", "--steps", "20", "--warmup", "20", "--threads", "2", "--json"});
  ASSERT_EQ(j.code, 0) << j.err;
  EXPECT_TRUE(std::regex_search(j.out, std::regex(R"("threads": 2, .*"hand_off_ns": [1-9][0-9]*\})"))) << j.out;
}

}  // namespace
