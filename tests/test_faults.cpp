// Faults during a run: instability (exit 3, run.json "failed", the last good checkpoint
// kept), unwritable output directories and a full disk (a clean failure, never a
// half-written config.toml, run.json or checkpoint).
#include <gtest/gtest.h>

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "io/atomic_file.hpp"
#include "io/checkpoint.hpp"
#include "core/errors.hpp"
#include "scenario/config_parse.hpp"
#include "support/test_support.hpp"

namespace fs = std::filesystem;
using namespace granseg;

namespace {

using granseg::testing::Proc;
using granseg::testing::slurp;
using granseg::testing::TempDir;

// args[0] is the program.
Proc run(const std::vector<std::string>& args) {
  return granseg::testing::run_process(args[0], {args.begin() + 1, args.end()}, 600);
}

std::vector<std::string> small_system() {
  return {"--set", "system.width=20",           "--set", "base.teeth=2",
          "--set", "grains.layers=3",           "--set", "run.settle_cycles=2",
          "--set", "run.cycles=6",              "--set", "output.checkpoint_every=1",
          "--set", "output.series_every=0.5",   "--set", "output.profile_every=1",
          "--set", "output.flow_every=1",       "--set", "output.snapshot_every=2",
          "--set", "output.trajectory_every=1", "--set", "output.trajectory_fraction=0.2"};
}

std::vector<std::string> run_args(const fs::path& dir, const std::vector<std::string>& extra = {}) {
  std::vector<std::string> a{GRANSEG_BINARY, "run"};
  for (const auto& s : small_system()) a.push_back(s);
  a.insert(a.end(), extra.begin(), extra.end());
  for (const std::string& s : std::vector<std::string>{"--out", dir.string(), "--threads", "1", "--quiet"})
    a.push_back(s);
  return a;
}

// The command line as one shell word list (for sh -c).
std::string shell_line(const std::vector<std::string>& args) {
  std::string line;
  for (const auto& a : args) line += " '" + a + "'";
  return line;
}

std::string json_string(const std::string& json, const std::string& key) {
  std::smatch m;
  if (std::regex_search(json, m, std::regex("\"" + key + "\": *\"((?:[^\"\\\\]|\\\\.)*)\""))) return m[1];
  return "<missing>";
}

bool one_line(const std::string& s) {
  return !s.empty() && s.back() == '\n' && std::count(s.begin(), s.end(), '\n') == 1;
}

std::vector<std::string> hidden_files(const fs::path& dir) {
  std::vector<std::string> v;
  if (!fs::exists(dir)) return v;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.path().filename().string()[0] == '.') v.push_back(e.path().string());
  return v;
}

// What any failed run must leave: no temporaries, complete files only.
void expect_no_half_files(const fs::path& dir, const std::string& full_config) {
  EXPECT_EQ(hidden_files(dir), std::vector<std::string>{});
  if (fs::exists(dir / "config.toml")) {
    EXPECT_EQ(slurp(dir / "config.toml"), full_config) << "config.toml is not the complete config";
  }
  if (fs::exists(dir / "run.json")) {
    const std::string j = slurp(dir / "run.json");
    EXPECT_TRUE(j.size() > 2 && j.substr(j.size() - 2) == "}\n") << "run.json incomplete: " << j;
    EXPECT_EQ(json_string(j, "status"), "failed") << j;
  }
  const fs::path ck = dir / "checkpoint" / "state.bin";
  if (fs::exists(ck)) {
    const std::string bytes = read_file(ck);
    EXPECT_NO_THROW(decode_checkpoint<2>(bytes, ck.string())) << "checkpoint incomplete";
  }
  for (const char* csv : {"series.csv", "profiles.csv", "flow.csv", "trajectories.csv"}) {
    if (!fs::exists(dir / csv)) continue;
    const std::string t = slurp(dir / csv);
    EXPECT_TRUE(t.empty() || t.back() == '\n') << csv << " ends in half a row";
  }
}

class Faults : public ::testing::Test {
 protected:
  TempDir tmp_;
};

TEST_F(Faults, TooLargeDtIsRefusedBeforeTheRun) {
  // The config check knows the contact time: dt = 0.2 is bad input (exit 2) naming
  // run.dt, and no run directory is made.
  const Proc p = run(run_args(tmp_ / "dt", {"--set", "run.dt=0.2"}));
  EXPECT_EQ(p.code, 2) << p.err;
  EXPECT_TRUE(one_line(p.err)) << p.err;
  EXPECT_NE(p.err.find("run.dt"), std::string::npos) << p.err;
  EXPECT_FALSE(fs::exists(tmp_ / "dt" / "run.json"));
}

TEST_F(Faults, UnstableIntegrationFailsWithExit3) {
  // Passes the config check (dt is fine for the stiffness) but the damping is far too
  // strong for dt: the explicit integration blows up.
  const fs::path d = tmp_ / "unstable";
  const Proc p = run(run_args(d, {"--set", "contact.gamma_n=5000"}));
  EXPECT_EQ(p.code, 3) << p.err;
  EXPECT_TRUE(one_line(p.err)) << p.err;
  EXPECT_NE(p.err.find("unstable"), std::string::npos) << p.err;
  EXPECT_TRUE(std::regex_search(p.err, std::regex("step -?[0-9]+"))) << "no step: " << p.err;
  EXPECT_TRUE(p.err.find("overlap") != std::string::npos || p.err.find("finite") != std::string::npos)
      << "no cause: " << p.err;
  const std::string j = slurp(d / "run.json");
  EXPECT_EQ(json_string(j, "status"), "failed") << j;
  EXPECT_NE(json_string(j, "message").find("step"), std::string::npos) << j;
  EXPECT_NE(json_string(j, "end_time"), "<missing>") << j;
  expect_no_half_files(d, slurp(d / "config.toml"));
}

// The excessive-overlap message names the grains (or the grain and the base) besides the
// step and the cause.
TEST_F(Faults, UnstableMessageNamesTheGrain) {
  const Proc p = run(run_args(tmp_ / "unstable", {"--set", "contact.gamma_n=5000"}));
  EXPECT_EQ(p.code, 3) << p.err;
  EXPECT_TRUE(std::regex_search(p.err, std::regex("grain (id )?[0-9]+|grains (id )?[0-9]+ and (id )?[0-9]+")))
      << "no grain named: " << p.err;
}

TEST_F(Faults, GrainEscapingTheTopFailsAndKeepsTheLastCheckpoint) {
  const fs::path d = tmp_ / "escape";
  const std::vector<std::string> strong{"--set", "system.height=12", "--set", "base.frequency=0.8",
                                        "--set", "output.checkpoint_every=0.25"};
  const Proc p = run(run_args(d, strong));
  ASSERT_EQ(p.code, 3) << p.err;
  EXPECT_TRUE(one_line(p.err)) << p.err;
  std::smatch m;
  ASSERT_TRUE(std::regex_search(p.err, m, std::regex("grain id ([0-9]+) at step (-?[0-9]+)"))) << p.err;
  const long fail_step = std::stol(m[2]);
  EXPECT_NE(p.err.find("container top"), std::string::npos) << p.err;
  const std::string j = slurp(d / "run.json");
  EXPECT_EQ(json_string(j, "status"), "failed") << j;
  EXPECT_NE(json_string(j, "message").find("container top"), std::string::npos) << j;

  // The last good checkpoint is there and whole, from before the failure.
  const fs::path ck = d / "checkpoint" / "state.bin";
  ASSERT_TRUE(fs::exists(ck));
  const auto c = decode_checkpoint<2>(read_file(ck), ck.string());
  EXPECT_GT(c.state.step, 0);
  EXPECT_LT(c.state.step, fail_step);
  for (const auto& [name, bytes] : c.csv_bytes) EXPECT_LE(bytes, fs::file_size(d / name)) << name;
  expect_no_half_files(d, slurp(d / "config.toml"));

  // Resuming it meets the same fault at the same step (the run is deterministic).
  const Proc again = run({GRANSEG_BINARY, "resume", d.string(), "--quiet", "--threads", "1"});
  EXPECT_EQ(again.code, 3) << again.err;
  EXPECT_EQ(again.err, p.err);
  EXPECT_EQ(json_string(slurp(d / "run.json"), "status"), "failed");
}

TEST_F(Faults, UnwritableOutputDirectory) {
  const fs::path file = tmp_ / "plain-file";
  { std::ofstream(file) << "not a directory\n"; }
  for (const fs::path& out : {file / "run", file, fs::path("/proc/granseg-test-run"),
                              fs::path("/proc/self/granseg-test-run")}) {
    SCOPED_TRACE(out.string());
    const Proc p = run(run_args(out));
    EXPECT_TRUE(p.code == 1 || p.code == 2) << p.code << ": " << p.err;
    EXPECT_TRUE(one_line(p.err)) << p.err;
    EXPECT_NE(p.err.find(out.string()), std::string::npos) << "does not name the directory: " << p.err;
    EXPECT_EQ(slurp(file), "not a directory\n");
    EXPECT_FALSE(fs::exists(out / "config.toml"));
  }
}

TEST_F(Faults, FullDiskFailsCleanly) {
  // `ulimit -f` (512-byte blocks in sh) caps every file's size; with SIGXFSZ ignored a
  // write past it fails with EFBIG, as on a full disk. The limits hit config.toml,
  // run.json, a snapshot at the start, and a CSV in the middle of the run.
  const fs::path ref = tmp_ / "ref";
  const Proc ok = run(run_args(ref, {"--set", "run.cycles=20"}));
  ASSERT_EQ(ok.code, 0) << ok.err;
  const std::string full_config = slurp(ref / "config.toml");
  for (int blocks : {1, 2, 8, 33, 40}) {
    SCOPED_TRACE("ulimit -f " + std::to_string(blocks));
    const fs::path d = tmp_ / ("full-" + std::to_string(blocks));
    const std::string cmd = "trap '' XFSZ; ulimit -f " + std::to_string(blocks) + "; exec" +
                            shell_line(run_args(d, {"--set", "run.cycles=20"}));
    const Proc p = run({"/bin/sh", "-c", cmd});
    EXPECT_EQ(p.code, 1) << p.err;
    EXPECT_TRUE(one_line(p.err)) << p.err;
    EXPECT_NE(p.err.find("File too large"), std::string::npos) << p.err;
    expect_no_half_files(d, full_config);
    if (blocks == 40) {
      // Failed in mid-run on a CSV: there is a checkpoint, and with room again the
      // run resumes to the same end as the run that never failed.
      EXPECT_NE(p.err.find(".csv"), std::string::npos) << p.err;
      ASSERT_TRUE(fs::exists(d / "checkpoint" / "state.bin"));
      const Proc r = run({GRANSEG_BINARY, "resume", d.string(), "--quiet", "--threads", "1"});
      ASSERT_EQ(r.code, 0) << r.err;
      EXPECT_EQ(json_string(slurp(d / "run.json"), "status"), "finished");
      for (const char* f : {"series.csv", "profiles.csv", "flow.csv", "trajectories.csv", "config.toml",
                            "snapshots/00000020.xyz"})
        EXPECT_TRUE(slurp(ref / f) == slurp(d / f)) << f << " differs from the run that had room";
    }
  }
}

}  // namespace
