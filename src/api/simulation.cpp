// The library's Simulation (include/granseg/granseg.hpp) over the engine, the run setup
// and the run driver the command line uses.
#include <fmt/format.h>

#include <algorithm>
#include <numeric>
#include <variant>

#include "app/build_info.hpp"
#include "app/run_driver.hpp"
#include "app/run_setup.hpp"
#include "core/errors.hpp"
#include "engine/engine.hpp"
#include "granseg/granseg.hpp"
#include "scenario/config_parse.hpp"

namespace granseg {
namespace {

// Calls f, turning the engine's and the parser's errors into the library's.
template <class F>
auto translated(F&& f) -> decltype(f()) {
  try {
    return f();
  } catch (const InputError& e) {
    throw Error(ErrorKind::input, e.what());
  } catch (const InstabilityError& e) {
    throw Error(ErrorKind::unstable, e.what());
  } catch (const StoppedError& e) {
    throw Error(ErrorKind::stopped, e.what());
  } catch (const Error&) {
    throw;
  } catch (const std::exception& e) {
    throw Error(ErrorKind::output, e.what());
  }
}

Config load(const SimulationOptions& o) {
  std::vector<std::string> sets;
  for (const auto& [key, value] : o.set) sets.push_back(key + "=" + value);
  Config cfg = o.config_file.empty() ? parse_config_string("", sets, "<library>") : parse_config_file(o.config_file, sets);
  if (o.seed) cfg.run.seed = *o.seed;
  return cfg;
}

// The grains' order by id.
template <int D>
std::vector<std::uint32_t> by_id(const State<D>& s) {
  std::vector<std::uint32_t> order(s.size());
  std::iota(order.begin(), order.end(), 0u);
  std::sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) { return s.id[a] < s.id[b]; });
  return order;
}

template <int D, class Get>
GrainTable table(const State<D>& s, std::size_t width, Get get) {
  const auto order = by_id(s);
  std::vector<double> values;
  values.reserve(order.size() * width);
  for (const std::uint32_t i : order) get(i, values);
  return GrainTable(order.size(), width, std::move(values));
}

}  // namespace

struct Simulation::Impl {
  Config cfg;
  int threads = 0;
  std::variant<std::unique_ptr<Engine<2>>, std::unique_ptr<Engine<3>>> engine;

  template <class F>
  decltype(auto) visit(F&& f) const {
    return std::visit([&](const auto& e) -> decltype(auto) { return f(*e); }, engine);
  }
  template <class F>
  decltype(auto) visit(F&& f) {
    return std::visit([&](auto& e) -> decltype(auto) { return f(*e); }, engine);
  }
};

Simulation::Simulation(SimulationOptions o) : impl_(std::make_unique<Impl>()) {
  translated([&] {
    impl_->cfg = load(o);
    impl_->threads = o.threads > 0 ? o.threads : impl_->cfg.run.threads;
    set_threads(impl_->threads);
    if (impl_->cfg.system.dimension == 2) {
      RunSetup<2> s = make_run_setup<2>(impl_->cfg);
      impl_->engine = std::make_unique<Engine<2>>(std::move(s.params), std::move(s.initial));
    } else {
      RunSetup<3> s = make_run_setup<3>(impl_->cfg);
      impl_->engine = std::make_unique<Engine<3>>(std::move(s.params), std::move(s.initial));
    }
  });
}

Simulation::Simulation(std::vector<std::pair<std::string, std::string>> set, std::string config_file,
                       std::optional<std::uint64_t> seed, int threads)
    : Simulation([&] {
        SimulationOptions o;
        o.set = std::move(set);
        o.config_file = std::move(config_file);
        o.seed = seed;
        o.threads = threads;
        return o;
      }()) {}

Simulation::~Simulation() = default;
Simulation::Simulation(Simulation&&) noexcept = default;
Simulation& Simulation::operator=(Simulation&&) noexcept = default;

int Simulation::dimension() const { return impl_->cfg.system.dimension; }
std::size_t Simulation::grains() const {
  return impl_->visit([](const auto& e) { return e.state().size(); });
}

void Simulation::advance(std::int64_t steps) {
  if (steps < 0) throw Error(ErrorKind::input, fmt::format("advance: steps must be >= 0, got {}", steps));
  translated([&] {
    set_threads(impl_->threads);
    impl_->visit([&](auto& e) { e.advance(steps); });
  });
}

void Simulation::run(const std::string& out_dir) const {
  translated([&] {
    RunOptions opt;
    opt.out = out_dir;
    opt.threads = impl_->threads;
    opt.quiet = true;
    opt.progress = false;
    run_simulation(impl_->cfg, opt);
  });
}

double Simulation::time() const {
  return impl_->visit([](const auto& e) { return e.state().time; });
}
double Simulation::cycle() const { return time() * impl_->cfg.base.frequency; }
std::int64_t Simulation::step() const {
  return impl_->visit([](const auto& e) { return e.state().step; });
}
double Simulation::steps_per_cycle() const { return 1.0 / (impl_->cfg.base.frequency * impl_->cfg.run.dt); }
std::string Simulation::config_toml() const { return to_toml(impl_->cfg); }

GrainTable Simulation::positions() const {
  return impl_->visit([](const auto& e) {
    const auto& s = e.state();
    constexpr int D = std::remove_cvref_t<decltype(s)>::kDimension;
    return table(s, D, [&](std::uint32_t i, std::vector<double>& out) {
      for (int a = 0; a < D; ++a) out.push_back(s.pos[i][a]);
    });
  });
}

GrainTable Simulation::velocities() const {
  return impl_->visit([](const auto& e) {
    const auto& s = e.state();
    constexpr int D = std::remove_cvref_t<decltype(s)>::kDimension;
    return table(s, D, [&](std::uint32_t i, std::vector<double>& out) {
      for (int a = 0; a < D; ++a) out.push_back(s.vel[i][a]);
    });
  });
}

GrainTable Simulation::spins() const {
  return impl_->visit([](const auto& e) {
    const auto& s = e.state();
    constexpr int D = std::remove_cvref_t<decltype(s)>::kDimension;
    return table(s, D == 2 ? 1 : 3, [&](std::uint32_t i, std::vector<double>& out) {
      if constexpr (D == 2) out.push_back(s.spin[i]);
      else for (int a = 0; a < 3; ++a) out.push_back(s.spin[i][a]);
    });
  });
}

std::vector<double> Simulation::diameters() const {
  return impl_->visit([](const auto& e) {
    const auto& s = e.state();
    std::vector<double> out;
    for (const std::uint32_t i : by_id(s)) out.push_back(s.diameter[i]);
    return out;
  });
}

std::vector<int> Simulation::species() const {
  return impl_->visit([](const auto& e) {
    const auto& s = e.state();
    std::vector<int> out;
    for (const std::uint32_t i : by_id(s)) out.push_back(s.species[i] == Species::large ? 1 : 0);
    return out;
  });
}

std::vector<std::uint64_t> Simulation::ids() const {
  return impl_->visit([](const auto& e) {
    const auto& s = e.state();
    std::vector<std::uint64_t> out;
    for (const std::uint32_t i : by_id(s)) out.push_back(s.id[i]);
    return out;
  });
}

std::string version() { return fmt::format("{} ({}, kernels {})", build_version(), build_commit(), build_kernels()); }

}  // namespace granseg
