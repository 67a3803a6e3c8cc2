#include "sim/sector.hpp"

#include <stdexcept>
#include <string>

#include "core/preset.hpp"

namespace sfs::sim {

Sector::Sector(double degrees) {
  if (!sector_divides_full_turn(degrees))
    throw std::invalid_argument("a sector's angle must divide 360 degrees, not " + std::to_string(degrees));
  copies_ = static_cast<int>(std::lround(360.0 / degrees));  // as CylindricalGeometry::sector_angle
  cos_.assign(static_cast<std::size_t>(copies_), 1.0);
  sin_.assign(static_cast<std::size_t>(copies_), 0.0);
  for (int m = 1; m < copies_; ++m) {
    const double a = 2.0 * std::numbers::pi * m / copies_;
    cos_[static_cast<std::size_t>(m)] = std::cos(a);
    sin_[static_cast<std::size_t>(m)] = std::sin(a);
  }
  far_c_ = copies_ > 1 ? cos_[1] : 1.0;
  far_s_ = copies_ > 1 ? sin_[1] : 0.0;
}

Sector::Rotation Sector::rotation(int m) const {
  const int k = ((m % copies_) + copies_) % copies_;
  if (k == 0) return {};
  return {cos_[static_cast<std::size_t>(k)], sin_[static_cast<std::size_t>(k)], false};
}

int Sector::fold_steps(double x, double y) const {
  if (!has_seam() || (above_face_0(x, y) >= 0.0 && below_far_face(x, y) > 0.0)) return 0;
  double phi = std::atan2(y, x);
  if (phi < 0.0) phi += 2.0 * std::numbers::pi;
  const int inside = static_cast<int>(std::floor(phi / angle()));  // the copy of the sector it lies in
  int m = -inside;  // rotating by -inside angles brings it home; as the nearer of the two ways round
  m = ((m % copies_) + copies_) % copies_;
  if (2 * m > copies_) m -= copies_;
  return m;
}

double Sector::smallest_interaction_radius(double degrees, double cutoff) {
  if (!sector_divides_full_turn(degrees) || degrees >= 360.0) return 0.0;
  const double half = 0.5 * degrees * std::numbers::pi / 180.0;
  return cutoff / std::sin(half);
}

}  // namespace sfs::sim
