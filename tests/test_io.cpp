// Output and input files: atomic writes, CSV rows, XYZ / VTP snapshots, run.json.
#include <gtest/gtest.h>

#include <signal.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <regex>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "engine/state.hpp"
#include "io/atomic_file.hpp"
#include "io/csv_reader.hpp"
#include "io/csv_writer.hpp"
#include "core/errors.hpp"
#include "io/run_json.hpp"
#include "io/scene_geometry.hpp"
#include "io/vtp.hpp"
#include "io/xyz.hpp"
#include "support/test_support.hpp"

namespace fs = std::filesystem;
using namespace granseg;

namespace {

constexpr const char* kPython = "/usr/bin/python3";

using granseg::testing::TempDir;

std::vector<std::string> entries(const fs::path& dir) {
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator(dir)) out.push_back(e.path().filename().string());
  std::sort(out.begin(), out.end());
  return out;
}

void write_plain(const fs::path& file, const std::string& content) {
  std::ofstream(file, std::ios::binary) << content;
}

int run_command(const std::string& cmd) {
  const int status = std::system(cmd.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string quote(const fs::path& p) { return "'" + p.string() + "'"; }

bool python_has(const std::string& module) {
  return run_command(fmt::format("{} -c 'import {}' >/dev/null 2>&1", kPython, module)) == 0;
}

// Runs `body` in a forked child and returns its exit code; the child reports through
// _exit so the parent's test state is untouched.
template <class F>
int in_child(F body) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    int code = 99;
    try {
      code = body();
    } catch (...) {
      code = 98;
    }
    ::_exit(code);
  }
  int status = 0;
  ::waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

// ---------------------------------------------------------------- atomic files

TEST(AtomicFile, ReplacesContentAndLeavesNoTemporary) {
  TempDir dir;
  const auto file = dir / "run.json";
  write_file_atomic(file, "first");
  EXPECT_EQ(read_file(file), "first");
  write_file_atomic(file, "second, longer content\n");
  EXPECT_EQ(read_file(file), "second, longer content\n");
  write_file_atomic(file, "");
  EXPECT_EQ(read_file(file), "");
  EXPECT_EQ(entries(dir.path()), std::vector<std::string>{"run.json"});
}

TEST(AtomicFile, MissingDirectoryThrowsOutputErrorNamingTheFile) {
  TempDir dir;
  const auto file = dir / "no-such-dir" / "run.json";
  try {
    write_file_atomic(file, "x");
    FAIL() << "no error";
  } catch (const OutputError& e) {
    EXPECT_TRUE(contains(e.what(), file.string())) << e.what();
    EXPECT_TRUE(contains(e.what(), std::strerror(ENOENT))) << e.what();
    EXPECT_FALSE(contains(e.what(), "\n"));
  }
  EXPECT_TRUE(entries(dir.path()).empty());
}

TEST(AtomicFile, UnwritableDirectoryThrowsOutputError) {
  TempDir dir;
  // Only the inner directory is locked; its parent is searchable by anyone.
  fs::permissions(dir.path(), fs::perms::owner_all | fs::perms::group_read | fs::perms::group_exec |
                                  fs::perms::others_read | fs::perms::others_exec);
  const auto sub = dir / "locked";
  fs::create_directory(sub);
  write_file_atomic(sub / "f.txt", "old");
  fs::permissions(sub, fs::perms::owner_read | fs::perms::owner_exec | fs::perms::group_read |
                           fs::perms::group_exec | fs::perms::others_read | fs::perms::others_exec);
  // Root ignores permissions, so the child drops to an unprivileged user first.
  const int code = in_child([&] {
    if (::geteuid() == 0 && (::setgid(65534) != 0 || ::setuid(65534) != 0)) return 10;
    try {
      write_file_atomic(sub / "f.txt", "new");
      return 11;
    } catch (const OutputError& e) {
      return contains(e.what(), (sub / "f.txt").string()) && contains(e.what(), std::strerror(EACCES)) ? 0 : 12;
    }
  });
  EXPECT_EQ(code, 0);
  EXPECT_EQ(read_file(sub / "f.txt"), "old");
  EXPECT_EQ(entries(sub), std::vector<std::string>{"f.txt"});
}

TEST(AtomicFile, FileSizeLimitFailsCleanlyAndKeepsTheOldFile) {
  TempDir dir;
  const auto file = dir / "checkpoint.bin";
  write_file_atomic(file, "old complete version\n");
  const int code = in_child([&] {
    ::signal(SIGXFSZ, SIG_IGN);  // the write then fails with EFBIG instead of killing us
    const rlimit lim{1000, 1000};
    if (::setrlimit(RLIMIT_FSIZE, &lim) != 0) return 10;
    try {
      write_file_atomic(file, std::string(100000, 'x'));
      return 11;
    } catch (const OutputError& e) {
      return contains(e.what(), file.string()) && contains(e.what(), std::strerror(EFBIG)) ? 0 : 12;
    }
  });
  EXPECT_EQ(code, 0);
  EXPECT_EQ(read_file(file), "old complete version\n");
  EXPECT_EQ(entries(dir.path()), std::vector<std::string>{"checkpoint.bin"});
}

TEST(AtomicFile, ReadMissingFileThrowsInputError) {
  TempDir dir;
  try {
    read_file(dir / "absent.xyz");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_TRUE(contains(e.what(), (dir / "absent.xyz").string())) << e.what();
  }
}

// ---------------------------------------------------------------- CSV

TEST(CsvWriter, WritesHeaderRowsAndTruncates) {
  TempDir dir;
  const auto file = dir / "series.csv";
  std::uint64_t after_first = 0;
  {
    CsvWriter w(file, {"cycle", "time", "name", "count"}, false);
    EXPECT_EQ(w.bytes(), std::string("cycle,time,name,count\n").size());
    w.row(0.1, 0.25, "left", 3);
    after_first = w.bytes();
    w.row(1e300, -0.0, std::string("a,\"b\""), std::uint64_t{18446744073709551615u});
    const std::vector<double> values{1.0 / 3, 2, 3, 4};
    w.row_values(values);
    EXPECT_EQ(w.bytes(), fs::file_size(file));
    EXPECT_THROW(w.row(1.0), std::logic_error);
    w.sync();
  }
  EXPECT_EQ(read_file(file),
            "cycle,time,name,count\n"
            "0.1,0.25,left,3\n"
            "1e+300,-0,\"a,\"\"b\"\"\",18446744073709551615\n"
            "0.3333333333333333,2,3,4\n");

  // Restart: cut back to the checkpoint's size, then append.
  CsvWriter::truncate(file, after_first);
  {
    CsvWriter w(file, {"cycle", "time", "name", "count"}, true);
    EXPECT_EQ(w.bytes(), after_first);
    w.row(2, 5, "right", 0);
  }
  EXPECT_EQ(read_file(file), "cycle,time,name,count\n0.1,0.25,left,3\n2,5,right,0\n");

  // Resuming with other columns, or to a size the file never reached, is bad input.
  EXPECT_THROW(CsvWriter(file, {"cycle", "x"}, true), InputError);
  EXPECT_THROW(CsvWriter::truncate(file, 1u << 20), InputError);
  // Without resume the file starts over.
  CsvWriter fresh(file, {"a"}, false);
  EXPECT_EQ(read_file(file), "a\n");
}

// What the writer quotes the reader reads back: commas, quotes and line breaks in cells,
// empty cells, numbers in shortest round-trip form.
TEST(CsvWriter, TheReaderReadsBackWhatItWrites) {
  const auto dir = fs::temp_directory_path() / ("granseg-csv-quotes-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::vector<std::string> words{"plain", "a,b", "say \"hi\"", "two\nlines", "", "\"", ",", "x\r\ny"};
  {
    CsvWriter w(dir / "t.csv", {"k", "word", "value"}, false);
    for (std::size_t k = 0; k < words.size(); ++k) w.row(static_cast<std::uint64_t>(k), words[k], 0.1 * static_cast<double>(k));
  }
  const CsvTable t = read_csv(dir / "t.csv");
  EXPECT_EQ(t.columns, (std::vector<std::string>{"k", "word", "value"}));
  ASSERT_EQ(t.rows.size(), words.size());
  for (std::size_t k = 0; k < words.size(); ++k) {
    EXPECT_EQ(t.rows[k][0], std::to_string(k));
    EXPECT_EQ(t.rows[k][1], words[k]) << k;
    EXPECT_EQ(std::stod(t.rows[k][2]), 0.1 * static_cast<double>(k));
  }
  EXPECT_THROW(parse_csv("a,\"b\n1,2\n", "open.csv"), InputError);
  fs::remove_all(dir);
}

TEST(CsvWriter, ResumeOnMissingFileWritesHeader) {
  TempDir dir;
  CsvWriter::truncate(dir / "absent.csv", 0);
  CsvWriter w(dir / "absent.csv", {"x", "y"}, true);
  const char* species = "small";
  w.row(1, species);
  EXPECT_EQ(read_file(dir / "absent.csv"), "x,y\n1,small\n");
}

TEST(CsvWriter, WriteErrorsAreOutputErrors) {
  if (!fs::exists("/dev/full")) GTEST_SKIP() << "no /dev/full";
  try {
    CsvWriter w("/dev/full", {"a"}, false);
    FAIL() << "no error";
  } catch (const OutputError& e) {
    EXPECT_TRUE(contains(e.what(), "/dev/full")) << e.what();
    EXPECT_TRUE(contains(e.what(), std::strerror(ENOSPC))) << e.what();
  }
  TempDir dir;
  EXPECT_THROW(CsvWriter(dir / "no" / "x.csv", {"a"}, false), OutputError);
}

TEST(CsvWriter, RowCutOffBySizeLimitLeavesWholeRows) {
  TempDir dir;
  const auto file = dir / "trajectories.csv";
  const int code = in_child([&] {
    ::signal(SIGXFSZ, SIG_IGN);
    CsvWriter w(file, {"id", "text"}, false);
    const rlimit lim{w.bytes() + 30, w.bytes() + 30};
    if (::setrlimit(RLIMIT_FSIZE, &lim) != 0) return 10;
    w.row(1, "short");
    try {
      w.row(2, std::string(100, 'y'));  // only part of it fits under the limit
      return 11;
    } catch (const OutputError&) {
      return fs::file_size(file) == w.bytes() ? 0 : 12;
    }
  });
  EXPECT_EQ(code, 0);
  EXPECT_EQ(read_file(file), "id,text\n1,short\n");
}

// ---------------------------------------------------------------- XYZ

// Doubles over many magnitudes and both signs, so formatting is tested on hard cases.
double random_double(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::uniform_int_distribution<int> e(-30, 30);
  return std::ldexp(u(rng), e(rng));
}

template <int D>
State<D> random_state(std::size_t n, std::uint64_t seed, double density) {
  std::mt19937_64 rng(seed);
  State<D> s;
  std::uniform_real_distribution<double> diam(0.9, 1.4);
  for (std::size_t i = 0; i < n; ++i) {
    Vec<D> r;
    for (int k = 0; k < D; ++k) r[k] = random_double(rng) * 100;
    s.add(i % 3 == 0 ? Species::large : Species::small, diam(rng), r, density);
    for (int k = 0; k < D; ++k) s.vel.back()[k] = random_double(rng);
    if constexpr (D == 2) s.spin.back() = random_double(rng);
    else for (int k = 0; k < 3; ++k) s.spin.back()[k] = random_double(rng);
    s.id.back() = 7 * i + 3;  // ids with gaps, as after grains left through an outlet
  }
  s.next_id = 7 * (n - 1) + 4;  // what a reader can know: the largest id + 1
  if (n > 1) {
    s.vel[1] = Vec<D>{};  // exact zeros and a negative zero
    s.pos[1][0] = -0.0;
  }
  return s;
}

template <class T>
bool same_bits(const std::vector<T>& a, const std::vector<T>& b) {
  if (a.size() != b.size()) return false;
  return std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0;
}

template <int D>
void expect_identical(const State<D>& a, const State<D>& b) {
  ASSERT_EQ(a.size(), b.size());
  EXPECT_TRUE(same_bits(a.pos, b.pos));
  EXPECT_TRUE(same_bits(a.vel, b.vel));
  EXPECT_TRUE(same_bits(a.spin, b.spin));
  EXPECT_TRUE(same_bits(a.diameter, b.diameter));
  EXPECT_TRUE(same_bits(a.inv_mass, b.inv_mass));
  EXPECT_TRUE(same_bits(a.inv_inertia, b.inv_inertia));
  EXPECT_EQ(a.species, b.species);
  EXPECT_EQ(a.id, b.id);
  EXPECT_EQ(a.next_id, b.next_id);
}

template <int D>
void round_trip(std::uint64_t seed) {
  TempDir dir;
  const double density = 1.7;
  const auto s = random_state<D>(500, seed, density);
  const auto file = dir / "snap.xyz";
  write_file_atomic(file, format_xyz(s, 12.5, 31.25, 180, 10, 100, false));
  expect_identical(s, read_xyz<D>(file, density));
}

TEST(Xyz, RoundTripIsBitIdentical2D) { round_trip<2>(1); }
TEST(Xyz, RoundTripIsBitIdentical3D) { round_trip<3>(2); }

TEST(Xyz, TwoDimensionalLayout) {
  State<2> s;
  s.add(Species::large, 1.2, Vec2{{3.0, 4.5}}, 1.0);
  s.vel[0] = Vec2{{0.5, -1.0}};
  s.spin[0] = 2.0;  // counter-clockwise in x-z: about -y
  const auto text = format_xyz(s, 1.0, 2.5, 180, 10, 100, true);
  EXPECT_EQ(text,
            "1\n"
            "Lattice=\"180 0 0 0 1 0 0 0 100\" "
            "Properties=species:S:1:pos:R:3:id:I:1:radius:R:1:velo:R:3:omega:R:3 "
            "cycle=1 time=2.5 dimension=2 pbc=\"T F F\"\n"
            "La 3 0 4.5 0 0.6 0.5 0 -1 0 -2 0\n");
  const auto t3 = format_xyz(State<3>{}, 0, 0, 20, 20, 50, true, true);
  EXPECT_TRUE(contains(t3, "Lattice=\"20 0 0 0 20 0 0 0 50\"")) << t3;
  EXPECT_TRUE(contains(t3, "pbc=\"T T F\"")) << t3;
}

TEST(Xyz, ReadsOtherAcceptedLayouts) {
  TempDir dir;
  const auto file = dir / "initial.xyz";
  // Words for species, diameter instead of radius, no velocities, extra columns.
  write_plain(file,
              "2\r\n"
              "properties=pos:R:3:mass:R:1:species:S:1:diameter:R:1 note=\"some text\" pbc=\"F F F\"\r\n"
              "  1.5 0 2.5 3.0 small 1.0  \r\n"
              "4 0 5 9 large 1.4\r\n"
              "\n");
  const auto s = read_xyz<2>(file, 1.0);
  ASSERT_EQ(s.size(), 2u);
  EXPECT_EQ(s.species[0], Species::small);
  EXPECT_EQ(s.species[1], Species::large);
  EXPECT_EQ(s.pos[1], (Vec2{{4.0, 5.0}}));
  EXPECT_EQ(s.diameter[1], 1.4);
  EXPECT_EQ(s.vel[1], Vec2{});
  EXPECT_EQ(s.spin[1], 0.0);
  EXPECT_DOUBLE_EQ(s.mass(1), 1.4 * 1.4);
  EXPECT_EQ(s.id, (std::vector<std::uint64_t>{0, 1}));
  EXPECT_EQ(s.next_id, 2u);
}

struct BadXyz {
  std::string content;
  int line;
  std::string says;
};

TEST(Xyz, MalformedFilesGiveFileAndLine) {
  const std::string props =
      "Properties=species:S:1:pos:R:3:id:I:1:radius:R:1:velo:R:3:omega:R:3";
  const std::string head = "2\n" + props + " dimension=2\n";
  const std::string g1 = "Sm 1 0 2 0 0.5 0 0 0 0 0 0\n";
  const std::string g2 = "La 3 0 2 1 0.6 0 0 0 0 0 0\n";
  const std::vector<BadXyz> cases{
      {"", 1, "number of grains"},
      {"two\n" + props + "\n", 1, "number of grains"},
      {"-1\n" + props + "\n", 1, "number of grains"},
      {"1\n", 2, "comment line"},
      {"1\ncycle=1\n" + g1, 2, "no Properties"},
      {"1\nProperties=species:S:1:radius:R:1\nSm 0.5\n", 2, "'pos'"},
      {"1\nProperties=species:S:1:pos:R:3\nSm 1 0 2\n", 2, "radius"},
      {"1\nProperties=species:S:1:pos:R:2:radius:R:1\nSm 1 2 0.5\n", 2, "pos"},
      {"1\nProperties=species:S:1:pos:R\nSm 1 2 0.5\n", 2, "name:type:count"},
      {"1\nProperties=species:S:1:pos:R:3:radius:R:1 note=\"open\n" + g1, 2, "closing quote"},
      {"2\n" + props + " dimension=3\n" + g1 + g2, 2, "dimension=3"},
      {head + g1, 4, "ends after 1 of 2"},
      {head + "Sm 1 0 2 0 0.5 0 0 0 0 0\n" + g2, 3, "expected 12 fields"},
      {head + g1 + "\n" + g2, 4, "expected 12 fields"},
      {head + "Sm 1 0 abc 0 0.5 0 0 0 0 0 0\n" + g2, 3, "'abc' is not a number"},
      {head + g1 + "La 3 0 2 1 0.6 nan 0 0 0 0 0\n", 4, "not finite"},
      {head + g1 + "La 3 0 2 1 0.6 0 0 0 0 inf 0\n", 4, "not finite"},
      {head + g1 + "La 3 0 2 1 1e999 0 0 0 0 0 0\n", 4, "out of range"},
      {head + "Sm 1 0 2 0 -0.5 0 0 0 0 0 0\n" + g2, 3, "must be positive"},
      {head + "Sm 1 0 2 0 0 0 0 0 0 0 0\n" + g2, 3, "must be positive"},
      {head + "He 1 0 2 0 0.5 0 0 0 0 0 0\n" + g2, 3, "species 'He'"},
      {head + "Sm 1 0.2 2 0 0.5 0 0 0 0 0 0\n" + g2, 3, "y = 0"},
      {head + "Sm 1 0 2 0 0.5 0 1 0 0 0 0\n" + g2, 3, "velocity y = 0"},
      {head + "Sm 1 0 2 0 0.5 0 0 0 1 0 0\n" + g2, 3, "spin about y"},
      {head + "Sm 1 0 2 x 0.5 0 0 0 0 0 0\n" + g2, 3, "id 'x'"},
      {head + g1 + "La 3 0 2 0 0.6 0 0 0 0 0 0\n", 4, "repeats the one on line 3"},
      {head + g1 + g2 + "1\n", 5, "more lines"},
  };
  TempDir dir;
  const auto file = dir / "bad.xyz";
  for (const auto& c : cases) {
    write_plain(file, c.content);
    try {
      read_xyz<2>(file, 1.0);
      ADD_FAILURE() << "accepted:\n" << c.content;
    } catch (const InputError& e) {
      const std::string msg = e.what();
      const std::string where = fmt::format("{}:{}: ", file.string(), c.line);
      EXPECT_EQ(msg.rfind(where, 0), 0u) << msg << "\nfor:\n" << c.content;
      EXPECT_TRUE(contains(msg, c.says)) << msg;
      EXPECT_FALSE(contains(msg, "\n")) << msg;
    }
  }
  EXPECT_THROW(read_xyz<3>(dir / "absent.xyz", 1.0), InputError);
}

// Both a 2D and a 3D snapshot, read by ASE: grain count, symbols, positions (exactly,
// since both sides parse shortest round-trip decimals), velocities, spins, radii.
TEST(Xyz, AseReadsSnapshots) {
  if (!python_has("ase.io")) GTEST_SKIP() << kPython << " cannot import ase";
  TempDir dir;
  const auto s2 = random_state<2>(40, 5, 1.0);
  const auto s3 = random_state<3>(60, 6, 1.0);
  write_file_atomic(dir / "a2.xyz", format_xyz(s2, 3.5, 8.75, 180, 10, 100, true));
  write_file_atomic(dir / "a3.xyz", format_xyz(s3, 4.0, 10, 20, 20, 50, false));

  // What ASE must find, as JSON (the same shortest decimals).
  auto expected = [](const auto& s, int dim) {
    std::string sym, pos, vel, omega, radius;
    for (std::size_t i = 0; i < s.size(); ++i) {
      const char* sep = i ? "," : "";
      sym += fmt::format("{}\"{}\"", sep, s.species[i] == Species::large ? "La" : "Sm");
      radius += fmt::format("{}{}", sep, s.diameter[i] / 2);
      if constexpr (std::is_same_v<std::decay_t<decltype(s)>, State<2>>) {
        pos += fmt::format("{}[{},0,{}]", sep, s.pos[i][0], s.pos[i][1]);
        vel += fmt::format("{}[{},0,{}]", sep, s.vel[i][0], s.vel[i][1]);
        omega += fmt::format("{}[0,{},0]", sep, -s.spin[i]);
      } else {
        pos += fmt::format("{}[{},{},{}]", sep, s.pos[i][0], s.pos[i][1], s.pos[i][2]);
        vel += fmt::format("{}[{},{},{}]", sep, s.vel[i][0], s.vel[i][1], s.vel[i][2]);
        omega += fmt::format("{}[{},{},{}]", sep, s.spin[i][0], s.spin[i][1], s.spin[i][2]);
      }
    }
    return fmt::format(
        "{{\"n\":{},\"dim\":{},\"symbols\":[{}],\"pos\":[{}],\"velo\":[{}],\"omega\":[{}],\"radius\":[{}]}}",
        s.size(), dim, sym, pos, vel, omega, radius);
  };
  write_plain(dir / "a2.json", expected(s2, 2));
  write_plain(dir / "a3.json", expected(s3, 3));
  write_plain(dir / "check.py", R"(import sys, json
import numpy as np
import ase.io
for stem in sys.argv[1:]:
    a = ase.io.read(stem + ".xyz", format="extxyz")
    e = json.load(open(stem + ".json"))
    assert len(a) == e["n"], (stem, len(a))
    assert a.get_chemical_symbols() == e["symbols"], stem
    assert np.array_equal(a.positions, np.array(e["pos"])), stem
    assert np.array_equal(a.arrays["velo"], np.array(e["velo"])), stem
    assert np.array_equal(a.arrays["omega"], np.array(e["omega"])), stem
    assert np.array_equal(a.arrays["radius"], np.array(e["radius"])), stem
    assert a.info["dimension"] == e["dim"], stem
print("ok")
)");
  EXPECT_EQ(run_command(fmt::format("{} {} {} {}", kPython, quote(dir / "check.py"),
                                    quote(dir / "a2"), quote(dir / "a3"))),
            0);
}

// ---------------------------------------------------------------- VTP

TEST(Vtp, ParsesAsXmlWithOnePointPerGrain) {
  TempDir dir;
  const auto s2 = random_state<2>(25, 7, 1.0);
  const auto s3 = random_state<3>(31, 8, 1.0);
  write_file_atomic(dir / "f2.vtp", format_vtp(s2, SnapshotClock{2.5}, VtkFormat::ascii));
  write_file_atomic(dir / "f3.vtp", format_vtp(s3, SnapshotClock{3.0}, VtkFormat::ascii));
  write_file_atomic(dir / "f0.vtp", format_vtp(State<3>{}, SnapshotClock{}, VtkFormat::ascii));
  write_plain(dir / "check.py", R"(import sys
import xml.etree.ElementTree as ET
for path, n in zip(sys.argv[1::2], map(int, sys.argv[2::2])):
    root = ET.parse(path).getroot()
    assert root.get("type") == "PolyData"
    piece = root.find("PolyData/Piece")
    assert int(piece.get("NumberOfPoints")) == n and int(piece.get("NumberOfVerts")) == n
    def values(a):
        return (a.text or "").split()
    pts = piece.find("Points/DataArray")
    assert pts.get("NumberOfComponents") == "3" and len(values(pts)) == 3 * n, path
    arrays = {a.get("Name"): a for a in piece.find("PointData")}
    for name, comps in [("radius", 1), ("diameter", 1), ("species", 1), ("id", 1),
                        ("velocity", 3), ("omega", 3)]:
        assert len(values(arrays[name])) == comps * n, (path, name)
    assert set(values(arrays["species"])) <= {"0", "1"}
    verts = {a.get("Name"): values(a) for a in piece.find("Verts")}
    assert verts["connectivity"] == [str(i) for i in range(n)]
    assert verts["offsets"] == [str(i + 1) for i in range(n)]
    if n:
        r = [float(x) for x in values(arrays["radius"])]
        d = [float(x) for x in values(arrays["diameter"])]
        assert all(2 * a == b for a, b in zip(r, d))
print("ok")
)");
  EXPECT_EQ(run_command(fmt::format("{} {} {} 25 {} 31 {} 0", kPython, quote(dir / "check.py"),
                                    quote(dir / "f2.vtp"), quote(dir / "f3.vtp"),
                                    quote(dir / "f0.vtp"))),
            0);
  // 2D points sit in the x-z plane.
  const auto text = format_vtp(s2, SnapshotClock{}, VtkFormat::ascii);
  EXPECT_TRUE(contains(text, fmt::format("{} 0 {}", s2.pos[0][0], s2.pos[0][1])));
}

// Binary snapshots: the arrays appended and zlib-compressed as VTK's readers expect (the
// VTK tests read them back), at most a quarter of the text's bytes.
TEST(Vtp, BinaryIsCompressedAppendedAndAQuarterOfTheText) {
  const auto s = random_state<3>(3000, 11, 1.0);
  const SnapshotClock clock{7, 17.5, 0.25};
  const std::string bin = format_vtp(s, clock, VtkFormat::binary);
  const std::string text = format_vtp(s, clock, VtkFormat::ascii);
  EXPECT_TRUE(contains(bin, "compressor=\"vtkZLibDataCompressor\"")) << bin.substr(0, 400);
  EXPECT_TRUE(contains(bin, "header_type=\"UInt64\""));
  EXPECT_TRUE(contains(bin, "<AppendedData encoding=\"raw\">"));
  EXPECT_FALSE(contains(bin, "format=\"ascii\">\n"));  // only the field data is text
  EXPECT_TRUE(contains(bin, "Name=\"base_offset\" NumberOfTuples=\"1\" format=\"ascii\">0.25<"));
  EXPECT_LE(4 * bin.size(), text.size()) << bin.size() << " vs " << text.size();
}

// The geometry: a 2D sawtooth between walls with an opening in the right wall.
TEST(SceneGeometry, BaseSurfaceAndWallsFollowTheProfileAndTheOpenings) {
  EngineParams<2> p;
  p.base = make_sawtooth(SawtoothSpec{.span = 12.0, .teeth = 2, .height = 2.0, .spacing = 0.5});
  p.max_diameter = 1.2;
  auto& box = p.container;
  box.lo[0] = 0;
  box.hi[0] = 12;
  box.kind[0] = Boundary::walls;
  box.lo[1] = -1.5;
  box.hi[1] = 20;
  box.openings.push_back({1, 3.0, 5.0});
  const std::size_t m = p.base.size();
  const std::string base = base_surface<2>(p).format(VtkFormat::ascii);
  // The top extruded along y (m - 1 quads) and the faces at both ends of y (2 (m - 1)).
  EXPECT_TRUE(contains(base, fmt::format("NumberOfPolys=\"{}\"", 3 * (m - 1)))) << m;
  const VtkPolyData walls = wall_surfaces<2>(p);
  EXPECT_EQ(walls.point_count(), 12u);  // the left wall whole, the right one in two parts
  EXPECT_TRUE(contains(walls.format(VtkFormat::ascii), "NumberOfPolys=\"3\""));
  const std::string grains = format_base_grains_xyz<2>(p, "Lattice=\"12 0 0 0 1 0 0 0 20\"");
  EXPECT_EQ(grains.substr(0, grains.find('\n')), std::to_string(m));
  // A periodic box has no walls.
  box.kind[0] = Boundary::periodic;
  EXPECT_EQ(wall_surfaces<2>(p).point_count(), 0u);
}

// ---------------------------------------------------------------- run.json

TEST(RunJson, IsValidJsonWithEscapedStrings) {
  TempDir dir;
  RunInfo info;
  info.version = "0.1.0";
  info.git_commit = "abc1234";
  info.status = "failed";
  info.seed = 18446744073709551615u;
  info.threads = 2;
  info.start_time = iso_time_now();
  info.message = "grain 12 at \"x\" \\ path\nline\ttab \x01 caf\xc3\xa9 bad\xff";
  info.cycles_done = 12.5;
  info.cycles_planned = 100;
  info.extra = {{"grains", 1440}, {"wall_seconds", 0.25}, {"bad", std::nan("")}};
  const auto file = dir / "run.json";
  write_run_json(file, info);
  EXPECT_EQ(run_command(fmt::format("{} -c \"import json,sys; json.load(open(sys.argv[1]))\" {}",
                                    kPython, quote(file))),
            0);
  write_plain(dir / "check.py", R"(import sys, json
j = json.load(open(sys.argv[1], encoding="utf-8"))
assert j["status"] == "failed" and j["seed"] == 18446744073709551615 and j["threads"] == 2
assert j["message"] == 'grain 12 at "x" \\ path\nline\ttab \x01 caf\u00e9 bad\ufffd', repr(j["message"])
assert j["end_time"] is None and j["cycles_done"] == 12.5 and j["cycles_planned"] == 100
assert j["grains"] == 1440 and j["wall_seconds"] == 0.25 and j["bad"] is None
print("ok")
)");
  EXPECT_EQ(run_command(fmt::format("{} {} {}", kPython, quote(dir / "check.py"), quote(file))), 0);

  info.extra = {{"seed", 1}};
  EXPECT_THROW(format_run_json(info), std::invalid_argument);
}

TEST(RunJson, IsoTimeIsUtc) {
  EXPECT_TRUE(std::regex_match(iso_time_now(),
                               std::regex(R"(\d{4}-\d{2}-\d{2}T\d{2}:\d{2}:\d{2}Z)")));
}

}  // namespace
