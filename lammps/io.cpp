#include "lammps/io.hpp"

#include <cmath>
#include <fstream>
#include <iomanip>
#include <numbers>
#include <sstream>

#include "core/atomic_file.hpp"
#include "core/errors.hpp"

namespace sfs::lammps {

using namespace sfs::sim;  // the bridge speaks the engine's types throughout

namespace {
std::string g17(double v) {
  std::ostringstream s;
  s << std::setprecision(17) << v;
  return s.str();
}
}  // namespace

std::string lammps_pair_style(const HertzMindlinParams& law) {
  const double f = 1.0 / law.lammps_divisor();
  const bool damp_t = law.gamma_t > 0.0;
  return "pair_style gran/hertz/history " + g17(f * law.kn) + " " + g17(f * law.kt) + " " +
         g17(f * law.gamma_n) + " " + g17(f * law.gamma_t) + " " + g17(law.mu) + " " +
         (damp_t ? "1" : "0");
}

std::string lammps_fix_wall(const HertzMindlinParams& law, const PlaneWall& w) {
  std::string style = lammps_pair_style(law);
  style = style.substr(std::string("pair_style gran/hertz/history ").size());
  static const char* planes[3] = {"xplane", "yplane", "zplane"};
  const std::string pos = g17(w.position);
  std::string out = "wall/gran hertz/history " + style + " " + planes[w.axis] + " " +
                    (w.side > 0 ? pos + " NULL" : "NULL " + pos);
  static const char* dims[3] = {"x", "y", "z"};
  for (int c = 0; c < 3; ++c)
    if (w.velocity[c] != 0.0) out += std::string(" shear ") + dims[c] + " " + g17(w.velocity[c]);
  return out + " contacts";
}

std::string lammps_plane_fix_id(std::size_t k) { return "plane" + std::to_string(k); }

std::string lammps_fix_move(const WallMotion& m) {
  switch (m.kind) {
    case WallMotion::Kind::fixed: return "linear 0 0 0";
    case WallMotion::Kind::translate: return "linear " + g17(m.vx) + " " + g17(m.vy) + " " + g17(m.vz);
    case WallMotion::Kind::rotate: {
      if (m.omega == 0.0) return "linear 0 0 0";
      const double period = 2.0 * std::numbers::pi / std::fabs(m.omega);
      return "rotate " + g17(m.cx) + " " + g17(m.cy) + " 0 0 0 " + (m.omega > 0 ? "1" : "-1") + " " +
             g17(period);
    }
  }
  return "linear 0 0 0";
}

std::string lammps_cell_commands(const System& s, const std::string& data_file, const std::string& before_read) {
  std::ostringstream o;
  o << std::setprecision(17);
  const auto& d = s.domain();
  o << "units           lj\natom_style      sphere\n"
    << "boundary        " << (d.periodic_x ? "p" : "f") << " " << (d.periodic_y ? "p" : "f") << " f\n"
    << "comm_modify     vel yes\n"
    << before_read << "read_data       " << data_file << "\n"
    << lammps_pair_style(s.config().law) << "\npair_coeff      * *\n"
    << "neighbor        " << s.config().skin << " bin\n"
    << "neigh_modify    delay 0 every 1 check yes\n"
    << "group           free type 1\ngroup           walls subtract all free\n";
  const int types = lammps_atom_types(s);
  for (int k = 1; k < types; ++k) o << "group           w" << k << " type " << k + 1 << "\n";
  if (types > 1)
    o << "neigh_modify    exclude group walls walls   # glued wall grains never interact\n"
      << "fix             freeze walls freeze\n";
  for (std::size_t k = 0; k < s.planes().size(); ++k)
    o << "fix             " << lammps_plane_fix_id(k) << " free " << lammps_fix_wall(s.config().law, s.planes()[k]) << "\n";
  o << "fix             integrate free nve/sphere\n"
    << "fix             gravity free gravity " << s.config().gravity << " vector 0 0 -1\n"
    << "timestep        " << s.config().dt << "\n";
  return o.str();
}

std::string lammps_move_commands(const System& s) {
  std::ostringstream o;
  const int types = lammps_atom_types(s);
  for (int k = 1; k < types; ++k)
    if (k < static_cast<int>(s.walls().size()))
      o << "fix             move" << k << " w" << k << " move " << lammps_fix_move(s.walls()[k]) << "   # "
        << s.walls()[k].name << "\n";
  return o.str();
}

int lammps_atom_types(const System& s) {
  int maxpart = 0;
  for (auto k : s.particles().part) maxpart = std::max(maxpart, static_cast<int>(k));
  return std::max(1 + maxpart, static_cast<int>(s.walls().size()));
}

void write_lammps_data(const System& s, const std::filesystem::path& path) {
  const auto& p = s.particles();
  const auto& d = s.domain();
  double lo[3] = {1e300, 1e300, 1e300}, hi[3] = {-1e300, -1e300, -1e300};
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double c[3] = {p.x[i], p.y[i], p.z[i]};
    for (int a = 0; a < 3; ++a) lo[a] = std::min(lo[a], c[a]), hi[a] = std::max(hi[a], c[a]);
  }
  for (int a = 0; a < 3; ++a) {
    lo[a] = std::max(lo[a] - 2.0, d.lo[a]);
    hi[a] = std::min(hi[a] + 2.0, d.hi[a]);
  }
  if (d.periodic_x) lo[0] = 0.0, hi[0] = d.lx;
  if (d.periodic_y) lo[1] = 0.0, hi[1] = d.ly;
  std::ostringstream o;
  o << std::setprecision(17);
  o << "LAMMPS data file written by sfsreport (atom_style sphere)\n\n"
    << p.size() << " atoms\n"
    << lammps_atom_types(s) << " atom types\n\n"
    << lo[0] << " " << hi[0] << " xlo xhi\n"
    << lo[1] << " " << hi[1] << " ylo yhi\n"
    << lo[2] << " " << hi[2] << " zlo zhi\n\nAtoms # sphere\n\n";
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double dia = 2.0 * p.radius[i];
    // density such that LAMMPS's mass 4/3 pi r^3 rho equals ours
    const double rho = p.mass[i] / (4.0 * std::numbers::pi / 3.0 * p.radius[i] * p.radius[i] * p.radius[i]);
    o << p.id[i] + 1 << " " << 1 + static_cast<int>(p.part[i]) << " " << dia << " " << rho << " "
      << d.remap_x(p.x[i]) << " " << d.remap_y(p.y[i]) << " " << p.z[i] << "\n";
  }
  o << "\nVelocities\n\n";
  for (std::size_t i = 0; i < p.size(); ++i)
    o << p.id[i] + 1 << " " << p.vx[i] << " " << p.vy[i] << " " << p.vz[i] << " " << p.wx[i] << " "
      << p.wy[i] << " " << p.wz[i] << "\n";
  write_text_atomic(path, o.str());
}

}  // namespace sfs::lammps
