#pragma once
// Where the force loop's kernels have AVX-512 paths (the distance test, the gather of the
// touching pairs' motion), decided once: SFS_AVX512_KERNELS. Each such path performs the
// scalar path's IEEE operations on the same operands, so a binary built without AVX-512
// runs the same physics to the last bit (tests/test_pair_kernels.cpp runs in both builds).
//
// The gather turns grain records (one 64-byte record per grain, eight doubles) into
// structure-of-arrays columns with one 8x8 transpose, which moves data only.
#if defined(__AVX512F__) && defined(__AVX512VL__) && defined(__AVX512BW__)
#include <immintrin.h>
#define SFS_AVX512_KERNELS 1

namespace sfs::sim::simd {

/// In place: row l's element c becomes row c's element l.
inline void transpose8x8(__m512d r[8]) {
  // Pairs of rows interleaved: t[2p] holds elements 0,2,4,6 of rows 2p, 2p+1; t[2p+1] 1,3,5,7.
  __m512d t[8];
  for (int p = 0; p < 4; ++p) {
    // _mm512_shuffle_pd, not unpacklo/hi: GCC 12's unpack intrinsics warn of an
    // uninitialised operand of their own.
    t[2 * p] = _mm512_shuffle_pd(r[2 * p], r[2 * p + 1], 0x00);
    t[2 * p + 1] = _mm512_shuffle_pd(r[2 * p], r[2 * p + 1], 0xFF);
  }
  // Quads of rows: 128-bit pieces of two interleaved pairs.
  const __m512i even = _mm512_setr_epi64(0, 1, 8, 9, 4, 5, 12, 13);
  const __m512i odd = _mm512_setr_epi64(2, 3, 10, 11, 6, 7, 14, 15);
  __m512d u[8];
  for (int h = 0; h < 2; ++h)  // rows 0-3, then 4-7
    for (int s = 0; s < 2; ++s) {  // elements 0,2,4,6 (s = 0) or 1,3,5,7
      const __m512d a = t[4 * h + s], b = t[4 * h + 2 + s];
      u[4 * h + 2 * s] = _mm512_permutex2var_pd(a, even, b);     // elements s, 4+s
      u[4 * h + 2 * s + 1] = _mm512_permutex2var_pd(a, odd, b);  // elements 2+s, 6+s
    }
  // Halves: rows 0-3 of an element beside rows 4-7.
  const __m512i lo = _mm512_setr_epi64(0, 1, 2, 3, 8, 9, 10, 11);
  const __m512i hi = _mm512_setr_epi64(4, 5, 6, 7, 12, 13, 14, 15);
  // u[0]: elements 0 | 4, u[1]: 2 | 6, u[2]: 1 | 5, u[3]: 3 | 7 (and u[4..7] for rows 4-7).
  constexpr int element_of[4] = {0, 2, 1, 3};
  for (int q = 0; q < 4; ++q) {
    const int e = element_of[q];
    r[e] = _mm512_permutex2var_pd(u[q], lo, u[4 + q]);
    r[e + 4] = _mm512_permutex2var_pd(u[q], hi, u[4 + q]);
  }
}

}  // namespace sfs::sim::simd
#endif
