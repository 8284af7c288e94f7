// The slab decomposition of app/slab_split.hpp.
//
// Same bits as one process. The engine sums the forces on a grain in the order of its
// partners' indices (then the base), whatever its thread blocks, and the pair forces are
// exactly antisymmetric; so a rank that holds a grain's every partner, ordered as one
// process orders them, computes that grain's force to the same bits. Each rank keeps
// every grain's one-process index as its key and its own arrays sorted by key. The
// spatial sort renumbers the grains cell by cell, cells numbered with x slowest, each
// cell's grains in their old order: at a sort every grain first moves to the rank whose
// columns hold it, each rank orders its own grains by (cell, key), and the rank's first
// new key is the number of grains on the ranks before it. The engine's own sort is off.
//
// Ghosts. A slab is whole cell columns, each at least the largest range plus the skin
// wide, balanced by grain count at the start and at every sort; a rank holds ghost
// copies of the grains in the columns on either side of its slab. Until the grains have moved more than a skin relative to each other (the
// diagonal of the box of every grain's displacement since the last exchange of
// grains, reduced over the ranks at every step) every partner of an owned grain is
// there. Then, inside the step after the drift (Engine's step hook), grains move to the
// rank whose columns hold them and the ghost sets are made again. After every step the
// owners send their ghosts' positions, velocities, spins, forces and torques, so the
// next drift of a ghost is its owner's arithmetic.
#include "app/slab_split.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>

#include "core/errors.hpp"
#include "engine/cell_grid.hpp"

#ifdef GRANSEG_HAVE_MPI
#define OMPI_SKIP_MPICXX 1
#define MPICH_SKIP_MPICXX 1
#include <mpi.h>
#endif

namespace granseg {

#ifdef GRANSEG_HAVE_MPI

MpiScope::MpiScope() {
  int started = 0;
  MPI_Initialized(&started);
  if (!started) {
    int provided = 0;
    MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided);
    owns_ = true;
  }
}

MpiScope::~MpiScope() {
  int done = 0;
  MPI_Finalized(&done);
  if (owns_ && !done) MPI_Finalize();
}

void abort_job(int code) {
  std::fflush(stderr);
  MPI_Abort(MPI_COMM_WORLD, code);
  std::_Exit(code);
}

namespace {

using Clock = std::chrono::steady_clock;

// The width of a cell column at least: the largest range plus the skin (as the lists' grid).
template <int D>
double column_reach(const EngineParams<D>& p) {
  return cutoff_factor(p.law) * p.max_diameter + p.skin;
}

// A whole grain, as it moves between ranks.
template <int D>
struct Record {
  Vec<D> pos, vel, force;
  Spin<D> spin, torque;
  double diameter, inv_mass, inv_inertia;
  std::uint64_t id, key;
  Species species;
};

// What changes in a step: a ghost's update.
template <int D>
struct Motion {
  Vec<D> pos, vel, force;
  Spin<D> spin, torque;
};

template <class T>
int byte_count(std::size_t n) {
  const std::size_t b = n * sizeof(T);
  if (b > static_cast<std::size_t>(std::numeric_limits<int>::max()))
    throw InputError(fmt::format("slab exchange of {} bytes: larger than one MPI message", b));
  return static_cast<int>(b);
}

}  // namespace

template <int D>
struct SlabSplit<D>::Impl {
  EngineParams<D> p;
  int sort_every = 0;
  int rank = 0, size = 1;
  CellGrid<D> grid;
  typename CellGrid<D>::Geometry g;
  std::vector<int> column_owner, slab_start;
  std::vector<int> partners;                          // ranks that hold ghosts of mine or mine of theirs
  std::vector<std::vector<std::uint32_t>> send_idx;   // per partner: my grains it holds as ghosts
  std::vector<std::vector<std::uint32_t>> recv_idx;   // per partner: where its grains sit here
  std::vector<std::uint64_t> key;                     // per local grain
  std::vector<char> owned;                            // per local grain
  std::vector<Vec<D>> ref;                            // positions at the last exchange of grains
  std::unique_ptr<Engine<D>> engine;
  State<D> whole;
  double overlap = 0;
  CommTally tally;

  int column_of(const Vec<D>& r) const { return g.index(0, r[0]); }

  // The ranks that hold ghosts of a grain in column q (not this one), at most two.
  int needers(int q, int (&out)[2]) const {
    const int n = g.n[0];
    int count = 0;
    for (int dq : {-1, 1}) {
      int c = q + dq;
      if (c < 0 || c >= n) {
        if (!g.periodic[0]) continue;
        c = (c + n) % n;
      }
      const int o = column_owner[static_cast<std::size_t>(c)];
      if (o != rank && (count == 0 || out[0] != o)) out[count++] = o;
    }
    return count;
  }

  Record<D> take(const State<D>& s, std::size_t i, std::uint64_t k) const {
    return {s.pos[i], s.vel[i], s.force[i], s.spin[i], s.torque[i], s.diameter[i], s.inv_mass[i],
            s.inv_inertia[i], s.id[i], k, s.species[i]};
  }
  static void put(State<D>& s, const Record<D>& r) {
    s.pos.push_back(r.pos);
    s.vel.push_back(r.vel);
    s.force.push_back(r.force);
    s.spin.push_back(r.spin);
    s.torque.push_back(r.torque);
    s.diameter.push_back(r.diameter);
    s.inv_mass.push_back(r.inv_mass);
    s.inv_inertia.push_back(r.inv_inertia);
    s.species.push_back(r.species);
    s.id.push_back(r.id);
  }

  // The slabs: whole columns, balanced by grain count, one column at least each. The
  // counts are of `pos`, summed over the ranks when `over_ranks` (each passes its own).
  void cut(const std::vector<Vec<D>>& pos, bool over_ranks) {
    const int n = g.n[0];
    std::vector<double> cum(static_cast<std::size_t>(n) + 1, 0.0);
    for (const auto& r : pos) cum[static_cast<std::size_t>(column_of(r)) + 1] += 1;
    if (over_ranks) MPI_Allreduce(MPI_IN_PLACE, cum.data() + 1, n, MPI_DOUBLE, MPI_SUM, MPI_COMM_WORLD);
    for (int c = 0; c < n; ++c) cum[static_cast<std::size_t>(c) + 1] += cum[static_cast<std::size_t>(c)];
    const double total = cum.back();
    slab_start.assign(static_cast<std::size_t>(size) + 1, n);
    slab_start[0] = 0;
    for (int r = 1; r < size; ++r) {
      int c = slab_start[static_cast<std::size_t>(r) - 1] + 1;
      while (c < n - (size - r) && cum[static_cast<std::size_t>(c)] < total * r / size) ++c;
      slab_start[static_cast<std::size_t>(r)] = c;
    }
    column_owner.assign(static_cast<std::size_t>(n), 0);
    for (int r = 0; r < size; ++r)
      for (int c = slab_start[static_cast<std::size_t>(r)]; c < slab_start[static_cast<std::size_t>(r) + 1]; ++c)
        column_owner[static_cast<std::size_t>(c)] = r;
    partners.clear();
    for (int c = slab_start[static_cast<std::size_t>(rank)]; c < slab_start[static_cast<std::size_t>(rank) + 1]; ++c) {
      int o[2];
      const int k = needers(c, o);
      for (int m = 0; m < k; ++m)
        if (std::find(partners.begin(), partners.end(), o[m]) == partners.end()) partners.push_back(o[m]);
    }
    std::sort(partners.begin(), partners.end());
  }

  // Sends each partner its vector of T, receives theirs (counts first).
  template <class T>
  std::vector<std::vector<T>> swap_with_partners(const std::vector<std::vector<T>>& out) {
    const std::size_t m = partners.size();
    std::vector<int> n_out(m), n_in(m);
    std::vector<MPI_Request> req(2 * m);
    for (std::size_t k = 0; k < m; ++k) {
      n_out[k] = static_cast<int>(out[k].size());
      MPI_Irecv(&n_in[k], 1, MPI_INT, partners[k], 7, MPI_COMM_WORLD, &req[k]);
      MPI_Isend(&n_out[k], 1, MPI_INT, partners[k], 7, MPI_COMM_WORLD, &req[m + k]);
    }
    MPI_Waitall(static_cast<int>(2 * m), req.data(), MPI_STATUSES_IGNORE);
    std::vector<std::vector<T>> in(m);
    for (std::size_t k = 0; k < m; ++k) {
      in[k].resize(static_cast<std::size_t>(n_in[k]));
      MPI_Irecv(in[k].data(), byte_count<T>(in[k].size()), MPI_BYTE, partners[k], 8, MPI_COMM_WORLD, &req[k]);
      MPI_Isend(out[k].data(), byte_count<T>(out[k].size()), MPI_BYTE, partners[k], 8, MPI_COMM_WORLD,
                &req[m + k]);
      tally.bytes += static_cast<double>(out[k].size() * sizeof(T) + sizeof(int));
    }
    MPI_Waitall(static_cast<int>(2 * m), req.data(), MPI_STATUSES_IGNORE);
    return in;
  }

  // Grains to the ranks whose columns hold them (any rank: an all-to-all).
  std::vector<Record<D>> migrate(std::vector<Record<D>> mine) {
    std::vector<std::vector<Record<D>>> out(static_cast<std::size_t>(size));
    std::vector<Record<D>> keep;
    for (const auto& r : mine) {
      const int o = column_owner[static_cast<std::size_t>(column_of(r.pos))];
      (o == rank ? keep : out[static_cast<std::size_t>(o)]).push_back(r);
    }
    std::vector<int> n_out(static_cast<std::size_t>(size)), n_in(static_cast<std::size_t>(size));
    for (int r = 0; r < size; ++r) n_out[static_cast<std::size_t>(r)] = byte_count<Record<D>>(out[static_cast<std::size_t>(r)].size());
    MPI_Alltoall(n_out.data(), 1, MPI_INT, n_in.data(), 1, MPI_INT, MPI_COMM_WORLD);
    std::vector<int> d_out(static_cast<std::size_t>(size)), d_in(static_cast<std::size_t>(size));
    std::vector<char> buf_out, buf_in;
    int at_out = 0, at_in = 0;
    for (int r = 0; r < size; ++r) {
      const auto u = static_cast<std::size_t>(r);
      d_out[u] = at_out, at_out += n_out[u];
      d_in[u] = at_in, at_in += n_in[u];
      const auto* bytes = reinterpret_cast<const char*>(out[u].data());
      buf_out.insert(buf_out.end(), bytes, bytes + n_out[u]);
    }
    tally.bytes += static_cast<double>(at_out) + static_cast<double>(size) * sizeof(int);
    buf_in.resize(static_cast<std::size_t>(at_in));
    MPI_Alltoallv(buf_out.data(), n_out.data(), d_out.data(), MPI_BYTE, buf_in.data(), n_in.data(), d_in.data(),
                  MPI_BYTE, MPI_COMM_WORLD);
    const std::size_t got = buf_in.size() / sizeof(Record<D>);
    const std::size_t had = keep.size();
    keep.resize(had + got);
    if (got > 0) std::memcpy(static_cast<void*>(keep.data() + had), buf_in.data(), got * sizeof(Record<D>));
    return keep;
  }

  // New keys at a spatial sort: the one-process cell order, numbered across the ranks.
  void renumber(std::vector<Record<D>>& mine) const {
    std::vector<std::pair<std::uint64_t, std::uint32_t>> order(mine.size());
    for (std::size_t i = 0; i < mine.size(); ++i) {
      std::uint64_t cell = 0;
      for (int a = 0; a < D; ++a) cell = cell * static_cast<std::uint64_t>(g.n[a]) + static_cast<std::uint64_t>(g.index(a, mine[i].pos[a]));
      order[i] = {cell, static_cast<std::uint32_t>(i)};
    }
    std::sort(order.begin(), order.end(), [&](const auto& x, const auto& y) {
      return x.first != y.first ? x.first < y.first : mine[x.second].key < mine[y.second].key;
    });
    std::uint64_t count = mine.size(), first = 0;
    MPI_Exscan(&count, &first, 1, MPI_UINT64_T, MPI_SUM, MPI_COMM_WORLD);
    if (rank == 0) first = 0;
    std::vector<Record<D>> sorted(mine.size());
    for (std::size_t k = 0; k < order.size(); ++k) {
      sorted[k] = mine[order[k].second];
      sorted[k].key = first + k;
    }
    mine.swap(sorted);
  }

  // This rank's state made again from the grains it owns: ghosts from the partners,
  // everything in key order, the send and receive lists, the references of the
  // displacements.
  State<D> assemble(std::vector<Record<D>> mine, const State<D>& clock) {
    std::sort(mine.begin(), mine.end(), [](const auto& x, const auto& y) { return x.key < y.key; });
    std::vector<std::vector<Record<D>>> out(partners.size());
    std::vector<std::vector<std::uint64_t>> out_keys(partners.size());
    for (const auto& r : mine) {
      int o[2];
      const int k = needers(column_of(r.pos), o);
      for (int m = 0; m < k; ++m) {
        const auto at = static_cast<std::size_t>(std::find(partners.begin(), partners.end(), o[m]) - partners.begin());
        out[at].push_back(r);
        out_keys[at].push_back(r.key);
      }
    }
    const auto in = swap_with_partners(out);
    // Every local grain: (key, partner or -1 for mine, place in that partner's message).
    struct Entry { std::uint64_t key; int from; std::uint32_t at; };
    std::vector<Entry> all;
    for (std::size_t i = 0; i < mine.size(); ++i) all.push_back({mine[i].key, -1, static_cast<std::uint32_t>(i)});
    for (std::size_t k = 0; k < in.size(); ++k)
      for (std::size_t i = 0; i < in[k].size(); ++i) all.push_back({in[k][i].key, static_cast<int>(k), static_cast<std::uint32_t>(i)});
    std::sort(all.begin(), all.end(), [](const Entry& x, const Entry& y) { return x.key < y.key; });
    State<D> s;
    s.time = clock.time;
    s.step = clock.step;
    s.next_id = clock.next_id;
    key.clear();
    owned.clear();
    recv_idx.assign(partners.size(), {});
    for (std::size_t k = 0; k < in.size(); ++k) recv_idx[k].resize(in[k].size());
    std::vector<std::uint32_t> local_of_mine(mine.size());
    for (std::size_t l = 0; l < all.size(); ++l) {
      const Entry& e = all[l];
      const Record<D>& r = e.from < 0 ? mine[e.at] : in[static_cast<std::size_t>(e.from)][e.at];
      put(s, r);
      key.push_back(e.key);
      owned.push_back(static_cast<char>(e.from < 0));
      if (e.from < 0) local_of_mine[e.at] = static_cast<std::uint32_t>(l);
      else recv_idx[static_cast<std::size_t>(e.from)][e.at] = static_cast<std::uint32_t>(l);
    }
    send_idx.assign(partners.size(), {});
    for (std::size_t k = 0; k < out.size(); ++k) {
      // Sent in key order, as `mine` is: the local index of each.
      std::size_t i = 0;
      for (const std::uint64_t kk : out_keys[k]) {
        while (mine[i].key != kk) ++i;
        send_idx[k].push_back(local_of_mine[i]);
      }
    }
    ref = s.pos;
    ++tally.migrations;
    return s;
  }

  std::vector<Record<D>> my_records(const State<D>& s) const {
    std::vector<Record<D>> mine;
    for (std::size_t i = 0; i < s.size(); ++i)
      if (owned[i]) mine.push_back(take(s, i, key[i]));
    return mine;
  }

  // The step hook: the displacement bound reduced over the ranks; past the skin, or at a
  // spatial sort, the grains exchanged.
  bool on_step(State<D>& s) {
    const auto t0 = Clock::now();
    const bool sort_due = sort_every > 0 && s.step % sort_every == 0;
    double box[2 * D];
    for (int a = 0; a < D; ++a) box[a] = box[D + a] = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < s.size(); ++i) {
      if (!owned[i]) continue;
      for (int a = 0; a < D; ++a) {
        double d = s.pos[i][a] - ref[i][a];
        if (p.container.periodic(a)) d -= p.container.length(a) * std::nearbyint(d / p.container.length(a));
        box[a] = std::min(box[a], d);
        box[D + a] = std::min(box[D + a], -d);
      }
    }
    MPI_Allreduce(MPI_IN_PLACE, box, 2 * D, MPI_DOUBLE, MPI_MIN, MPI_COMM_WORLD);
    tally.bytes += sizeof(box);
    double diag2 = 0;
    for (int a = 0; a < D; ++a)
      if (box[a] <= -box[D + a]) diag2 += (box[a] + box[D + a]) * (box[a] + box[D + a]);
    bool changed = false;
    if (sort_due || !(diag2 <= p.skin * p.skin)) {
      std::vector<Record<D>> mine = my_records(s);
      if (sort_due) {  // the slabs balanced again for where the grains are now
        std::vector<Vec<D>> pos(mine.size());
        for (std::size_t i = 0; i < mine.size(); ++i) pos[i] = mine[i].pos;
        cut(pos, true);
      }
      mine = migrate(std::move(mine));
      if (sort_due) renumber(mine);
      s = assemble(std::move(mine), s);
      changed = true;
    }
    tally.seconds += std::chrono::duration<double>(Clock::now() - t0).count();
    return changed;
  }

  // After a step: the owners' motion of every ghost.
  void update_ghosts() {
    const auto t0 = Clock::now();
    State<D>& s = engine->state();
    const std::size_t m = partners.size();
    std::vector<std::vector<Motion<D>>> out(m), in(m);
    std::vector<MPI_Request> req(2 * m);
    for (std::size_t k = 0; k < m; ++k) {
      out[k].reserve(send_idx[k].size());
      for (const std::uint32_t i : send_idx[k]) out[k].push_back({s.pos[i], s.vel[i], s.force[i], s.spin[i], s.torque[i]});
      in[k].resize(recv_idx[k].size());
      MPI_Irecv(in[k].data(), byte_count<Motion<D>>(in[k].size()), MPI_BYTE, partners[k], 9, MPI_COMM_WORLD, &req[k]);
      MPI_Isend(out[k].data(), byte_count<Motion<D>>(out[k].size()), MPI_BYTE, partners[k], 9, MPI_COMM_WORLD,
                &req[m + k]);
      tally.bytes += static_cast<double>(out[k].size() * sizeof(Motion<D>));
    }
    MPI_Waitall(static_cast<int>(2 * m), req.data(), MPI_STATUSES_IGNORE);
    for (std::size_t k = 0; k < m; ++k)
      for (std::size_t q = 0; q < in[k].size(); ++q) {
        const std::uint32_t i = recv_idx[k][q];
        const Motion<D>& mo = in[k][q];
        s.pos[i] = mo.pos, s.vel[i] = mo.vel, s.force[i] = mo.force, s.spin[i] = mo.spin, s.torque[i] = mo.torque;
      }
    tally.seconds += std::chrono::duration<double>(Clock::now() - t0).count();
  }

  void steps(std::int64_t k) {
    for (std::int64_t u = 0; u < k; ++u) {
      engine->advance(1);
      update_ghosts();
      ++tally.steps;
    }
    gather();
  }

  // The whole state on rank 0, in key order; the largest overlap reduced there.
  void gather() {
    const State<D>& s = engine->state();
    std::vector<Record<D>> mine = my_records(s);
    const int n = byte_count<Record<D>>(mine.size());
    std::vector<int> counts(static_cast<std::size_t>(size)), displs(static_cast<std::size_t>(size));
    MPI_Gather(&n, 1, MPI_INT, counts.data(), 1, MPI_INT, 0, MPI_COMM_WORLD);
    std::vector<Record<D>> all;
    if (rank == 0) {
      std::size_t total = 0;
      for (int r = 0; r < size; ++r) {
        displs[static_cast<std::size_t>(r)] = static_cast<int>(total);
        total += static_cast<std::size_t>(counts[static_cast<std::size_t>(r)]);
      }
      all.resize(total / sizeof(Record<D>));
    }
    MPI_Gatherv(mine.data(), n, MPI_BYTE, all.data(), counts.data(), displs.data(), MPI_BYTE, 0, MPI_COMM_WORLD);
    double o = engine->last_max_overlap();
    MPI_Reduce(&o, &overlap, 1, MPI_DOUBLE, MPI_MAX, 0, MPI_COMM_WORLD);
    if (rank != 0) return;
    std::sort(all.begin(), all.end(), [](const auto& x, const auto& y) { return x.key < y.key; });
    whole = State<D>{};
    whole.time = s.time;
    whole.step = s.step;
    whole.next_id = s.next_id;
    for (const auto& r : all) put(whole, r);
  }
};

template <int D>
void SlabSplit<D>::check(const EngineParams<D>& p, int ranks) {
  if (!p.container.openings.empty())
    throw InputError(fmt::format("mpirun -np {}: a container with openings (the separator's outlets) runs on one "
                                 "process only; run it without mpirun",
                                 ranks));
  const double len = p.container.hi[0] - p.container.lo[0];
  const double reach = column_reach(p);
  const int n = std::max(1, static_cast<int>(std::floor(std::max(len, reach) / reach)));
  if (ranks > n)
    throw InputError(fmt::format(
        "mpirun -np {}: the box has {} cell columns along x ({:.4g} wide: the largest range plus the skin), and "
        "each rank's slab needs one at least; use at most {} ranks or a longer box",
        ranks, n, len / n, n));
}

template <int D>
SlabSplit<D>::SlabSplit(EngineParams<D> params, const State<D>& whole_state, bool forces_valid)
    : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  MPI_Comm_rank(MPI_COMM_WORLD, &m.rank);
  MPI_Comm_size(MPI_COMM_WORLD, &m.size);
  check(params, m.size);
  m.p = params;
  m.sort_every = params.sort_every;
  params.sort_every = 0;  // the sorts are this class's (see the top of the file)
  double lo[D], hi[D];
  bool per[D];
  for (int a = 0; a < D; ++a) {
    lo[a] = params.container.lo[a];
    hi[a] = params.container.hi[a];
    per[a] = params.container.periodic(a);
  }
  m.grid.configure(lo, hi, per, column_reach(params));
  m.g = m.grid.view().g;
  m.cut(whole_state.pos, false);
  std::vector<Record<D>> mine;
  for (std::size_t i = 0; i < whole_state.size(); ++i)
    if (m.column_owner[static_cast<std::size_t>(m.column_of(whole_state.pos[i]))] == m.rank)
      mine.push_back(m.take(whole_state, i, i));
  State<D> local = m.assemble(std::move(mine), whole_state);
  m.engine = std::make_unique<Engine<D>>(params, std::move(local), forces_valid);
  m.update_ghosts();  // the ghosts' forces, from their owners
  m.engine->set_step_hook([this](State<D>& s) { return impl_->on_step(s); });
  m.gather();
}

template <int D>
SlabSplit<D>::~SlabSplit() = default;

template <int D>
void SlabSplit<D>::advance(std::int64_t steps) {
  MPI_Bcast(&steps, 1, MPI_INT64_T, 0, MPI_COMM_WORLD);
  impl_->steps(steps);
}

template <int D>
void SlabSplit<D>::finish() {
  std::int64_t none = 0;
  MPI_Bcast(&none, 1, MPI_INT64_T, 0, MPI_COMM_WORLD);
}

template <int D>
void SlabSplit<D>::follow() {
  for (;;) {
    std::int64_t steps = 0;
    MPI_Bcast(&steps, 1, MPI_INT64_T, 0, MPI_COMM_WORLD);
    if (steps <= 0) return;
    impl_->steps(steps);
  }
}

template <int D>
CommTally SlabSplit<D>::comm_over_ranks() const {
  const CommTally& t = impl_->tally;
  double sum[2] = {t.bytes, static_cast<double>(t.migrations)};
  MPI_Allreduce(MPI_IN_PLACE, sum, 2, MPI_DOUBLE, MPI_SUM, MPI_COMM_WORLD);
  CommTally out = t;
  out.bytes = sum[0];
  out.migrations = static_cast<std::int64_t>(sum[1]) / impl_->size;
  out.seconds = max_over_ranks(t.seconds);
  return out;
}

template <int D>
double SlabSplit<D>::max_over_ranks(double x) const {
  MPI_Allreduce(MPI_IN_PLACE, &x, 1, MPI_DOUBLE, MPI_MAX, MPI_COMM_WORLD);
  return x;
}

#else  // no MPI in this build

MpiScope::MpiScope() {
  throw InputError("this granseg is built without MPI: one system cannot be spread over ranks");
}
MpiScope::~MpiScope() = default;
void abort_job(int code) { std::_Exit(code); }

template <int D>
struct SlabSplit<D>::Impl {
  std::unique_ptr<Engine<D>> engine;
  State<D> whole;
  double overlap = 0;
  int rank = 0, size = 1;
  std::vector<int> slab_start;
  typename CellGrid<D>::Geometry g;
  CommTally tally;
};
template <int D>
void SlabSplit<D>::check(const EngineParams<D>&, int) {
  throw InputError("this granseg is built without MPI: one system cannot be spread over ranks");
}
template <int D>
SlabSplit<D>::SlabSplit(EngineParams<D>, const State<D>&, bool) {
  throw InputError("this granseg is built without MPI: one system cannot be spread over ranks");
}
template <int D>
SlabSplit<D>::~SlabSplit() = default;
template <int D>
void SlabSplit<D>::advance(std::int64_t) {}
template <int D>
void SlabSplit<D>::finish() {}
template <int D>
void SlabSplit<D>::follow() {}
template <int D>
CommTally SlabSplit<D>::comm_over_ranks() const { return {}; }
template <int D>
double SlabSplit<D>::max_over_ranks(double x) const { return x; }

#endif

template <int D>
const State<D>& SlabSplit<D>::whole() const { return impl_->whole; }
template <int D>
double SlabSplit<D>::max_overlap() const { return impl_->overlap; }
template <int D>
Engine<D>& SlabSplit<D>::local() { return *impl_->engine; }
template <int D>
const Engine<D>& SlabSplit<D>::local() const { return *impl_->engine; }
template <int D>
int SlabSplit<D>::rank() const { return impl_->rank; }
template <int D>
int SlabSplit<D>::ranks() const { return impl_->size; }
template <int D>
int SlabSplit<D>::columns() const { return impl_->g.n[0]; }
template <int D>
double SlabSplit<D>::column_width() const { return 1.0 / impl_->g.inv[0]; }
template <int D>
const std::vector<int>& SlabSplit<D>::slab_starts() const { return impl_->slab_start; }
template <int D>
CommTally SlabSplit<D>::comm() const { return impl_->tally; }
template <int D>
void SlabSplit<D>::reset_comm() { impl_->tally = {}; }

template class SlabSplit<2>;
template class SlabSplit<3>;

}  // namespace granseg
