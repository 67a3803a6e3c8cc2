#include "sim/full_cell.hpp"

#include <algorithm>

namespace sfs::sim {

Particles full_cell_of(const Particles& p, const Sector& sector) {
  Particles out = p;
  if (!sector.has_seam()) return out;
  std::int64_t n = 0;  // one past the largest id: copy m's ids start at m n
  for (const auto id : p.id) n = std::max(n, id + 1);
  out.reserve(p.size() * static_cast<std::size_t>(sector.copies()));
  for (int m = 1; m < sector.copies(); ++m) {
    const Sector::Rotation r = sector.rotation(m);
    for (std::size_t i = 0; i < p.size(); ++i) {
      const auto k = out.add(p.x[i], p.y[i], p.z[i], p.radius[i], p.mass[i], p.part[i]);
      out.id[k] = p.id[i] + m * n;
      double* vectors[6][2] = {{&out.x[k], &out.y[k]},   {&out.vx[k], &out.vy[k]}, {&out.wx[k], &out.wy[k]},
                               {&out.fx[k], &out.fy[k]}, {&out.tx[k], &out.ty[k]}, {&out.x0[k], &out.y0[k]}};
      out.vx[k] = p.vx[i], out.vy[k] = p.vy[i], out.vz[k] = p.vz[i];
      out.wx[k] = p.wx[i], out.wy[k] = p.wy[i], out.wz[k] = p.wz[i];
      out.fx[k] = p.fx[i], out.fy[k] = p.fy[i], out.fz[k] = p.fz[i];
      out.tx[k] = p.tx[i], out.ty[k] = p.ty[i], out.tz[k] = p.tz[i];
      out.x0[k] = p.x0[i], out.y0[k] = p.y0[i], out.z0[k] = p.z0[i];
      for (auto& v : vectors) r.apply(*v[0], *v[1]);
    }
  }
  return out;
}

}  // namespace sfs::sim
