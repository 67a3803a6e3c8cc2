#pragma once
// The contact law of the paper (Silbert et al. 2001; DESIGN.md "Contact model"), written
// once as a stateless evaluator (HOOMD-blue's evaluator shape): the force loop is a
// template over the law, and the law knows nothing of neighbour lists or storage.
//
// Conventions (DESIGN.md): for grains i, j, r_ij = x_i - x_j, n = r_ij / r, overlap
// delta = R_i + R_j - r. Hertz factor h = sqrt(delta R_eff / (d/4)) (= sqrt(delta/d) for
// equal grains). Normal force on i: F_n = h (k_n delta - m_eff gamma_n v_n) n with
// v_n = (v_i - v_j).n. Tangential: v_t = (v_i - v_j) - v_n n - (R_i w_i + R_j w_j) x n,
// history xi += v_t dt kept in the tangent plane, F_t = -h (k_t xi + m_eff gamma_t v_t),
// Coulomb cap |F_t| <= mu |F_n| with xi rescaled to the capped force.
// Torques: T_i = -R_i n x F_t and T_j = -R_j n x F_t.
// The arithmetic follows LAMMPS pair gran/hertz/history (2021) step by step so the
// two agree to round-off; LAMMPS's sqrt(delta R_eff) factor absorbs our 1/sqrt(d/4)
// into doubled k_n, gamma_n (DESIGN.md).
#include <cmath>
#include <numbers>

namespace sfs::sim {

struct Vec3 {
  double x = 0, y = 0, z = 0;
};

struct HertzMindlinParams {
  double kn = 2.0e5;           ///< [m g/d]
  double kt = 2.0e5 * 2 / 7.;  ///< [m g/d]
  double gamma_n = 50.0;       ///< [sqrt(g/d)]
  double gamma_t = 0.0;        ///< [sqrt(g/d)]
  double mu = 0.5;
  double d_ref = 1.0;          ///< the d in the Hertz factor [d]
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
  double fn_mag;   ///< |F_n|, for diagnostics and the Coulomb test
  double overlap;  ///< delta
  bool sliding;    ///< the Coulomb cap was active
};

class HertzMindlin {
public:
  explicit HertzMindlin(const HertzMindlinParams& p)
      : p_(p),
        // LAMMPS-form constants: h k_n = sqrt(delta R_eff) (k_n / sqrt(d/4)).
        kn_(p.kn / std::sqrt(p.d_ref / 4.0)),
        kt_(p.kt / std::sqrt(p.d_ref / 4.0)),
        gn_(p.gamma_n / std::sqrt(p.d_ref / 4.0)),
        gt_(p.gamma_t / std::sqrt(p.d_ref / 4.0)) {}

  [[nodiscard]] const HertzMindlinParams& params() const { return p_; }

  /// The Hertz factor h of DESIGN.md.
  [[nodiscard]] static double hertz_factor(double delta, double r_eff, double d_ref = 1.0) {
    return std::sqrt(delta * r_eff / (d_ref / 4.0));
  }

  /// Evaluates one touching pair. xi is the pair's tangential history (3 doubles,
  /// oriented for i); it is advanced by v_t dt and projected/rescaled only when
  /// update_history is true, so evaluating forces alone never changes a trajectory.
  ContactOutput evaluate(const ContactInput& c, double* xi, double dt, bool update_history) const {
    const double r = std::sqrt(c.rsq);
    const double rinv = 1.0 / r;
    const double rsqinv = 1.0 / c.rsq;
    const double radsum = c.ri + c.rj;

    const double vnnr = c.dv.x * c.del.x + c.dv.y * c.del.y + c.dv.z * c.del.z;
    const double vn1 = c.del.x * vnnr * rsqinv;
    const double vn2 = c.del.y * vnnr * rsqinv;
    const double vn3 = c.del.z * vnnr * rsqinv;
    const double vt1 = c.dv.x - vn1;
    const double vt2 = c.dv.y - vn2;
    const double vt3 = c.dv.z - vn3;
    const double wr1 = c.wsum.x * rinv;
    const double wr2 = c.wsum.y * rinv;
    const double wr3 = c.wsum.z * rinv;

    const double damp = c.meff * gn_ * vnnr * rsqinv;
    double ccel = kn_ * (radsum - r) * rinv - damp;
    const double polyhertz = std::sqrt((radsum - r) * c.ri * c.rj / radsum);
    ccel *= polyhertz;

    const double vtr1 = vt1 - (c.del.z * wr2 - c.del.y * wr3);
    const double vtr2 = vt2 - (c.del.x * wr3 - c.del.z * wr1);
    const double vtr3 = vt3 - (c.del.y * wr1 - c.del.x * wr2);

    double s0 = xi[0], s1 = xi[1], s2 = xi[2];
    if (update_history) {
      s0 += vtr1 * dt;
      s1 += vtr2 * dt;
      s2 += vtr3 * dt;
    }
    const double shrmag = std::sqrt(s0 * s0 + s1 * s1 + s2 * s2);
    // Keep the history in the tangent plane (the pair has rotated since it was stored).
    const double rsht = (s0 * c.del.x + s1 * c.del.y + s2 * c.del.z) * rsqinv;
    if (update_history) {
      s0 -= rsht * c.del.x;
      s1 -= rsht * c.del.y;
      s2 -= rsht * c.del.z;
    }

    bool sliding = false;
    double fs1 = -polyhertz * (kt_ * s0 + c.meff * gt_ * vtr1);
    double fs2 = -polyhertz * (kt_ * s1 + c.meff * gt_ * vtr2);
    double fs3 = -polyhertz * (kt_ * s2 + c.meff * gt_ * vtr3);

    const double fs = std::sqrt(fs1 * fs1 + fs2 * fs2 + fs3 * fs3);
    const double fn = p_.mu * std::fabs(ccel * r);
    if (fs > fn) {
      sliding = true;
      if (shrmag != 0.0) {
        // Rescale the spring so that it alone (plus damping) gives the capped force.
        const double ratio = fn / fs;
        const double damp_t = kt_ > 0 ? c.meff * gt_ / kt_ : 0.0;
        s0 = ratio * (s0 + damp_t * vtr1) - damp_t * vtr1;
        s1 = ratio * (s1 + damp_t * vtr2) - damp_t * vtr2;
        s2 = ratio * (s2 + damp_t * vtr3) - damp_t * vtr3;
        fs1 *= ratio;
        fs2 *= ratio;
        fs3 *= ratio;
      } else {
        fs1 = fs2 = fs3 = 0.0;
      }
    }
    if (update_history) {
      xi[0] = s0;
      xi[1] = s1;
      xi[2] = s2;
    }

    ContactOutput out;
    out.f = {c.del.x * ccel + fs1, c.del.y * ccel + fs2, c.del.z * ccel + fs3};
    out.tor = {rinv * (c.del.y * fs3 - c.del.z * fs2), rinv * (c.del.z * fs1 - c.del.x * fs3),
               rinv * (c.del.x * fs2 - c.del.y * fs1)};
    out.fn_mag = std::fabs(ccel * r);
    out.overlap = radsum - r;
    out.sliding = sliding;
    return out;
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
  double kn_, kt_, gn_, gt_;
};

}  // namespace sfs::sim
