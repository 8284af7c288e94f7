// Runs scripts/granseg_plot.py on small synthetic run directories, as `granseg plot`
// does, and checks the figures appear.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

namespace fs = std::filesystem;

namespace {

const char* const kPython = "/usr/bin/python3";

std::string quote(const fs::path& p) {
  std::string out = "'";
  for (char c : p.string()) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

int run(const std::string& cmd) {
  const int st = std::system(cmd.c_str());
  return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

bool have_matplotlib() {
  return run(std::string(kPython) + " -c 'import matplotlib, numpy' >/dev/null 2>&1") == 0;
}

std::string plot_cmd(const std::string& args, const fs::path& err) {
  const fs::path script = fs::path(GRANSEG_SOURCE_DIR) / "scripts" / "granseg_plot.py";
  return std::string(kPython) + " " + quote(script) + " " + args + " >/dev/null 2>" + quote(err);
}

fs::path scratch_dir(const std::string& tag) {
  std::random_device rd;
  fs::path d = fs::temp_directory_path() / ("granseg-plot-" + tag + "-" + std::to_string(rd()));
  fs::create_directories(d);
  return d;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// A run that segregates: large grains drift left, the flow reverses with height.
void write_run(const fs::path& d, double strength) {
  const double width = 60.0;
  {
    std::ofstream f(d / "series.csv");
    f << "cycle,time,com_large_x,com_small_x,kinetic_energy,max_overlap\n";
    for (int c = 0; c <= 2000; c += 20) {
      const double s = strength * (1.0 - std::exp(-c / 500.0));
      f << c << ',' << c / 0.4 << ',' << 30.0 - 15.0 * s << ',' << 30.0 + 2.6 * s << ','
        << 0.5 + 0.05 * std::sin(c * 0.1) << ',' << 0.02 + 0.002 * std::cos(c * 0.07) << '\n';
    }
  }
  {
    std::ofstream f(d / "profiles.csv");
    f << "cycle,x,large,small\n";
    for (int c = 0; c <= 2000; c += 500) {
      const double s = strength * c / 2000.0;
      for (double x = 2.5; x < width; x += 5.0) {
        const double large = 1.2 * (1.0 + s * std::tanh((20.0 - x) / 6.0));
        f << c << ',' << x << ',' << large << ',' << 8.0 - 1.4 * large << '\n';
      }
    }
  }
  {
    std::ofstream f(d / "flow.csv");
    f << "cycle,z,vx\n";
    for (int c = 500; c <= 2000; c += 500)
      for (double z = 0.5; z < 10.0; z += 1.0)
        f << c << ',' << z << ',' << strength * (z < 5.0 ? 0.02 : -0.015) << '\n';
  }
  {
    std::ofstream f(d / "trajectories.csv");
    f << "id,species,cycle,x,z\n";
    for (int id = 0; id < 12; ++id)
      for (int k = 0; k < 7; ++k)
        f << id << ',' << (id % 4 == 0 ? "large" : "small") << ',' << 1400 + 100 * k << ','
          << 4.0 + 4.5 * id + 0.8 * k * (id % 2 ? 1 : -1) << ',' << 2.0 + (id % 5) + 0.3 * k
          << '\n';
  }
}

void expect_png(const fs::path& p) {
  ASSERT_TRUE(fs::exists(p)) << p;
  EXPECT_GT(fs::file_size(p), 5000u) << p;
  std::ifstream in(p, std::ios::binary);
  char sig[8] = {};
  in.read(sig, 8);
  EXPECT_EQ(std::string(sig + 1, 3), "PNG") << p;
}

// The points a figure drew, by line label, from the NAME.lines.csv the script writes beside
// NAME.png (panel,line,label,x,y).
std::map<std::string, std::vector<std::pair<double, double>>> drawn_lines(const fs::path& png) {
  fs::path csv = png;
  csv.replace_extension(".lines.csv");
  std::ifstream in(csv);
  std::string row;
  std::getline(in, row);
  std::map<std::string, std::vector<std::pair<double, double>>> lines;
  while (std::getline(in, row)) {
    std::vector<std::string> f;
    std::stringstream ss(row);
    for (std::string cell; std::getline(ss, cell, ',');) f.push_back(cell);
    if (f.size() == 5) lines[f[2]].emplace_back(std::stod(f[3]), std::stod(f[4]));
  }
  return lines;
}

}  // namespace

TEST(PlotScript, DrawsEveryFigure) {
  if (!have_matplotlib()) GTEST_SKIP() << kPython << " cannot import matplotlib";
  const fs::path d = scratch_dir("all");
  write_run(d, 1.0);
  const int rc = run(plot_cmd(quote(d) + " --out " + quote(d / "all.png") +
                                  " --title 'synthetic run'", d / "err.txt"));
  ASSERT_EQ(rc, 0) << slurp(d / "err.txt");
  for (const char* name : {"all.png", "com.png", "profiles.png", "flow.png",
                           "trajectories.png", "energy.png"})
    expect_png(d / name);
  // The centre-of-mass figure draws the series itself: every row, the values written (to
  // the 6 digits the file holds).
  auto com = drawn_lines(d / "com.png");
  ASSERT_EQ(com["large"].size(), 101u);
  ASSERT_EQ(com["small"].size(), 101u);
  for (const auto& [cycle, x] : com["large"])
    EXPECT_NEAR(x, 30.0 - 15.0 * (1.0 - std::exp(-cycle / 500.0)), 1e-4) << "cycle " << cycle;
  for (const auto& [cycle, x] : com["small"])
    EXPECT_NEAR(x, 30.0 + 2.6 * (1.0 - std::exp(-cycle / 500.0)), 1e-4) << "cycle " << cycle;
  // The profile figure draws the last profile's large-grain curve: falling from left to right.
  std::size_t falling = 0;
  for (const auto& [label, pts] : drawn_lines(d / "profiles.png"))
    if (pts.size() == 12 && pts.front().second > pts.back().second + 1.0) ++falling;
  EXPECT_GE(falling, 1u) << "no profile curve of the large grains";
  fs::remove_all(d);
}

TEST(PlotScript, DefaultsToFiguresFolderAndOverlaysRuns) {
  if (!have_matplotlib()) GTEST_SKIP() << kPython << " cannot import matplotlib";
  const fs::path root = scratch_dir("overlay");
  fs::create_directories(root / "a");
  fs::create_directories(root / "b");
  write_run(root / "a", 1.0);
  write_run(root / "b", 0.5);
  const int rc = run(plot_cmd(quote(root / "a") + " " + quote(root / "b"), root / "err.txt"));
  ASSERT_EQ(rc, 0) << slurp(root / "err.txt");
  for (const char* name : {"com.png", "profiles.png", "flow.png", "trajectories.png",
                           "energy.png"})
    expect_png(root / "a" / "figures" / name);
  fs::remove_all(root);
}

TEST(PlotScript, HeaderOnlyFilesAreNotAnError) {
  if (!have_matplotlib()) GTEST_SKIP() << kPython << " cannot import matplotlib";
  const fs::path d = scratch_dir("header");
  std::ofstream(d / "series.csv") << "cycle,time,com_large_x,com_small_x,kinetic_energy,max_overlap\n";
  std::ofstream(d / "profiles.csv") << "cycle,x,large,small\n";
  std::ofstream(d / "flow.csv") << "cycle,z,vx\n";
  std::ofstream(d / "trajectories.csv") << "id,species,cycle,x,z\n";
  const int rc = run(plot_cmd(quote(d) + " --out " + quote(d / "all.png"), d / "err.txt"));
  EXPECT_EQ(rc, 0) << slurp(d / "err.txt");
  EXPECT_TRUE(fs::exists(d / "all.png"));
  fs::remove_all(d);
}

TEST(PlotScript, DirectoryWithoutRunFilesFails) {
  if (!have_matplotlib()) GTEST_SKIP() << kPython << " cannot import matplotlib";
  const fs::path d = scratch_dir("empty");
  const fs::path err = d.parent_path() / (d.filename().string() + ".err");
  const int rc = run(plot_cmd(quote(d), err));
  EXPECT_NE(rc, 0);
  const std::string msg = slurp(err);
  EXPECT_NE(msg.find(d.string()), std::string::npos) << msg;
  EXPECT_EQ(std::count(msg.begin(), msg.end(), '\n'), 1) << msg;
  fs::remove(err);
  fs::remove_all(d);
}
