#pragma once
// The pair traversal, written once for any contact law (HOOMD-blue's PotentialPair
// shape): a law is a small evaluator with `evaluate(ContactInput, xi, dt, update)`.
//
// Determinism (Chrono DEM-Engine's scheme): phase 1 walks owners in parallel and
// writes each owner's own force sum plus one force record per pair; phase 2 walks
// grains in parallel and adds the records of the pairs where the grain is the
// partner, in the reverse list's fixed order. No atomics, no per-thread buffers: the
// result is the same bits for any thread count.
#include <algorithm>
#include <cstdint>
#include <vector>

#include "sim/domain.hpp"
#include "sim/hertz_mindlin.hpp"
#include "sim/neighbor_list.hpp"
#include "sim/particles.hpp"

namespace sfs::sim {

struct ForceScratch {
  std::vector<double> pf;    ///< force on the owner, 3 per pair
  std::vector<double> ptor;  ///< n x F_t, 3 per pair
};

struct ForceStats {
  std::int64_t contacts = 0;        ///< touching pairs
  std::int64_t free_contacts = 0;   ///< touching pairs between two free grains
  double max_overlap = 0.0;         ///< largest overlap [d]
  std::int64_t sliding = 0;         ///< contacts at the Coulomb cap
};

/// Computes contact forces and torques into p.f*, p.t* (overwritten), plus gravity on
/// free grains. Advances tangential history only when update_history is true.
template <class Law>
ForceStats compute_forces(const Law& law, Particles& p, NeighborList& nl, const Domain& dom,
                          double dt, double gravity, bool update_history, ForceScratch& s) {
  const auto n = static_cast<std::int64_t>(p.size());
  const std::size_t np = nl.pairs();
  s.pf.resize(3 * np);
  s.ptor.resize(3 * np);
  const double* x = p.x.data();
  const double* y = p.y.data();
  const double* z = p.z.data();
  const double* vx = p.vx.data();
  const double* vy = p.vy.data();
  const double* vz = p.vz.data();
  const double* wx = p.wx.data();
  const double* wy = p.wy.data();
  const double* wz = p.wz.data();
  const double* rad = p.radius.data();
  const double* mass = p.mass.data();
  const std::uint8_t* part = p.part.data();
  const std::uint32_t* off = nl.offset.data();
  const std::uint32_t* jl = nl.partner.data();
  double* hist = nl.history.data();
  double* pf = s.pf.data();
  double* pt = s.ptor.data();
  double* fx = p.fx.data();
  double* fy = p.fy.data();
  double* fz = p.fz.data();
  double* tx = p.tx.data();
  double* ty = p.ty.data();
  double* tz = p.tz.data();

  std::int64_t contacts = 0, free_contacts = 0, sliding = 0;
  double max_overlap = 0.0;

#pragma omp parallel for schedule(dynamic, 256) reduction(+ : contacts, free_contacts, sliding) \
    reduction(max : max_overlap)
  for (std::int64_t i = 0; i < n; ++i) {
    const double xi = x[i], yi = y[i], zi = z[i];
    const double vxi = vx[i], vyi = vy[i], vzi = vz[i];
    const double ri = rad[i];
    const double wxi = ri * wx[i], wyi = ri * wy[i], wzi = ri * wz[i];
    const double mi = mass[i];
    const bool wall_i = part[i] != 0;
    double sfx = 0, sfy = 0, sfz = 0, stx = 0, sty = 0, stz = 0;
    for (auto k = off[i]; k < off[i + 1]; ++k) {
      const auto j = jl[k];
      const double dx = xi - x[j];
      const double dy = dom.wrap_dy(yi - y[j]);
      const double dz = zi - z[j];
      const double rsq = dx * dx + dy * dy + dz * dz;
      const double rj = rad[j];
      const double radsum = ri + rj;
      double* h = hist + 3 * k;
      if (rsq >= radsum * radsum) {
        h[0] = h[1] = h[2] = 0.0;  // separated: the pair forgets its history
        pf[3 * k] = pf[3 * k + 1] = pf[3 * k + 2] = 0.0;
        pt[3 * k] = pt[3 * k + 1] = pt[3 * k + 2] = 0.0;
        continue;
      }
      const double mj = mass[j];
      // A glued wall grain is infinitely heavy: m_eff is the free grain's mass.
      const double meff = wall_i ? mj : (part[j] != 0 ? mi : mi * mj / (mi + mj));
      ContactInput c{{dx, dy, dz},
                     rsq,
                     {vxi - vx[j], vyi - vy[j], vzi - vz[j]},
                     {wxi + rj * wx[j], wyi + rj * wy[j], wzi + rj * wz[j]},
                     ri,
                     rj,
                     meff};
      const ContactOutput o = law.evaluate(c, h, dt, update_history);
      ++contacts;
      if (!wall_i && part[j] == 0) ++free_contacts;
      max_overlap = std::max(max_overlap, o.overlap);
      if (o.sliding) ++sliding;
      pf[3 * k] = o.f.x, pf[3 * k + 1] = o.f.y, pf[3 * k + 2] = o.f.z;
      pt[3 * k] = o.tor.x, pt[3 * k + 1] = o.tor.y, pt[3 * k + 2] = o.tor.z;
      sfx += o.f.x, sfy += o.f.y, sfz += o.f.z;
      stx += o.tor.x, sty += o.tor.y, stz += o.tor.z;
    }
    fx[i] = sfx, fy[i] = sfy, fz[i] = sfz;
    tx[i] = -ri * stx, ty[i] = -ri * sty, tz[i] = -ri * stz;
  }

  const std::uint32_t* roff = nl.rev_offset.data();
  const std::uint32_t* rp = nl.rev_pair.data();
#pragma omp parallel for schedule(static)
  for (std::int64_t j = 0; j < n; ++j) {
    double sfx = 0, sfy = 0, sfz = 0, stx = 0, sty = 0, stz = 0;
    for (auto q = roff[j]; q < roff[j + 1]; ++q) {
      const auto k = rp[q];
      sfx += pf[3 * k], sfy += pf[3 * k + 1], sfz += pf[3 * k + 2];
      stx += pt[3 * k], sty += pt[3 * k + 1], stz += pt[3 * k + 2];
    }
    const double rj = rad[j];
    fx[j] -= sfx, fy[j] -= sfy, fz[j] -= sfz;
    tx[j] -= rj * stx, ty[j] -= rj * sty, tz[j] -= rj * stz;
    if (part[j] == 0) fz[j] -= mass[j] * gravity;  // LAMMPS fix gravity: after the pair forces
  }
  return {contacts, free_contacts, max_overlap, sliding};
}

}  // namespace sfs::sim
