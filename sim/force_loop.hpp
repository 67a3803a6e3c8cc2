#pragma once
// The pair traversal, written once for any contact law (HOOMD-blue's PotentialPair
// shape): a law (the ContactLaw concept, sim/contact.hpp) provides `kernel<Update>(...)` on
// small structs of doubles, branch-free, so a loop over a batch of contacts vectorises and
// gives the same bits as one at a time.
//
// One evaluation, in named steps (evaluate_forces): refresh_list_cache (after a new active
// list), then each thread over its range of owners, block by block (run_range): the distance
// test (distance_test.hpp), gather_motion, run_law, scatter_batch; then, once the earlier
// ranges are done, the partner side of the grains they reach (finish_reached_grains), each
// part of the range handed to the completion as soon as it is final.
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
#include <bit>
#include <cstdint>
#include <memory>
#include <omp.h>
#include <thread>
#include <vector>

#include "sim/cache_aligned.hpp"
#include "sim/distance_test.hpp"
#include "sim/domain.hpp"
#include "sim/contact.hpp"
#include "sim/neighbor_list.hpp"
#include "sim/particles.hpp"
#include "sim/simd_transpose.hpp"
#include "sim/thread_ranges.hpp"

namespace sfs::sim {

/// What the pair loop reads of a touching pair's grains besides their positions
/// (PackedPosition, all the distance test reads), packed for the same reason. The mass
/// carries the wall flag in its sign, and stands twice, so that the vector gather builds
/// a pair's record [v_i - v_j, m_i, w_i + w_j, m_j] from the two grains' records with
/// masked operations only (gather_motion).
struct alignas(64) PackedMotion {
  double vx, vy, vz;
  double m;           ///< the mass, negative for a glued wall grain
  double wx, wy, wz;  ///< R w (the contact-velocity term), premultiplied
  double m_again;     ///< m again, for lane 7 of the vector gather's pair record
};
/// PackedMotion's m: a grain's mass, with the wall flag as its sign bit (so that a wall
/// grain of zero mass, -0, keeps it), and the two read back from it.
[[nodiscard]] inline double signed_mass(double mass, bool wall) { return wall ? -mass : mass; }
/// The sign bit as an integer test: std::signbit kept GCC from vectorising the m_eff loop.
[[nodiscard]] inline bool wall_of_signed_mass(double m) { return std::bit_cast<std::int64_t>(m) < 0; }
[[nodiscard]] inline double mass_of_signed_mass(double m) { return wall_of_signed_mass(m) ? -m : m; }
/// The touching pairs of a block of owners, as structure-of-arrays so that the law runs
/// over them as one vectorised loop.
struct ContactBatch {
  /// mi, mj: the two grains' signed masses (signed_mass), read by gather_motion's m_eff pass.
  /// Cache-line aligned, so that the vectorised passes' loads and stores do not split lines.
  CacheAlignedVector<double> dx, dy, dz, rsq, dvx, dvy, dvz, wsx, wsy, wsz, ri, rj, mi, mj, meff, h0, h1, h2;
  CacheAlignedVector<double> fx, fy, fz, tx, ty, tz;
  CacheAlignedVector<std::uint32_t> pair, owner, partner;
  void reserve(std::size_t n) {
    if (pair.size() >= n) return;
    for (auto* v : {&dx, &dy, &dz, &rsq, &dvx, &dvy, &dvz, &wsx, &wsy, &wsz, &ri, &rj, &mi, &mj, &meff,
                    &h0, &h1, &h2, &fx, &fy, &fz, &tx, &ty, &tz})
      v->resize(n);
    for (auto* v : {&pair, &owner, &partner}) v->resize(n);
  }
};

struct ForceStats {
  std::int64_t contacts = 0;        ///< touching pairs
  std::int64_t free_contacts = 0;   ///< touching pairs between two free grains
  double max_overlap = 0.0;         ///< largest overlap [d]
  std::int64_t sliding = 0;         ///< contacts at the Coulomb cap
  /// Adds another part's statistics (counts summed, the largest overlap kept: exact in any
  /// order, so the threads' parts give the same totals on any thread count).
  ForceStats& operator+=(const ForceStats& o) {
    contacts += o.contacts;
    free_contacts += o.free_contacts;
    sliding += o.sliding;
    max_overlap = std::max(max_overlap, o.max_overlap);
    return *this;
  }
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
      if (spins > spins_before_yield) {
        std::this_thread::yield();
        continue;
      }
#if defined(__x86_64__) || defined(__i386__)
      __builtin_ia32_pause();
#endif
    }
  }

private:
  /// Pause instructions before yielding: a few microseconds, longer than the usual wait
  /// for a neighbouring range (its border grains), far shorter than a scheduler slice.
  static constexpr int spins_before_yield = 4000;
  struct alignas(64) Flag {
    std::atomic<std::int64_t> v{0};
  };
  std::unique_ptr<Flag[]> flags_;
  std::size_t n_ = 0;
};

/// A grain's partner side summed on the fly: a PairRecord on a cache line of its own. The
/// scatter reads and writes one per touching pair, and a bare 48-byte record straddles two
/// lines every other grain (one line each: about 1 % faster, bench/README.md).
struct alignas(64) PartnerSum {
  PairRecord r;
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
  std::vector<PartnerSum> partner_sum;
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

/// Packs grain i for the pair loop.
inline void pack_grain(const Particles& p, std::int64_t i, PackedPosition* pos, PackedMotion* mot) {
  const double rad = p.radius[i];
  const double m = signed_mass(p.mass[i], p.part[i] != 0);
  pos[i] = {p.x[i], p.y[i], p.z[i], rad};
  mot[i] = {p.vx[i], p.vy[i], p.vz[i], m, rad * p.wx[i], rad * p.wy[i], rad * p.wz[i], m};
}

#ifdef SFS_AVX512_KERNELS
/// Packs grains i..i+7 from their state as columns (x, v, w: one lane per grain), the
/// rest read from p: pack_grain's copies and products, eight at a time (the records
/// built by transposes).
/// Inlined: as a call, its nine vector arguments went through memory (the call was 4.7 % of
/// a one-thread profile).
[[gnu::always_inline]] inline void pack_eight(const Particles& p, std::int64_t i, __m512d x, __m512d y,
                                              __m512d z, __m512d vx, __m512d vy, __m512d vz, __m512d wx,
                                              __m512d wy, __m512d wz, PackedPosition* pos, PackedMotion* mot) {
  const __m512d rad = _mm512_loadu_pd(&p.radius[i]);
  const __m128i part = _mm_maskz_loadu_epi8(0xFF, &p.part[i]);
  const auto wall = static_cast<__mmask8>(_mm_test_epi8_mask(part, part));
  const __m512d mass = _mm512_loadu_pd(&p.mass[i]);
  const __m512d m = _mm512_mask_xor_pd(mass, wall, mass, _mm512_set1_pd(-0.0));  // signed_mass
  __m512d q[4] = {x, y, z, rad};
  simd::transpose_blocks4(q);  // q[g]: grain g's record | grain g + 4's
  // Two adjacent records per store: [g | g + 1] from the low halves of q[g], q[g + 1], and
  // [g + 4 | g + 5] from their high halves.
  const __m512i low = _mm512_setr_epi64(0, 1, 2, 3, 8, 9, 10, 11), high = _mm512_setr_epi64(4, 5, 6, 7, 12, 13, 14, 15);
  for (int g = 0; g < 4; g += 2) {
    _mm512_storeu_pd(&pos[i + g].x, _mm512_permutex2var_pd(q[g], low, q[g + 1]));
    _mm512_storeu_pd(&pos[i + g + 4].x, _mm512_permutex2var_pd(q[g], high, q[g + 1]));
  }
  __m512d c[8] = {vx, vy, vz, m, _mm512_mul_pd(rad, wx), _mm512_mul_pd(rad, wy), _mm512_mul_pd(rad, wz), m};
  simd::transpose8x8(c);  // c[g]: grain g's record
  for (int g = 0; g < 8; ++g) _mm512_store_pd(&mot[i + g].vx, c[g]);
}
#endif

/// Packs grains r for the pair loop (s.pos and s.mot sized for p by size_packing).
inline void pack_grains(const Particles& p, GrainRange r, ForceScratch& s) {
  for (std::int64_t i = r.begin; i < r.end; ++i) pack_grain(p, i, s.pos.data(), s.mot.data());
}
inline void size_packing(const Particles& p, ForceScratch& s) {
  s.pos.resize(p.size());
  s.mot.resize(p.size());
}


/// Owners per block of the force loop: the touching pairs of a block's owners are tested,
/// gathered, run through the law and scattered as one batch. Larger blocks cost less per
/// pair (each pass's set-up and vector tail per block; 256 against 64 owners: +5 % on the
/// bench, 512 no more than 256, bench/README.md), while the thread ranges stay whole split
/// units of owners_per_batch, so that they can be balanced finely.
inline constexpr std::int64_t owners_per_block = 256;
/// Owners before a thread range's end at which the partners beyond it are prefetched.
inline constexpr std::int64_t border_prefetch_owners = 512;
/// The pair records grow to the active list's size plus 1/record_spare_divisor of it, so
/// that a slightly longer list after the next filter does not reallocate.
inline constexpr std::size_t record_spare_divisor = 4;

/// A completion that does nothing (forces only).
struct NoCompletion {
  void operator()(GrainRange) const {}
};

namespace detail {

/// The arrays one evaluation reads and writes, named once.
struct ForceViews {
  std::int64_t n;  ///< grains
  // The grains' packed state (pack_grains), masses and wall flags.
  const PackedPosition* pos;
  const PackedMotion* mot;
  const double* mass;
  const double* radius;  ///< the grains' radii: pos[i].r is a copy (a column: the owners' flush vectorises)
  const std::uint8_t* part;
  // The active list (NeighborList::Active), with its history.
  const std::uint32_t* offset;
  const std::uint32_t* partner;
  const std::uint32_t* owner;
  const std::uint32_t* rev_pos;
  const std::uint32_t* rev_offset;
  double* history;
  // The scratch's per-pair and per-grain state (ForceScratch).
  const std::uint32_t* reach;
  std::uint8_t* touch;
  PairRecord* rec;
  PartnerSum* partner_sum;
  PairRecord* pair_result;  ///< null unless the pair results are kept
  // The result.
  double* fx;
  double* fy;
  double* fz;
  double* tx;
  double* ty;
  double* tz;
  double gravity;

  /// Grain j's partner side q, once all its owners are done, then gravity (LAMMPS fix
  /// gravity: after the pair forces).
  void add_partner_side(std::int64_t j, const PairRecord& q) const {
    const double rj = pos[j].r;
    fx[j] -= q.f[0], fy[j] -= q.f[1], fz[j] -= q.f[2];
    tx[j] -= rj * q.tor[0], ty[j] -= rj * q.tor[1], tz[j] -= rj * q.tor[2];
    if (part[j] == 0) fz[j] -= mass[j] * gravity;
  }
  /// The same sum from the records, in the reverse list's order.
  [[nodiscard]] PairRecord recorded_side(std::int64_t j) const {
    PairRecord q{};
    for (auto slot = rev_offset[j]; slot < rev_offset[j + 1]; ++slot) {
      const PairRecord& r = rec[slot];
      q.f[0] += r.f[0], q.f[1] += r.f[1], q.f[2] += r.f[2];
      q.tor[0] += r.tor[0], q.tor[1] += r.tor[1], q.tor[2] += r.tor[2];
    }
    return q;
  }
};

inline ForceViews views_of(Particles& p, NeighborList& nl, ForceScratch& s, double gravity) {
  auto& act = nl.active;
  return {.n = static_cast<std::int64_t>(p.size()),
          .pos = s.pos.data(),
          .mot = s.mot.data(),
          .mass = p.mass.data(),
          .radius = p.radius.data(),
          .part = p.part.data(),
          .offset = act.offset.data(),
          .partner = act.partner.data(),
          .owner = act.owner.data(),
          .rev_pos = act.rev_pos.data(),
          .rev_offset = act.rev_offset.data(),
          .history = act.history.data(),
          .reach = s.reach.data(),
          .touch = s.touch.data(),
          .rec = s.rec.data(),
          .partner_sum = s.partner_sum.data(),
          .pair_result = s.keep_pair_results ? s.pair_result.data() : nullptr,
          .fx = p.fx.data(),
          .fy = p.fy.data(),
          .fz = p.fz.data(),
          .tx = p.tx.data(),
          .ty = p.ty.data(),
          .tz = p.tz.data(),
          .gravity = gravity};
}

/// After a new active list: a pair "was touching" exactly when it carries history, no
/// record has been written yet, and each grain's reach is recomputed. The records are
/// grown with room to spare (record_spare_divisor), never shrunk: a fresh allocation at
/// every filter cost page faults on a virtual machine.
inline void refresh_list_cache(const Particles& p, const NeighborList& nl, ForceScratch& s) {
  const auto& act = nl.active;
  const std::size_t np = act.pair.size();
  if (s.list_build == act.filters && s.touch.size() == np && s.reach.size() == p.size() + 1) return;
  const auto n = static_cast<std::int64_t>(p.size());
  s.touch.resize(np);
  if (s.rec.size() < np) s.rec.resize(np + np / record_spare_divisor);
  s.reach.resize(p.size() + 1);
  const double* hist = act.history.data();
  std::uint8_t* touched = s.touch.data();
  PairRecord* records = s.rec.data();
  std::uint32_t* far = s.reach.data();
  const auto pairs = static_cast<std::int64_t>(np);
#pragma omp parallel
  {
#pragma omp for schedule(static) nowait
    for (std::int64_t a = 0; a < pairs; ++a) {
      const double* h = hist + 3 * a;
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

/// Step 2: the rest of each touching pair's inputs (relative motion and m_eff; the spring
/// came with the distance test), in two passes: the two grains' motion records into columns
/// (eight pairs at a time with AVX-512: a 64-byte load per grain and one transpose, the tail
/// one pair at a time; bench/README.md has the gain), m_eff from the signed masses
/// (vectorised); then the prefetch of the partners' sums for step 4.
template <ContactLaw Law>
void gather_motion(const ForceViews& v, ContactBatch& B, std::size_t nb, ForceStats& st) {
  std::size_t b = 0;
#ifdef SFS_AVX512_KERNELS
  // A pair's record: lanes 0-2 v_i - v_j, 4-6 w_i + w_j, 3 keeps m_i, 7 takes m_j.
  for (; b + 8 <= nb; b += 8) {
    __m512d r[8];
    for (int l = 0; l < 8; ++l) {
      const __m512d mi = _mm512_load_pd(&v.mot[B.owner[b + l]]);
      const __m512d mj = _mm512_load_pd(&v.mot[B.partner[b + l]]);
      const __m512d dv = _mm512_mask_sub_pd(mi, 0x07, mi, mj);
      r[l] = _mm512_mask_mov_pd(_mm512_mask_add_pd(dv, 0x70, mi, mj), 0x80, mj);
    }
    simd::transpose8x8(r);
    _mm512_storeu_pd(&B.dvx[b], r[0]), _mm512_storeu_pd(&B.dvy[b], r[1]), _mm512_storeu_pd(&B.dvz[b], r[2]);
    _mm512_storeu_pd(&B.mi[b], r[3]);
    _mm512_storeu_pd(&B.wsx[b], r[4]), _mm512_storeu_pd(&B.wsy[b], r[5]), _mm512_storeu_pd(&B.wsz[b], r[6]);
    _mm512_storeu_pd(&B.mj[b], r[7]);
  }
#endif
  for (; b < nb; ++b) {
    const PackedMotion& mi = v.mot[B.owner[b]];
    const PackedMotion& mj = v.mot[B.partner[b]];
    B.dvx[b] = mi.vx - mj.vx, B.dvy[b] = mi.vy - mj.vy, B.dvz[b] = mi.vz - mj.vz;
    B.wsx[b] = mi.wx + mj.wx, B.wsy[b] = mi.wy + mj.wy, B.wsz[b] = mi.wz + mj.wz;
    B.mi[b] = mi.m, B.mj[b] = mj.m;
  }
  const double* __restrict msi = B.mi.data();
  const double* __restrict msj = B.mj.data();
  double* __restrict meff = B.meff.data();
  std::int64_t free_pairs = 0;
#pragma omp simd reduction(+ : free_pairs)
  for (std::size_t c = 0; c < nb; ++c) {
    const bool wall_i = wall_of_signed_mass(msi[c]), wall_j = wall_of_signed_mass(msj[c]);
    free_pairs += !wall_i & !wall_j;
    meff[c] = Law::effective_mass(mass_of_signed_mass(msi[c]), mass_of_signed_mass(msj[c]), wall_i, wall_j);
  }
  st.free_contacts += free_pairs;
  for (std::size_t c = 0; c < nb; ++c) {
    // The partner's on-the-fly sum is read and written in step 4 (scatter_batch), where
    // waiting for it cost a third of that step: ask for its line now, while the law runs
    // (without it the linear cell ran 16 % slower, bench/README.md).
    __builtin_prefetch(v.partner_sum + B.partner[c], 1);
  }
}

/// Step 3: the law over the batch, one vectorised loop, with the statistics of its contacts
/// (the largest overlap and the count at the Coulomb cap: exact in any order).
template <bool Update, ContactLaw Law>
void run_law(const Law& law, ContactBatch& B, std::size_t nb, double dt, ForceStats& st) {
  // The law is copied so that its constants cannot alias the output arrays, and the
  // batch's arrays are named by local __restrict pointers: GCC takes no-alias facts from
  // those, not from members of a struct, and without them this loop does not vectorise.
  const Law lw = law;
  const double* __restrict dx = B.dx.data();
  const double* __restrict dy = B.dy.data();
  const double* __restrict dz = B.dz.data();
  const double* __restrict rsq = B.rsq.data();
  const double* __restrict ri = B.ri.data();
  const double* __restrict rj = B.rj.data();
  const double* __restrict dvx = B.dvx.data();
  const double* __restrict dvy = B.dvy.data();
  const double* __restrict dvz = B.dvz.data();
  const double* __restrict wsx = B.wsx.data();
  const double* __restrict wsy = B.wsy.data();
  const double* __restrict wsz = B.wsz.data();
  const double* __restrict meff = B.meff.data();
  double* __restrict h0 = B.h0.data();
  double* __restrict h1 = B.h1.data();
  double* __restrict h2 = B.h2.data();
  double* __restrict fx = B.fx.data();
  double* __restrict fy = B.fy.data();
  double* __restrict fz = B.fz.data();
  double* __restrict tx = B.tx.data();
  double* __restrict ty = B.ty.data();
  double* __restrict tz = B.tz.data();
  double max_overlap = st.max_overlap;
  std::int64_t sliding = 0;
#pragma omp simd reduction(max : max_overlap) reduction(+ : sliding)
  for (std::size_t b = 0; b < nb; ++b) {
    const PairGeometry g{.dx = dx[b], .dy = dy[b], .dz = dz[b], .rsq = rsq[b], .ri = ri[b], .rj = rj[b]};
    const PairMotion m{.dvx = dvx[b], .dvy = dvy[b], .dvz = dvz[b], .wsx = wsx[b], .wsy = wsy[b], .wsz = wsz[b],
                       .meff = meff[b]};
    Spring s{h0[b], h1[b], h2[b]};
    PairForce out;
    lw.template kernel<Update>(g, m, dt, s, out);
    if constexpr (Update) h0[b] = s.x, h1[b] = s.y, h2[b] = s.z;
    fx[b] = out.fx, fy[b] = out.fy, fz[b] = out.fz;
    tx[b] = out.tx, ty[b] = out.ty, tz[b] = out.tz;
    max_overlap = std::max(max_overlap, out.overlap);
    sliding += out.capped != 0.0;
  }
  st.max_overlap = max_overlap;
  st.sliding += sliding;
}

/// The grains of a thread's range whose partner side is summed on the fly, [begin, end):
/// from the first grain no earlier range reaches to the range's end. The range's other
/// grains, and all grains outside it, get their partner side from records.
struct OnTheFly {
  std::uint32_t begin, end;
  [[nodiscard]] bool holds(std::uint32_t j) const { return j >= begin && j < end; }
};

/// The owners' own sums of a block, one column per component, by owner within the block.
struct OwnerSums {
  alignas(64) double f[6][owners_per_block];
};

/// Owners [i0, i1) are done: each one's own sum becomes its force (torque -R_i tor), and its
/// partner side too where that is summed on the fly (all its owners lie below it, in this
/// range, so they are done as well).
inline void flush_owners(const ForceViews& v, std::int64_t i0, std::int64_t i1, const OwnerSums& sums,
                         const OnTheFly& fly) {
  // Columns in, columns out: one vectorised loop (the force arrays are distinct).
  double *fx = v.fx + i0, *fy = v.fy + i0, *fz = v.fz + i0, *tx = v.tx + i0, *ty = v.ty + i0, *tz = v.tz + i0;
  const double* r = v.radius + i0;
  const std::int64_t owners = i1 - i0;
#pragma omp simd
  for (std::int64_t o = 0; o < owners; ++o) {
    fx[o] = sums.f[0][o], fy[o] = sums.f[1][o], fz[o] = sums.f[2][o];
    tx[o] = -r[o] * sums.f[3][o], ty[o] = -r[o] * sums.f[4][o], tz[o] = -r[o] * sums.f[5][o];
  }
  for (std::int64_t i = std::max<std::int64_t>(i0, fly.begin); i < i1; ++i) {
    PairRecord& q = v.partner_sum[i].r;
    v.add_partner_side(i, q);
    q = PairRecord{};
  }
}

/// Step 4: the springs back, each result to its partner (on the fly or a record), and the
/// owners' own sums; owners [i0, i1) are final at the end.
inline void scatter_batch(const ForceViews& v, const ContactBatch& B, std::size_t nb, std::int64_t i0,
                          std::int64_t i1, const OnTheFly& fly, ForceStats& st) {
  // Each owner's sum runs over its pairs in list order, from +0; it restarts where the
  // owner changes and is stored at every pair, so that an owner's last store is its sum
  // (owners without a contact keep the zero they start with), and the block's owners are
  // made final in one pass after it (flush_owners). A flush inside this loop, at each
  // owner change (a loop of varying trip count around the partner side), was 5 % slower
  // overall (bench/README.md).
  OwnerSums sums;
  for (auto& col : sums.f) std::fill(std::begin(col), std::end(col), 0.0);
  double s0 = 0, s1 = 0, s2 = 0, s3 = 0, s4 = 0, s5 = 0;
  std::int64_t last = -1;
  for (std::size_t b = 0; b < nb; ++b) {
    const auto k = B.pair[b];
    const std::int64_t i = B.owner[b];
    double* h = v.history + 3 * k;
    h[0] = B.h0[b], h[1] = B.h1[b], h[2] = B.h2[b];
    const PairRecord res{{B.fx[b], B.fy[b], B.fz[b]}, {B.tx[b], B.ty[b], B.tz[b]}};
    if (v.pair_result != nullptr) v.pair_result[k] = res;
    const auto j = B.partner[b];
    if (fly.holds(j)) {
      PairRecord& q = v.partner_sum[j].r;
      q.f[0] += res.f[0], q.f[1] += res.f[1], q.f[2] += res.f[2];
      q.tor[0] += res.tor[0], q.tor[1] += res.tor[1], q.tor[2] += res.tor[2];
    } else {
      v.rec[v.rev_pos[k]] = res;
    }
    const bool same = i == last;
    last = i;
    s0 = (same ? s0 : 0.0) + res.f[0], s1 = (same ? s1 : 0.0) + res.f[1], s2 = (same ? s2 : 0.0) + res.f[2];
    s3 = (same ? s3 : 0.0) + res.tor[0], s4 = (same ? s4 : 0.0) + res.tor[1], s5 = (same ? s5 : 0.0) + res.tor[2];
    const auto o = static_cast<std::size_t>(i - i0);
    sums.f[0][o] = s0, sums.f[1][o] = s1, sums.f[2][o] = s2;
    sums.f[3][o] = s3, sums.f[4][o] = s4, sums.f[5][o] = s5;
  }
  flush_owners(v, i0, i1, sums, fly);
  st.contacts += static_cast<std::int64_t>(nb);
}

/// The grains of r, which earlier ranges reach: their partner side from the records, once
/// those ranges are done.
inline void finish_reached_grains(const ForceViews& v, GrainRange r) {
  for (std::int64_t j = r.begin; j < r.end; ++j) v.add_partner_side(j, v.recorded_side(j));
}

/// One thread's range of owners, block by block (steps 1-4); returns its statistics.
template <bool Update, ContactLaw Law>
ForceStats run_range(const Law& law, const ForceViews& v, const Domain& dom, double dt, ContactBatch& B,
                     const OnTheFly& fly, GrainRange own) {
  ForceStats st;
  // The partners beyond the range were just packed by the next thread, in its core's
  // cache: a few hundred owners before the end their records are requested, so that they
  // arrive while this thread still works.
  const std::int64_t prefetch_from = own.end - border_prefetch_owners;
  bool prefetched = false;
  for (std::int64_t i0 = own.begin; i0 < own.end; i0 += owners_per_block) {
    const std::int64_t i1 = std::min(own.end, i0 + owners_per_block);
    if (!prefetched && i1 > prefetch_from) {
      prefetched = true;
      for (std::int64_t j = own.end; j < v.reach[own.end]; ++j) {
        __builtin_prefetch(v.pos + j);
        __builtin_prefetch(v.mot + j);
      }
    }
    // The grains that first become partners in the next block, [reach[i1], reach[i2]): their
    // records, read by its distance test and gather, and their on-the-fly sums, from L3 while
    // this block works (2.3 % faster on the linear cell; two blocks ahead they were evicted
    // again before use, 1.4 % slower than one, bench/README.md).
    const std::int64_t i2 = std::min(own.end, i1 + owners_per_block);
    for (auto j = v.reach[i1]; j < v.reach[i2]; ++j) {
      __builtin_prefetch(v.pos + j);
      __builtin_prefetch(v.mot + j);
      __builtin_prefetch(v.partner_sum + j, 1);
    }
    B.reserve(v.offset[i1] - v.offset[i0] + distance_test_vector_tail);
    // 1. Distance test (sim/distance_test.hpp).
    DistanceTestIo io{v.pos, v.owner, v.partner, v.rev_pos, v.touch, v.history, v.rec,
                      B.dx.data(), B.dy.data(), B.dz.data(), B.rsq.data(), B.ri.data(),
                      B.rj.data(), B.pair.data(), B.owner.data(), B.partner.data(),
                      B.h0.data(), B.h1.data(), B.h2.data()};
    const std::size_t nb = test_distances(io, dom, v.offset[i0], v.offset[i1]);
    gather_motion<Law>(v, B, nb, st);  // 2.
    run_law<Update>(law, B, nb, dt, st);  // 3.
    scatter_batch(v, B, nb, i0, i1, fly, st);  // 4.
  }
  return st;
}

template <bool Update, ContactLaw Law, class Completion>
ForceStats evaluate_forces(const Law& law, Particles& p, NeighborList& nl, const Domain& dom, double dt,
                           double gravity, ForceScratch& s, bool packed, const Completion& complete) {
  refresh_list_cache(p, nl, s);
  const auto n = static_cast<std::int64_t>(p.size());
  const int threads = omp_get_max_threads();
  const bool serial = threads == 1;
  s.partner_sum.resize(p.size());  // zero between evaluations: each grain clears its own
  if (s.keep_pair_results) s.pair_result.resize(nl.active.pair.size());
  s.pair_results_valid = s.keep_pair_results;
  if (!packed) size_packing(p, s);
  s.batch.resize(static_cast<std::size_t>(threads));
  s.thread_stats.assign(s.batch.size(), ForceStats{});
  s.busy.assign(s.batch.size(), 0.0);
  s.done.resize(s.batch.size());
  const std::int64_t epoch = ++s.evaluations;
  // Thread ranges: whole batches of owners, by expected work, then by measured speed.
  const GrainSplit split = s.balance.split(nl.active.work, n, threads);
  const ForceViews v = views_of(p, nl, s, gravity);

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
    // Grains of this range from `border` on have no owner in an earlier range: their
    // partner side is summed on the fly. The others' comes from records.
    const auto border = std::clamp<std::int64_t>(v.reach[own.begin], own.begin, own.end);
    const OnTheFly fly{static_cast<std::uint32_t>(border), static_cast<std::uint32_t>(own.end)};
    s.thread_stats[static_cast<std::size_t>(part_id)] =
        run_range<Update>(law, v, dom, dt, s.batch[static_cast<std::size_t>(part_id)], fly, own);
    // This range's records are written.
    if (!serial) s.done.publish(part_id, epoch);

    // Grains no earlier range reaches are final now; the others once those ranges are done.
    complete(GrainRange{border, own.end});
    if (border > own.begin) {
      const double waiting = omp_get_wtime();
      for (int t = 0; t < part_id; ++t) s.done.wait(t, epoch);
      clock += omp_get_wtime() - waiting;  // waiting is not work
      finish_reached_grains(v, GrainRange{own.begin, border});
      complete(GrainRange{own.begin, border});
    }
    if (!serial) s.busy[static_cast<std::size_t>(part_id)] = omp_get_wtime() - clock;
  }
  s.balance.report(s.busy);
  ForceStats total;
  for (const ForceStats& t : s.thread_stats) total += t;
  return total;
}

}  // namespace detail

/// Computes contact forces and torques into p.f*, p.t* (overwritten), plus gravity on
/// free grains. Advances tangential history only when update_history is true.
/// packed: s.pos and s.mot already hold the grains' current state (pack_grains).
/// complete(range) is called, on the thread that owns them, for grains whose force is
/// final, each grain exactly once (the integrator's half kick, so that it needs no
/// parallel region and no barrier of its own).
template <ContactLaw Law, class Completion = NoCompletion>
ForceStats compute_forces(const Law& law, Particles& p, NeighborList& nl, const Domain& dom,
                          double dt, double gravity, bool update_history, ForceScratch& s,
                          bool packed = false, const Completion& complete = {}) {
  return update_history ? detail::evaluate_forces<true>(law, p, nl, dom, dt, gravity, s, packed, complete)
                        : detail::evaluate_forces<false>(law, p, nl, dom, dt, gravity, s, packed, complete);
}

}  // namespace sfs::sim
