#include "sim/sampler.hpp"

#include <algorithm>
#include <cmath>

namespace sfs::sim {

void collect_sample(const System& s, std::vector<GrainPoint>& grains, std::vector<ContactSegment>& contacts) {
  const auto& p = s.particles();
  grains.clear();
  contacts.clear();
  for (std::size_t i = 0; i < p.size(); ++i)
    if (p.part[i] == 0) grains.push_back({p.x[i], p.y[i], p.z[i], p.vx[i], p.vy[i], p.vz[i], p.mass[i], p.radius[i]});
  s.for_each_contact([&](std::size_t i, std::size_t j, const double* f, const double* del) {
    const double r = std::sqrt(del[0] * del[0] + del[1] * del[1] + del[2] * del[2]);
    const double n[3] = {del[0] / r, del[1] / r, del[2] / r};
    const double delta = p.radius[i] + p.radius[j] - r;
    // Contact point: the middle of the overlap, R_i - delta/2 from i's centre towards j.
    const double arm = p.radius[i] - 0.5 * delta;
    const double xi[3] = {p.x[i], p.y[i], p.z[i]};
    const double c[3] = {xi[0] - arm * n[0], xi[1] - arm * n[1], xi[2] - arm * n[2]};
    ContactSegment seg{};
    const bool wall_i = p.part[i] != 0, wall_j = p.part[j] != 0;
    if (!wall_i && !wall_j) {
      for (int k = 0; k < 3; ++k) seg.a[k] = xi[k], seg.b[k] = xi[k] - del[k], seg.c[k] = c[k], seg.f[k] = f[k];
    } else if (!wall_i) {
      for (int k = 0; k < 3; ++k) seg.a[k] = xi[k], seg.b[k] = c[k], seg.c[k] = c[k], seg.f[k] = f[k];
    } else {
      // j is the free grain: its centre is c + (R_j - delta/2) n ... from the contact point along -n.
      const double xj[3] = {xi[0] - del[0], xi[1] - del[1], xi[2] - del[2]};
      for (int k = 0; k < 3; ++k) seg.a[k] = xj[k], seg.b[k] = c[k], seg.c[k] = c[k], seg.f[k] = -f[k];
    }
    contacts.push_back(seg);
  });
}

double pile_top(const System& s) {
  const auto& p = s.particles();
  double top = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i)
    if (p.part[i] == 0) top = std::max(top, p.z[i] + p.radius[i]);
  return top;
}

}  // namespace sfs::sim
