#include "scenario/scenario.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cmath>
#include <numeric>

#include "core/errors.hpp"
#include "core/random.hpp"
#include "scenario/contact_law.hpp"

namespace granseg {
namespace {

// Lattice sites in the horizontal plane (x in 2D; x, y in 3D), each at least `a` from
// its neighbours and from the side walls.
template <int D>
std::vector<Vec<D>> horizontal_sites(const RunPlan& plan, double a) {
  std::vector<Vec<D>> sites;
  const double W = plan.width;
  if constexpr (D == 2) {
    const int nx = std::max(1, static_cast<int>(std::floor(W / a)));
    for (int k = 0; k < nx; ++k) sites.push_back(Vec<2>{{(k + 0.5) * W / nx, 0.0}});
  } else if (plan.cylinder) {
    const double R = 0.5 * W - 0.5 * a;
    const int n = static_cast<int>(std::floor(R / a));
    for (int i = -n; i <= n; ++i)
      for (int j = -n; j <= n; ++j)
        if (std::hypot(i * a, j * a) <= R) sites.push_back(Vec<3>{{i * a, j * a, 0.0}});
  } else {
    const int nx = std::max(1, static_cast<int>(std::floor(W / a)));
    const int ny = std::max(1, static_cast<int>(std::floor(plan.depth / a)));
    for (int i = 0; i < nx; ++i)
      for (int j = 0; j < ny; ++j) sites.push_back(Vec<3>{{(i + 0.5) * W / nx, (j + 0.5) * plan.depth / ny, 0.0}});
  }
  return sites;
}

// A loose lattice above the base (spacing 1.02 x the largest diameter, filled bottom-up),
// species assigned by a seeded random permutation, sizes and small velocities random.
template <int D>
State<D> generate(const Config& c, const RunPlan& plan, const EngineParams<D>& p) {
  const double a = 1.02 * plan.largest_diameter;
  const auto sites = horizontal_sites<D>(plan, a);
  const std::size_t n = plan.grains;
  const std::size_t rows = (n + sites.size() - 1) / sites.size();
  const double z0 = p.base.top() + 0.5 * p.base.diameter + 0.5 * a + 0.05;
  const double ztop = z0 + static_cast<double>(rows - 1) * a;
  if (ztop + a >= c.system.height)
    throw InputError(fmt::format(
        "config: {} grains do not fit: their starting lattice reaches z = {:.4g}, above "
        "system.height = {} (lower grains.layers or raise system.height)",
        n, ztop + a, c.system.height));
  // Which lattice slots hold large grains: a random permutation from the seed.
  std::vector<std::uint32_t> order(n);
  std::iota(order.begin(), order.end(), 0u);
  std::vector<double> key(n);
  for (std::size_t k = 0; k < n; ++k) key[k] = uniform(c.run.seed, Stream::species, k);
  std::stable_sort(order.begin(), order.end(), [&](auto x, auto y) { return key[x] < key[y]; });
  std::vector<char> large(n, 0);
  for (std::size_t k = 0; k < plan.large; ++k) large[order[k]] = 1;

  State<D> s;
  for (std::size_t k = 0; k < n; ++k) {
    const Uniform4 u = uniform4(c.run.seed, Stream::sizes, k);
    const Species sp = large[k] ? Species::large : Species::small;
    const double nominal = large[k] ? c.grains.large.diameter : c.grains.small.diameter;
    const double d = nominal * (1.0 - c.grains.spread * u.u[0]);
    Vec<D> r = sites[k % sites.size()];
    r[D - 1] = z0 + static_cast<double>(k / sites.size()) * a;
    r[0] += (u.u[1] - 0.5) * (a - d);  // jitter inside the slot
    if constexpr (D == 3) r[1] += (u.u[2] - 0.5) * (a - d);
    s.add(sp, d, r, c.grains.density);
    const Uniform4 v = uniform4(c.run.seed, Stream::velocities, k);
    for (int q = 0; q < D; ++q) s.vel.back()[q] = 0.2 * (v.u[q] - 0.5);
  }
  return s;
}

// An [initial] file's grains must lie in the container and may not overlap by more
// than a quarter of their size.
template <int D>
void check_initial(const EngineParams<D>& p, const State<D>& s, const std::string& file) {
  if (s.size() == 0) throw InputError(fmt::format("{}: no grains", file));
  const auto& box = p.container;
  for (std::size_t i = 0; i < s.size(); ++i) {
    const auto& r = s.pos[i];
    bool inside = r[D - 1] > box.lo[D - 1] && r[D - 1] < box.hi[D - 1];
    for (int a = 0; a < D - 1; ++a)
      if (!box.cylinder && box.kind[a] != Boundary::periodic && (r[a] < box.lo[a] || r[a] > box.hi[a]))
        inside = false;
    if constexpr (D == 3)
      if (box.cylinder && std::hypot(r[0], r[1]) > box.radius) inside = false;
    if (!inside)
      throw InputError(fmt::format("{}: grain {} at ({}) lies outside the container", file, i, fmt::join(r.c, ", ")));
  }
  // Overlaps: a coarse sort along x keeps the pairwise check near-linear.
  std::vector<std::uint32_t> idx(s.size());
  std::iota(idx.begin(), idx.end(), 0u);
  std::sort(idx.begin(), idx.end(), [&](auto x, auto y) { return s.pos[x][0] < s.pos[y][0]; });
  const double dmax = *std::max_element(s.diameter.begin(), s.diameter.end());
  for (std::size_t a = 0; a < idx.size(); ++a)
    for (std::size_t b = a + 1; b < idx.size(); ++b) {
      const auto i = idx[a], j = idx[b];
      if (s.pos[j][0] - s.pos[i][0] > dmax && !box.periodic(0)) break;
      const double sigma = 0.5 * (s.diameter[i] + s.diameter[j]);
      if (norm(box.separation(s.pos[i], s.pos[j])) < 0.75 * sigma)
        throw InputError(fmt::format("{}: grains {} and {} overlap by more than 25% of their size", file, i, j));
    }
}

// The separator's floor outlets are holes in the base: the base grains over them go.
BaseProfile without_floor_outlets(BaseProfile base, const Config& c) {
  for (const auto& o : c.outlets) {
    if (o.wall != OutletWall::floor) continue;
    BaseProfile kept = base;
    kept.s.clear();
    kept.z.clear();
    for (std::size_t k = 0; k < base.size(); ++k)
      if (base.s[k] < o.lo || base.s[k] > o.hi) {
        kept.s.push_back(base.s[k]);
        kept.z.push_back(base.z[k]);
      }
    base = std::move(kept);
  }
  return base;
}

}  // namespace

template <int D>
EngineParams<D> make_engine_params(const Config& c, const RunPlan& plan) {
  EngineParams<D> p;
  p.law = make_law(c.contact);
  p.damping = {c.contact.gamma_n, c.contact.gamma_s, c.contact.mu, c.contact.transverse};
  p.g = c.gravity.g;
  p.dt = c.run.dt;
  p.skin = c.run.skin;
  p.settle_drag = c.run.settle_drag;
  p.max_diameter = plan.largest_diameter;
  p.base = without_floor_outlets(make_base(c, plan), c);
  auto& box = p.container;
  const double W = c.system.width;
  if (plan.cylinder) {
    box.cylinder = true;
    box.radius = 0.5 * W;
    for (int a = 0; a < 2; ++a) {
      box.lo[a] = -0.5 * W;
      box.hi[a] = 0.5 * W;
      box.kind[a] = Boundary::open;
    }
  } else {
    box.lo[0] = 0;
    box.hi[0] = W;
    box.kind[0] = plan.periodic_sides ? Boundary::periodic : Boundary::walls;
    if constexpr (D == 3) {
      box.lo[1] = 0;
      box.hi[1] = c.system.depth;
      box.kind[1] = Boundary::periodic;
    }
    if (plan.periodic_sides) p.base_period = W;
  }
  p.mapping = plan.cylinder ? BaseMapping::radial : BaseMapping::planar;  // the grooves follow the geometry
  // The separator's outlets: openings in a side wall, or a hole in the base.
  for (const auto& o : c.outlets) {
    const int where = o.wall == OutletWall::left ? 0 : o.wall == OutletWall::right ? 1 : 2;
    box.openings.push_back({where, o.lo, o.hi});
  }
  box.lo[D - 1] = RunPlan::kFloorZ;
  box.hi[D - 1] = c.system.height;
  box.kind[D - 1] = Boundary::open;
  return p;
}

template <int D>
State<D> make_initial_state(const Config& c, const RunPlan& plan, const EngineParams<D>& p,
                            std::optional<State<D>> from_file) {
  State<D> s;
  if (from_file) {
    s = std::move(*from_file);
    check_initial<D>(p, s, c.initial.file);
  } else {
    s = generate<D>(c, plan, p);
  }
  s.step = -plan.settle_steps;
  s.time = static_cast<double>(s.step) * c.run.dt;
  return s;
}

template EngineParams<2> make_engine_params<2>(const Config&, const RunPlan&);
template EngineParams<3> make_engine_params<3>(const Config&, const RunPlan&);
template State<2> make_initial_state<2>(const Config&, const RunPlan&, const EngineParams<2>&, std::optional<State<2>>);
template State<3> make_initial_state<3>(const Config&, const RunPlan&, const EngineParams<3>&, std::optional<State<3>>);

}  // namespace granseg
