#include "report/departures.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "core/paper.hpp"
#include "report/format.hpp"

namespace sfs::report {

namespace {

bool differs(double ours, double paper) { return std::fabs(ours - paper) > 1e-9 * std::max(1.0, std::fabs(paper)); }

}  // namespace

std::vector<Departure> departures_from_paper(const Preset& p) {
  std::vector<Departure> out;
  const auto add = [&](std::string key, double ours, std::string paper, std::string effect) {
    out.push_back({std::move(key), format_setting(ours), std::move(paper), std::move(effect)});  // as written
  };
  const auto& m = p.material;
  if (differs(m.kn, paper::kn)) {
    const double ratio = paper::kn / m.kn;
    add("material.kn", m.kn, format_setting(paper::kn),
        ratio > 1 ? "contacts " + format_setting(ratio, 3) +
                        "x softer: larger overlaps and a longer collision time, which allow a larger time step"
                  : "contacts stiffer than the paper's");
  }
  if (differs(m.gamma_n, paper::gamma_n))
    add("material.gamma_n", m.gamma_n, format_setting(paper::gamma_n),
        "normal damping; scaled as kn^(3/5) it keeps the paper's restitution at every impact speed");
  if (differs(m.gamma_t, paper::gamma_t)) add("material.gamma_t", m.gamma_t, "0", "tangential damping, absent in the paper");
  if (differs(m.kt_over_kn, paper::kt_over_kn)) add("material.kt_over_kn", m.kt_over_kn, "2/7", "tangential stiffness ratio");
  if (differs(m.friction, paper::friction)) add("material.friction", m.friction, "0.5", "microscopic friction coefficient");
  if (differs(m.polydispersity, paper::polydispersity))
    add("material.polydispersity", m.polydispersity, "0 (mono-disperse)", "polydisperse grains");
  if (differs(p.integration.dt, paper::dt)) add("integration.dt", p.integration.dt, format_setting(paper::dt), "time step");
  const auto grains = static_cast<double>(p.geometry.grains);
  if (grains < paper::grains_min || grains > paper::grains_max)
    add("geometry.grains", grains, "80000-100000", "a smaller packing: lower filling height, fewer cells in the zone");
  const auto& s = p.sampling;
  if (differs(s.bin, paper::bin)) add("sampling.bin", s.bin, "0.9", "cross-section resolution");
  if (differs(p.analysis.I_cut, paper::I_cut))
    add("analysis.I_cut", p.analysis.I_cut, format_number(paper::I_cut), "boundary of the fluctuation-fluidized zone");

  if (p.geometry.type == GeometryType::linear) {
    const auto& g = p.geometry.linear;
    if (differs(g.length_y, paper::linear_length_y))
      add("geometry.linear.length_y", g.length_y, format_setting(paper::linear_length_y), "periodic length along the split");
    if (differs(g.width_x, paper::linear_width_x))
      add("geometry.linear.width_x", g.width_x, format_setting(paper::linear_width_x),
          "a narrower cell: side walls closer to the shear zone");
    const double v = std::fabs(p.driving.velocity);
    if (v > paper::linear_velocity * (1 + 1e-9) || v < paper::linear_velocity_min * (1 - 1e-9))
      add("driving.velocity", p.driving.velocity, "0.005-0.05",
          v > paper::linear_velocity ? format_setting(v / paper::linear_velocity, 3) +
                                           "x faster driving: higher inertial numbers, a more fluidized cell"
                                     : "slower driving than the paper's range");
    if (s.t_end < paper::linear_t_start)
      add("sampling.t_end", s.t_end, "7150-9150 (window)",
          "a young flow: the plates have slid " + format_number(std::fabs(p.driving.velocity) * s.t_end, 3) +
              " d past each other by the end of the window, against the paper's " +
              format_number(paper::linear_velocity * paper::linear_t_end, 3) + " d");
  } else {
    const auto& g = p.geometry.cylindrical;
    const double w = std::fabs(p.driving.omega);
    if (w > paper::cylinder_omega * (1 + 1e-9) || w < paper::cylinder_omega_min * (1 - 1e-9))
      add("driving.omega", p.driving.omega, "0.005-0.015", "disc rate outside the paper's range");
    if (g.rotating != "disc") out.push_back({"geometry.cylindrical.rotating", g.rotating, "disc", "the outer part turns"});
    if (s.t_end < paper::cylinder_t_start)
      add("sampling.t_end", s.t_end, "8000-10000 (window)",
          "a young flow: the disc has turned " + format_number(w * s.t_end / (2 * std::numbers::pi), 3) +
              " times by the end of the window, against the paper's ~24");
  }
  return out;
}

}  // namespace sfs::report
