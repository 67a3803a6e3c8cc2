// The force loop's building blocks against plain references written here: the distance
// test and the gather of the touching pairs' motion (both vectorised where AVX-512 is
// available), the flat walls' law over a batch (vectorised by the compiler), the split of
// grains into thread ranges and its adaptation to the threads' speeds.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <random>
#include <limits>
#include <bit>
#include <vector>

#include "sim/distance_test.hpp"
#include "sim/domain.hpp"
#include "sim/force_loop.hpp"
#include "sim/hertz_mindlin.hpp"
#include "sim/thread_ranges.hpp"
#include "sim/wall_contact_batch.hpp"

namespace {

using sfs::sim::DistanceTestIo;
using sfs::sim::Domain;
using sfs::sim::GrainRange;
using sfs::sim::GrainSplit;
using sfs::sim::PackedPosition;
using sfs::sim::PairRecord;

// Grains close together in a box periodic along x and y (so that wraps happen and about
// half of the pairs touch), every pair of a small set listed. A packed set has every grain
// within 0.42 of the others (radii 0.4 to 0.6) and every pair touching and carrying a spring, so that each lane
// of every vector body and tail is kept: a mask one lane short loses a spring for certain.
struct PairSet {
  Domain dom;
  std::vector<PackedPosition> pos;
  std::vector<std::uint32_t> owner, partner, rev_pos;
  std::vector<std::uint8_t> touch;
  std::vector<double> history;  ///< 3 per pair, in pair order (as NeighborList::Active::history)
  std::vector<PairRecord> record;  ///< by reverse slot

  explicit PairSet(unsigned seed, bool packed = false) {
    dom.periodic_x = dom.periodic_y = true;
    dom.lx = 3.0;
    dom.ly = 2.5;
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    const double spread = packed ? 0.1 : 1.0;
    for (int i = 0; i < 12; ++i)
      pos.push_back({spread * dom.lx * u(rng), spread * dom.ly * u(rng), spread * 1.5 * u(rng),
                     0.4 + 0.2 * u(rng)});
    for (std::uint32_t i = 0; i < pos.size(); ++i)
      for (std::uint32_t j = i + 1; j < pos.size(); ++j) {
        owner.push_back(i);
        partner.push_back(j);
      }
    const auto np = owner.size();
    for (std::uint32_t k = 0; k < np; ++k) {
      rev_pos.push_back(static_cast<std::uint32_t>((k * 7) % np));  // a bijection (np = 66, gcd 1)
      touch.push_back(static_cast<std::uint8_t>(packed || u(rng) < 0.5));
    }
    history.assign(3 * np, 0.0);
    record.assign(np, PairRecord{{7.0, 0, 0}, {0, 0, -7.0}});  // what the last evaluation left
    for (std::uint32_t k = 0; k < np; ++k)
      if (touch[k]) history[3 * k + 0] = 1.0 + k, history[3 * k + 1] = 0.5 - k, history[3 * k + 2] = -1.0 - 2 * k;
  }
};

/// n grains with random positions, radii, masses, velocities and spins, every third a glued
/// wall grain, grain 5 among them with mass 0 (its flag must survive as the sign of -0).
sfs::sim::Particles random_grains(int n, unsigned seed) {
  sfs::sim::Particles p;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int i = 0; i < n; ++i) {
    const double x = u(rng), y = u(rng), z = u(rng);
    const double r = 0.4 + 0.1 * (u(rng) + 1.0);
    const double m = 0.8 + 0.3 * (u(rng) + 1.0);
    p.add(x, y, z, r, m, i % 3 == 2 ? 1 : 0);
    p.vx[i] = u(rng), p.vy[i] = u(rng), p.vz[i] = u(rng);
    p.wx[i] = 3 * u(rng), p.wy[i] = 3 * u(rng), p.wz[i] = 3 * u(rng);
  }
  p.mass[5] = 0.0;
  return p;
}

double wrapped_rsq(const PairSet& s, std::uint32_t k) {
  const PackedPosition& a = s.pos[s.owner[k]];
  const PackedPosition& b = s.pos[s.partner[k]];
  const double dx = s.dom.wrap_dx(a.x - b.x), dy = s.dom.wrap_dy(a.y - b.y), dz = a.z - b.z;
  return dx * dx + dy * dy + dz * dz;
}

TEST(DistanceTest, MatchesAPlainLoopOnEveryRangeLength) {
  for (unsigned seed = 1; seed <= 4; ++seed) {
    const bool packed = seed == 4;  // every pair touching, with a spring (PairSet)
    const PairSet ref(seed, packed);
    const auto np = static_cast<std::uint32_t>(ref.owner.size());
    // Ranges of every length from 0 to 17 (vector bodies and tails), at several starts, the
    // last ending at the arrays' end (where the springs' masked loads meet the end of history).
    for (std::uint32_t k0 : {0u, 3u, 40u, 49u})  // 49: ranges up to the last pair (66)
      for (std::uint32_t len = 0; len <= 17 && k0 + len <= np; ++len) {
        PairSet s = ref;
        std::vector<double> dx(len + 8), dy(len + 8), dz(len + 8), rsq(len + 8), ri(len + 8), rj(len + 8);
        std::vector<std::uint32_t> pair(len + 8), own(len + 8), mate(len + 8);
        std::vector<double> h0(len + 8), h1(len + 8), h2(len + 8);
        DistanceTestIo io{s.pos.data(), s.owner.data(), s.partner.data(), s.rev_pos.data(),
                          s.touch.data(), s.history.data(), s.record.data(),
                          dx.data(), dy.data(), dz.data(), rsq.data(), ri.data(), rj.data(),
                          pair.data(), own.data(), mate.data(), h0.data(), h1.data(), h2.data()};
        const std::size_t nb = sfs::sim::test_distances(io, s.dom, k0, k0 + len);

        std::size_t expect = 0;
        for (std::uint32_t k = k0; k < k0 + len; ++k) {
          const PackedPosition& a = ref.pos[ref.owner[k]];
          const PackedPosition& b = ref.pos[ref.partner[k]];
          const bool t = wrapped_rsq(ref, k) < (a.r + b.r) * (a.r + b.r);
          EXPECT_EQ(s.touch[k], t ? 1 : 0) << "pair " << k;
          const double* h = &s.history[3 * k];
          if (ref.touch[k] && !t) {
            EXPECT_EQ(h[0], 0.0) << "separated pair " << k << " keeps history";
          }
          if (t && ref.touch[k]) {
            EXPECT_EQ(h[0], 1.0 + k) << "touching pair " << k << " lost history";
          }
          // The partner reads a separated pair's record as zero; other records stay.
          const PairRecord& r = s.record[ref.rev_pos[k]];
          const bool separated = ref.touch[k] && !t;
          EXPECT_EQ(r.f[0], separated ? 0.0 : 7.0) << "pair " << k;
          EXPECT_EQ(r.tor[2], separated ? 0.0 : -7.0) << "pair " << k;
          if (!t) continue;
          ASSERT_LT(expect, nb);
          EXPECT_EQ(pair[expect], k);
          EXPECT_EQ(own[expect], ref.owner[k]);
          EXPECT_EQ(mate[expect], ref.partner[k]);
          EXPECT_EQ(rsq[expect], wrapped_rsq(ref, k));  // the same bits
          EXPECT_EQ(dx[expect], ref.dom.wrap_dx(a.x - b.x));
          EXPECT_EQ(dy[expect], ref.dom.wrap_dy(a.y - b.y));
          EXPECT_EQ(dz[expect], a.z - b.z);
          EXPECT_EQ(ri[expect], a.r);
          EXPECT_EQ(rj[expect], b.r);
          // The spring it carried (zero for a pair that has just begun to touch).
          EXPECT_EQ(h0[expect], ref.history[3 * k + 0]) << "pair " << k;
          EXPECT_EQ(h1[expect], ref.history[3 * k + 1]) << "pair " << k;
          EXPECT_EQ(h2[expect], ref.history[3 * k + 2]) << "pair " << k;
          ++expect;
        }
        EXPECT_EQ(nb, expect) << "k0 " << k0 << " len " << len;
        if (packed) {
          EXPECT_EQ(nb, len) << "the packed set has a pair that does not touch";
        }
        // Pairs outside the range are left alone.
        for (std::uint32_t k = 0; k < np; ++k)
          if (k < k0 || k >= k0 + len) {
            EXPECT_EQ(s.touch[k], ref.touch[k]);
            EXPECT_EQ(s.record[ref.rev_pos[k]].f[0], 7.0);
          }
      }
  }
}

TEST(DistanceTest, OpenAxesNeverWrap) {
  PairSet s(7);
  s.dom.periodic_x = s.dom.periodic_y = false;
  // Far apart along x: would be neighbours across a period of 3, but the axis is open.
  s.pos[0] = {0.1, 0.0, 0.0, 0.5};
  s.pos[1] = {2.9, 0.0, 0.0, 0.5};
  std::vector<double> buf(16);
  std::vector<std::uint32_t> ibuf(16);
  DistanceTestIo io{s.pos.data(), s.owner.data(), s.partner.data(), s.rev_pos.data(),
                    s.touch.data(), s.history.data(), s.record.data(),
                    buf.data(), buf.data(), buf.data(), buf.data(), buf.data(), buf.data(),
                    ibuf.data(), ibuf.data(), ibuf.data(), buf.data(), buf.data(), buf.data()};
  EXPECT_EQ(sfs::sim::test_distances(io, s.dom, 0, 1), 0u);  // pair 0 is (0, 1)
  s.dom.periodic_x = true;
  EXPECT_EQ(sfs::sim::test_distances(io, s.dom, 0, 1), 1u);
}

TEST(PairKernels, ThisProgramTestsTheKernelPathItIsBuiltFor) {
  // This file is built twice: with the host's AVX-512 paths (sfs_unit_tests) and without
  // (sfs_scalar_kernel_tests). On a host or build without AVX-512 both test the scalar path:
  // said here as a skipped test, not left silent.
#if defined(SFS_SCALAR_KERNEL_TESTS)
#ifdef SFS_AVX512_KERNELS
  FAIL() << "the scalar kernel tests were built with the AVX-512 paths";
#endif
#elif !defined(SFS_AVX512_KERNELS)
  GTEST_SKIP() << "built without AVX-512 (an older CPU or -DSFS_NATIVE=OFF): the vector kernels are not tested "
                  "here, only the scalar ones, twice";
#endif
}

// Only where the vector path exists (without AVX-512 the integrator packs one grain at a
// time with pack_grain itself; ThisProgramTestsTheKernelPathItIsBuiltFor says which is tested).
#ifdef SFS_AVX512_KERNELS
TEST(PackGrains, EightAtATimeGivesTheRecordsOfOneAtATime) {
  // The integrator packs eight grains at a time from its registers (pack_eight): every
  // field of every record must have the bits of pack_grain's, a wall grain's mass sign
  // included (one of mass 0, whose flag is the sign of -0), and NaNs unchanged.
  const int n = 16;
  sfs::sim::Particles p = random_grains(n, 5);
  p.vy[9] = -std::numeric_limits<double>::quiet_NaN();
  p.wz[12] = std::numeric_limits<double>::quiet_NaN();
  sfs::sim::ForceScratch one, eight;
  sfs::sim::size_packing(p, one);
  sfs::sim::size_packing(p, eight);
  for (int i = 0; i < n; ++i) sfs::sim::pack_grain(p, i, one.pos.data(), one.mot.data());
  for (int i = 0; i < n; i += 8) {
    const auto col = [&](const sfs::sim::GrainColumn& a) { return _mm512_loadu_pd(&a[static_cast<std::size_t>(i)]); };
    sfs::sim::pack_eight(p, i, col(p.x), col(p.y), col(p.z), col(p.vx), col(p.vy), col(p.vz), col(p.wx), col(p.wy),
                         col(p.wz), eight.pos.data(), eight.mot.data());
  }
  const auto bits = [](double x) { return std::bit_cast<std::uint64_t>(x); };
  for (int i = 0; i < n; ++i) {
    const auto& a = one.pos[static_cast<std::size_t>(i)];
    const auto& b = eight.pos[static_cast<std::size_t>(i)];
    EXPECT_EQ(bits(a.x), bits(b.x)) << "grain " << i;
    EXPECT_EQ(bits(a.y), bits(b.y)) << "grain " << i;
    EXPECT_EQ(bits(a.z), bits(b.z)) << "grain " << i;
    EXPECT_EQ(bits(a.r), bits(b.r)) << "grain " << i;
    const double* ma = &one.mot[static_cast<std::size_t>(i)].vx;
    const double* mb = &eight.mot[static_cast<std::size_t>(i)].vx;
    for (int f = 0; f < 8; ++f) EXPECT_EQ(bits(ma[f]), bits(mb[f])) << "grain " << i << " field " << f;
  }
  EXPECT_TRUE(std::signbit(one.mot[5].m)) << "the zero-mass wall grain lost its flag";
}
#endif

TEST(GatherMotion, MatchesThePairsDefinitionOnEveryBatchLength) {
  // Grains with random motion and masses, every third a glued wall grain (one of mass 0:
  // its flag must survive as the sign of -0), packed as a step packs them; every pair
  // listed, each batch taken as if all its pairs touched. The engine never lists a pair of
  // two wall grains, but they are here: m_eff is symmetric in the masses otherwise, and only
  // they would show the two grains' masses swapped.
  const int n = 12;
  sfs::sim::Particles p = random_grains(n, 11);
  // NaNs of both signs, owners' and partners': v_i - v_j must carry the NaN a scalar
  // subtraction gives (v_i + (-v_j), the negation a sign flip, would flip a partner's NaN's
  // sign: checked by breaking it), and so must ws.
  p.vx[3] = std::numeric_limits<double>::quiet_NaN();
  p.vz[7] = -std::numeric_limits<double>::quiet_NaN();
  p.wy[4] = -std::numeric_limits<double>::quiet_NaN();
  sfs::sim::ForceScratch scratch;
  sfs::sim::size_packing(p, scratch);
  sfs::sim::pack_grains(p, GrainRange{0, n}, scratch);
  std::vector<std::uint32_t> owner, partner;
  for (std::uint32_t i = 0; i < n; ++i)
    for (std::uint32_t j = i + 1; j < n; ++j) owner.push_back(i), partner.push_back(j);
  const auto np = static_cast<std::uint32_t>(owner.size());
  sfs::sim::detail::ForceViews v{};  // the springs come with the distance test (DistanceTest above)
  scratch.partner_sum.resize(n);     // gather_motion prefetches the partners' sums
  v.n = n, v.mot = scratch.mot.data(), v.partner_sum = scratch.partner_sum.data();

  for (std::uint32_t k0 : {0u, 5u, 40u})
    for (std::uint32_t len = 0; len <= 20 && k0 + len <= np; ++len) {
      sfs::sim::ContactBatch B;
      B.reserve(len + sfs::sim::distance_test_vector_tail);
      // Each batch in reverse pair order: the motion must follow the batch's owner and
      // partner, not the slot.
      for (std::uint32_t b = 0; b < len; ++b) {
        const std::uint32_t k = k0 + len - 1 - b;
        B.pair[b] = k, B.owner[b] = owner[k], B.partner[b] = partner[k];
      }
      sfs::sim::ForceStats st;
      sfs::sim::detail::gather_motion<sfs::sim::HertzMindlin>(v, B, len, st);
      std::int64_t free_pairs = 0;
      for (std::uint32_t b = 0; b < len; ++b) {
        const std::uint32_t k = k0 + len - 1 - b, i = owner[k], j = partner[k];
        const bool wi = p.is_wall(i), wj = p.is_wall(j);
        free_pairs += !wi && !wj;
        // The same bits as the definitions (sim/contact.hpp): dv = v_i - v_j, ws = R_i w_i + R_j w_j.
        // Compared as bits: a NaN must be the same NaN.
        const auto bits = [](double x) { return std::bit_cast<std::uint64_t>(x); };
        EXPECT_EQ(bits(B.dvx[b]), bits(p.vx[i] - p.vx[j])) << "pair " << k;
        EXPECT_EQ(bits(B.dvy[b]), bits(p.vy[i] - p.vy[j])) << "pair " << k;
        EXPECT_EQ(bits(B.dvz[b]), bits(p.vz[i] - p.vz[j])) << "pair " << k;
        EXPECT_EQ(bits(B.wsx[b]), bits(p.radius[i] * p.wx[i] + p.radius[j] * p.wx[j])) << "pair " << k;
        EXPECT_EQ(bits(B.wsy[b]), bits(p.radius[i] * p.wy[i] + p.radius[j] * p.wy[j])) << "pair " << k;
        EXPECT_EQ(bits(B.wsz[b]), bits(p.radius[i] * p.wz[i] + p.radius[j] * p.wz[j])) << "pair " << k;
        EXPECT_EQ(B.meff[b], sfs::sim::HertzMindlin::effective_mass(p.mass[i], p.mass[j], wi, wj)) << "pair " << k;
      }
      EXPECT_EQ(st.free_contacts, free_pairs) << "k0 " << k0 << " len " << len;
    }
}

/// One wall contact through the law, alone: not inlined, so that this reference stays a
/// scalar evaluation however the caller's loop is compiled.
template <bool Update>
[[gnu::noinline]] sfs::sim::PairForce one_wall_contact(const sfs::sim::HertzMindlin& law,
                                                       const sfs::sim::WallGeometry& g,
                                                       const sfs::sim::PairMotion& m, double dt,
                                                       sfs::sim::Spring& s) {
  sfs::sim::PairForce out{};
  law.wall_kernel<Update>(g, m, dt, s, out);
  return out;
}

template <bool Update>
void check_wall_batch(const sfs::sim::HertzMindlin& law) {
  // Random contacts of every batch length from 0 to 19 (vector bodies and tails): overlaps
  // from 1e-6 to 5 % of R along any axis, both signs, sliding and sticking (springs from zero
  // to far past the Coulomb cap, tangential speeds up to 2 d/t0), the wall's side either way.
  std::mt19937_64 rng(29);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const double dt = 2.5e-4;
  const auto bits = [](double x) { return std::bit_cast<std::uint64_t>(x); };
  std::int64_t capped = 0, free_springs = 0;
  for (std::size_t len = 0; len < 20; ++len) {
    sfs::sim::WallContactBatch B;
    B.clear(len);
    std::vector<sfs::sim::WallGeometry> g(len);
    std::vector<sfs::sim::PairMotion> m(len);
    std::vector<sfs::sim::Spring> s(len);
    for (std::size_t c = 0; c < len; ++c) {
      const double r = 0.45 + 0.05 * (u(rng) + 1.0);
      const double overlap = r * std::pow(10.0, -6.0 + 2.35 * (u(rng) + 1.0));  // 1e-6 R to 0.05 R
      double d[3] = {0.0, 0.0, 0.0};
      d[c % 3] = (u(rng) < 0 ? -1.0 : 1.0) * (r - overlap);
      g[c] = {.dx = d[0], .dy = d[1], .dz = d[2], .ri = r};
      m[c] = {.dvx = 2 * u(rng), .dvy = 2 * u(rng), .dvz = 2 * u(rng), .wsx = u(rng), .wsy = u(rng),
              .wsz = u(rng), .meff = 0.8 + 0.2 * u(rng)};
      const double scale = c % 4 == 0 ? 0.0 : std::pow(10.0, -4.0 + 2.0 * (u(rng) + 1.0));
      s[c] = {scale * u(rng), scale * u(rng), scale * u(rng)};
      B.add(static_cast<std::uint32_t>(c), 0, 3 * c, g[c], m[c], s[c], overlap);
    }
    sfs::sim::run_wall_law<Update>(law, B, dt);
    ASSERT_EQ(B.size, len);
    for (std::size_t c = 0; c < len; ++c) {
      sfs::sim::Spring spring = s[c];
      const sfs::sim::PairForce want = one_wall_contact<Update>(law, g[c], m[c], dt, spring);
      EXPECT_EQ(bits(B.fx[c]), bits(want.fx)) << "len " << len << " contact " << c;
      EXPECT_EQ(bits(B.fy[c]), bits(want.fy)) << "len " << len << " contact " << c;
      EXPECT_EQ(bits(B.fz[c]), bits(want.fz)) << "len " << len << " contact " << c;
      EXPECT_EQ(bits(B.tx[c]), bits(want.tx)) << "len " << len << " contact " << c;
      EXPECT_EQ(bits(B.ty[c]), bits(want.ty)) << "len " << len << " contact " << c;
      EXPECT_EQ(bits(B.tz[c]), bits(want.tz)) << "len " << len << " contact " << c;
      EXPECT_EQ(B.capped[c], want.capped) << "len " << len << " contact " << c;
      EXPECT_EQ(bits(B.h0[c]), bits(spring.x)) << "len " << len << " contact " << c;
      EXPECT_EQ(bits(B.h1[c]), bits(spring.y)) << "len " << len << " contact " << c;
      EXPECT_EQ(bits(B.h2[c]), bits(spring.z)) << "len " << len << " contact " << c;
      capped += want.capped != 0.0;
      free_springs += want.capped == 0.0;
    }
  }
  // Both branches of the Coulomb cap were taken (the batch is not all of one kind).
  EXPECT_GT(capped, 20);
  EXPECT_GT(free_springs, 20);
}

TEST(WallLaw, ABatchGivesTheBitsOfOneContactAtATime) {
  sfs::sim::HertzMindlinParams p;
  p.kn = 2.0e4, p.kt = 2.0e4 * 2 / 7., p.gamma_n = 12.56;  // the linear preset's
  check_wall_batch<true>(sfs::sim::HertzMindlin(p));
  check_wall_batch<false>(sfs::sim::HertzMindlin(p));
  p.gamma_t = 3.0;  // tangential damping, zero in the paper's law
  check_wall_batch<true>(sfs::sim::HertzMindlin(p));
}

TEST(GrainSplit, RangesTileTheGrainsInWholeBatchesAndBalanceWork) {
  const std::int64_t n = 1000;
  // Work rising steeply with the grain index: an even split by grains would be unbalanced.
  std::vector<std::uint32_t> work(n + 1, 0);
  for (std::int64_t i = 0; i < n; ++i) work[i + 1] = work[i] + static_cast<std::uint32_t>(1 + i / 10);
  const GrainSplit split = sfs::sim::grain_split(work, n);
  for (int parts : {1, 2, 3, 5}) {
    std::int64_t next = 0;
    double largest = 0;
    for (int t = 0; t < parts; ++t) {
      const GrainRange r = split.part(t, parts);
      EXPECT_EQ(r.begin, next);
      EXPECT_EQ(r.begin % sfs::sim::owners_per_batch, 0);
      next = r.end;
      largest = std::max(largest, static_cast<double>(work[r.end] - work[r.begin]));
    }
    EXPECT_EQ(next, n);
    // Within one batch's work of the ideal (the last batch is the heaviest).
    const double batch_work = work[n] - work[n - sfs::sim::owners_per_batch];
    EXPECT_LE(largest, work[n] / static_cast<double>(parts) + batch_work) << parts << " parts";
  }
  // No work prefix (or one of another length): whole batches split evenly.
  const GrainSplit even = sfs::sim::grain_split(std::vector<std::uint32_t>(5), n);
  EXPECT_EQ(even.part(0, 2).end, 8 * sfs::sim::owners_per_batch);
  EXPECT_EQ(even.part(1, 2).end, n);
}

TEST(RangeBalance, BordersFollowTheMeasuredSpeedsOneBatchAStep) {
  const std::int64_t n = 64 * 40;  // 40 batches of uniform work
  std::vector<std::uint32_t> work(n + 1);
  for (std::int64_t i = 0; i <= n; ++i) work[i] = static_cast<std::uint32_t>(i);
  sfs::sim::RangeBalance balance;
  GrainSplit split = balance.split(work, n, 2);
  EXPECT_EQ(split.first_batch(1, 2), 20);  // starts from the work split
  // Thread 0 runs at half the speed of thread 1: its share should go to a third.
  std::int64_t last = 20;
  for (int step = 0; step < 40; ++step) {
    const double w0 = static_cast<double>(split.part(0, 2).end), w1 = static_cast<double>(n) - w0;
    balance.report({w0 / 1.0, w1 / 2.0});
    split = balance.split(work, n, 2);
    const std::int64_t b = split.first_batch(1, 2);
    EXPECT_LE(std::abs(b - last), 1) << "step " << step;
    EXPECT_EQ(split.part(0, 2).end, split.part(1, 2).begin);
    EXPECT_EQ(split.part(1, 2).end, n);
    last = b;
  }
  EXPECT_NEAR(static_cast<double>(last), 40.0 / 3.0, 1.0);
  // A new grain count starts over from the work split.
  std::vector<std::uint32_t> other(n / 2 + 1);
  for (std::size_t i = 0; i < other.size(); ++i) other[i] = static_cast<std::uint32_t>(i);
  EXPECT_EQ(balance.split(other, n / 2, 2).first_batch(1, 2), 10);
  // Without adaptation: the work split.
  balance.adapt = false;
  EXPECT_EQ(balance.split(work, n, 2).first_batch(1, 2), 20);
}

}  // namespace
