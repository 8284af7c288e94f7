#include "engine/integrator.hpp"

#include <fmt/format.h>
#include <omp.h>

#include <string>
#include <type_traits>

#include "core/errors.hpp"
#include "engine/parallel.hpp"

namespace granseg {

template <int D>
void Integrator<D>::prepare(std::size_t grains, std::size_t threads) {
  // Sized here; each thread blanks its own entries in its part (begin).
  fast_.resize(threads);
  tally_.resize(threads);
  if (!box_.openings.empty()) exit_of_.assign(grains, -1);
}

template <int D>
void Integrator<D>::begin(std::size_t t, std::size_t team) {
  fast_[t].grains.clear();
  if (t != 0) return;
  for (std::size_t u = team; u < tally_.size(); ++u) {
    tally_[u] = DriftTally{};
    fast_[u].grains.clear();
  }
}

template <int D>
void Integrator<D>::kick_and_drift(State<D>& s, const DriftRefs<D>& refs, double zb_next) {
  const std::int64_t n = static_cast<std::int64_t>(s.size());
  with_min_image(box_, [&](const auto sep) {
    const auto drift_in = drift(s, refs, zb_next, sep);
    on_threads([&] {
      const auto d = drift_in;  // thread-private: no use goes through the closure
      const auto t = static_cast<std::size_t>(omp_get_thread_num());
      begin(t, static_cast<std::size_t>(omp_get_num_threads()));
      DriftTally tally;
      std::vector<std::uint32_t>& fast = fast_[t].grains;
      // Whole blocks of rows per thread, in ascending order (each thread's share as the
      // static schedule gives it).
      constexpr std::int64_t kDriftRows = std::remove_cvref_t<decltype(d)>::kRows;
      const std::int64_t blocks = (n + kDriftRows - 1) / kDriftRows;
#pragma omp for schedule(static)
      for (std::int64_t k = 0; k < blocks; ++k) {
        const auto lo = static_cast<std::uint32_t>(k * kDriftRows);
        d.template rows<false>(lo, static_cast<std::uint32_t>(std::min(n, (k + 1) * kDriftRows)), tally, fast);
      }
      tally_[t] = tally;
    });
  });
}

template <int D>
DriftTally Integrator<D>::combined() const {
  DriftTally all;
  for (const auto& t : tally_) all.add(t);
  return all;
}

template <int D>
std::size_t Integrator<D>::fast_count() const {
  std::size_t n = 0;
  for (const auto& f : fast_) n += f.grains.size();
  return n;
}

template <int D>
bool Integrator<D>::finish(State<D>& s, const DriftTally& all, bool bounds_finite) {
  if (all.first_bad < static_cast<std::int64_t>(s.size()) || !bounds_finite) report_bad_state(s);
  if (!all.any_exit) return false;
  std::vector<char> gone(s.size(), 0);
  for (std::size_t i = 0; i < s.size(); ++i)
    if (exit_of_[i] >= 0) {
      gone[i] = 1;
      exits_.push_back({exit_of_[i], s.species[i], s.id[i]});
    }
  s.remove_if(gone);
  return true;
}

template <int D>
void Integrator<D>::report_bad_state(const State<D>& s) const {
  const double ztop = box_.hi[D - 1];
  const double zfloor = box_.lo[D - 1];
  for (std::size_t i = 0; i < s.size(); ++i) {
    const double z = s.pos[i][D - 1];
    std::string why;
    if (!finite(s.pos[i]) || !finite(s.vel[i]) || !finite(s.spin[i]))
      why = "position, velocity or spin is not finite (dt too large for the contact stiffness?)";
    else if (z >= ztop)
      why = fmt::format("reached the container top z = {} (raise system.height)", ztop);
    else if (z < zfloor)
      why = fmt::format("fell through the base to z = {:.4g}", z);
    else
      continue;
    throw InstabilityError(fmt::format("grain id {} at step {} (time {:.6g}): {}", s.id[i], s.step + 1,
                                       static_cast<double>(s.step + 1) * dt_, why));
  }
  throw InstabilityError(fmt::format("step {}: a grain moved by a non-finite distance", s.step + 1));
}

template class Integrator<2>;
template class Integrator<3>;

}  // namespace granseg
