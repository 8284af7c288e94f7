#include "app/separator_run.hpp"

#include <fmt/format.h>

#include "core/bytes.hpp"
#include "io/csv_reader.hpp"
#include "measure/separator_summary.hpp"

namespace granseg {

template <int D>
SeparatorRun<D>::SeparatorRun(const Config& cfg, const RunPlan& plan, const Engine<D>& engine)
    : cfg_(cfg), active_(cfg.feed.enabled || !cfg.outlets.empty()) {
  if (cfg.feed.enabled) feeder_ = std::make_unique<Feeder<D>>(cfg, plan, engine.params());
  for (const Species sp : engine.state().species) ++initial_[sp == Species::large ? 1 : 0];
}

template <int D>
std::vector<GrainExit> SeparatorRun<D>::step(Engine<D>& engine) {
  const std::int64_t now = engine.state().step;
  if (feeder_ && now >= 0 && feeder_->insert_due(engine.state(), now, engine.base_offset()) > 0)
    engine.state_changed();
  if (feeder_) counts_.fed = {feeder_->counters.small, feeder_->counters.large};
  std::vector<GrainExit> exits = engine.take_exits();
  for (const GrainExit& e : exits) ++counts_.out[e.species == Species::large ? 1 : 0];
  return exits;
}

template <int D>
std::vector<std::pair<std::string, std::string>> SeparatorRun<D>::save() const {
  ByteWriter sep;
  sep.put(initial_);
  sep.put(counts_.out);
  std::vector<std::pair<std::string, std::string>> blocks{{"separator", sep.take()}};
  if (feeder_) {
    ByteWriter feed;
    feed.put(feeder_->counters.next);
    feed.put(feeder_->counters.small);
    feed.put(feeder_->counters.large);
    blocks.emplace_back("feed", feed.take());
  }
  return blocks;
}

template <int D>
void SeparatorRun<D>::restore(const std::vector<std::pair<std::string, std::string>>& blocks,
                              const std::string& source) {
  auto find = [&](const std::string& name) -> const std::string& {
    for (const auto& [n, b] : blocks)
      if (n == name) return b;
    throw InputError(fmt::format("checkpoint {}: has no block '{}'", source, name));
  };
  ByteReader sep(find("separator"), fmt::format("checkpoint {}: block 'separator'", source));
  initial_ = sep.get<std::array<std::uint64_t, 2>>();
  counts_.out = sep.get<std::array<std::uint64_t, 2>>();
  if (!sep.done()) sep.fail("trailing bytes");
  if (!feeder_) return;
  ByteReader feed(find("feed"), fmt::format("checkpoint {}: block 'feed'", source));
  feeder_->counters.next = feed.get<std::uint64_t>();
  feeder_->counters.small = feed.get<std::uint64_t>();
  feeder_->counters.large = feed.get<std::uint64_t>();
  if (!feed.done()) feed.fail("trailing bytes");
  counts_.fed = {feeder_->counters.small, feeder_->counters.large};
}

template <int D>
std::vector<std::pair<std::string, double>> SeparatorRun<D>::summary(const std::filesystem::path& dir) const {
  std::vector<std::pair<std::string, double>> out;
  const NumericTable series = read_numeric_csv(dir / "series.csv");
  const double from = 0.5 * cfg_.run.cycles;
  const int c_cycle = series.column("cycle"), c_fs = series.column("fed_small"), c_fl = series.column("fed_large");
  const int c_hs = series.column("held_small"), c_hl = series.column("held_large");
  if (series.rows.empty() || c_fs < 0) return out;
  const auto* start = &series.rows.back();
  for (const auto& r : series.rows)
    if (r[static_cast<std::size_t>(c_cycle)] >= from) {
      start = &r;
      break;
    }
  const auto& end = series.rows.back();
  auto col = [](const std::vector<double>& r, int c) { return r[static_cast<std::size_t>(c)]; };
  const double fed_small = col(end, c_fs) - col(*start, c_fs), fed_large = col(end, c_fl) - col(*start, c_fl);
  out.emplace_back("initial_small", static_cast<double>(initial_[0]));
  out.emplace_back("initial_large", static_cast<double>(initial_[1]));
  out.emplace_back("steady_from_cycle", col(*start, c_cycle));
  out.emplace_back("holdup_small", col(end, c_hs));
  out.emplace_back("holdup_large", col(end, c_hl));
  if (cfg_.outlets.empty()) return out;
  const NumericTable outlets = read_numeric_csv(dir / "outlets.csv");
  const SeparatorSummary sum = summarise_outlets(outlets.rows, cfg_.outlets.size(), col(*start, c_cycle),
                                                 col(end, c_cycle), fed_small, fed_large);
  for (std::size_t k = 0; k < cfg_.outlets.size(); ++k) {
    out.emplace_back(fmt::format("outlet{}_throughput", k), sum.throughput[k]);
    out.emplace_back(fmt::format("outlet{}_large_share", k), sum.large_share[k]);
    out.emplace_back(fmt::format("outlet{}_recovery_large", k), sum.recovery_of_large[k]);
    out.emplace_back(fmt::format("outlet{}_recovery_small", k), sum.recovery_of_small[k]);
  }
  out.emplace_back("recovery_large", sum.recovery_large);
  out.emplace_back("recovery_small", sum.recovery_small);
  return out;
}

template class SeparatorRun<2>;
template class SeparatorRun<3>;

}  // namespace granseg
