// `granseg paper`: drawing the figure from the runs and their means.
#include <fmt/format.h>
#include <fmt/ranges.h>

#include <optional>

#include "app/commands.hpp"
#include "app/helper_programs.hpp"
#include "app/paper_job.hpp"
#include "io/atomic_file.hpp"

namespace granseg {
namespace fs = std::filesystem;

namespace {

std::string shell_quote(const std::string& s) {
  if (s.find_first_of(" \t\"'\\$`*?[]{}()<>|;&!#~") == std::string::npos && !s.empty()) return s;
  std::string q = "'";
  for (char c : s) {
    if (c == '\'') q += "'\\''";
    else q += c;
  }
  return q + "'";
}

fs::path paper_script() { return scripts_dir() / "paper_figures.py"; }

// The separator: its purity maps, and the chosen point's snapshot and movie.
void draw_separator(const PaperJob& job, const std::vector<fs::path>& data_dirs, DrawnFigures& d) {
  const std::string& figure = job.experiment.name;
  const fs::path figs = job.out / "figures";
  run_figure_script("separator", figs / (figure + "-map.png"), job.title, data_dirs);
  d.separator_table = read_file(figs / (figure + "-map.md"));
  d.notes.push_back(fmt::format("figures/{}-map.png: purity of each product over feed rate x large-outlet height, and "
                                "the outflow of the chosen point", figure));
  const auto at = d.separator_table.find("best: ");
  const std::string best =
      at == std::string::npos ? "none" : d.separator_table.substr(at + 6, d.separator_table.find('\n', at) - at - 6);
  if (best == "none") return;
  render_run(best, std::nullopt, figs / (figure + ".png"));
  d.notes.push_back(fmt::format("figures/{}.png: the chosen point's last snapshot (feed band and outlets marked)", figure));
  try {
    render_movie(best, figs / (figure + ".mp4"), 10);
    d.notes.push_back(fmt::format("figures/{}.mp4: the chosen point's run, one frame per snapshot", figure));
  } catch (const std::exception& ex) {
    d.notes.push_back(fmt::format("figures/{}.mp4: not made ({})", figure, ex.what()));
  }
}

// The cylinder: radial centres of mass, and the last snapshot with a wedge cut away.
void draw_cylinder(const PaperJob& job, const std::vector<fs::path>& data_dirs, DrawnFigures& d) {
  const std::string& figure = job.experiment.name;
  const fs::path figs = job.out / "figures";
  run_figure_script("cylinder", figs / (figure + "-com.png"), job.title, data_dirs);
  d.notes.push_back(fmt::format("figures/{}-com.png: radial centre of mass of each species", figure));
  try {
    render_run(data_dirs.front(), std::nullopt, figs / (figure + ".png"));
    d.notes.push_back(fmt::format("figures/{}.png: the last snapshot", figure));
  } catch (const std::exception& ex) {
    // The 3D renderer (POV-Ray) may be missing; the measurement stands anyway.
    d.notes.push_back(fmt::format("figures/{}.png: not drawn ({})", figure, ex.what()));
    fmt::print(stderr, "paper {}: snapshot not rendered: {}\n", figure, ex.what());
  }
}

void draw(const PaperJob& job, const std::vector<fs::path>& data_dirs, DrawnFigures& d) {
  const PaperExperiment& e = job.experiment;
  const std::string& figure = e.name;
  const fs::path main_png = job.out / "figures" / (figure + ".png");
  switch (e.figure) {
    case PaperFigure::strip:
      render_run_strip(data_dirs.front(), e.strip_cycles, main_png);
      d.notes.push_back(fmt::format("figures/{}.png: snapshots at cycles {}", figure, fmt::join(e.strip_cycles, ", ")));
      return;
    case PaperFigure::profiles:
      // The mean's own figures are drawn into mean/figures; the profiles are this one.
      plot_runs({data_dirs.front()}, {});
      fs::copy_file(data_dirs.front() / "figures" / "profiles.png", main_png, fs::copy_options::overwrite_existing);
      fs::copy_file(data_dirs.front() / "figures" / "profiles.lines.csv", job.out / "figures" / (figure + ".lines.csv"),
                    fs::copy_options::overwrite_existing);
      d.notes.push_back(fmt::format("figures/{}.png: ensemble-mean concentration profiles, normalised by the container "
                                    "mean and smoothed (also {}/figures/)",
                                    figure, fs::relative(data_dirs.front(), job.out).string()));
      return;
    case PaperFigure::com:
      run_figure_script("com", main_png, job.title, data_dirs);
      d.notes.push_back(fmt::format("figures/{}.png: ensemble-mean centre of mass of the large grains", figure));
      return;
    case PaperFigure::trajectories:
      run_figure_script("trajectories", main_png, job.title, data_dirs);
      d.notes.push_back(fmt::format("figures/{}.png: last five trajectory points per tracked grain", figure));
      return;
    case PaperFigure::flow:
      run_figure_script("flow", main_png, job.title, data_dirs);
      d.notes.push_back(fmt::format("figures/{}.png: ensemble-mean horizontal velocity against height", figure));
      return;
    case PaperFigure::cylinder: draw_cylinder(job, data_dirs, d); return;
    case PaperFigure::separator: draw_separator(job, data_dirs, d); return;
  }
}

}  // namespace

std::string command_line(const std::vector<std::string>& args) {
  std::string s;
  for (const auto& a : args) {
    if (!s.empty()) s += ' ';
    s += shell_quote(a);
  }
  return s;
}

std::string figure_kind(PaperFigure f) {
  switch (f) {
    case PaperFigure::strip: return "strip";
    case PaperFigure::profiles: return "profiles";
    case PaperFigure::com: return "com";
    case PaperFigure::trajectories: return "trajectories";
    case PaperFigure::flow: return "flow";
    case PaperFigure::cylinder: return "cylinder";
    case PaperFigure::separator: return "separator";
  }
  return "?";
}

void run_figure_script(const std::string& kind, const fs::path& png, const std::string& title,
                       const std::vector<fs::path>& data_dirs) {
  std::vector<std::string> args{plot_python(), paper_script().string(), kind, "--out", png.string(),
                                "--title", title};
  for (const auto& d : data_dirs) args.push_back(d.string());
  run_and_wait(args, fmt::format("paper: the figure script ({})", command_line(args)));
}

fs::path variant_data(const PaperVariant& v, const std::vector<fs::path>& runs, const fs::path& out) {
  if (v.runs <= 1) return runs.front();
  const fs::path mean = out / v.name / "mean";
  average_runs(runs, mean);
  return mean;
}

DrawnFigures draw_paper_figures(const PaperJob& job, const std::vector<VariantResult>& results) {
  DrawnFigures d;
  std::vector<fs::path> data_dirs;
  for (const auto& r : results)
    if (!r.data.empty()) data_dirs.push_back(r.data);
  if (data_dirs.empty()) return d;
  try {
    draw(job, data_dirs, d);
  } catch (const std::exception& ex) {
    // Reported after README.md is written, so the numbers survive.
    d.error = ex.what();
    d.notes.push_back(fmt::format("drawing failed: {}", ex.what()));
  }
  return d;
}

// A profile or a snapshot of part of an ensemble would read as the result, so only
// centre-of-mass and flow figures, whose curves stand on their own, are drawn partly.
// A failure to draw is reported in the paragraph and does not change how the stop ends.
std::string draw_partial(const PaperJob& job, const fs::path& png) {
  const PaperExperiment& e = job.experiment;
  fs::remove(png);
  if (e.figure != PaperFigure::com && e.figure != PaperFigure::flow) return "";
  std::vector<std::string> complete;
  try {
    std::vector<fs::path> data_dirs;
    for (std::size_t k = 0; k < e.variants.size(); ++k) {
      std::vector<fs::path> runs;
      bool all = true;
      for (const auto& t : job.tasks)
        if (t.variant == k) {
          all = all && t.code == 0;
          runs.push_back(t.dir);
        }
      if (!all || runs.empty()) continue;
      data_dirs.push_back(variant_data(e.variants[k], runs, job.out));
      complete.push_back(e.variants[k].name);
    }
    if (complete.empty()) return "";
    run_figure_script(figure_kind(e.figure), png,
                      fmt::format("{} (partial: {} of {} curves)", job.title, complete.size(), e.variants.size()),
                      data_dirs);
  } catch (const std::exception& ex) {
    return fmt::format("\nThe partial figure was not drawn: {}\n", ex.what());
  }
  return fmt::format("\nfigures/{}: the {} of {} curves whose runs all finished ({}), each the mean of its runs.\n",
                     png.filename().string(), complete.size(), e.variants.size(), fmt::join(complete, ", "));
}

}  // namespace granseg
