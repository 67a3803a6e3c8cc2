#pragma once
// Step 1 of the force loop: which listed pairs touch, and their springs. Most of a step's
// listed pairs are tested here and about a third are rejected; with AVX-512 it runs eight
// pairs at a time (the two grains' position records loaded and transposed into columns, the
// eight springs loaded as three vectors and de-interleaved, compress for the branch-free
// compaction of touching pairs).
//
// Both paths perform the same IEEE operations in the same order (the library is built
// without FMA contraction), so they give the same bits: a binary built without AVX-512
// runs the same physics.
#include <algorithm>
#include <cstddef>
#include <cstdint>

#include "sim/domain.hpp"
#include "sim/simd_transpose.hpp"

namespace sfs::sim {

/// What the pair loop reads of a grain's position, packed: the partner is a random access,
/// and separate arrays would cost a cache miss each.
struct alignas(32) PackedPosition {
  double x, y, z, r;
};

/// A touching pair's result as its partner reads it: the force on the owner and n x F_t.
/// Kept per reverse-list slot; zero for a pair that does not touch.
struct PairRecord {
  double f[3];
  double tor[3];
};

/// Entries each output array holds past the pairs tested: the AVX-512 path stores eight
/// lanes at a time.
inline constexpr std::size_t distance_test_vector_tail = 8;

/// The pairs of a block and where the test's results go.
struct DistanceTestIo {
  // In: the active pairs, flat (owner and partner of each).
  const PackedPosition* pos;
  const std::uint32_t* owner;
  const std::uint32_t* partner;
  const std::uint32_t* rev_pos;  ///< reverse-list slot of each active pair
  // In/out: touching at the last evaluation (becomes: touching now); history (3 per active
  // pair, NeighborList::Active::history) and the partner's record (by reverse slot), both
  // cleared where a pair separated.
  std::uint8_t* touch;
  double* history;
  PairRecord* record;
  // Out, compacted to the touching pairs: separation, squared distance, radii, pair, owner,
  // partner.
  // Each array needs room for distance_test_vector_tail entries past the pairs tested.
  double *dx, *dy, *dz, *rsq, *ri, *rj;
  std::uint32_t *pair, *own, *mate;  ///< mate: the pair's partner
  /// The touching pairs' springs (history), compacted likewise: read here, where the pairs
  /// are walked in order eight at a time, they cost three contiguous loads per eight pairs
  /// instead of three scattered ones per touching pair (1 % faster, bench/README.md).
  double *h0, *h1, *h2;
};

namespace detail {

#ifdef SFS_AVX512_KERNELS
/// The position records of eight grains (indices idx) as columns x, y, z, r: eight 32-byte
/// loads and one transpose, in place of a gather per field (four). Lanes beyond a range's
/// end carry index 0, a valid grain.
inline void load_positions(const PackedPosition* pos, __m256i idx, __m512d& x, __m512d& y, __m512d& z,
                           __m512d& r) {
  alignas(32) std::uint32_t g[8];
  _mm256_store_si256(reinterpret_cast<__m256i*>(g), idx);
  // q[p] = [record p | record p + 4], built with a masked load and a masked broadcast:
  // GCC 12's cast and insert intrinsics warn of an uninitialised upper half.
  __m512d q[4];
  for (int p = 0; p < 4; ++p)
    q[p] = _mm512_mask_broadcast_f64x4(_mm512_maskz_loadu_pd(0x0F, &pos[g[p]].x), 0xF0,
                                       _mm256_load_pd(&pos[g[p + 4]].x));
  simd::transpose_blocks4(q);
  x = q[0], y = q[1], z = q[2], r = q[3];
}
#endif

inline void separate(DistanceTestIo& io, std::uint32_t k) {
  double* h = io.history + 3 * k;
  h[0] = h[1] = h[2] = 0.0;
  io.record[io.rev_pos[k]] = PairRecord{};
}

}  // namespace detail

/// Tests active pairs [k0, k1); returns how many touch (written compacted from index 0).
/// A pair that just separated forgets its tangential history, and its record reads zero.
inline std::size_t test_distances(DistanceTestIo& io, const Domain& dom, std::uint32_t k0,
                                  std::uint32_t k1) {
  std::size_t nb = 0;
#ifdef SFS_AVX512_KERNELS
  // Domain::MinimumImage, eight lanes at a time.
  const Domain::MinimumImage ix = dom.image_x(), iy = dom.image_y();
  const __m512d hx = _mm512_set1_pd(ix.half), nhx = _mm512_set1_pd(-ix.half);
  const __m512d hy = _mm512_set1_pd(iy.half), nhy = _mm512_set1_pd(-iy.half);
  const __m512d lx = _mm512_set1_pd(ix.period), ly = _mm512_set1_pd(iy.period);
  const __m256i lanes = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
  const __m128i one = _mm_set1_epi8(1);
  for (std::uint32_t k = k0; k < k1; k += 8) {
    const std::uint32_t left = k1 - k;
    const __mmask8 live = simd::first_lanes(left);
    const __m256i vi = _mm256_maskz_loadu_epi32(live, io.owner + k);
    const __m256i vj = _mm256_maskz_loadu_epi32(live, io.partner + k);
    __m512d xi, yi, zi, ri, xj, yj, zj, rj;
    detail::load_positions(io.pos, vi, xi, yi, zi, ri);
    detail::load_positions(io.pos, vj, xj, yj, zj, rj);
    const __m512d dx = simd::minimum_image(_mm512_sub_pd(xi, xj), hx, nhx, lx);
    const __m512d dy = simd::minimum_image(_mm512_sub_pd(yi, yj), hy, nhy, ly);
    const __m512d dz = _mm512_sub_pd(zi, zj);
    const __m512d rsq = _mm512_add_pd(_mm512_add_pd(_mm512_mul_pd(dx, dx), _mm512_mul_pd(dy, dy)),
                                      _mm512_mul_pd(dz, dz));
    const __m512d rs = _mm512_add_pd(ri, rj);
    const __mmask8 t = _mm512_mask_cmp_pd_mask(live, rsq, _mm512_mul_pd(rs, rs), _CMP_LT_OQ);

    const __m128i was = _mm_maskz_loadu_epi8(live, io.touch + k);
    const auto separated = static_cast<unsigned>(_mm_test_epi8_mask(was, was) & ~t);
    for (unsigned m = separated; m != 0; m &= m - 1)  // rare: separations per step are few
      detail::separate(io, k + static_cast<std::uint32_t>(__builtin_ctz(m)));
    _mm_mask_storeu_epi8(io.touch + k, live, _mm_maskz_mov_epi8(t, one));

    _mm512_storeu_pd(io.dx + nb, _mm512_maskz_compress_pd(t, dx));
    _mm512_storeu_pd(io.dy + nb, _mm512_maskz_compress_pd(t, dy));
    _mm512_storeu_pd(io.dz + nb, _mm512_maskz_compress_pd(t, dz));
    _mm512_storeu_pd(io.rsq + nb, _mm512_maskz_compress_pd(t, rsq));
    _mm512_storeu_pd(io.ri + nb, _mm512_maskz_compress_pd(t, ri));
    _mm512_storeu_pd(io.rj + nb, _mm512_maskz_compress_pd(t, rj));
    const __m256i vk = _mm256_add_epi32(_mm256_set1_epi32(static_cast<int>(k)), lanes);
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(io.pair + nb), _mm256_maskz_compress_epi32(t, vk));
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(io.own + nb), _mm256_maskz_compress_epi32(t, vi));
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(io.mate + nb), _mm256_maskz_compress_epi32(t, vj));
    // The springs: a separated pair's is never kept, so whether it was cleared first does
    // not matter.
    const std::uint32_t live_doubles = 3 * std::min<std::uint32_t>(left, 8);
    const auto live3 = [live_doubles](std::uint32_t q) {
      return simd::first_lanes(live_doubles > 8 * q ? live_doubles - 8 * q : 0);
    };
    const double* h = io.history + 3 * std::size_t{k};
    __m512d sx, sy, sz;
    simd::deinterleave3(_mm512_maskz_loadu_pd(live3(0), h), _mm512_maskz_loadu_pd(live3(1), h + 8),
                        _mm512_maskz_loadu_pd(live3(2), h + 16), sx, sy, sz);
    _mm512_storeu_pd(io.h0 + nb, _mm512_maskz_compress_pd(t, sx));
    _mm512_storeu_pd(io.h1 + nb, _mm512_maskz_compress_pd(t, sy));
    _mm512_storeu_pd(io.h2 + nb, _mm512_maskz_compress_pd(t, sz));
    nb += static_cast<std::size_t>(__builtin_popcount(t));
  }
#else
  for (std::uint32_t k = k0; k < k1; ++k) {
    const PackedPosition gi = io.pos[io.owner[k]];
    const PackedPosition& gj = io.pos[io.partner[k]];
    const double dx = dom.wrap_dx(gi.x - gj.x);
    const double dy = dom.wrap_dy(gi.y - gj.y);
    const double dz = gi.z - gj.z;
    const double rsq = dx * dx + dy * dy + dz * dz;
    const double radsum = gi.r + gj.r;
    // Candidates are written for every pair and kept for touching ones (branch-free
    // compaction: whether a listed pair touches is close to a coin flip for the branch
    // predictor).
    const bool t = rsq < radsum * radsum;
    if (io.touch[k] && !t) detail::separate(io, k);  // rare: separations per step are few
    io.touch[k] = t;
    io.dx[nb] = dx, io.dy[nb] = dy, io.dz[nb] = dz, io.rsq[nb] = rsq;
    io.ri[nb] = gi.r, io.rj[nb] = gj.r;
    io.pair[nb] = k, io.own[nb] = io.owner[k], io.mate[nb] = io.partner[k];
    const double* h = io.history + 3 * std::size_t{k};
    io.h0[nb] = h[0], io.h1[nb] = h[1], io.h2[nb] = h[2];
    nb += t;
  }
#endif
  return nb;
}

}  // namespace sfs::sim
