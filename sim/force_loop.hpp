#pragma once
// The pair traversal, written once for any contact law (HOOMD-blue's PotentialPair
// shape): a law provides `kernel<Update>(...)` on plain doubles, branch-free, so a loop
// over a batch of contacts vectorises and gives the same bits as one at a time.
//
// Determinism: owners are processed in blocks, each thread one contiguous range of
// them; each block gathers its touching pairs into a structure-of-arrays batch, runs the
// law over it and sums each owner's forces in list order. A grain's partner side (the
// reactions of the pairs where it is the partner) is summed in owner order, which is the
// reverse list's order: on the fly as the owners go where they all lie in the grain's own
// range, else from records the owners leave in the reverse list's slots (zero where a
// pair does not touch), once the earlier ranges are done. Both give the same sum, term by
// term. No atomic sums, and no sum depends on where the thread ranges lie: the result is
// the same bits for any split and any thread count, so the ranges are free to follow the
// threads' speeds (thread_ranges.hpp: RangeBalance).
//
// A grain's force is final once its own range is done, unless an earlier range lists it
// as a partner (then once that range is done too). A caller's per-grain completion (the
// integrator's half kick) runs as soon as that holds, in the same parallel region: a
// thread waits only for the earlier ranges, and only for the grains they reach.
#include <algorithm>
#include <atomic>
#include <cstdint>
#include <memory>
#include <omp.h>
#include <thread>
#include <vector>

#include "sim/distance_test.hpp"
#include "sim/domain.hpp"
#include "sim/hertz_mindlin.hpp"
#include "sim/neighbor_list.hpp"
#include "sim/particles.hpp"
#include "sim/thread_ranges.hpp"

namespace sfs::sim {

/// What the pair loop reads of a touching pair's grains besides their positions
/// (PackedPosition, all the distance test reads), packed for the same reason.
struct alignas(64) PackedMotion {
  double vx, vy, vz, m;
  double wx, wy, wz;  ///< R w (the contact-velocity term), premultiplied
  double wall;        ///< 1 for a glued wall grain, else 0
};
/// The touching pairs of a block of owners, as structure-of-arrays so that the law runs
/// over them as one vectorised loop.
struct ContactBatch {
  std::vector<double> dx, dy, dz, rsq, dvx, dvy, dvz, wsx, wsy, wsz, ri, rj, meff, h0, h1, h2;
  std::vector<double> fx, fy, fz, tx, ty, tz, overlap, capped;
  std::vector<std::uint32_t> pair, owner;
  void reserve(std::size_t n) {
    if (pair.size() >= n) return;
    for (auto* v : {&dx, &dy, &dz, &rsq, &dvx, &dvy, &dvz, &wsx, &wsy, &wsz, &ri, &rj, &meff, &h0,
                    &h1, &h2, &fx, &fy, &fz, &tx, &ty, &tz, &overlap, &capped})
      v->resize(n);
    pair.resize(n);
    owner.resize(n);
  }
};

struct ForceStats {
  std::int64_t contacts = 0;        ///< touching pairs
  std::int64_t free_contacts = 0;   ///< touching pairs between two free grains
  double max_overlap = 0.0;         ///< largest overlap [d]
  std::int64_t sliding = 0;         ///< contacts at the Coulomb cap
};

/// Per-thread "my owners' records of evaluation e are written" flags, each on its own cache
/// line. A copy starts with fresh flags (they describe a running evaluation, not state).
class RangeDoneFlags {
public:
  RangeDoneFlags() = default;
  RangeDoneFlags(const RangeDoneFlags&) {}
  RangeDoneFlags& operator=(const RangeDoneFlags&) { return *this; }
  void resize(std::size_t n) {
    if (n > n_) flags_ = std::make_unique<Flag[]>(n), n_ = n;
  }
  void publish(int t, std::int64_t e) { flags_[t].v.store(e, std::memory_order_release); }
  /// Spins, then yields: with more threads than free cores the range awaited may need
  /// this thread's core.
  void wait(int t, std::int64_t e) const {
    for (int spins = 0; flags_[t].v.load(std::memory_order_acquire) != e; ++spins) {
      if (spins > 4000) {
        std::this_thread::yield();
        continue;
      }
#if defined(__x86_64__) || defined(__i386__)
      __builtin_ia32_pause();
#endif
    }
  }

private:
  struct alignas(64) Flag {
    std::atomic<std::int64_t> v{0};
  };
  std::unique_ptr<Flag[]> flags_;
  std::size_t n_ = 0;
};

struct ForceScratch {
  std::vector<PackedPosition> pos;
  std::vector<PackedMotion> mot;
  /// Each active pair's result in its reverse-list slot, for a partner an earlier range
  /// reaches: that grain reads its partners' side in sequence once the earlier ranges are
  /// done. Zero where a pair does not touch (cleared with the list and when a pair
  /// separates); where the partner is summed on the fly a slot may hold an older result,
  /// which is rewritten before it is read again.
  std::vector<PairRecord> rec;
  /// The partners' side of a grain that no earlier range reaches, summed as its owners
  /// go (all in the same range, in order) and cleared when read.
  std::vector<PairRecord> partner_sum;
  std::vector<PairRecord> pair_result;  ///< each touching pair's result in active order (for_each_contact)
  bool keep_pair_results = true;       ///< write pair_result (only the sampler reads it)
  bool pair_results_valid = false;     ///< the last evaluation wrote it
  std::vector<std::uint8_t> touch;    ///< pair k touched at the last evaluation (forward order)
  std::vector<ContactBatch> batch;    ///< one per thread
  std::int64_t list_build = -1;       ///< the neighbour-list build `touch` belongs to
  /// One past the furthest partner of the owners before grain i (n + 1 entries, per
  /// list). In a range that starts at b, the grains from reach[b] on have no owner in an
  /// earlier range; the owners of a range that ends at e read no grain from reach[e] on.
  std::vector<std::uint32_t> reach;
  RangeBalance balance;
  RangeDoneFlags done;
  std::int64_t evaluations = 0;
  std::vector<ForceStats> thread_stats;
  std::vector<double> busy;  ///< per thread: seconds worked in the last evaluation
};

/// Packs grains r for the pair loop (s.pos and s.mot sized for p by size_packing).
inline void pack_grains(const Particles& p, GrainRange r, ForceScratch& s) {
  PackedPosition* pos = s.pos.data();
  PackedMotion* mot = s.mot.data();
  for (std::int64_t i = r.begin; i < r.end; ++i) {
    const double rad = p.radius[i];
    pos[i] = {p.x[i], p.y[i], p.z[i], rad};
    mot[i] = {p.vx[i], p.vy[i], p.vz[i], p.mass[i], rad * p.wx[i], rad * p.wy[i], rad * p.wz[i],
              p.part[i] != 0 ? 1.0 : 0.0};
  }
}
inline void size_packing(const Particles& p, ForceScratch& s) {
  s.pos.resize(p.size());
  s.mot.resize(p.size());
}


/// Batches before a thread range's end at which the partners beyond it are prefetched.
inline constexpr std::int64_t border_prefetch_batches = 8;

namespace detail {

template <bool Update, class Law>
void run_law(const Law& law, ContactBatch& B, std::size_t nb, double dt) {
  // The law is copied so that its constants cannot alias the output arrays.
  const Law lw = law;
  double* __restrict dx = B.dx.data();
  double* __restrict dy = B.dy.data();
  double* __restrict dz = B.dz.data();
  double* __restrict rsq = B.rsq.data();
  double* __restrict vx = B.dvx.data();
  double* __restrict vy = B.dvy.data();
  double* __restrict vz = B.dvz.data();
  double* __restrict wx = B.wsx.data();
  double* __restrict wy = B.wsy.data();
  double* __restrict wz = B.wsz.data();
  double* __restrict ri = B.ri.data();
  double* __restrict rj = B.rj.data();
  double* __restrict m = B.meff.data();
  double* __restrict h0 = B.h0.data();
  double* __restrict h1 = B.h1.data();
  double* __restrict h2 = B.h2.data();
  double* __restrict fx = B.fx.data();
  double* __restrict fy = B.fy.data();
  double* __restrict fz = B.fz.data();
  double* __restrict tx = B.tx.data();
  double* __restrict ty = B.ty.data();
  double* __restrict tz = B.tz.data();
  double* __restrict ov = B.overlap.data();
  double* __restrict cap = B.capped.data();
#pragma omp simd
  for (std::size_t b = 0; b < nb; ++b)
    lw.template kernel<Update>(dx[b], dy[b], dz[b], rsq[b], vx[b], vy[b], vz[b], wx[b], wy[b],
                               wz[b], ri[b], rj[b], m[b], dt, h0[b], h1[b], h2[b], fx[b], fy[b],
                               fz[b], tx[b], ty[b], tz[b], ov[b], cap[b]);
}

}  // namespace detail

/// A completion that does nothing (forces only).
struct NoCompletion {
  void operator()(GrainRange) const {}
};

/// Computes contact forces and torques into p.f*, p.t* (overwritten), plus gravity on
/// free grains. Advances tangential history only when update_history is true.
/// packed: s.pos and s.mot already hold the grains' current state (pack_grains).
/// complete(range) is called, on the thread that owns them, for grains whose force is
/// final, each grain exactly once (the integrator's half kick, so that it needs no
/// parallel region and no barrier of its own).
template <class Law, class Completion = NoCompletion>
ForceStats compute_forces(const Law& law, Particles& p, NeighborList& nl, const Domain& dom,
                          double dt, double gravity, bool update_history, ForceScratch& s,
                          bool packed = false, const Completion& complete = {}) {
  const auto n = static_cast<std::int64_t>(p.size());
  const auto& act = nl.active;
  const std::size_t np = act.pair.size();
  double* hist = nl.history.data();
  const std::uint32_t* lp = act.pair.data();
  if (s.list_build != act.filters || s.touch.size() != np || s.reach.size() != p.size() + 1) {
    // A new active list: a pair "was touching" exactly when it carries history, and no
    // record has been written yet. The records are grown with room to spare, never
    // shrunk: a fresh allocation at every filter cost page faults on a virtual machine.
    s.touch.resize(np);
    if (s.rec.size() < np) s.rec.resize(np + np / 4);
    s.reach.resize(p.size() + 1);
    std::uint8_t* touched = s.touch.data();
    PairRecord* records = s.rec.data();
    std::uint32_t* far = s.reach.data();
    const auto pairs = static_cast<std::int64_t>(np);
#pragma omp parallel
    {
#pragma omp for schedule(static) nowait
      for (std::int64_t a = 0; a < pairs; ++a) {
        const double* h = hist + 3 * lp[a];
        touched[a] = h[0] != 0.0 || h[1] != 0.0 || h[2] != 0.0;
        records[a] = PairRecord{};
      }
#pragma omp for schedule(static)
      for (std::int64_t i = 0; i < n; ++i) {
        std::uint32_t m = 0;
        for (auto k = act.offset[i]; k < act.offset[i + 1]; ++k) m = std::max(m, act.partner[k] + 1);
        far[i + 1] = m;
      }
    }
    far[0] = 0;
    for (std::int64_t i = 0; i < n; ++i) far[i + 1] = std::max(far[i + 1], far[i]);
    s.list_build = act.filters;
  }
  const int threads = omp_get_max_threads();
  const bool serial = threads == 1;
  const bool keep = s.keep_pair_results;
  s.partner_sum.resize(p.size());  // zero between evaluations: each grain clears its own
  if (keep) s.pair_result.resize(np);
  s.pair_results_valid = keep;
  if (!packed) size_packing(p, s);
  s.batch.resize(static_cast<std::size_t>(threads));
  s.thread_stats.assign(s.batch.size(), ForceStats{});
  s.busy.assign(s.batch.size(), 0.0);
  s.done.resize(s.batch.size());
  const std::int64_t epoch = ++s.evaluations;
  // Thread ranges: whole batches of owners, by expected work, then by measured speed.
  const GrainSplit split = s.balance.split(act.work, n, threads);
  PackedPosition* pos = s.pos.data();
  PackedMotion* mot = s.mot.data();
  const double* mass = p.mass.data();
  const std::uint8_t* part = p.part.data();
  const std::uint32_t* off = act.offset.data();
  const std::uint32_t* jl = act.partner.data();
  const std::uint32_t* aown = act.owner.data();
  const std::uint32_t* rpos = act.rev_pos.data();
  const std::uint32_t* roff = act.rev_offset.data();
  const std::uint32_t* reach = s.reach.data();
  PairRecord* rec = s.rec.data();
  PairRecord* psum = s.partner_sum.data();
  PairRecord* pres = s.pair_result.data();
  std::uint8_t* touch = s.touch.data();
  double* fx = p.fx.data();
  double* fy = p.fy.data();
  double* fz = p.fz.data();
  double* tx = p.tx.data();
  double* ty = p.ty.data();
  double* tz = p.tz.data();

  // Grain j's partner side q, once all its owners are done, then gravity (LAMMPS fix
  // gravity: after the pair forces).
  const auto add_partner_side = [&](std::int64_t j, const PairRecord& q) {
    const double rj = pos[j].r;
    fx[j] -= q.f[0], fy[j] -= q.f[1], fz[j] -= q.f[2];
    tx[j] -= rj * q.tor[0], ty[j] -= rj * q.tor[1], tz[j] -= rj * q.tor[2];
    if (part[j] == 0) fz[j] -= mass[j] * gravity;
  };
  // The same sum from the records, in the reverse list's order.
  const auto recorded_side = [&](std::int64_t j) {
    PairRecord q{};
    for (auto slot = roff[j]; slot < roff[j + 1]; ++slot) {
      const PairRecord& r = rec[slot];
      q.f[0] += r.f[0], q.f[1] += r.f[1], q.f[2] += r.f[2];
      q.tor[0] += r.tor[0], q.tor[1] += r.tor[1], q.tor[2] += r.tor[2];
    }
    return q;
  };

  // One parallel region. Each thread works on its own contiguous range of grains
  // throughout, the range the integrator gives it too, so the cores share only the
  // grains at the ranges' borders.
#pragma omp parallel num_threads(threads)
  {
    const int part_id = omp_get_thread_num();
    const int nparts = omp_get_num_threads();
    double clock = serial ? 0.0 : omp_get_wtime();
    const GrainRange own = split.part(part_id, nparts);
    if (!packed) {
      pack_grains(p, own, s);
#pragma omp barrier
      if (!serial) clock = omp_get_wtime();
    }
    ContactBatch& B = s.batch[static_cast<std::size_t>(part_id)];
    ForceStats st;
    // Grains of this range from `border` on have no owner in an earlier range: their
    // partner side is summed on the fly. The others' comes from records.
    const auto border = std::clamp<std::int64_t>(reach[own.begin], own.begin, own.end);
    const auto on_the_fly_begin = static_cast<std::uint32_t>(border);
    const auto on_the_fly_end = static_cast<std::uint32_t>(own.end);
    // The partners beyond the range were just packed by the next thread, in its core's
    // cache: a few batches before the end their records are requested, so that they
    // arrive while this thread still works.
    const std::int64_t blk_end = split.first_batch(part_id + 1, nparts);
    const std::int64_t prefetch_at = blk_end - border_prefetch_batches;
    for (std::int64_t blk = split.first_batch(part_id, nparts); blk < blk_end; ++blk) {
      const std::int64_t i0 = blk * owners_per_batch;
      const std::int64_t i1 = std::min(n, i0 + owners_per_batch);
      if (blk == prefetch_at)
        for (std::int64_t j = own.end; j < reach[own.end]; ++j) {
          __builtin_prefetch(pos + j);
          __builtin_prefetch(mot + j);
        }
      B.reserve(off[i1] - off[i0] + 8);
      // 1. Distance test (sim/distance_test.hpp).
      DistanceTestIo io{pos, aown, jl, lp, rpos, touch, hist, rec,
                        B.dx.data(), B.dy.data(), B.dz.data(), B.rsq.data(), B.ri.data(),
                        B.rj.data(), B.pair.data(), B.owner.data()};
      const std::size_t nb = test_distances(io, dom, off[i0], off[i1]);
      // 2. Gather the rest of each contact's inputs.
      for (std::size_t b = 0; b < nb; ++b) {
        const auto k = B.pair[b];
        const auto i = B.owner[b];
        const auto j = jl[k];
        const PackedMotion& mi = mot[i];
        const PackedMotion& mj = mot[j];
        const bool wall_i = mi.wall != 0.0, wall_j = mj.wall != 0.0;
        st.free_contacts += !wall_i & !wall_j;
        B.dvx[b] = mi.vx - mj.vx, B.dvy[b] = mi.vy - mj.vy, B.dvz[b] = mi.vz - mj.vz;
        B.wsx[b] = mi.wx + mj.wx, B.wsy[b] = mi.wy + mj.wy, B.wsz[b] = mi.wz + mj.wz;
        B.meff[b] = Law::effective_mass(mi.m, mj.m, wall_i, wall_j);
        const double* h = hist + 3 * lp[k];
        B.h0[b] = h[0], B.h1[b] = h[1], B.h2[b] = h[2];
      }
      // 3. The law over the batch, vectorised.
      if (update_history)
        detail::run_law<true>(law, B, nb, dt);
      else
        detail::run_law<false>(law, B, nb, dt);
      // 4. History back, records for the partners, and each owner's own sum in list order;
      // a grain's partner side as soon as its owners are done (all below it).
      std::int64_t cur = i0;
      double sfx = 0, sfy = 0, sfz = 0, stx = 0, sty = 0, stz = 0;
      auto flush = [&](std::int64_t i) {
        const double ri = pos[i].r;
        fx[i] = sfx, fy[i] = sfy, fz[i] = sfz;
        tx[i] = -ri * stx, ty[i] = -ri * sty, tz[i] = -ri * stz;
        sfx = sfy = sfz = stx = sty = stz = 0;
        if (i >= border) {
          PairRecord& q = psum[i];
          add_partner_side(i, q);
          q = PairRecord{};
        }
      };
      for (std::size_t b = 0; b < nb; ++b) {
        const auto k = B.pair[b];
        const std::int64_t i = B.owner[b];
        while (cur < i) flush(cur++);
        double* h = hist + 3 * lp[k];
        h[0] = B.h0[b], h[1] = B.h1[b], h[2] = B.h2[b];
        const PairRecord res{{B.fx[b], B.fy[b], B.fz[b]}, {B.tx[b], B.ty[b], B.tz[b]}};
        if (keep) pres[k] = res;
        const auto j = jl[k];
        if (j >= on_the_fly_begin && j < on_the_fly_end) {
          PairRecord& q = psum[j];
          q.f[0] += res.f[0], q.f[1] += res.f[1], q.f[2] += res.f[2];
          q.tor[0] += res.tor[0], q.tor[1] += res.tor[1], q.tor[2] += res.tor[2];
        } else {
          rec[rpos[k]] = res;
        }
        sfx += B.fx[b], sfy += B.fy[b], sfz += B.fz[b];
        stx += B.tx[b], sty += B.ty[b], stz += B.tz[b];
        st.max_overlap = std::max(st.max_overlap, B.overlap[b]);
        st.sliding += B.capped[b] != 0.0;
      }
      while (cur < i1) flush(cur++);
      st.contacts += static_cast<std::int64_t>(nb);
    }
    s.thread_stats[static_cast<std::size_t>(part_id)] = st;
    // This range's records are written.
    if (!serial) s.done.publish(part_id, epoch);

    // Grains no earlier range reaches are final now; the others once those ranges are done.
    complete(GrainRange{border, own.end});
    if (border > own.begin) {
      const double waiting = omp_get_wtime();
      for (int t = 0; t < part_id; ++t) s.done.wait(t, epoch);
      clock += omp_get_wtime() - waiting;  // waiting is not work
      for (std::int64_t j = own.begin; j < border; ++j) add_partner_side(j, recorded_side(j));
      complete(GrainRange{own.begin, border});
    }
    if (!serial) s.busy[static_cast<std::size_t>(part_id)] = omp_get_wtime() - clock;
  }
  s.balance.report(s.busy);
  ForceStats total;
  for (const ForceStats& t : s.thread_stats) {
    total.contacts += t.contacts;
    total.free_contacts += t.free_contacts;
    total.sliding += t.sliding;
    total.max_overlap = std::max(total.max_overlap, t.max_overlap);
  }
  return total;
}

}  // namespace sfs::sim
