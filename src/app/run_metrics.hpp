#pragma once
// The segregation metrics of a finished run directory (measure/segregation_metrics.hpp),
// from its config.toml, series.csv and last snapshot. InputError naming a missing or
// malformed file.
#include <filesystem>

#include "measure/segregation_metrics.hpp"
#include "scenario/config.hpp"

namespace granseg {

// The container as the metrics see it.
MetricGeometry metric_geometry(const Config& cfg);

SegregationMetrics measure_run(const std::filesystem::path& run_dir);

}  // namespace granseg
