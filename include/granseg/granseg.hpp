#pragma once
// granseg as a C++ library: a simulation of a vibrated granular layer built from the same
// config keys as the command line (`--set KEY=VALUE`), stepped from the caller's code, its
// grains read back as plain arrays; or run to its end into a run directory, exactly as
// `granseg run` does.
//
//   #include <granseg/granseg.hpp>
//   granseg::Simulation sim({{"system.width", "60"}, {"base.teeth", "7"}}, "", 3);
//   sim.advance(5000);
//   for (std::size_t i = 0; i < sim.grains(); ++i) { auto r = sim.positions()[i]; ... }
//
// CMake: find_package(granseg) and target_link_libraries(app PRIVATE granseg::granseg).
// Errors are granseg::Error (bad input: kind() == ErrorKind::input, the same one-line
// message as the command line; an unstable simulation: ErrorKind::unstable).
#include <cstddef>
#include <cstdint>
#include <initializer_list>
#include <memory>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#if defined(_WIN32)
#define GRANSEG_API
#else
#define GRANSEG_API __attribute__((visibility("default")))
#endif

namespace granseg {

// input: bad config, arguments or files; unstable: the simulation blew up; stopped: a
// signal stopped a run at its checkpoint; output: anything else (files not written).
enum class ErrorKind { input, unstable, stopped, output };

class GRANSEG_API Error : public std::runtime_error {
 public:
  Error(ErrorKind kind, const std::string& message) : std::runtime_error(message), kind_(kind) {}
  ErrorKind kind() const { return kind_; }

 private:
  ErrorKind kind_;
};

// Per-grain values, one row of `width` numbers per grain: positions and velocities have
// one column per axis (2D: x, z; 3D: x, y, z), spins one (2D) or three (3D).
class GRANSEG_API GrainTable {
 public:
  GrainTable() = default;
  GrainTable(std::size_t rows, std::size_t width, std::vector<double> values)
      : rows_(rows), width_(width), values_(std::move(values)) {}
  std::size_t size() const { return rows_; }
  std::size_t width() const { return width_; }
  std::span<const double> operator[](std::size_t i) const { return {values_.data() + i * width_, width_}; }
  const std::vector<double>& values() const { return values_; }  // row after row

 private:
  std::size_t rows_ = 0, width_ = 0;
  std::vector<double> values_;
};

struct SimulationOptions {
  SimulationOptions() = default;  // declared: not an aggregate, so `Simulation({{k, v}})` means the list
  std::vector<std::pair<std::string, std::string>> set;  // {key, value} as `--set KEY=VALUE`
  std::string config_file;                              // optional TOML file, read first
  std::optional<std::uint64_t> seed;                    // overrides run.seed
  int threads = 0;                                      // 0: run.threads (0 there: all cores)
};

class GRANSEG_API Simulation {
 public:
  explicit Simulation(SimulationOptions options);
  Simulation(std::vector<std::pair<std::string, std::string>> set = {}, std::string config_file = {},
             std::optional<std::uint64_t> seed = std::nullopt, int threads = 0);
  // The same from a brace list, {{"base.teeth", "40"}, ...} (even of one pair).
  Simulation(std::initializer_list<std::pair<std::string, std::string>> set, std::string config_file = {},
             std::optional<std::uint64_t> seed = std::nullopt, int threads = 0)
      : Simulation(std::vector<std::pair<std::string, std::string>>(set), std::move(config_file), seed, threads) {}
  ~Simulation();
  Simulation(Simulation&&) noexcept;
  Simulation& operator=(Simulation&&) noexcept;

  int dimension() const;
  std::size_t grains() const;

  // `steps` time steps from the current state (the first ones settle the bed with the
  // base at rest, as a run does: time and step are negative until vibration starts).
  void advance(std::int64_t steps);
  // The whole run the config describes, from its start, into `out_dir`: the same files,
  // bit for bit, as `granseg run`. This object's own state is left as it is.
  void run(const std::string& out_dir) const;

  double time() const;
  double cycle() const;  // time x frequency
  std::int64_t step() const;
  double steps_per_cycle() const;
  // The resolved config, as config.toml would hold it.
  std::string config_toml() const;

  // Copies of the grains' state, one row per grain, in ascending id: the order does not
  // change when the engine reorders its arrays.
  GrainTable positions() const;
  GrainTable velocities() const;
  GrainTable spins() const;
  std::vector<double> diameters() const;
  std::vector<int> species() const;  // 0 small, 1 large
  std::vector<std::uint64_t> ids() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// "0.2.0 (commit, kernels x86-64-v4)": the version, the commit and the instruction-set
// level of the kernels this process runs.
GRANSEG_API std::string version();

}  // namespace granseg
