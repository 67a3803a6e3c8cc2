#pragma once
// Where the force loop's kernels have AVX-512 paths (the distance test, the gather of the
// touching pairs' motion), decided once: SFS_AVX512_KERNELS. Each such path performs the
// scalar path's IEEE operations on the same operands, so a binary built without AVX-512
// runs the same physics to the last bit (tests/test_pair_kernels.cpp runs in both builds).
//
// Both kernels read one record per grain (a 32-byte position, a 64-byte motion) and turn
// eight records into structure-of-arrays columns with the transposes below, which move
// data only: on this project's machine eight loads and a transpose cost less than a gather
// per field (bench/README.md).
#if defined(__AVX512F__) && defined(__AVX512VL__) && defined(__AVX512BW__)
#include <cstdint>
#include <immintrin.h>
#define SFS_AVX512_KERNELS 1

namespace sfs::sim::simd {

/// Four rows of eight as two 4x4 blocks side by side (lanes 0-3 and 4-7), each block
/// transposed: afterwards q[c] holds element c of rows 0-3 in lanes 0-3 and element 4 + c
/// of rows 0-3 in lanes 4-7.
inline void transpose_blocks4(__m512d q[4]) {
  // Per 128-bit piece, the even or the odd elements of two rows side by side.
  // _mm512_shuffle_pd, not unpacklo/hi: GCC 12's unpack intrinsics warn of an
  // uninitialised operand of their own.
  const __m512d even01 = _mm512_shuffle_pd(q[0], q[1], 0x00), odd01 = _mm512_shuffle_pd(q[0], q[1], 0xFF);
  const __m512d even23 = _mm512_shuffle_pd(q[2], q[3], 0x00), odd23 = _mm512_shuffle_pd(q[2], q[3], 0xFF);
  // 128-bit pieces of both: elements s, 4 + s (first) or 2 + s, 6 + s (second) of rows 0-3.
  const __m512i first = _mm512_setr_epi64(0, 1, 8, 9, 4, 5, 12, 13);
  const __m512i second = _mm512_setr_epi64(2, 3, 10, 11, 6, 7, 14, 15);
  q[0] = _mm512_permutex2var_pd(even01, first, even23);
  q[1] = _mm512_permutex2var_pd(odd01, first, odd23);
  q[2] = _mm512_permutex2var_pd(even01, second, even23);
  q[3] = _mm512_permutex2var_pd(odd01, second, odd23);
}

/// Lanes [0, n) of eight: all eight for n >= 8 (a range's tail: the lanes that hold items).
inline __mmask8 first_lanes(std::uint32_t n) { return n >= 8 ? __mmask8(0xFF) : __mmask8((1u << n) - 1u); }

/// Domain::MinimumImage, eight lanes at a time, with the same selects: one period taken off
/// where v > half, added where v < -half (NaN: neither).
inline __m512d minimum_image(__m512d v, __m512d half, __m512d minus_half, __m512d period) {
  return _mm512_mask_add_pd(_mm512_mask_sub_pd(v, _mm512_cmp_pd_mask(v, half, _CMP_GT_OQ), v, period),
                            _mm512_cmp_pd_mask(v, minus_half, _CMP_LT_OQ), v, period);
}

/// In place: row l's element c becomes row c's element l.
inline void transpose8x8(__m512d r[8]) {
  transpose_blocks4(r);      // r[c]: element c | 4 + c of rows 0-3
  transpose_blocks4(r + 4);  // r[4 + c]: element c | 4 + c of rows 4-7
  const __m512i lo = _mm512_setr_epi64(0, 1, 2, 3, 8, 9, 10, 11);
  const __m512i hi = _mm512_setr_epi64(4, 5, 6, 7, 12, 13, 14, 15);
  __m512d out[8];
  for (int c = 0; c < 4; ++c) {
    out[c] = _mm512_permutex2var_pd(r[c], lo, r[4 + c]);
    out[4 + c] = _mm512_permutex2var_pd(r[c], hi, r[4 + c]);
  }
  for (int c = 0; c < 8; ++c) r[c] = out[c];
}

/// Eight records of three (x0 y0 z0 x1 ... z7, in a, b, c) as three columns x, y, z.
inline void deinterleave3(__m512d a, __m512d b, __m512d c, __m512d& x, __m512d& y, __m512d& z) {
  // The first five or six of each column from a and b, the rest from c.
  x = _mm512_permutex2var_pd(_mm512_permutex2var_pd(a, _mm512_setr_epi64(0, 3, 6, 9, 12, 15, 0, 0), b),
                             _mm512_setr_epi64(0, 1, 2, 3, 4, 5, 10, 13), c);
  y = _mm512_permutex2var_pd(_mm512_permutex2var_pd(a, _mm512_setr_epi64(1, 4, 7, 10, 13, 0, 0, 0), b),
                             _mm512_setr_epi64(0, 1, 2, 3, 4, 8, 11, 14), c);
  z = _mm512_permutex2var_pd(_mm512_permutex2var_pd(a, _mm512_setr_epi64(2, 5, 8, 11, 14, 0, 0, 0), b),
                             _mm512_setr_epi64(0, 1, 2, 3, 4, 9, 12, 15), c);
}

}  // namespace sfs::sim::simd
#endif
