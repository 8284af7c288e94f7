// Config and sweep parsing: defaults, round trip, --set overrides, and one test per
// class of bad input (each must be an InputError whose message names the key).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <numbers>
#include <string>
#include <vector>

#include "core/errors.hpp"
#include "scenario/config_parse.hpp"
#include "scenario/run_plan.hpp"
#include "scenario/sweep_parse.hpp"

namespace granseg {
namespace {

// The message of the InputError that parsing throws ("" when it does not throw).
std::string error_of(const std::string& text, const std::vector<std::string>& sets = {}) {
  try {
    parse_config_string(text, sets);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

void expect_error(const std::string& text, const std::vector<std::string>& sets,
                  std::initializer_list<const char*> parts) {
  const std::string msg = error_of(text, sets);
  ASSERT_FALSE(msg.empty()) << "no InputError for: " << text << " with " << sets.size() << " sets";
  EXPECT_EQ(msg.find('\n'), std::string::npos) << "message is not one line: " << msg;
  for (const char* p : parts) EXPECT_NE(msg.find(p), std::string::npos) << "'" << p << "' not in: " << msg;
}

// Field-by-field comparison, one section at a time so a failure names the section.
void expect_same(const Config& a, const Config& b) {
  EXPECT_TRUE(a.system == b.system);
  EXPECT_TRUE(a.grains == b.grains);
  EXPECT_TRUE(a.contact == b.contact);
  EXPECT_TRUE(a.base == b.base);
  EXPECT_TRUE(a.gravity == b.gravity);
  EXPECT_TRUE(a.run == b.run);
  EXPECT_TRUE(a.output == b.output);
  EXPECT_TRUE(a.initial == b.initial);
  EXPECT_TRUE(a.feed == b.feed);
  EXPECT_TRUE(a.outlets == b.outlets);
  EXPECT_TRUE(a == b);
}

TEST(Config, DefaultsAreThePapersFig2System) {
  const Config c = default_config();
  EXPECT_EQ(c.system.dimension, 2);
  EXPECT_EQ(c.system.geometry, Geometry::box);
  EXPECT_DOUBLE_EQ(c.system.width, 180.0);
  EXPECT_DOUBLE_EQ(c.grains.layers, 8.0);
  EXPECT_DOUBLE_EQ(c.grains.spread, 0.1);
  EXPECT_DOUBLE_EQ(c.grains.small.diameter, 1.0);
  EXPECT_DOUBLE_EQ(c.grains.large.diameter, 1.2);
  EXPECT_DOUBLE_EQ(c.grains.fraction, 0.15);
  EXPECT_EQ(c.contact.law, ContactLaw::wca);
  EXPECT_DOUBLE_EQ(c.contact.mu, 0.5);
  EXPECT_DOUBLE_EQ(c.contact.gamma_n, 5.0);
  EXPECT_DOUBLE_EQ(c.contact.gamma_s, 5.0);
  EXPECT_EQ(c.base.shape, BaseShape::sawtooth);
  EXPECT_EQ(c.base.teeth, 20);
  EXPECT_DOUBLE_EQ(c.base.tooth_height, 2.0);
  EXPECT_DOUBLE_EQ(c.base.grain_diameter, 0.33);
  EXPECT_DOUBLE_EQ(c.base.grain_spacing, 0.17);
  EXPECT_DOUBLE_EQ(c.base.amplitude, 1.0);
  EXPECT_DOUBLE_EQ(c.base.frequency, 0.4);
  EXPECT_DOUBLE_EQ(c.gravity.g, 5.0);
  EXPECT_FALSE(c.feed.enabled);
  EXPECT_TRUE(c.outlets.empty());
  EXPECT_TRUE(c == Config{});
}

TEST(Config, DerivedNumbers) {
  const Config c = default_config();
  // Sizes uniform in [0.9 d, d]: mean 0.95 d; 15% large at 1.2.
  const RunPlan p = make_run_plan(c);
  EXPECT_NEAR(p.mean_diameter, 0.95 * 1.03, 1e-12);
  EXPECT_NEAR(p.grain_estimate, 8.0 * 180.0 / (0.95 * 1.03), 1e-9);
  EXPECT_EQ(p.grains, 1472u);
  EXPECT_EQ(p.large, 221u);
  // WCA, smallest grain 0.9: k = 456 / 0.81, m_eff = 0.81 / 2.
  EXPECT_NEAR(p.contact_time, std::numbers::pi / std::sqrt(456.0 / 0.81 / 0.405), 1e-12);
  EXPECT_GT(p.contact_time / 10.0, c.run.dt);
  EXPECT_DOUBLE_EQ(p.tooth_width, 9.0);
  EXPECT_DOUBLE_EQ(p.steps_per_cycle, 500.0);
  EXPECT_EQ(p.run_steps, 16000 * 500);
  EXPECT_DOUBLE_EQ(p.cycle_of(1250), 2.5);
}

TEST(Config, RoundTripOfDefaults) {
  const Config c = default_config();
  const std::string text = to_toml(c);
  for (const char* key : {"[system]", "dimension = 2", "[grains.small]", "[grains.large]",
                          "fraction = 0.15", "[contact]", "law = \"wca\"", "[base]", "teeth = 20",
                          "[gravity]", "[run]", "seed = 1", "[output]", "[initial]"})
    EXPECT_NE(text.find(key), std::string::npos) << key << " not in:\n" << text;
  EXPECT_EQ(text.find("[feed]"), std::string::npos);
  EXPECT_EQ(text.find("outlets"), std::string::npos);
  expect_same(parse_config_string(text), c);
}

TEST(Config, RoundTripOfEveryFieldChanged) {
  Config c;
  c.system.dimension = 3;
  c.system.geometry = Geometry::cylinder;
  c.system.width = 40.1;
  c.system.depth = 7.0;
  c.system.height = 55.5;
  c.grains.layers = 3.3;
  c.grains.spread = 0.1 + 0.2;  // 0.30000000000000004: needs all 17 digits
  c.grains.density = 1.0 / 3.0;
  c.grains.small.diameter = 0.97;
  c.grains.large.diameter = 1.41;
  c.grains.fraction = 0.3;
  c.contact.law = ContactLaw::hertz;
  c.contact.epsilon = 2.5;
  c.contact.stiffness = 1234.5;
  c.contact.gamma_n = 1.5;
  c.contact.gamma_s = 2.5;
  c.contact.mu = 0.25;
  c.contact.transverse = false;
  c.base.teeth = 7;
  c.base.tooth_width = 2.5;
  c.base.tooth_height = 1.75;
  c.base.steep_fraction = 0.2;
  c.base.grain_diameter = 0.3;
  c.base.grain_spacing = 0.15;
  c.base.amplitude = 0.8;
  c.base.frequency = 0.55;
  c.base.grooves = Grooves::circular;
  c.gravity.g = 4.5;
  c.run.cycles = 123.0;
  c.run.dt = 0.0015;
  c.run.seed = 987654321;
  c.run.settle_cycles = 5.0;
  c.run.threads = 2;
  c.output.series_every = 1.5;
  c.output.profile_every = 2.5;
  c.output.profile_bins = 12;
  c.output.flow_every = 3.5;
  c.output.flow_bin = 0.75;
  c.output.snapshot_every = 45.0;
  c.output.trajectory_fraction = 0.125;
  c.output.trajectory_every = 5.5;
  c.output.checkpoint_every = 6.5;
  c.initial.file = "/tmp/start \"one\".xyz";
  c.feed.enabled = true;
  c.feed.x0 = 10.25;
  c.feed.x1 = 12.5;
  c.feed.z = 30.0;
  c.feed.rate = 2.5;
  c.feed.fraction = 0.4;
  c.feed.small.diameter = 0.95;
  c.feed.large.diameter = 1.3;
  c.feed.speed = 0.7;
  c.outlets = {{OutletWall::left, 1.0, 3.5}, {OutletWall::floor, 0.5, 2.0}, {OutletWall::right, 0.0, 9.0}};
  const std::string text = to_toml(c);
  expect_same(parse_config_string(text), c);
  // And once more: the written text is itself stable.
  EXPECT_EQ(to_toml(parse_config_string(text)), text);
}

TEST(Config, SetOverridesEachType) {
  const Config c = parse_config_string("[base]\nteeth = 10\n",
      {"base.teeth=40", "grains.large.diameter=1.4", "contact.law=linear", "base.shape=\"flat\"",
       "contact.transverse=false", "system.width=200", "run.seed=42", "initial.file=start.xyz",
       "output.profile_bins=18.0"});
  EXPECT_EQ(c.base.teeth, 40);
  EXPECT_DOUBLE_EQ(c.grains.large.diameter, 1.4);
  EXPECT_EQ(c.contact.law, ContactLaw::linear);
  EXPECT_EQ(c.base.shape, BaseShape::flat);
  EXPECT_FALSE(c.contact.transverse);
  EXPECT_DOUBLE_EQ(c.system.width, 200.0);
  EXPECT_EQ(c.run.seed, 42u);
  EXPECT_EQ(c.initial.file, (std::filesystem::current_path() / "start.xyz").string());
  EXPECT_EQ(c.output.profile_bins, 18);
}

TEST(Config, ApplySetEditsTheTable) {
  ConfigValue t;
  apply_set(t, "base.teeth = 40");
  apply_set(t, "contact.law=linear");
  apply_set(t, "feed.x=[80, 100]");
  ASSERT_NE(t.find("base.teeth"), nullptr);
  ASSERT_NE(t.find("base.teeth")->as_integer(), nullptr);
  EXPECT_EQ(*t.find("base.teeth")->as_integer(), 40);
  ASSERT_NE(t.find("contact.law")->as_string(), nullptr);
  EXPECT_EQ(*t.find("contact.law")->as_string(), "linear");
  ASSERT_TRUE(t.find("feed.x")->is_array());
  EXPECT_EQ(t.find("feed.x")->items().size(), 2u);
  EXPECT_THROW(apply_set(t, "base.teeth.x=1"), InputError);  // base.teeth is not a table
}

TEST(Config, SetOfFeedArrayEnablesFeedWithGrainSizes) {
  const Config c = parse_config_string("", {"grains.small.diameter=0.9", "feed.x=[80,100]"});
  EXPECT_TRUE(c.feed.enabled);
  EXPECT_DOUBLE_EQ(c.feed.x0, 80.0);
  EXPECT_DOUBLE_EQ(c.feed.x1, 100.0);
  EXPECT_FALSE(c.feed.z.has_value());
  EXPECT_DOUBLE_EQ(c.feed.small.diameter, 0.9);  // defaults to [grains]
  EXPECT_DOUBLE_EQ(c.feed.large.diameter, 1.2);
}

TEST(Config, FractionAcceptedUnderEitherSpelling) {
  EXPECT_DOUBLE_EQ(parse_config_string("[grains]\nfraction = 0.3\n").grains.fraction, 0.3);
  EXPECT_DOUBLE_EQ(parse_config_string("[grains.large]\nfraction = 0.4\n").grains.fraction, 0.4);
  // A --set of one spelling replaces the other.
  EXPECT_DOUBLE_EQ(parse_config_string("[grains]\nfraction = 0.3\n", {"grains.large.fraction=0.2"})
                       .grains.fraction, 0.2);
  expect_error("[grains]\nfraction = 0.3\n[grains.large]\nfraction = 0.4\n", {}, {"grains.fraction"});
}

TEST(Config, OutletsAndFeedFromFile) {
  const Config c = parse_config_string(
      "[feed]\nx = [85, 95]\nrate = 3\n[[outlets]]\nwall = \"left\"\nz = [2, 6]\n"
      "[[outlets]]\nwall = \"floor\"\nx = [0, 4.5]\n");
  EXPECT_TRUE(c.feed.enabled);
  EXPECT_DOUBLE_EQ(c.feed.rate, 3.0);
  ASSERT_EQ(c.outlets.size(), 2u);
  EXPECT_EQ(c.outlets[0].wall, OutletWall::left);
  EXPECT_DOUBLE_EQ(c.outlets[0].hi, 6.0);
  EXPECT_EQ(c.outlets[1].wall, OutletWall::floor);
  EXPECT_DOUBLE_EQ(c.outlets[1].hi, 4.5);
}

TEST(Config, SetMovesOrAddsAnOutlet) {
  const std::string file = "[[outlets]]\nwall = \"left\"\nz = [2, 6]\n";
  const Config moved = parse_config_string(file, {"outlets.0.z=[7, 9.5]"});
  ASSERT_EQ(moved.outlets.size(), 1u);
  EXPECT_EQ(moved.outlets[0].wall, OutletWall::left);
  EXPECT_DOUBLE_EQ(moved.outlets[0].lo, 7.0);
  EXPECT_DOUBLE_EQ(moved.outlets[0].hi, 9.5);
  const Config added = parse_config_string(file, {"outlets.1.wall=\"right\"", "outlets.1.z=[1, 3]"});
  ASSERT_EQ(added.outlets.size(), 2u);
  EXPECT_EQ(added.outlets[1].wall, OutletWall::right);
  EXPECT_DOUBLE_EQ(added.outlets[1].hi, 3.0);
  const Config fresh = parse_config_string("", {"outlets.0.wall=floor", "outlets.0.x=[0, 2]"});
  ASSERT_EQ(fresh.outlets.size(), 1u);
  EXPECT_EQ(fresh.outlets[0].wall, OutletWall::floor);
  expect_error(file, {"outlets.3.z=[1, 2]"}, {"outlets.3.z", "there are 1 outlets"});
  expect_error(file, {"outlets.0.zz=[1, 2]"}, {"outlets[0].zz"});
}

TEST(ConfigErrors, UnknownKeySuggestsNearest) {
  expect_error("[base]\nteth = 40\n", {}, {"unknown key 'base.teth'", "did you mean 'base.teeth'"});
  expect_error("", {"base.teth=40"}, {"unknown key 'base.teth'", "did you mean 'base.teeth'"});
  expect_error("[system]\nteeth = 40\n", {}, {"'system.teeth'", "'base.teeth'"});
  expect_error("[[outlets]]\nwal = \"left\"\n", {}, {"outlets[0].wal", "outlets[0].wall"});
  expect_error("", {"outlets.wall=left"}, {"outlets"});
  expect_error("[nonsense]\nzzz = 1\n", {}, {"unknown key 'nonsense.zzz'"});
  expect_error("[sytem]\nwidth = 90\n", {}, {"'sytem.width'", "did you mean 'system.width'"});
}

TEST(ConfigErrors, WrongType) {
  expect_error("", {"base.teeth=x"}, {"base.teeth must be an integer, got string \"x\""});
  expect_error("", {"base.teeth=2.5"}, {"base.teeth must be an integer", "2.5"});
  expect_error("", {"system.width=\"wide\""}, {"system.width must be a number"});
  expect_error("", {"contact.transverse=1"}, {"contact.transverse must be true or false"});
  expect_error("", {"feed.x=5"}, {"feed.x must be an array of two numbers"});
  expect_error("[system]\nwidth = [1, 2]\n", {}, {"system.width"});
  EXPECT_EQ(parse_config_string("", {"base.teeth=40.0"}).base.teeth, 40);  // integral float
  EXPECT_DOUBLE_EQ(parse_config_string("", {"system.width=150"}).system.width, 150.0);
}

TEST(ConfigErrors, ZeroOrNegativeSize) {
  expect_error("", {"system.width=0"}, {"system.width must be > 0, got 0"});
  expect_error("", {"grains.small.diameter=-1"}, {"grains.small.diameter must be > 0"});
  expect_error("", {"grains.density=0"}, {"grains.density"});
  expect_error("", {"run.dt=0"}, {"run.dt"});
  expect_error("", {"base.teeth=0"}, {"base.teeth must be >= 1"});
  expect_error("", {"output.series_every=0"}, {"output.series_every"});
  expect_error("", {"system.dimension=4"}, {"system.dimension must be 2 or 3"});
  expect_error("", {"gravity.g=-1"}, {"gravity.g must be >= 0"});
  expect_error("", {"system.width=inf"}, {"system.width"});
}

TEST(ConfigErrors, FractionOutsideUnitInterval) {
  expect_error("", {"grains.large.fraction=1.5"}, {"grains.large.fraction must be in [0, 1], got 1.5"});
  expect_error("", {"grains.fraction=-0.1"}, {"grains.fraction must be in [0, 1]"});
  expect_error("", {"grains.spread=1"}, {"grains.spread must be in [0, 1)"});
  expect_error("", {"output.trajectory_fraction=2"}, {"output.trajectory_fraction"});
}

TEST(ConfigErrors, TeethNarrowerThanABaseGrain) {
  expect_error("", {"base.teeth=1000"}, {"base.teeth", "narrower than a base grain"});
  expect_error("", {"base.tooth_width=0.2"}, {"base.tooth_width", "narrower than a base grain"});
  expect_error("", {"base.grain_spacing=0.5"}, {"base.grain_spacing", "fall through"});
}

TEST(ConfigErrors, DtTooLargeForContact) {
  expect_error("", {"run.dt=0.05"}, {"run.dt", "must be below 0.00"});
  expect_error("", {"contact.law=linear", "contact.stiffness=1e6", "run.dt=0.001"}, {"run.dt"});
  expect_error("", {"contact.law=hertz", "contact.stiffness=1e7", "run.dt=0.001"}, {"run.dt"});
  EXPECT_NO_THROW(parse_config_string("", {"contact.law=linear", "run.dt=0.01"}));
}

TEST(ConfigErrors, AbsurdGrainCount) {
  expect_error("", {"system.width=1e9"}, {"grains.layers", "system.width", "grains"});
  expect_error("", {"system.dimension=3", "system.width=1e5", "system.depth=1e5"},
               {"grains.layers", "system.width"});
}

TEST(ConfigErrors, BadEnum) {
  expect_error("", {"contact.law=springy"},
               {"contact.law must be one of \"wca\", \"linear\", \"hertz\", got \"springy\""});
  expect_error("", {"system.geometry=sphere"}, {"system.geometry", "\"box\", \"cylinder\""});
  expect_error("[[outlets]]\nwall = \"top\"\nz = [1, 2]\n", {}, {"outlets[0].wall", "\"floor\""});
}

TEST(ConfigErrors, Contradictions) {
  expect_error("", {"system.geometry=cylinder"}, {"system.geometry", "system.dimension = 3"});
  expect_error("", {"base.amplitude=30", "system.height=40"}, {"base.amplitude", "system.height"});
  expect_error("", {"feed.x=[170, 190]"}, {"feed.x", "system.width"});
  expect_error("", {"feed.x=[80, 90]", "feed.rate=0"}, {"feed.rate must be > 0"});
  expect_error("[[outlets]]\nwall = \"left\"\nz = [5, 2]\n", {}, {"outlets[0].z"});
  expect_error("[[outlets]]\nwall = \"floor\"\nx = [170, 200]\n", {}, {"outlets[0].x", "system.width"});
  expect_error("[[outlets]]\nwall = \"floor\"\nz = [1, 2]\n", {}, {"outlets[0].z", "outlets[0].x"});
}

TEST(ConfigErrors, SyntaxAndFiles) {
  EXPECT_THROW(parse_config_string("[system\nwidth = 1", {}, "bad.toml"), InputError);
  try {
    parse_config_string("[system\nwidth = 1", {}, "bad.toml");
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.toml:1"), std::string::npos) << e.what();
  }
  try {
    parse_config_file("/nonexistent/granseg-test.toml");
    ADD_FAILURE() << "no error for a missing file";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/granseg-test.toml"), std::string::npos);
  }
  expect_error("", {"base.teeth"}, {"KEY=VALUE"});
}

TEST(Config, FileResolvesRelativeInitialState) {
  const auto dir = std::filesystem::temp_directory_path() / "granseg-test-config";
  std::filesystem::create_directories(dir);
  const auto path = dir / "c.toml";
  std::ofstream(path) << "[initial]\nfile = \"start.xyz\"\n[base]\nteeth = 30\n";
  const Config c = parse_config_file(path.string(), {"base.frequency=0.5"});
  EXPECT_EQ(c.initial.file, (dir / "start.xyz").string());
  EXPECT_EQ(c.base.teeth, 30);
  EXPECT_DOUBLE_EQ(c.base.frequency, 0.5);
  // The written config names the same file when read from another folder.
  const auto copy = dir / "sub" / "config.toml";
  std::filesystem::create_directories(copy.parent_path());
  std::ofstream(copy) << to_toml(c);
  EXPECT_TRUE(parse_config_file(copy.string()) == c);
  // A --set path is taken from the working directory.
  EXPECT_EQ(parse_config_file(path.string(), {"initial.file=other.xyz"}).initial.file,
            (std::filesystem::current_path() / "other.xyz").string());
  std::filesystem::remove_all(dir);
}

TEST(Sweep, ListAndRangeAxes) {
  const SweepSpec s = parse_sweep_string(
      "runs = 6\nconfig = \"base.toml\"\n[set]\n\"system.width\" = 90\n"
      "[axes]\n\"base.teeth\" = [10, 20, 40, 80]\n"
      "\"grains.large.diameter\" = { from = 1.1, to = 1.5, step = 0.1 }\n",
      "/data/sweeps");
  EXPECT_EQ(s.runs, 6);
  EXPECT_EQ(s.config_path, "/data/sweeps/base.toml");
  EXPECT_EQ(s.sets, std::vector<std::string>{"system.width=90"});
  ASSERT_EQ(s.axes.size(), 2u);
  EXPECT_EQ(s.axes[0].first, "base.teeth");
  EXPECT_EQ(s.axes[0].second, (std::vector<std::string>{"10", "20", "40", "80"}));
  EXPECT_EQ(s.axes[1].first, "grains.large.diameter");
  EXPECT_EQ(s.axes[1].second, (std::vector<std::string>{"1.1", "1.2", "1.3", "1.4", "1.5"}));
  EXPECT_EQ(sweep_point_count(s), 20u);
  const auto points = sweep_points(s);
  ASSERT_EQ(points.size(), 20u);
  // First axis slowest; [set] first in every point.
  EXPECT_EQ(points[0], (std::vector<std::string>{"system.width=90", "base.teeth=10", "grains.large.diameter=1.1"}));
  EXPECT_EQ(points[1][2], "grains.large.diameter=1.2");
  EXPECT_EQ(points[5][1], "base.teeth=20");
  EXPECT_EQ(points[19], (std::vector<std::string>{"system.width=90", "base.teeth=80", "grains.large.diameter=1.5"}));
  // Every point is a valid --set list.
  for (const auto& p : points) EXPECT_NO_THROW(parse_config_string("", p));
  EXPECT_DOUBLE_EQ(parse_config_string("", points[7]).grains.large.diameter, 1.3);
}

TEST(Sweep, IntegerRangeStringsAndDefaults) {
  const SweepSpec s = parse_sweep_string(
      "[axes]\nbase.teeth = { from = 10, to = 40, step = 10 }\n\"contact.law\" = [\"wca\", \"linear\"]\n");
  EXPECT_EQ(s.runs, 1);
  EXPECT_TRUE(s.config_path.empty());
  EXPECT_EQ(s.axes[0].second, (std::vector<std::string>{"10", "20", "30", "40"}));
  EXPECT_EQ(s.axes[1].second, (std::vector<std::string>{"\"wca\"", "\"linear\""}));
  const auto points = sweep_points(s);
  ASSERT_EQ(points.size(), 8u);
  EXPECT_EQ(parse_config_string("", points[1]).contact.law, ContactLaw::linear);
  EXPECT_EQ(sweep_points(parse_sweep_string("runs = 2\n")).size(), 1u);
}

TEST(Sweep, Errors) {
  auto message = [](const std::string& text) -> std::string {
    try {
      parse_sweep_string(text);
    } catch (const InputError& e) {
      return e.what();
    }
    return "";
  };
  EXPECT_NE(message("[axes]\n\"base.teth\" = [1, 2]\n").find("did you mean 'base.teeth'"), std::string::npos);
  EXPECT_NE(message("[set]\n\"sytem.width\" = 90\n").find("'system.width'"), std::string::npos);
  EXPECT_NE(message("[axes]\n\"base.teeth\" = { from = 1, to = 5, step = 0 }\n").find("base.teeth"),
            std::string::npos);
  EXPECT_NE(message("[axes]\n\"base.teeth\" = { from = 5, to = 1, step = 1 }\n").find("base.teeth"),
            std::string::npos);
  EXPECT_NE(message("[axes]\n\"base.teeth\" = { from = 1, to = 5 }\n").find("step"), std::string::npos);
  EXPECT_NE(message("[axes]\n\"base.teeth\" = []\n").find("base.teeth"), std::string::npos);
  EXPECT_NE(message("runs = 0\n").find("runs"), std::string::npos);
  EXPECT_NE(message("run = 3\n").find("'run'"), std::string::npos);
}

}  // namespace

// base.grooves follows the geometry unless given, and must agree with it when given.
TEST(Config, GroovesFollowTheGeometry) {
  EXPECT_EQ(default_config().base.grooves, Grooves::linear);
  const Config cyl = parse_config_string("", {"system.dimension=3", "system.geometry=cylinder"});
  EXPECT_EQ(cyl.base.grooves, Grooves::circular);
  EXPECT_NE(to_toml(cyl).find("grooves = \"circular\""), std::string::npos);
  EXPECT_EQ(parse_config_string(to_toml(cyl)), cyl);
  EXPECT_NO_THROW(parse_config_string("", {"system.dimension=3", "base.grooves=linear"}));
  try {
    parse_config_string("", {"system.dimension=3", "system.geometry=cylinder", "base.grooves=linear"});
    ADD_FAILURE() << "linear grooves in a cylinder were accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("base.grooves"), std::string::npos) << e.what();
  }
  EXPECT_THROW(parse_config_string("", {"base.grooves=circular"}), InputError);
}

}  // namespace granseg
