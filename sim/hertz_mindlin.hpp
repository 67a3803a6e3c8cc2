#pragma once
// The contact law of the paper (Silbert et al. 2001; design document §4), written
// once as a stateless evaluator (HOOMD-blue's evaluator shape): the force loop is a
// template over the law, and the law knows nothing of neighbour lists or storage.
//
// Conventions (design document §4): for grains i, j, r_ij = x_i - x_j, n = r_ij / r, overlap
// delta = R_i + R_j - r. Hertz factor h = sqrt(delta R_eff / (d/4)) (= sqrt(delta/d) for
// equal grains). Normal force on i: F_n = h (k_n delta - m_eff gamma_n v_n) n with
// v_n = (v_i - v_j).n. Tangential: v_t = (v_i - v_j) - v_n n - (R_i w_i + R_j w_j) x n,
// history xi += v_t dt kept in the tangent plane, F_t = -h (k_t xi + m_eff gamma_t v_t),
// Coulomb cap |F_t| <= mu |F_n| with xi rescaled to the capped force.
// Torques: T_i = -R_i n x F_t and T_j = -R_j n x F_t.
// The arithmetic follows LAMMPS pair gran/hertz/history (2021) step by step so the
// two agree to round-off; LAMMPS's sqrt(delta R_eff) factor absorbs our 1/sqrt(d/4)
// into doubled k_n, gamma_n (HertzMindlinParams::lammps_divisor).
#include <cmath>
#include <numbers>

#include "sim/contact.hpp"
#include "sim/vec3.hpp"

namespace sfs::sim {

struct HertzMindlinParams {
  double kn = 2.0e5;           ///< [m g/d]
  double kt = 2.0e5 * 2 / 7.;  ///< [m g/d]
  double gamma_n = 50.0;       ///< [sqrt(g/d)]
  double gamma_t = 0.0;        ///< [sqrt(g/d)]
  double mu = 0.5;
  double d_ref = 1.0;          ///< the d in the Hertz factor [d]
  /// LAMMPS writes the Hertz factor as sqrt(delta R_eff), ours is sqrt(delta R_eff / (d/4)):
  /// the same physics takes LAMMPS constants k_n / sqrt(d/4), gamma_n / sqrt(d/4) (k_n and
  /// gamma_n doubled for d = 1). The one home of that factor (design document §4).
  [[nodiscard]] double lammps_divisor() const { return std::sqrt(d_ref / 4.0); }
};

/// Per-pair inputs. delta = (x_i - x_j) with the periodic image already applied.
struct ContactInput {
  Vec3 del;        ///< x_i - x_j
  double rsq;      ///< |del|^2, already known to be < (R_i + R_j)^2
  Vec3 dv;         ///< v_i - v_j
  Vec3 wsum;       ///< R_i w_i + R_j w_j
  double ri, rj;   ///< radii
  double meff;     ///< m_i m_j/(m_i + m_j), or the free grain's mass against a wall grain
};

/// Per-pair outputs: force on i (j gets the opposite) and tor = n x F_t, so that the
/// torque on i is -R_i tor and on j is -R_j tor.
struct ContactOutput {
  Vec3 f;
  Vec3 tor;
  double overlap;  ///< delta
  bool sliding;    ///< the Coulomb cap was active
};

class HertzMindlin {
public:
  explicit HertzMindlin(const HertzMindlinParams& p)
      : p_(p),
        // LAMMPS-form constants: h k_n = sqrt(delta R_eff) (k_n / sqrt(d/4)).
        kn_(p.kn / p.lammps_divisor()),
        kt_(p.kt / p.lammps_divisor()),
        gn_(p.gamma_n / p.lammps_divisor()),
        gt_(p.gamma_t / p.lammps_divisor()),
        gt_over_kt_(kt_ > 0.0 ? gt_ / kt_ : 0.0) {}

  [[nodiscard]] const HertzMindlinParams& params() const { return p_; }

  /// m_eff of a pair; a glued wall grain is infinitely heavy, so against one it is the
  /// free grain's mass (LAMMPS: the frozen partner's mass drops out).
  [[nodiscard]] static double effective_mass(double mi, double mj, bool wall_i, bool wall_j) {
    return wall_i ? mj : (wall_j ? mi : mi * mj / (mi + mj));
  }

  /// The spring for which the law's tangential force, before the Coulomb cap, is fs: the
  /// inverse of F_t = -h (k_t xi + m_eff gamma_t v_t) for the pair's geometry and motion
  /// (`lammps import` recovers LAMMPS's stored springs with it).
  [[nodiscard]] Spring history_from_tangential(const PairGeometry& g, const PairMotion& m, const double fs[3]) const {
    const double r = std::sqrt(g.rsq);
    const double radsum = g.ri + g.rj;
    const double polyhertz = std::sqrt((radsum - r) * g.ri * g.rj / radsum);
    const ContactVelocity v = tangential_velocity(g.dx, g.dy, g.dz, 1.0 / g.rsq, 1.0 / r, m);
    const double vtr[3] = {v.vtr1, v.vtr2, v.vtr3};
    double s[3];
    for (int q = 0; q < 3; ++q) s[q] = -(fs[q] / polyhertz + m.meff * gt_ * vtr[q]) / kt_;
    return {s[0], s[1], s[2]};
  }

  /// The Hertz factor h (docs/design.md §4).
  [[nodiscard]] static double hertz_factor(double delta, double r_eff, double d_ref = 1.0) {
    return std::sqrt(delta * r_eff / (d_ref / 4.0));
  }

  /// The law, branch-free so that a loop over a batch of contacts vectorises
  /// (`#pragma omp simd`) and gives the same bits as one contact at a time. The spring is
  /// advanced, kept in the tangent plane and rescaled at the Coulomb cap only when `Update`
  /// is true: a template parameter, because a select on a run-time flag would not vectorise.
  template <bool Update>
  [[gnu::always_inline]] inline void kernel(const PairGeometry& g, const PairMotion& m, double dt,
                                            Spring& s, PairForce& out) const {
    const double r = std::sqrt(g.rsq);
    const double radsum = g.ri + g.rj;
    // Hertz factor sqrt(delta R_eff), R_eff = R_i R_j / (R_i + R_j), in LAMMPS's order.
    const double polyhertz = std::sqrt((radsum - r) * g.ri * g.rj / radsum);
    contact<Update>(Frame{g.dx, g.dy, g.dz, g.rsq, r, radsum - r, polyhertz}, m, dt, s, out);
    out.overlap = radsum - r;
  }

  /// A grain against a flat wall (LAMMPS fix wall/gran hertz/history): the wall is an
  /// infinitely large, infinitely heavy body, so R_eff = R_i and m_eff = m_i. The motion's
  /// dv is the grain's velocity minus the wall's, ws = R_i w_i. out.overlap is not set.
  template <bool Update>
  [[gnu::always_inline]] inline void wall_kernel(const WallGeometry& g, const PairMotion& m, double dt,
                                                 Spring& s, PairForce& out) const {
    const double rsq = g.dx * g.dx + g.dy * g.dy + g.dz * g.dz;
    const double r = std::sqrt(rsq);
    const double polyhertz = std::sqrt((g.ri - r) * g.ri);
    contact<Update>(Frame{g.dx, g.dy, g.dz, rsq, r, g.ri - r, polyhertz}, m, dt, s, out);
  }

  /// A contact's geometry once known: the separation, rsq, r, the overlap delta and the
  /// Hertz factor in LAMMPS's form.
  struct Frame {
    double dx, dy, dz, rsq, r, delta, polyhertz;
  };

  /// The law proper, once the contact's geometry is known. Sets all of out but overlap.
  template <bool Update>
  [[gnu::always_inline]] inline void contact(const Frame& c, const PairMotion& m, double dt, Spring& s,
                                             PairForce& out) const {
    const double dx = c.dx, dy = c.dy, dz = c.dz, r = c.r;
    const double rinv = 1.0 / r;
    const double rsqinv = 1.0 / c.rsq;
    const double meff = m.meff;

    const ContactVelocity v = tangential_velocity(dx, dy, dz, rsqinv, rinv, m);
    const double vtr1 = v.vtr1, vtr2 = v.vtr2, vtr3 = v.vtr3;

    const double damp = meff * gn_ * v.vnnr * rsqinv;
    double ccel = kn_ * c.delta * rinv - damp;
    ccel *= c.polyhertz;

    // History: advance by v_t dt, then project into the tangent plane (the pair has
    // rotated since it was stored). Its length before the projection decides, as in
    // LAMMPS, whether a capped spring can be rescaled. Every candidate value is computed
    // and then selected, never computed under a condition, so the compiler may
    // vectorise this body (a conditional FP operation counts as control flow).
    const double a0 = Update ? s.x + vtr1 * dt : s.x;
    const double a1 = Update ? s.y + vtr2 * dt : s.y;
    const double a2 = Update ? s.z + vtr3 * dt : s.z;
    const double shear_sq = a0 * a0 + a1 * a1 + a2 * a2;
    const double rsht = (a0 * dx + a1 * dy + a2 * dz) * rsqinv;
    const double p0 = a0 - rsht * dx, p1 = a1 - rsht * dy, p2 = a2 - rsht * dz;
    const double b0 = Update ? p0 : a0;
    const double b1 = Update ? p1 : a1;
    const double b2 = Update ? p2 : a2;

    const double fs1 = -c.polyhertz * (kt_ * b0 + meff * gt_ * vtr1);
    const double fs2 = -c.polyhertz * (kt_ * b1 + meff * gt_ * vtr2);
    const double fs3 = -c.polyhertz * (kt_ * b2 + meff * gt_ * vtr3);

    // Coulomb cap: |F_t| <= mu |F_n|, the spring rescaled to give the capped force.
    const double fs = std::sqrt(fs1 * fs1 + fs2 * fs2 + fs3 * fs3);
    const double fn = p_.mu * std::fabs(ccel * r);
    const bool cap = fs > fn;
    const bool spring = shear_sq != 0.0;
    const double ratio_any = fn / fs;  // inf or NaN where fs = 0: then never selected
    const double ratio = cap ? ratio_any : 1.0;
    const double dtm = meff * gt_over_kt_;
    const double r0 = ratio * (b0 + dtm * vtr1) - dtm * vtr1;
    const double r1 = ratio * (b1 + dtm * vtr2) - dtm * vtr2;
    const double r2 = ratio * (b2 + dtm * vtr3) - dtm * vtr3;
    const bool rescale = cap & spring;  // not &&: no short-circuit branch
    const double c0 = rescale ? r0 : b0;
    const double c1 = rescale ? r1 : b1;
    const double c2 = rescale ? r2 : b2;
    const double q1 = fs1 * ratio, q2 = fs2 * ratio, q3 = fs3 * ratio;
    const double g1 = cap ? (spring ? q1 : 0.0) : fs1;
    const double g2 = cap ? (spring ? q2 : 0.0) : fs2;
    const double g3 = cap ? (spring ? q3 : 0.0) : fs3;
    if constexpr (Update) {
      s.x = c0;
      s.y = c1;
      s.z = c2;
    }

    out.fx = dx * ccel + g1;
    out.fy = dy * ccel + g2;
    out.fz = dz * ccel + g3;
    out.tx = rinv * (dy * g3 - dz * g2);
    out.ty = rinv * (dz * g1 - dx * g3);
    out.tz = rinv * (dx * g2 - dy * g1);
    out.capped = cap ? 1.0 : 0.0;
  }

  /// v_n = (v_i - v_j).n times r, and the contact point's tangential velocity.
  struct ContactVelocity {
    double vnnr, vtr1, vtr2, vtr3;
  };

  /// v_n = (v_i - v_j).n times r (vnnr) and the contact-point tangential velocity
  /// v_t - (R_i w_i + R_j w_j) x n, in LAMMPS's order of operations.
  [[gnu::always_inline]] static inline ContactVelocity tangential_velocity(double dx, double dy, double dz,
                                                                         double rsqinv, double rinv,
                                                                         const PairMotion& m) {
    const double vnnr = m.dvx * dx + m.dvy * dy + m.dvz * dz;
    const double vt1 = m.dvx - dx * vnnr * rsqinv;
    const double vt2 = m.dvy - dy * vnnr * rsqinv;
    const double vt3 = m.dvz - dz * vnnr * rsqinv;
    const double wr1 = m.wsx * rinv;
    const double wr2 = m.wsy * rinv;
    const double wr3 = m.wsz * rinv;
    return {vnnr, vt1 - (dz * wr2 - dy * wr3), vt2 - (dx * wr3 - dz * wr1), vt3 - (dy * wr1 - dx * wr2)};
  }

  /// Evaluates one touching pair. xi is the pair's tangential history (3 doubles,
  /// oriented for i); it is advanced only when update_history is true, so evaluating
  /// forces alone never changes a trajectory.
  ContactOutput evaluate(const ContactInput& c, double* xi, double dt, bool update_history) const {
    const PairGeometry g{.dx = c.del.x, .dy = c.del.y, .dz = c.del.z, .rsq = c.rsq, .ri = c.ri, .rj = c.rj};
    const PairMotion m{.dvx = c.dv.x, .dvy = c.dv.y, .dvz = c.dv.z, .wsx = c.wsum.x, .wsy = c.wsum.y,
                       .wsz = c.wsum.z, .meff = c.meff};
    Spring s{xi[0], xi[1], xi[2]};
    PairForce f{};
    if (update_history)
      kernel<true>(g, m, dt, s, f);
    else
      kernel<false>(g, m, dt, s, f);
    xi[0] = s.x, xi[1] = s.y, xi[2] = s.z;  // unchanged unless update_history
    return {{f.fx, f.fy, f.fz}, {f.tx, f.ty, f.tz}, f.overlap, f.capped != 0.0};
  }

  /// Duration of a head-on collision of two grains of the given mass and radius at
  /// overlap scale delta, with the law linearised there (a damped spring of stiffness
  /// h k_n and damping rate h gamma_n): t_c = pi / sqrt(w0^2 - (h gamma_n / 2)^2).
  /// Used by the time-step rule dt <= t_c / 20.
  [[nodiscard]] double collision_time(double mass, double radius, double delta) const {
    const double meff = mass / 2.0;
    const double h = hertz_factor(delta, radius / 2.0, p_.d_ref);
    const double w0sq = h * p_.kn / meff;
    const double beta = 0.5 * h * p_.gamma_n;
    const double wsq = w0sq - beta * beta;
    return std::numbers::pi / std::sqrt(wsq > 0 ? wsq : w0sq);
  }

private:
  HertzMindlinParams p_;
  double kn_, kt_, gn_, gt_, gt_over_kt_;
};

static_assert(ContactLaw<HertzMindlin>);

}  // namespace sfs::sim
