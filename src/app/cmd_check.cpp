#include <fmt/format.h>

#include <cmath>

#include "app/commands.hpp"
#include "app/run_setup.hpp"
#include "scenario/config_parse.hpp"
#include "scenario/run_plan.hpp"
#include "scenario/scenario.hpp"

namespace granseg {

void print_check(const Config& cfg, const std::string& source) {
  // Everything a run refuses before its first step: the initial state is built here too
  // (an [initial] file read and checked, the generated lattice fitted into the container).
  check_run_setup(cfg);
  const RunPlan d = make_run_plan(cfg);
  fmt::print("# granseg check: {} is valid\n", source);
  fmt::print("{}\n", to_toml(cfg));
  fmt::print("# derived numbers\n");
  fmt::print("grains            = {} ({} small, {} large)\n", d.grains, d.small, d.large);
  fmt::print("mean_diameter     = {:.6g}\n", d.mean_diameter);
  fmt::print("base_grains       = {}\n", make_base(cfg, d).size());
  fmt::print("tooth_width       = {:.6g}\n", d.tooth_width);
  fmt::print("Gamma             = {:.6g}   (2 pi f)^2 A / g\n", d.gamma);
  fmt::print("dt                = {}\n", cfg.run.dt);
  fmt::print("steps_per_cycle   = {:.6g}\n", d.steps_per_cycle);
  fmt::print("contact_time      = {:.4g}   (dt is {:.1f} steps of it)\n", d.contact_time, d.contact_time / cfg.run.dt);
  fmt::print("settle_steps      = {}\n", d.settle_steps);
  fmt::print("run_steps         = {}\n", d.run_steps);
  // A rough figure of 120 ns per grain-step in 2D and three times that in 3D, on one core;
  // `granseg bench` measures this machine's.
  const double seconds = 120e-9 * static_cast<double>(d.grains) * static_cast<double>(d.settle_steps + d.run_steps) *
                         (cfg.system.dimension == 3 ? 3.0 : 1.0);
  fmt::print("estimated_time    = {:.0f} s on one core\n", seconds);
}

void print_config_keys() {
  fmt::print("| key | meaning | allowed | default |\n|---|---|---|---|\n");
  for (const auto& k : config_key_table()) {
    std::string allowed = k.allowed;
    for (std::size_t at = 0; (at = allowed.find('|', at)) != std::string::npos; at += 2) allowed.replace(at, 1, "\\|");
    fmt::print("| `{}` | {} | {} | {} |\n", k.key, k.meaning, allowed,
               k.default_value.empty() ? "(unset)" : "`" + k.default_value + "`");
  }
}

}  // namespace granseg
