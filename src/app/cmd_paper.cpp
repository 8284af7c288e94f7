// `granseg paper FIG`: the experiment behind one of the paper's figures (the table is in
// paper_experiments.cpp): plan, run, draw, report (app/paper_job.hpp).
#include <fmt/format.h>

#include <chrono>

#include "app/commands.hpp"
#include "app/paper_job.hpp"
#include "core/errors.hpp"
#include "io/atomic_file.hpp"
#include "io/run_json.hpp"

namespace granseg {
namespace fs = std::filesystem;

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// A stopped experiment says where it stands in its README (with a partial figure where
// that means something) and ends by the signal.
[[noreturn]] void stop(const PaperJob& job, int sig) {
  std::size_t finished = 0, stopped = 0, failed = 0;
  for (const auto& t : job.tasks) {
    if (t.code == 0) ++finished;
    else if (t.stopped) ++stopped;
    else if (t.code > 0) ++failed;
  }
  const std::size_t waiting = job.tasks.size() - finished - stopped - failed;
  const std::string& figure = job.experiment.name;
  const std::string where = fmt::format(
      "stopped by signal {}: {} of {} runs finished, {} stopped at their checkpoints, {} failed, {} not started", sig,
      finished, job.tasks.size(), stopped, failed, waiting);
  const std::string partial = draw_partial(job, job.out / "figures" / (figure + "-partial.png"));
  write_file_atomic(job.out / "README.md",
                    fmt::format("# granseg paper {}{}: not finished\n\n{} ({}). Run the same command again to carry "
                                "on: finished runs are kept and stopped ones resume from their checkpoints.\n{}",
                                figure, job.experiment.scale == PaperScale::full ? "" : " --quick", where,
                                iso_time_now(), partial));
  throw StoppedError(fmt::format("paper {}: {}; run the same command again to carry on", figure, where), sig);
}

}  // namespace

void run_paper(const std::string& figure, bool quick, const fs::path& out_arg, int jobs, int threads_per_run) {
  PaperJob job = plan_paper(figure, quick, out_arg, jobs, threads_per_run);
  const auto t0 = Clock::now();
  if (const int sig = run_paper_tasks(job); sig != 0) stop(job, sig);
  fs::remove(job.out / "figures" / (figure + "-partial.png"));  // the whole figure replaces it
  PaperTimes times;
  times.running = seconds_since(t0);

  const std::vector<VariantResult> results = collect_results(job);
  const auto t_draw = Clock::now();
  const DrawnFigures drawn = draw_paper_figures(job, results);
  times.drawing = seconds_since(t_draw);
  times.total = seconds_since(t0);
  write_file_atomic(job.out / "README.md", paper_readme(job, results, drawn, times));

  int failed = 0;
  bool unstable = false;
  for (const auto& t : job.tasks)
    if (t.code != 0) {
      ++failed;
      unstable |= t.code == 3;
    }
  fmt::print("granseg paper {}: {:.0f} s; figures in {}, summary in {}\n", figure, times.total,
             (job.out / "figures").string(), (job.out / "README.md").string());
  if (failed > 0) {
    const std::string msg = fmt::format("paper {}: {} of {} runs failed (see their run.json; {} has the rest)", figure,
                                        failed, job.tasks.size(), (job.out / "README.md").string());
    if (unstable) throw InstabilityError(msg);
    throw OutputError(msg);
  }
  if (!drawn.error.empty()) throw OutputError(fmt::format("paper {}: {}", figure, drawn.error));
}

}  // namespace granseg
