#include "app/run_metrics.hpp"

#include <fmt/format.h>

#include <cmath>

#include "core/errors.hpp"
#include "io/csv_reader.hpp"
#include "io/xyz.hpp"
#include "scenario/config_parse.hpp"
#include "scenario/run_plan.hpp"

namespace granseg {
namespace fs = std::filesystem;

namespace {

template <int D>
std::vector<GrainSample> read_grains(const fs::path& file, const Config& cfg, bool radial) {
  const State<D> s = read_xyz<D>(file, cfg.grains.density);
  std::vector<GrainSample> out(s.size());
  for (std::size_t i = 0; i < s.size(); ++i) {
    const auto& r = s.pos[i];
    double u = r[0];
    if constexpr (D == 3) {
      if (radial) u = std::hypot(r[0], r[1]);
    }
    out[i] = {u, r[D - 1], s.diameter[i], s.species[i] == Species::large};
  }
  return out;
}

// The snapshot with the largest cycle (names are zero-padded cycles, so the largest name).
fs::path last_snapshot(const fs::path& run_dir) {
  fs::path best;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(run_dir / "snapshots", ec)) {
    const fs::path p = e.path();
    if (p.extension() != ".xyz") continue;
    if (best.empty() || p.filename().string() > best.filename().string()) best = p;
  }
  if (best.empty()) throw InputError(fmt::format("{}: no snapshot to measure", (run_dir / "snapshots").string()));
  return best;
}

}  // namespace

MetricGeometry metric_geometry(const Config& cfg) {
  const RunPlan plan = make_run_plan(cfg);
  MetricGeometry g;
  g.dimension = plan.dimension;
  g.radial = plan.cylinder;
  g.walls = !plan.periodic_sides;
  g.lo = 0;
  g.hi = plan.base_span;
  return g;
}

SegregationMetrics measure_run(const fs::path& run_dir) {
  const Config cfg = parse_config_file((run_dir / "config.toml").string());
  const MetricGeometry g = metric_geometry(cfg);
  const fs::path series_file = run_dir / "series.csv";
  const NumericTable t = read_numeric_csv(series_file);
  const int ic = t.column("cycle");
  const int il = t.column(g.radial ? "com_large_r" : "com_large_x");
  const int is = t.column(g.radial ? "com_small_r" : "com_small_x");
  if (ic < 0 || il < 0 || is < 0)
    throw InputError(fmt::format("{}: missing cycle or centre-of-mass columns", series_file.string()));
  if (t.rows.empty()) throw InputError(fmt::format("{}: no rows", series_file.string()));
  ComHistory h;
  for (const auto& row : t.rows) {
    h.cycle.push_back(row[static_cast<std::size_t>(ic)]);
    h.large.push_back(row[static_cast<std::size_t>(il)]);
    h.small.push_back(row[static_cast<std::size_t>(is)]);
  }
  const fs::path snap = last_snapshot(run_dir);
  const auto grains = cfg.system.dimension == 2 ? read_grains<2>(snap, cfg, false) : read_grains<3>(snap, cfg, g.radial);
  return compute_metrics(h, grains, g);
}

}  // namespace granseg
