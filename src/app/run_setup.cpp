#include "app/run_setup.hpp"

#include <optional>

#include "io/xyz.hpp"
#include "scenario/scenario.hpp"

namespace granseg {

template <int D>
RunSetup<D> make_run_setup(const Config& cfg) {
  RunSetup<D> r{make_run_plan(cfg), {}, {}};
  r.params = make_engine_params<D>(cfg, r.plan);
  std::optional<State<D>> from_file;
  if (!cfg.initial.file.empty()) from_file = read_xyz<D>(cfg.initial.file, cfg.grains.density);
  r.initial = make_initial_state<D>(cfg, r.plan, r.params, std::move(from_file));
  return r;
}

void check_run_setup(const Config& cfg) {
  if (cfg.system.dimension == 2) make_run_setup<2>(cfg);
  else make_run_setup<3>(cfg);
}

template RunSetup<2> make_run_setup<2>(const Config&);
template RunSetup<3> make_run_setup<3>(const Config&);

}  // namespace granseg
