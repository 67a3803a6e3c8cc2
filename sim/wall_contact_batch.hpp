#pragma once
// The flat walls' touching contacts of one step as columns, so that the law runs over them as
// one vectorised loop, as the force loop's batch does for pairs (force_loop.hpp: run_law). A
// step of the `linear` cell has several hundred of them; one at a time, the law's square
// roots and divisions were most of the flat walls' 4 % of a one-thread profile, and they run
// on one thread while the others wait (System::plane_forces, bench/README.md).
//
// The vector loop performs the same IEEE operations as the law one contact at a time (the
// library is built without FMA contraction), so it gives the same bits.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "sim/contact.hpp"
#include "sim/hertz_mindlin.hpp"

namespace sfs::sim {

struct WallContactBatch {
  // Which contact: the grain, the plane, and where its spring lives in the walls' slab.
  std::vector<std::uint32_t> grain, plane;
  std::vector<std::size_t> spring_at;
  // The law's inputs (WallGeometry, PairMotion, Spring), its spring advanced in place, and
  // the contact's overlap (for the statistics: the wall kernel does not set it).
  std::vector<double> dx, dy, dz, ri, dvx, dvy, dvz, wsx, wsy, wsz, meff, h0, h1, h2, overlap;
  // Its results (PairForce but the overlap).
  std::vector<double> fx, fy, fz, tx, ty, tz, capped;
  std::size_t size = 0;

  /// Empties the batch, with room for up to n contacts.
  void clear(std::size_t n) {
    size = 0;
    if (grain.size() >= n) return;
    for (auto* v : {&grain, &plane}) v->resize(n);
    spring_at.resize(n);
    for (auto* v : {&dx, &dy, &dz, &ri, &dvx, &dvy, &dvz, &wsx, &wsy, &wsz, &meff, &h0, &h1, &h2, &overlap, &fx,
                    &fy, &fz, &tx, &ty, &tz, &capped})
      v->resize(n);
  }
  /// Appends a touching contact (room for it was made by clear).
  void add(std::uint32_t i, std::uint32_t k, std::size_t at, const WallGeometry& g, const PairMotion& m,
           const Spring& s, double delta) {
    const std::size_t c = size++;
    grain[c] = i, plane[c] = k, spring_at[c] = at;
    dx[c] = g.dx, dy[c] = g.dy, dz[c] = g.dz, ri[c] = g.ri;
    dvx[c] = m.dvx, dvy[c] = m.dvy, dvz[c] = m.dvz, wsx[c] = m.wsx, wsy[c] = m.wsy, wsz[c] = m.wsz;
    meff[c] = m.meff;
    h0[c] = s.x, h1[c] = s.y, h2[c] = s.z;
    overlap[c] = delta;
  }
};

/// The wall law (HertzMindlin::wall_kernel) over the batch, one vectorised loop; with Update
/// the springs are advanced in place.
template <bool Update>
void run_wall_law(const HertzMindlin& law, WallContactBatch& B, double dt) {
  // As in run_law: the law copied and the columns named by local __restrict pointers, without
  // which GCC does not vectorise the loop.
  const HertzMindlin lw = law;
  const double* __restrict dx = B.dx.data();
  const double* __restrict dy = B.dy.data();
  const double* __restrict dz = B.dz.data();
  const double* __restrict ri = B.ri.data();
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
  double* __restrict capped = B.capped.data();
  const std::size_t n = B.size;
#pragma omp simd
  for (std::size_t c = 0; c < n; ++c) {
    const WallGeometry g{.dx = dx[c], .dy = dy[c], .dz = dz[c], .ri = ri[c]};
    const PairMotion m{.dvx = dvx[c], .dvy = dvy[c], .dvz = dvz[c], .wsx = wsx[c], .wsy = wsy[c], .wsz = wsz[c],
                       .meff = meff[c]};
    Spring s{h0[c], h1[c], h2[c]};
    PairForce out;
    lw.template wall_kernel<Update>(g, m, dt, s, out);
    if constexpr (Update) h0[c] = s.x, h1[c] = s.y, h2[c] = s.z;
    fx[c] = out.fx, fy[c] = out.fy, fz[c] = out.fz;
    tx[c] = out.tx, ty[c] = out.ty, tz[c] = out.tz;
    capped[c] = out.capped;
  }
}

}  // namespace sfs::sim
