#pragma once
// What a contact law and the loops that call it exchange, one touching pair at a time
// (docs/design.md §4): plain doubles only, so that inside a vectorised loop over a batch
// the compiler keeps every member in a vector register (no bool, no branch; the batch's
// arrays are loaded into them and stored back member by member). The force loop
// (force_loop.hpp) and any law (hertz_mindlin.hpp) include this, not each other.
#include <concepts>

#include "core/exact_fp_guard.hpp"

namespace sfs::sim {

/// A touching pair's geometry: del = x_i - x_j (periodic image applied), rsq = |del|^2,
/// already known to be < (R_i + R_j)^2, and the radii.
struct PairGeometry {
  double dx, dy, dz, rsq, ri, rj;
};
/// A grain against a flat wall: (dx, dy, dz) = the centre minus its foot point on the wall
/// (length < R_i), and R_i.
struct WallGeometry {
  double dx, dy, dz, ri;
};
/// Relative motion: dv = v_i - v_j, ws = R_i w_i + R_j w_j, and m_eff.
struct PairMotion {
  double dvx, dvy, dvz, wsx, wsy, wsz, meff;
};
/// The tangential spring xi of a pair (its history), oriented for i.
struct Spring {
  double x, y, z;
};
/// The law's result: the force on i, tor = n x F_t (torque -R_i tor on i, -R_j tor on j),
/// the overlap, and capped = 1 where the Coulomb cap was active, else 0.
struct PairForce {
  double fx, fy, fz, tx, ty, tz, overlap, capped;
};

/// What the force loop (force_loop.hpp) needs of a contact law: the law of a touching pair
/// on the structs above, for a spring that is advanced (Update = true) or only read, and
/// m_eff of a pair given which grains are glued wall grains. kernel must be branch-free and
/// always inlined (the loop over a batch vectorises it) and must set every member of
/// PairForce (the loop reads them all). The law is copied into each evaluation, so it holds
/// constants only. HertzMindlin also provides what System's flat walls (wall_kernel) and
/// `lammps import` (history_from_tangential) use; a second law would need those too.
template <class L>
concept ContactLaw = std::copy_constructible<L> &&
    requires(const L& law, const PairGeometry& g, const PairMotion& m, double dt, Spring& s, PairForce& out,
             double mass, bool wall) {
      law.template kernel<true>(g, m, dt, s, out);
      law.template kernel<false>(g, m, dt, s, out);
      { L::effective_mass(mass, mass, wall, wall) } -> std::convertible_to<double>;
    };

}  // namespace sfs::sim
