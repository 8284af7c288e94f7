// Restarts: `granseg resume DIR` after SIGINT/SIGTERM, after `--cycles N` chunks and
// after SIGKILL at random moments ends with outputs bit-identical to the same run done
// in one go, on any thread count; damaged or crafted checkpoints are refused (exit 2).
#include <gtest/gtest.h>

#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <regex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "io/atomic_file.hpp"
#include "io/checkpoint.hpp"
#include "support/test_support.hpp"

namespace fs = std::filesystem;
using namespace granseg;

namespace {

// ---- processes ----

struct Proc {
  int code = -1;  // exit status, or 128 + signal
  std::string out, err;
};

using granseg::testing::slurp;
using granseg::testing::TempDir;

pid_t spawn(const std::vector<std::string>& args, const fs::path& out, const fs::path& err) {
  const pid_t pid = ::fork();
  if (pid < 0) throw std::runtime_error("fork failed");
  if (pid == 0) {
    const int o = ::open(out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int e = ::open(err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (o < 0 || e < 0) ::_exit(126);
    ::dup2(o, 1);
    ::dup2(e, 2);
    ::signal(SIGINT, SIG_DFL);
    ::signal(SIGTERM, SIG_DFL);
    std::vector<char*> argv;
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    ::execv(argv[0], argv.data());
    ::_exit(127);
  }
  return pid;
}

int wait_code(pid_t pid) {
  int st = 0;
  while (::waitpid(pid, &st, 0) < 0)
    if (errno != EINTR) return -1;
  if (WIFEXITED(st)) return WEXITSTATUS(st);
  if (WIFSIGNALED(st)) return 128 + WTERMSIG(st);
  return -1;
}

// Whether the child still runs; does not reap it.
bool alive(pid_t pid) {
  siginfo_t info{};
  if (::waitid(P_PID, static_cast<id_t>(pid), &info, WEXITED | WNOHANG | WNOWAIT) != 0) return false;
  return info.si_pid == 0;
}

const std::vector<std::string>& small_system() {
  static const std::vector<std::string> v = {
      "--set", "system.width=20",           "--set", "base.teeth=2",
      "--set", "grains.layers=3",           "--set", "run.settle_cycles=2",
      "--set", "run.cycles=20",             "--set", "output.checkpoint_every=1",
      "--set", "output.series_every=0.5",   "--set", "output.profile_every=1",
      "--set", "output.flow_every=1",       "--set", "output.snapshot_every=2",
      "--set", "output.trajectory_every=1", "--set", "output.trajectory_fraction=0.2"};
  return v;
}

std::vector<std::string> run_args(const fs::path& dir, int threads, const std::vector<std::string>& extra = {}) {
  std::vector<std::string> a{GRANSEG_BINARY, "run"};
  a.insert(a.end(), small_system().begin(), small_system().end());
  a.insert(a.end(), extra.begin(), extra.end());
  for (const std::string& s : std::vector<std::string>{"--out", dir.string(), "--threads", std::to_string(threads), "--quiet"})
    a.push_back(s);
  return a;
}

std::vector<std::string> resume_args(const fs::path& dir, int threads, const std::string& cycles = "") {
  std::vector<std::string> a{GRANSEG_BINARY, "resume", dir.string(), "--threads", std::to_string(threads),
                             "--quiet"};
  if (!cycles.empty()) { a.push_back("--cycles"); a.push_back(cycles); }
  return a;
}

Proc run(const std::vector<std::string>& args) {
  static int counter = 0;
  const fs::path base = fs::temp_directory_path() /
                        ("granseg-restart-proc-" + std::to_string(::getpid()) + "-" + std::to_string(counter++));
  Proc p;
  p.code = wait_code(spawn(args, base.string() + ".out", base.string() + ".err"));
  p.out = slurp(base.string() + ".out");
  p.err = slurp(base.string() + ".err");
  fs::remove(base.string() + ".out");
  fs::remove(base.string() + ".err");
  return p;
}

std::string status_of(const fs::path& dir) {
  const std::string j = slurp(dir / "run.json");
  std::smatch m;
  if (std::regex_search(j, m, std::regex("\"status\": *\"([a-z]*)\""))) return m[1];
  return "";
}

double cycles_done(const fs::path& dir) {
  const std::string j = slurp(dir / "run.json");
  std::smatch m;
  if (std::regex_search(j, m, std::regex("\"cycles_done\": *([-0-9.eE+]+)"))) return std::stod(m[1]);
  return -1;
}

int lines(const std::string& s) { return static_cast<int>(std::count(s.begin(), s.end(), '\n')); }

// Polls until `file` exists (or the process ended); false on timeout.
bool wait_for_file(const fs::path& file, pid_t pid, double seconds = 60) {
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (std::chrono::steady_clock::now() < until) {
    if (fs::exists(file)) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  (void)pid;
  return false;
}

// ---- comparison ----

std::vector<std::string> visible_files(const fs::path& dir) {
  std::vector<std::string> v;
  if (!fs::exists(dir)) return v;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().filename().string()[0] != '.') v.push_back(e.path().filename().string());
  std::sort(v.begin(), v.end());
  return v;
}

std::vector<std::string> hidden_files(const fs::path& dir) {
  std::vector<std::string> v;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.path().filename().string()[0] == '.') v.push_back(e.path().string());
  return v;
}

template <class T>
bool same_bits(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}

void expect_same_checkpoint(const fs::path& a_file, const fs::path& b_file) {
  const std::string a_bytes = read_file(a_file), b_bytes = read_file(b_file);
  ASSERT_EQ(checkpoint_dimension(a_bytes, a_file.string()), 2);
  const auto a = decode_checkpoint<2>(a_bytes, a_file.string());
  const auto b = decode_checkpoint<2>(b_bytes, b_file.string());
  EXPECT_EQ(a.config_toml, b.config_toml);
  EXPECT_EQ(a.state.step, b.state.step);
  EXPECT_EQ(std::memcmp(&a.state.time, &b.state.time, sizeof(double)), 0);
  EXPECT_EQ(a.state.next_id, b.state.next_id);
  EXPECT_TRUE(same_bits(a.state.pos, b.state.pos));
  EXPECT_TRUE(same_bits(a.state.vel, b.state.vel));
  EXPECT_TRUE(same_bits(a.state.force, b.state.force));
  EXPECT_TRUE(same_bits(a.state.spin, b.state.spin));
  EXPECT_TRUE(same_bits(a.state.torque, b.state.torque));
  EXPECT_TRUE(same_bits(a.state.diameter, b.state.diameter));
  EXPECT_TRUE(same_bits(a.state.inv_mass, b.state.inv_mass));
  EXPECT_TRUE(same_bits(a.state.species, b.state.species));
  EXPECT_TRUE(same_bits(a.state.id, b.state.id));
  EXPECT_EQ(a.csv_bytes, b.csv_bytes);
  EXPECT_EQ(a.blocks, b.blocks);  // every observer's sums, bit for bit
}

// Everything a run leaves, except run.json (times) and the checkpoint's start time.
void expect_same_outputs(const fs::path& ref, const fs::path& dir) {
  SCOPED_TRACE("comparing " + dir.string() + " with " + ref.string());
  for (const char* f : {"config.toml", "series.csv", "profiles.csv", "flow.csv", "trajectories.csv"}) {
    const std::string a = slurp(ref / f), b = slurp(dir / f);
    EXPECT_FALSE(a.empty()) << f;
    EXPECT_EQ(lines(a), lines(b)) << f << ": rows lost or duplicated";
    EXPECT_TRUE(a == b) << f << " differs";
  }
  const auto snaps = visible_files(ref / "snapshots");
  EXPECT_FALSE(snaps.empty());
  EXPECT_EQ(snaps, visible_files(dir / "snapshots"));
  for (const auto& s : snaps)
    EXPECT_TRUE(slurp(ref / "snapshots" / s) == slurp(dir / "snapshots" / s)) << "snapshot " << s << " differs";
  EXPECT_EQ(visible_files(dir / "checkpoint"), std::vector<std::string>{"state.bin"});
  expect_same_checkpoint(ref / "checkpoint" / "state.bin", dir / "checkpoint" / "state.bin");
  EXPECT_EQ(hidden_files(dir), std::vector<std::string>{}) << "temporary files left behind";
  EXPECT_EQ(status_of(dir), "finished");
}

// ---- the reference runs, made once ----

class Restart : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir;
    const auto t0 = std::chrono::steady_clock::now();
    const Proc p = run(run_args(ref20(), 1));
    ref_ms_ = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    ASSERT_EQ(p.code, 0) << p.err;
    ASSERT_EQ(status_of(ref20()), "finished");
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
  }
  static fs::path ref20() { return *dir_ / "ref20"; }
  static fs::path tmp(const std::string& name) { return *dir_ / name; }
  // The seed of the signal times: GRANSEG_TEST_SEED, else a fixed one, so that a failure
  // repeats; printed either way.
  static std::uint32_t random_seed() {
    const char* env = std::getenv("GRANSEG_TEST_SEED");
    const auto seed = env ? static_cast<std::uint32_t>(std::strtoul(env, nullptr, 10)) : 20261222u;
    std::cout << "[   seed   ] GRANSEG_TEST_SEED=" << seed << "\n";
    return seed;
  }
  // A random wait before a signal, short against the one-go run (ref_ms_), so that a
  // faster engine or machine cannot let the runs end before they are interrupted.
  static std::chrono::milliseconds random_wait(std::mt19937& rng, double share) {
    const int most = std::max(2, static_cast<int>(share * ref_ms_));
    return std::chrono::milliseconds(std::uniform_int_distribution<int>(0, most)(rng));
  }
  // Waits until the run in `dir` has checkpointed a randomly chosen cycle between `first`
  // and `last` (or has ended), then up to about one cycle more. The moment is picked
  // from the run's own progress, not the clock: a 20-cycle run takes ~0.1 s, and a
  // loaded machine slows the reference run as much as the run killed, so a share of its
  // time let some runs end before their signal.
  static void wait_for_cycle(std::mt19937& rng, const fs::path& dir, pid_t pid, int first, int last) {
    const double target = std::uniform_int_distribution<int>(first, last)(rng);
    while (alive(pid) && cycles_done(dir) < target) std::this_thread::sleep_for(std::chrono::microseconds(200));
    std::this_thread::sleep_for(random_wait(rng, 1.0 / 22));  // ref20: 2 settling + 20 cycles
  }
  static TempDir* dir_;
  static double ref_ms_;
};
TempDir* Restart::dir_ = nullptr;
double Restart::ref_ms_ = 0;

TEST_F(Restart, OneGoRunsAgreeOnAnyThreadCount) {
  // A short run on 2 and 3 threads against the same run on 1.
  const std::vector<std::string> six{"--set", "run.cycles=6"};
  const Proc p1 = run(run_args(tmp("six-t1"), 1, six));
  ASSERT_EQ(p1.code, 0) << p1.err;
  for (int t : {2, 3}) {
    const auto d = tmp("six-t" + std::to_string(t));
    const Proc p = run(run_args(d, t, six));
    ASSERT_EQ(p.code, 0) << p.err;
    expect_same_outputs(tmp("six-t1"), d);
  }
}

TEST_F(Restart, SignalsAndCycleChunksGiveTheOneGoRun) {
  const std::uint32_t seed = random_seed();
  SCOPED_TRACE("GRANSEG_TEST_SEED=" + std::to_string(seed));
  std::mt19937 rng(seed);
  const fs::path d = tmp("chunks");
  const fs::path ck = d / "checkpoint" / "state.bin";

  // 1. SIGINT during the first run: it checkpoints and says "stopped".
  pid_t pid = spawn(run_args(d, 1), tmp("chunks.out"), tmp("chunks.err"));
  wait_for_cycle(rng, d, pid, 1, 8);
  ::kill(pid, SIGINT);
  int code = wait_code(pid);
  // Not a success: once checkpointed the run ends by the signal it caught (as a shell
  // expects, so a loop over runs stops at Ctrl-C). The message says how to carry on.
  EXPECT_EQ(code, 128 + SIGINT) << slurp(tmp("chunks.err"));
  EXPECT_NE(slurp(tmp("chunks.err")).find("granseg resume " + d.string()), std::string::npos)
      << slurp(tmp("chunks.err"));
  ASSERT_EQ(status_of(d), "stopped") << slurp(d / "run.json");
  EXPECT_NE(slurp(d / "run.json").find("signal 2"), std::string::npos);
  double done = cycles_done(d);
  EXPECT_GT(done, 0);
  EXPECT_LT(done, 20);

  // 2. Chunks of N cycles on other thread counts: each stops N cycles on, "stopped",
  // without moving the planned end.
  const std::vector<std::pair<std::string, int>> chunks{{"1.5", 2}, {"1", 3}, {"0.7", 1}, {"1.25", 2}};
  for (const auto& [n, threads] : chunks) {
    const Proc p = run(resume_args(d, threads, n));
    ASSERT_EQ(p.code, 0) << p.err;
    const double now = cycles_done(d);
    EXPECT_NEAR(now - done, std::stod(n), 0.01) << "resume --cycles " << n;
    done = now;
    EXPECT_EQ(status_of(d), "stopped") << slurp(d / "run.json");
    EXPECT_NE(slurp(d / "config.toml").find("cycles = 20.0"), std::string::npos)
        << "resume --cycles moved the planned end";
  }

  // 3. SIGTERM during a resume: once it has written its first checkpoint (many cycles
  // before its end) the run is frozen, sent the signal, and let go, so the signal reaches
  // it while it runs, however fast the machine.
  const auto before = fs::last_write_time(ck);
  pid = spawn(resume_args(d, 1), tmp("chunks.out"), tmp("chunks.err"));
  while (fs::last_write_time(ck) == before && alive(pid)) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  ::kill(pid, SIGSTOP);
  const double at = cycles_done(d);
  ::kill(pid, SIGTERM);
  ::kill(pid, SIGCONT);
  code = wait_code(pid);
  std::cout << "[   path   ] SIGTERM reached the resume after its checkpoint at cycle " << at << "\n";
  ASSERT_LT(at, 19.0) << "the resume had nearly finished before the signal";
  EXPECT_EQ(status_of(d), "stopped") << slurp(d / "run.json");
  EXPECT_EQ(code, 128 + SIGTERM) << slurp(tmp("chunks.err"));

  // 4. To the planned end.
  const Proc p = run(resume_args(d, 1));
  ASSERT_EQ(p.code, 0) << p.err;
  EXPECT_EQ(status_of(d), "finished");
  EXPECT_DOUBLE_EQ(cycles_done(d), 20);
  expect_same_outputs(ref20(), d);

  // Resuming a finished run changes nothing.
  const Proc again = run(resume_args(d, 1));
  EXPECT_EQ(again.code, 0) << again.err;
  expect_same_outputs(ref20(), d);
}

// SIGTERM to `granseg ensemble`: the run going gets it and checkpoints, no further run
// starts, no mean is written, and the ensemble ends by the signal; the stopped run then
// resumes to the outputs of a run made in one go.
TEST_F(Restart, SigtermToAnEnsembleStopsItsRunsAtTheirCheckpoints) {
  const fs::path d = tmp("ens");
  std::vector<std::string> args{GRANSEG_BINARY, "ensemble", "--runs", "3", "--jobs", "1", "--threads", "1", "--out",
                                d.string()};
  args.insert(args.end(), small_system().begin(), small_system().end());
  const pid_t pid = spawn(args, tmp("ens.out"), tmp("ens.err"));
  const fs::path first = d / "run-01";
  ASSERT_TRUE(wait_for_file(first / "checkpoint" / "state.bin", pid));
  ::kill(pid, SIGTERM);
  EXPECT_EQ(wait_code(pid), 128 + SIGTERM) << slurp(tmp("ens.err"));
  EXPECT_EQ(status_of(first), "stopped") << slurp(first / "run.json");
  EXPECT_NE(slurp(tmp("ens.err")).find("no mean written"), std::string::npos) << slurp(tmp("ens.err"));
  EXPECT_FALSE(fs::exists(d / "run-02")) << "a run started after the signal";
  EXPECT_FALSE(fs::exists(d / "mean"));
  const Proc p = run(resume_args(first, 1));
  ASSERT_EQ(p.code, 0) << p.err;
  expect_same_outputs(ref20(), first);
}

TEST_F(Restart, SigkillAtRandomMomentsThenResume) {
  const std::uint32_t seed = random_seed();
  SCOPED_TRACE("GRANSEG_TEST_SEED=" + std::to_string(seed));
  std::mt19937 rng(seed);
  const fs::path d = tmp("killed");
  int kills = 0;
  bool saw_running = false;
  auto args = run_args(d, 1);
  for (int round = 0; round < 5; ++round) {
    const pid_t pid = spawn(args, tmp("killed.out"), tmp("killed.err"));
    wait_for_cycle(rng, d, pid, 3 * round + 1, 3 * round + 3);
    // run.json tells the truth while the run goes.
    const std::string st = status_of(d);
    if (st == "running") saw_running = true;
    const bool killed = ::kill(pid, SIGKILL) == 0;
    const int code = wait_code(pid);
    if (killed && code == 128 + SIGKILL) {
      ++kills;
      EXPECT_TRUE(st == "running" || st == "finished") << st;  // finished: killed on its way out
    } else {
      EXPECT_EQ(code, 0) << slurp(tmp("killed.err"));
    }
    args = resume_args(d, round % 2 + 1);
  }
  EXPECT_GE(kills, 3) << "the runs ended before the kills";
  EXPECT_TRUE(saw_running);
  const Proc p = run(resume_args(d, 1));
  ASSERT_EQ(p.code, 0) << p.err;
  expect_same_outputs(ref20(), d);
}

// The separator: grains fed in and taken out while the run is killed and resumed. The
// feed's counter-based stream and the checkpointed counters give the same grains, the
// same exits and the same outlets.csv as one uninterrupted run.
TEST_F(Restart, SeparatorKilledAndResumedEndsBitIdentical) {
  const std::vector<std::string> sep = {
      "--set", "feed.x=[8, 12]", "--set", "feed.rate=3", "--set", "grains.large.diameter=1.4",
      "--set", "outlets.0.wall=\"left\"", "--set", "outlets.0.z=[4, 9]",
      "--set", "outlets.1.wall=\"right\"", "--set", "outlets.1.z=[1.5, 3.5]"};
  const fs::path ref = tmp("sep-ref"), d = tmp("sep-killed");
  const Proc one = run(run_args(ref, 2, sep));
  ASSERT_EQ(one.code, 0) << one.err;
  const std::uint32_t seed = random_seed();
  SCOPED_TRACE("GRANSEG_TEST_SEED=" + std::to_string(seed));
  std::mt19937 rng(seed);
  auto args = run_args(d, 1, sep);
  int kills = 0;
  for (int round = 0; round < 4; ++round) {
    const pid_t pid = spawn(args, tmp("sep.out"), tmp("sep.err"));
    wait_for_cycle(rng, d, pid, 4 * round + 1, 4 * round + 4);
    if (::kill(pid, SIGKILL) == 0 && wait_code(pid) == 128 + SIGKILL) ++kills;
    args = resume_args(d, round % 2 + 1);
  }
  EXPECT_GE(kills, 2) << "the runs ended before the kills";
  const Proc p = run(resume_args(d, 1));
  ASSERT_EQ(p.code, 0) << p.err;
  expect_same_outputs(ref, d);
  const std::string outlets = slurp(ref / "outlets.csv");
  EXPECT_GT(lines(outlets), 10);
  EXPECT_TRUE(outlets == slurp(d / "outlets.csv")) << "outlets.csv differs";
  // Something was fed and something left, or the test proves nothing.
  const std::string series = slurp(ref / "series.csv");
  EXPECT_NE(series.find("fed_small"), std::string::npos);
  EXPECT_NE(slurp(ref / "run.json").find("\"outlet0_throughput\""), std::string::npos);
}

TEST_F(Restart, ResumeCyclesPastThePlannedEndExtendsTheRun) {
  const fs::path d = tmp("extend"), ref = tmp("extend-ref");
  ASSERT_EQ(run(run_args(d, 1, {"--set", "run.cycles=6"})).code, 0);
  ASSERT_EQ(run(run_args(ref, 1, {"--set", "run.cycles=8"})).code, 0);
  // Temporaries a killed run's atomic writes left behind go on resume.
  for (const char* t : {".series.csv.tmp-99999-0", "snapshots/.00000002.xyz.tmp-99999-1",
                        "checkpoint/.state.bin.tmp-99999-2"})
    std::ofstream(d / t) << "half";
  const Proc p = run(resume_args(d, 2, "2"));
  ASSERT_EQ(p.code, 0) << p.err;
  EXPECT_EQ(status_of(d), "finished");
  expect_same_outputs(ref, d);
}

TEST_F(Restart, BadCyclesArgument) {
  const fs::path d = tmp("badcycles");
  ASSERT_EQ(run(run_args(d, 1, {"--set", "run.cycles=2"})).code, 0);
  const std::string config = slurp(d / "config.toml");
  for (const std::string& n : std::vector<std::string>{"-1", "0", "nan", "inf", "x"}) {
    const Proc p = run(resume_args(d, 1, n));
    EXPECT_EQ(p.code, 2) << "--cycles " << n << ": " << p.err;
    EXPECT_EQ(lines(p.err), 1) << p.err;
    EXPECT_EQ(slurp(d / "config.toml"), config);
  }
}

// ---- damaged and crafted checkpoints ----

class BadCheckpoint : public Restart {
 protected:
  void SetUp() override {
    if (!fs::exists(tmp("short"))) {
      const Proc p = run(run_args(tmp("short"), 1, {"--set", "run.cycles=3"}));
      ASSERT_EQ(p.code, 0) << p.err;
    }
    good_ = read_file(tmp("short") / "checkpoint" / "state.bin");
  }
  // A copy of the short run with `bytes` as its checkpoint; resume's result.
  Proc resume_with(const std::string& name, const std::string& bytes) {
    const fs::path d = tmp("bad-" + name);
    fs::remove_all(d);
    fs::copy(tmp("short"), d, fs::copy_options::recursive);
    {
      std::ofstream f(d / "checkpoint" / "state.bin", std::ios::binary | std::ios::trunc);
      f << bytes;
    }
    return run(resume_args(d, 1));
  }
  void expect_refused(const std::string& name, const std::string& bytes, const std::string& says = "") {
    SCOPED_TRACE(name);
    const Proc p = resume_with(name, bytes);
    EXPECT_EQ(p.code, 2) << p.err;
    EXPECT_EQ(lines(p.err), 1) << p.err;
    EXPECT_NE(p.err.find("state.bin"), std::string::npos) << p.err;
    if (!says.empty()) {
      EXPECT_NE(p.err.find(says), std::string::npos) << p.err;
    }
  }
  static Checkpoint<2> decoded(const std::string& bytes) { return decode_checkpoint<2>(bytes, "test"); }
  std::string good_;
};

TEST_F(BadCheckpoint, DamagedFilesAreRefused) {
  expect_refused("empty", "", "not a granseg checkpoint");
  expect_refused("text", "[system]\nwidth = 20\nThis is not a checkpoint at all.\n", "not a granseg checkpoint");
  expect_refused("header-only", good_.substr(0, 32), "truncated");
  expect_refused("half", good_.substr(0, good_.size() / 2), "truncated");
  expect_refused("minus-one", good_.substr(0, good_.size() - 1), "truncated");
  expect_refused("plus-one", good_ + "x");
  std::mt19937 rng(7);
  for (int k = 0; k < 5; ++k) {
    std::string flipped = good_;
    const auto at = std::uniform_int_distribution<std::size_t>(32, good_.size() - 1)(rng);
    flipped[at] = static_cast<char>(flipped[at] ^ (1 << (k % 8)));
    expect_refused("flip-" + std::to_string(k), flipped, "checksum");
  }
  std::string magic = good_;
  magic[0] = 'X';
  expect_refused("magic", magic, "not a granseg checkpoint");
  std::string version = good_;
  version[8] = 9;
  expect_refused("version", version, "version");
  std::string dim = good_;
  dim[12] = 7;
  expect_refused("dimension", dim);
}

TEST_F(BadCheckpoint, MissingOrUnreadable) {
  const Proc none = run(resume_args(tmp("no-such-run"), 1));
  EXPECT_EQ(none.code, 2) << none.err;
  EXPECT_EQ(lines(none.err), 1) << none.err;
  const fs::path d = tmp("bad-dir");
  fs::remove_all(d);
  fs::copy(tmp("short"), d, fs::copy_options::recursive);
  fs::remove(d / "checkpoint" / "state.bin");
  fs::create_directory(d / "checkpoint" / "state.bin");
  const Proc p = run(resume_args(d, 1));
  EXPECT_EQ(p.code, 2) << p.err;
  EXPECT_EQ(lines(p.err), 1) << p.err;
}

TEST_F(BadCheckpoint, CsvShorterThanTheCheckpointSays) {
  const fs::path d = tmp("bad-csv");
  fs::remove_all(d);
  fs::copy(tmp("short"), d, fs::copy_options::recursive);
  const std::string series = slurp(d / "series.csv");
  fs::resize_file(d / "series.csv", series.size() / 2);
  const Proc p = run(resume_args(d, 1));
  EXPECT_EQ(p.code, 2) << p.err;
  EXPECT_EQ(lines(p.err), 1) << p.err;
  EXPECT_NE(p.err.find("series.csv"), std::string::npos) << p.err;
}

TEST_F(BadCheckpoint, CraftedCsvNamesCannotTouchOtherFiles) {
  // The checksum is no signature: a crafted checkpoint is well formed. Resume must
  // not truncate files outside the run's own outputs.
  const fs::path victim = tmp("victim.txt");
  for (const std::string& name : std::vector<std::string>{"../victim.txt", victim.string(), "config.toml", "other.csv"}) {
    SCOPED_TRACE(name);
    { std::ofstream(victim) << "precious\n"; }
    auto ck = decoded(good_);
    ck.csv_bytes.emplace_back(name, 0);
    const Proc p = resume_with("names", encode_checkpoint(ck));
    EXPECT_EQ(p.code, 2) << p.err;
    EXPECT_EQ(lines(p.err), 1) << p.err;
    EXPECT_EQ(slurp(victim), "precious\n");
    EXPECT_FALSE(slurp(tmp("bad-names") / "config.toml").empty());
  }
  // One that lacks a CSV's size could not cut that CSV back.
  auto ck = decoded(good_);
  ck.csv_bytes.erase(ck.csv_bytes.begin());
  const Proc p = resume_with("missing", encode_checkpoint(ck));
  EXPECT_EQ(p.code, 2) << p.err;
  EXPECT_EQ(lines(p.err), 1) << p.err;
}

TEST_F(BadCheckpoint, CraftedStateThatDoesNotMatchItsConfig) {
  {  // a 3D config inside a 2D checkpoint
    auto ck = decoded(good_);
    const auto at = ck.config_toml.find("dimension = 2");
    ASSERT_NE(at, std::string::npos);
    ck.config_toml.replace(at, 13, "dimension = 3");
    expect_refused("dim-config", encode_checkpoint(ck), "dimension");
  }
  {  // a config that does not parse
    auto ck = decoded(good_);
    ck.config_toml = "[system\nwidth = ";
    expect_refused("bad-config", encode_checkpoint(ck));
  }
}

}  // namespace
