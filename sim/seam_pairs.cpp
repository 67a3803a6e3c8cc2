#include "sim/seam_pairs.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <unordered_map>

namespace sfs::sim {

SeamPairs find_seam_pairs(const Particles& p, const Domain& d, double skin) {
  SeamPairs out;
  const Sector& sec = d.sector;
  if (!sec.has_seam()) return out;
  const std::size_t n = p.size();
  double rmax = 0.0;
  for (std::size_t i = 0; i < n; ++i) rmax = std::max(rmax, p.radius[i]);
  const double cutoff = 2.0 * rmax + skin;
  // The far face's grains, rotated back by one sector angle, lie just outside face 0: their
  // images that face 0's grains may touch. Both sets lie within a cutoff of the plane y = 0,
  // so a grid over (x, z) with cells of a cutoff finds every candidate in 3 x 3 cells.
  const Sector::Rotation back = sec.rotation(-1);
  struct Image {
    double x, y, z;
    std::uint32_t grain;
  };
  std::vector<Image> images;
  std::vector<std::uint32_t> face_0;
  for (std::size_t i = 0; i < n; ++i) {
    if (sec.near_far_face(p.x[i], p.y[i], cutoff)) {
      double x = p.x[i], y = p.y[i];
      back.apply(x, y);
      images.push_back({x, y, p.z[i], static_cast<std::uint32_t>(i)});
    }
    if (sec.near_face_0(p.x[i], p.y[i], cutoff)) face_0.push_back(static_cast<std::uint32_t>(i));
  }
  if (images.empty() || face_0.empty()) return out;
  const auto cell = [cutoff](double v) { return static_cast<std::int64_t>(std::floor(v / cutoff)); };
  const auto key = [](std::int64_t cx, std::int64_t cz) { return (cx << 32) ^ (cz & 0xffffffff); };
  std::unordered_map<std::int64_t, std::vector<std::uint32_t>> grid;  // cell -> images (indices)
  for (std::uint32_t k = 0; k < images.size(); ++k) grid[key(cell(images[k].x), cell(images[k].z))].push_back(k);

  struct Found {
    std::uint32_t owner, partner;
    std::int8_t image;
  };
  std::vector<Found> found;
  for (const std::uint32_t a : face_0) {
    const std::int64_t cx = cell(p.x[a]), cz = cell(p.z[a]);
    for (std::int64_t ox = -1; ox <= 1; ++ox)
      for (std::int64_t oz = -1; oz <= 1; ++oz) {
        const auto it = grid.find(key(cx + ox, cz + oz));
        if (it == grid.end()) continue;
        for (const std::uint32_t k : it->second) {
          const Image& b = images[k];
          if (b.grain == a || (p.part[a] != 0 && p.part[b.grain] != 0)) continue;
          const double dx = p.x[a] - b.x, dy = p.y[a] - b.y, dz = p.z[a] - b.z;
          const double rc = p.radius[a] + p.radius[b.grain] + skin;
          if (dx * dx + dy * dy + dz * dz >= rc * rc) continue;
          // a sees b through R(-1); b, as the owner, sees a through R(+1).
          if (a < b.grain)
            found.push_back({a, b.grain, -1});
          else
            found.push_back({b.grain, a, +1});
        }
      }
  }
  std::sort(found.begin(), found.end(),
            [](const Found& u, const Found& v) { return u.owner != v.owner ? u.owner < v.owner : u.partner < v.partner; });
  found.erase(std::unique(found.begin(), found.end(),
                          [](const Found& u, const Found& v) { return u.owner == v.owner && u.partner == v.partner; }),
              found.end());
  for (const Found& f : found) {
    out.owner.push_back(f.owner);
    out.partner.push_back(f.partner);
    out.image.push_back(f.image);
  }
  out.history.assign(3 * out.size(), 0.0);
  return out;
}

std::vector<std::int16_t> fold_into_sector(Particles& p, const Domain& d) {
  std::vector<std::int16_t> folds;
  const Sector& sec = d.sector;
  if (!sec.has_seam()) return folds;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const int m = sec.fold_steps(p.x[i], p.y[i]);
    if (m == 0) continue;
    if (folds.empty()) {
      std::int64_t max_id = 0;
      for (const auto id : p.id) max_id = std::max(max_id, id);
      folds.assign(static_cast<std::size_t>(max_id) + 1, 0);
    }
    const Sector::Rotation r = sec.rotation(m);
    r.apply(p.x[i], p.y[i]);
    r.apply(p.vx[i], p.vy[i]);
    r.apply(p.wx[i], p.wy[i]);
    if (p.is_wall(i)) r.apply(p.x0[i], p.y0[i]);
    folds[static_cast<std::size_t>(p.id[i])] = static_cast<std::int16_t>(m);
  }
  return folds;
}

}  // namespace sfs::sim
