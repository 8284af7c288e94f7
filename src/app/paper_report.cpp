// `granseg paper`: OUT/README.md, what ran, how long it took and what it showed.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <optional>

#include "app/paper_job.hpp"
#include "io/csv_reader.hpp"
#include "scenario/run_plan.hpp"

namespace granseg {
namespace fs = std::filesystem;

namespace {

std::vector<double> column(const NumericTable& t, const std::string& name) {
  std::vector<double> v;
  const int c = t.column(name);
  if (c < 0) return v;
  for (const auto& r : t.rows) v.push_back(r[static_cast<std::size_t>(c)]);
  return v;
}

// First value, and the mean over the last tenth of the samples (one sample is noisy).
struct StartEnd {
  double start = NAN, end = NAN;
};

StartEnd start_end(const std::vector<double>& v) {
  StartEnd s;
  if (v.empty()) return s;
  s.start = v.front();
  const std::size_t n = std::max<std::size_t>(1, v.size() / 10);
  double sum = 0;
  for (std::size_t i = v.size() - n; i < v.size(); ++i) sum += v[i];
  s.end = sum / static_cast<double>(n);
  return s;
}

struct ComNumbers {
  bool ok = false, radial = false;
  StartEnd large, small;
  double last_cycle = 0;
};

ComNumbers com_numbers(const fs::path& dir) {
  ComNumbers c;
  if (!fs::exists(dir / "series.csv")) return c;
  const NumericTable t = read_numeric_csv(dir / "series.csv");
  if (t.rows.empty()) return c;
  c.radial = t.column("com_large_r") >= 0;
  const std::string axis = c.radial ? "r" : "x";
  c.large = start_end(column(t, "com_large_" + axis));
  c.small = start_end(column(t, "com_small_" + axis));
  c.last_cycle = column(t, "cycle").back();
  c.ok = true;
  return c;
}

// Words for where the large grains ended up relative to the small ones; a gap under 2%
// of the width (radius) is within the run-to-run scatter of these sizes.
std::string direction(const ComNumbers& c, double width) {
  if (!c.ok || std::isnan(c.large.end) || std::isnan(c.small.end)) return "n/a";
  const double gap = c.large.end - c.small.end;
  const double scale = c.radial ? 0.5 * width : width;
  if (std::abs(gap) < 0.02 * scale) return "no clear separation";
  if (c.radial) return gap > 0 ? "large outwards" : "large inwards";
  return gap < 0 ? "large left" : "large right";
}

// Share of the large grains in the left half of the box, from the last profile block
// (0.5 when uniform).
std::optional<double> left_share(const fs::path& dir, double width) {
  if (!fs::exists(dir / "profiles.csv")) return std::nullopt;
  const NumericTable t = read_numeric_csv(dir / "profiles.csv");
  const auto cyc = column(t, "cycle"), x = column(t, "x"), large = column(t, "large");
  if (cyc.empty() || x.empty() || large.empty()) return std::nullopt;
  double left = 0, all = 0;
  for (std::size_t i = 0; i < cyc.size(); ++i) {
    if (cyc[i] != cyc.back()) continue;
    all += large[i];
    if (x[i] < 0.5 * width) left += large[i];
  }
  if (all <= 0) return std::nullopt;
  return left / all;
}

// The flow profile averaged over all blocks but the first (the start-up transient),
// per height bin.
struct FlowNumbers {
  bool ok = false;
  std::vector<double> z, vx;
  int blocks = 0;
};

FlowNumbers flow_numbers(const fs::path& dir) {
  FlowNumbers f;
  if (!fs::exists(dir / "flow.csv")) return f;
  const NumericTable t = read_numeric_csv(dir / "flow.csv");
  const auto cyc = column(t, "cycle"), z = column(t, "z"), vx = column(t, "vx");
  if (cyc.empty() || z.empty() || vx.empty()) return f;
  const double first = *std::min_element(cyc.begin(), cyc.end());
  const bool skip_first = *std::max_element(cyc.begin(), cyc.end()) > first;
  std::map<double, std::pair<double, int>> bins;
  std::map<double, bool> cycles;
  for (std::size_t i = 0; i < cyc.size(); ++i) {
    if (skip_first && cyc[i] == first) continue;
    auto& [sum, n] = bins[z[i]];
    sum += vx[i];
    ++n;
    cycles[cyc[i]] = true;
  }
  for (const auto& [zz, sn] : bins) {
    if (sn.second < static_cast<int>(cycles.size())) continue;  // a height reached only now and then: noise
    f.z.push_back(zz);
    f.vx.push_back(sn.first / sn.second);
  }
  f.blocks = static_cast<int>(cycles.size());
  f.ok = !f.z.empty();
  return f;
}

std::string fmt_num(double v, int digits = 2) {
  if (std::isnan(v)) return "n/a";
  return fmt::format("{:.{}f}", v, digits);
}

// The README's table of the centre-of-mass experiments: start and end of each species'
// centre of mass, direction, times.
std::string com_table(const PaperJob& job, const std::vector<VariantResult>& results) {
  const PaperExperiment& e = job.experiment;
  const bool radial = e.figure == PaperFigure::cylinder;
  const std::string ax = radial ? "r" : "x";
  std::string md = fmt::format(
      "| variant | teeth (width) | runs | large com_{0} start | large com_{0} end | small com_{0} end | "
      "large - small |{1} direction | wall per run (s) | CPU per run (s) |\n",
      ax, radial ? "" : " large in left half |");
  md += radial ? "|---|---|---|---|---|---|---|---|---|---|\n" : "|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (std::size_t k = 0; k < e.variants.size(); ++k) {
    const auto& r = results[k];
    const Config& cfg = job.configs[k];
    const ComNumbers c = r.data.empty() ? ComNumbers{} : com_numbers(r.data);
    const auto share = radial || r.data.empty() ? std::nullopt : left_share(r.data, cfg.system.width);
    const int n = static_cast<int>(r.runs.size()) + r.failed;
    md += fmt::format("| {} | {} ({:.3g}) | {}{} | {} | {} | {} | {} |", e.variants[k].name, cfg.base.teeth,
                      make_run_plan(cfg).tooth_width, r.runs.size(), r.failed ? fmt::format(" ({} failed)", r.failed) : "",
                      fmt_num(c.large.start), fmt_num(c.large.end), fmt_num(c.small.end),
                      fmt_num(c.large.end - c.small.end));
    if (!radial) md += fmt::format(" {} |", share ? fmt_num(*share) : "n/a");
    md += fmt::format(" {} | {:.0f} | {:.0f} |\n", direction(c, cfg.system.width), n ? r.wall / n : 0.0,
                      n ? r.cpu / n : 0.0);
  }
  md += fmt::format("\nStart: the first sample after settling; end: the mean over the last tenth of the samples "
                    "(of the ensemble mean where runs > 1). Uniform: {}. Variants are named by the paper's tooth "
                    "count; reduced scales keep its tooth width, so they have fewer teeth.\n",
                    radial ? "com_r = R * 2/3 for both species" : "com_x = width / 2, left-half share 0.5");
  return md;
}

std::string flow_table(const fs::path& data) {
  const FlowNumbers f = flow_numbers(data);
  if (!f.ok) return "";
  const auto hi = std::max_element(f.vx.begin(), f.vx.end()), lo = std::min_element(f.vx.begin(), f.vx.end());
  const auto ih = static_cast<std::size_t>(hi - f.vx.begin()), il = static_cast<std::size_t>(lo - f.vx.begin());
  std::string md = fmt::format(
      "\nFlow (mean of {} blocks after the first): largest vx = {:+.4f} at z = {:.1f}, smallest vx = {:+.4f} at z = "
      "{:.1f}; {}.\n",
      f.blocks, *hi, f.z[ih], *lo, f.z[il],
      *hi > 0 && *lo < 0 ? "oppositely directed flows at different heights" : "one direction only");
  md += "\n| z | vx |\n|---|---|\n";
  for (std::size_t i = 0; i < f.z.size(); ++i) md += fmt::format("| {:.1f} | {:+.4f} |\n", f.z[i], f.vx[i]);
  return md;
}

std::string header(const PaperJob& job, const PaperTimes& times) {
  const PaperExperiment& e = job.experiment;
  const PaperScale scale = e.scale;
  std::string md = fmt::format("# granseg paper {} ({} form)\n\n", e.name, scale_name(scale));
  md += e.caption + ".\n\n";
  md += fmt::format("Repeat: `granseg paper {}{} --out {}`{}\n\n", e.name, scale == PaperScale::quick ? " --quick" : "",
                    job.out.string(), scale == PaperScale::tiny ? " with GRANSEG_PAPER_SCALE=tiny" : "");
  md += fmt::format("- scale: {}; width {}, {} cycles per run\n", scale_name(scale), e.width, e.cycles);
  md += fmt::format("- runs: {} ({} at a time, {} thread(s) each, {} cores)\n", job.tasks.size(), job.concurrent,
                    job.threads, job.cores);
  if (job.reused + job.resumed > 0)
    md += fmt::format("- carried over from earlier invocations of this command: {} runs finished, {} resumed from "
                      "their checkpoints; per-run times (times.csv) sum every invocation, the wall time below is "
                      "this one's\n",
                      job.reused, job.resumed);
  double cpu = 0;
  for (const auto& t : job.tasks) cpu += t.cpu;
  md += fmt::format("- wall time: {:.0f} s in all ({:.0f} s simulating, {:.0f} s drawing); CPU time of the runs "
                    "(every invocation) {:.0f} s\n",
                    times.total, times.running, times.drawing, cpu);
  md += fmt::format("- figure kind: {}\n\n", figure_kind(e.figure));
  return md;
}

}  // namespace

std::string paper_readme(const PaperJob& job, const std::vector<VariantResult>& results, const DrawnFigures& drawn,
                         const PaperTimes& times) {
  const PaperExperiment& e = job.experiment;
  std::string md = header(job, times) + "## Results\n\n";
  if (e.figure == PaperFigure::separator) {
    md += "Steady state: the second half of each run. Throughput: grains per cycle out of each outlet; purity: "
          "share of the wanted species in each product (large on the left, small on the right); recovery: share "
          "of each species fed that left by its own outlet; hold-up: grains in the box at the end. The chosen "
          "point has the best mean purity among those whose outflow is at least 80% of the feed.\n\n";
    md += drawn.separator_table.empty() ? "(no table: the figure step failed)\n" : drawn.separator_table;
  } else if (e.figure != PaperFigure::flow) {  // the flow experiment has one species only
    md += com_table(job, results);
  }
  if (e.figure == PaperFigure::flow && !results.front().data.empty()) md += flow_table(results.front().data);
  md += "\n## Figures\n\n";
  for (const auto& n : drawn.notes) md += "- " + n + "\n";
  md += "\n## Runs\n\nEach run directory holds its fully resolved config.toml and run.json. The commands make "
        "each run from scratch (an interrupted one was continued with `granseg resume DIR`, which gives the same "
        "files).\n\n";
  for (std::size_t k = 0; k < e.variants.size(); ++k) {
    md += fmt::format("### {}\n\n```\n", e.variants[k].name);
    for (const auto& t : job.tasks)
      if (t.variant == k) md += command_line(t.run_args) + "\n";
    md += "```\n\n";
  }
  return md;
}

}  // namespace granseg
