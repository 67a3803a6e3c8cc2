#pragma once
// The pair traversal, written once for any contact law (HOOMD-blue's PotentialPair
// shape): a law provides `kernel<Update>(...)` on plain doubles, branch-free, so a loop
// over a batch of contacts vectorises and gives the same bits as one at a time.
//
// Determinism: owners are processed in blocks, each thread one contiguous range of
// them; each block gathers its touching pairs into a structure-of-arrays batch, runs the
// law over it and sums each owner's forces in list order. The reaction on a partner in
// the thread's own range is summed on the fly (the owners come in order); a partner in a
// later thread's range gets a record in the slot it will read, and a second pass sums
// those in the reverse list's fixed order. No atomic sums: the result is the same bits
// for a given thread count (and agrees with other thread counts to round-off).
//
// A grain's force is complete once its own range is done, unless an earlier range reaches
// it (then after that range's records are in). A caller's per-grain completion (the
// integrator's half kick) runs as soon as that holds, in the same parallel region: a
// thread waits only for the earlier ranges' records, and only where it needs them.
#include <algorithm>
#include <atomic>
#include <cstdint>
#include <memory>
#include <omp.h>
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
/// Per-pair result for the partner's gather: force on the owner and n x F_t.
struct PairRecord {
  double f[3];
  double tor[3];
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
  void wait(int t, std::int64_t e) const {
    while (flags_[t].v.load(std::memory_order_acquire) != e) {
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
  std::vector<PairRecord> rec;        ///< cross-range pairs, in reverse-list order: the partner reads it in sequence
  /// The partners' sums within a thread's range, accumulated as the owners go (and
  /// cleared when read), and each touching pair's result in active order (for_each_contact).
  std::vector<PairRecord> partner_sum;
  std::vector<PairRecord> pair_result;
  bool keep_pair_results = true;       ///< write pair_result (only the sampler reads it)
  bool pair_results_valid = false;     ///< the last evaluation wrote it
  std::vector<std::uint8_t> touch;    ///< pair k touched at the last evaluation (forward order)
  std::vector<std::uint8_t> touch_rev;  ///< the same, in reverse-list order
  std::vector<ContactBatch> batch;    ///< one per thread
  std::vector<std::uint32_t> cross_end;  ///< per thread: one past the last partner given a record
  std::int64_t list_build = -1;       ///< the neighbour-list build `touch` belongs to
  /// Per thread: one past the furthest partner any earlier range lists (fixed per filter
  /// and thread count): grains from there on need no records.
  std::vector<std::uint32_t> reach;
  std::int64_t reach_filter = -1;
  int reach_parts = 0;
  RangeDoneFlags done;
  std::int64_t evaluations = 0;
  std::vector<ForceStats> thread_stats;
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

namespace detail {

/// Per thread t of nparts: one past the furthest partner listed by any owner before t's
/// range (at least the range's begin).
inline void compute_reach(const NeighborList::Active& act, const GrainSplit& split, int nparts,
                          std::vector<std::uint32_t>& reach) {
  reach.assign(static_cast<std::size_t>(nparts), 0);
  std::uint32_t far = 0;
  for (int t = 1; t < nparts; ++t) {
    const GrainRange r = split.part(t - 1, nparts);
    for (auto k = act.offset[r.begin]; k < act.offset[r.end]; ++k) far = std::max(far, act.partner[k] + 1);
    reach[static_cast<std::size_t>(t)] = far;
  }
}

}  // namespace detail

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
  if (s.list_build != act.filters || s.touch.size() != np) {
    // A new active list: a pair "was touching" exactly when it carries history.
    s.touch.resize(np);
    for (std::size_t a = 0; a < np; ++a) {
      const double* h = hist + 3 * lp[a];
      s.touch[a] = h[0] != 0.0 || h[1] != 0.0 || h[2] != 0.0;
    }
    s.list_build = act.filters;
  }
  // Each thread walks a contiguous range of owners in order, so the contributions to a
  // partner inside its own range arrive in a fixed order and are summed on the fly. Only
  // pairs whose partner lies in a later thread's range leave a record, summed by the
  // partner afterwards in the reverse list's order. One thread: no records at all.
  const int threads = omp_get_max_threads();
  const bool serial = threads == 1;
  s.partner_sum.resize(p.size());  // zero between evaluations: each grain clears its own
  const bool keep = s.keep_pair_results;
  if (keep) s.pair_result.resize(np);
  s.pair_results_valid = keep;
  if (!serial) {
    s.rec.resize(np);
    s.touch_rev.resize(np);
  }
  if (!packed) size_packing(p, s);
  s.batch.resize(static_cast<std::size_t>(threads));
  s.cross_end.resize(s.batch.size());
  s.thread_stats.assign(s.batch.size(), ForceStats{});
  s.done.resize(s.batch.size());
  const std::int64_t epoch = ++s.evaluations;
  // Thread ranges: whole batches of owners split by expected work (sim/thread_ranges.hpp).
  const GrainSplit split = grain_split(act.work, n);
  if (s.reach_filter != act.filters || s.reach_parts != threads || s.reach.size() != s.batch.size()) {
    detail::compute_reach(act, split, threads, s.reach);
    s.reach_filter = act.filters;
    s.reach_parts = threads;
  }
  PackedPosition* pos = s.pos.data();
  PackedMotion* mot = s.mot.data();
  const double* mass = p.mass.data();
  const std::uint8_t* part = p.part.data();
  const std::uint32_t* off = act.offset.data();
  const std::uint32_t* jl = act.partner.data();
  const std::uint32_t* aown = act.owner.data();
  const std::uint32_t* rpos = act.rev_pos.data();
  PairRecord* rec = s.rec.data();
  PairRecord* psum = s.partner_sum.data();
  PairRecord* pres = s.pair_result.data();
  std::uint8_t* touch = s.touch.data();
  std::uint8_t* touch_rev = s.touch_rev.data();
  double* fx = p.fx.data();
  double* fy = p.fy.data();
  double* fz = p.fz.data();
  double* tx = p.tx.data();
  double* ty = p.ty.data();
  double* tz = p.tz.data();
  const std::uint32_t* roff = act.rev_offset.data();
  const std::uint32_t* rown = act.rev_owner.data();

  // One parallel region. Each thread works on its own contiguous range of grains
  // throughout, the range the integrator gives it too; the partner records it writes
  // then mostly stay in its own range, so the cores do not fight over cache lines.
#pragma omp parallel num_threads(threads)
  {
    const int part_id = omp_get_thread_num();
    const int nparts = omp_get_num_threads();
    const GrainRange own = split.part(part_id, nparts);
    if (!packed) {
      pack_grains(p, own, s);
#pragma omp barrier
    }
    ContactBatch& B = s.batch[static_cast<std::size_t>(part_id)];
    ForceStats st;
    std::int64_t free_contacts = 0;
    const std::int64_t blk_end = split.first_batch(part_id + 1, nparts);
    // Partners at or beyond this index belong to a later thread's range.
    const auto range_end = static_cast<std::uint32_t>(std::min(n, blk_end * owners_per_batch));
    std::uint32_t cross_end = 0;  // one past the last partner given a record
    // The partners beyond the range (as far as the last evaluation reached) were just
    // packed by the next thread, in its core's cache: a few batches before the border
    // their records are requested, so that they arrive while this thread still works.
    const std::uint32_t reach_before = std::min(s.cross_end[static_cast<std::size_t>(part_id)],
                                                static_cast<std::uint32_t>(n));
    const std::int64_t prefetch_at = blk_end - border_prefetch_batches;
    for (std::int64_t blk = split.first_batch(part_id, nparts); blk < blk_end; ++blk) {
      const std::int64_t i0 = blk * owners_per_batch;
      const std::int64_t i1 = std::min(n, i0 + owners_per_batch);
      if (blk == prefetch_at)
        for (std::uint32_t j = range_end; j < reach_before; ++j) {
          __builtin_prefetch(pos + j);
          __builtin_prefetch(mot + j);
        }
      B.reserve(off[i1] - off[i0] + 8);
      // 1. Distance test (sim/distance_test.hpp).
      DistanceTestIo io{pos, aown, jl, lp, rpos, range_end, touch, touch_rev, hist,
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
        free_contacts += !wall_i & !wall_j;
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
      // 4. History back, records for the partners, and each owner's own sum in list order.
      std::int64_t cur = i0;
      double sfx = 0, sfy = 0, sfz = 0, stx = 0, sty = 0, stz = 0;
      auto flush = [&](std::int64_t i) {
        const double ri = pos[i].r;
        fx[i] = sfx, fy[i] = sfy, fz[i] = sfz;
        tx[i] = -ri * stx, ty[i] = -ri * sty, tz[i] = -ri * stz;
        sfx = sfy = sfz = stx = sty = stz = 0;
        // Every pair where i is the partner has an owner below i: within this thread's
        // range their sum is complete now.
        PairRecord& q = psum[i];
        fx[i] -= q.f[0], fy[i] -= q.f[1], fz[i] -= q.f[2];
        tx[i] -= ri * q.tor[0], ty[i] -= ri * q.tor[1], tz[i] -= ri * q.tor[2];
        q = PairRecord{};
        // LAMMPS fix gravity: after the pair forces (records from an earlier thread's
        // range, pass 5, come after it: the same force to round-off).
        if (part[i] == 0) fz[i] -= mass[i] * gravity;
      };
      for (std::size_t b = 0; b < nb; ++b) {
        const auto k = B.pair[b];
        const std::int64_t i = B.owner[b];
        while (cur < i) flush(cur++);
        double* h = hist + 3 * lp[k];
        h[0] = B.h0[b], h[1] = B.h1[b], h[2] = B.h2[b];
        const PairRecord res{{B.fx[b], B.fy[b], B.fz[b]}, {B.tx[b], B.ty[b], B.tz[b]}};
        if (keep) pres[k] = res;
        if (jl[k] < range_end) {
          PairRecord& q = psum[jl[k]];
          q.f[0] += res.f[0], q.f[1] += res.f[1], q.f[2] += res.f[2];
          q.tor[0] += res.tor[0], q.tor[1] += res.tor[1], q.tor[2] += res.tor[2];
        } else {
          rec[rpos[k]] = res;
          cross_end = std::max(cross_end, jl[k] + 1);
        }
        sfx += B.fx[b], sfy += B.fy[b], sfz += B.fz[b];
        stx += B.tx[b], sty += B.ty[b], stz += B.tz[b];
        st.max_overlap = std::max(st.max_overlap, B.overlap[b]);
        st.sliding += B.capped[b] != 0.0;
      }
      while (cur < i1) flush(cur++);
      st.contacts += static_cast<std::int64_t>(nb);
    }
    st.free_contacts = free_contacts;
    s.thread_stats[static_cast<std::size_t>(part_id)] = st;
    s.cross_end[static_cast<std::size_t>(part_id)] = cross_end;
    // This range's records for later ranges are written.
    if (!serial) s.done.publish(part_id, epoch);

    // Grains no earlier range reaches are final now; the others after step 5.
    const auto border = std::clamp<std::int64_t>(s.reach[static_cast<std::size_t>(part_id)], own.begin, own.end);
    complete(GrainRange{border, own.end});
    if (border > own.begin) {
      // 5. Each grain adds the records of the pairs where it is the partner and the owner
      // is in an earlier thread's range, in the reverse list's order: a prefix of its
      // reverse list, since that is sorted by owner. (None with one thread.)
      std::uint32_t reached = 0;  // one past the last partner an earlier range gave a record
      for (int t = 0; t < part_id; ++t) {
        s.done.wait(t, epoch);
        reached = std::max(reached, s.cross_end[static_cast<std::size_t>(t)]);
      }
      const auto j0 = static_cast<std::uint32_t>(own.begin);
      const auto j1 = std::min(static_cast<std::uint32_t>(own.end), reached);
      for (std::uint32_t j = j0; j < j1; ++j) {
        double sfx = 0, sfy = 0, sfz = 0, stx = 0, sty = 0, stz = 0;
        for (auto q = roff[j]; q < roff[j + 1] && rown[q] < j0; ++q) {
          if (!touch_rev[q]) continue;
          const PairRecord& r = rec[q];
          sfx += r.f[0], sfy += r.f[1], sfz += r.f[2];
          stx += r.tor[0], sty += r.tor[1], stz += r.tor[2];
        }
        const double rj = pos[j].r;
        fx[j] -= sfx, fy[j] -= sfy, fz[j] -= sfz;
        tx[j] -= rj * stx, ty[j] -= rj * sty, tz[j] -= rj * stz;
      }
      complete(GrainRange{own.begin, border});
    }
  }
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
