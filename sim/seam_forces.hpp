#pragma once
// The forces of the pairs across a sector's seam (docs/design.md §17), after the interior
// pairs' force loop. Each pair is the interior pair of its owner i and the image of its
// partner j (sim/sector.hpp): the partner's position, velocity and angular velocity are
// rotated by the pair's image into i's frame, the law runs on them exactly as in the force
// loop, and j's share (the opposite force and its torque) is rotated back into j's frame.
// One pass in pair order: the sums are the same bits on any thread count.
#include <algorithm>
#include <vector>

#include "sim/contact.hpp"
#include "sim/force_loop.hpp"
#include "sim/grain_extras.hpp"
#include "sim/particles.hpp"
#include "sim/seam_pairs.hpp"
#include "sim/sector.hpp"

namespace sfs::sim {

/// A touching seam pair of the last evaluation, for the sampler: the force on the owner and
/// del = x_i - R(image) x_j (the branch to the partner's image).
struct SeamContact {
  std::uint32_t pair;
  double f[3], del[3];
};

/// The geometry and motion of seam pair k as the law sees it (j's image in i's frame), and
/// whether it touches.
struct SeamPairInput {
  PairGeometry g;
  PairMotion m;
  bool touching;
};

[[nodiscard]] inline SeamPairInput seam_pair_input(const Particles& p, const SeamPairs& seam, const Sector& sec,
                                                   std::size_t k) {
  const std::size_t i = seam.owner[k], j = seam.partner[k];
  const Sector::Rotation to_i = sec.rotation(seam.image[k]);
  double xj[3] = {p.x[j], p.y[j], p.z[j]}, vj[3] = {p.vx[j], p.vy[j], p.vz[j]}, wj[3] = {p.wx[j], p.wy[j], p.wz[j]};
  to_i.apply(xj), to_i.apply(vj), to_i.apply(wj);
  SeamPairInput in{};
  const double dx = p.x[i] - xj[0], dy = p.y[i] - xj[1], dz = p.z[i] - xj[2];
  const double rsq = dx * dx + dy * dy + dz * dz;
  const double ri = p.radius[i], rj = p.radius[j];
  in.touching = rsq < (ri + rj) * (ri + rj);
  in.g = {dx, dy, dz, rsq, ri, rj};
  // The force loop's packed motion (PackedMotion): R w premultiplied per grain, then summed.
  const double wsi[3] = {ri * p.wx[i], ri * p.wy[i], ri * p.wz[i]}, wsj[3] = {rj * wj[0], rj * wj[1], rj * wj[2]};
  in.m = {p.vx[i] - vj[0], p.vy[i] - vj[1], p.vz[i] - vj[2], wsi[0] + wsj[0], wsi[1] + wsj[1], wsi[2] + wsj[2], 0.0};
  return in;
}

/// The seam pairs' forces and torques, into out (added to the grains as their forces become
/// final), and their statistics into st; advances their springs when Update. A pair that does not
/// touch forgets its spring, as in the force loop. kept (if not null) receives the touching
/// pairs.
template <bool Update, ContactLaw Law>
void seam_forces(const Law& law, const Particles& p, SeamPairs& seam, const Sector& sec, double dt, ForceStats& st,
                 GrainExtras& out_forces, std::vector<SeamContact>* kept) {
  if (kept != nullptr) kept->clear();
  for (std::size_t k = 0; k < seam.size(); ++k) {
    double* h = &seam.history[3 * k];
    SeamPairInput in = seam_pair_input(p, seam, sec, k);
    if (!in.touching) {
      h[0] = h[1] = h[2] = 0.0;
      continue;
    }
    const std::size_t i = seam.owner[k], j = seam.partner[k];
    const bool wall_i = p.is_wall(i), wall_j = p.is_wall(j);
    in.m.meff = Law::effective_mass(p.mass[i], p.mass[j], wall_i, wall_j);
    Spring s{h[0], h[1], h[2]};
    PairForce out{};
    law.template kernel<Update>(in.g, in.m, dt, s, out);
    if constexpr (Update) h[0] = s.x, h[1] = s.y, h[2] = s.z;
    const double ri = p.radius[i], rj = p.radius[j];
    const double fi[3] = {out.fx, out.fy, out.fz}, lever_i[3] = {ri * out.tx, ri * out.ty, ri * out.tz};
    out_forces.add(static_cast<std::uint32_t>(i), fi, lever_i);
    // j's share in j's frame (the opposite force; the same torque's sign, as the force loop's).
    const Sector::Rotation to_j = sec.rotation(-seam.image[k]);
    double f[3] = {out.fx, out.fy, out.fz}, tor[3] = {out.tx, out.ty, out.tz};
    to_j.apply(f), to_j.apply(tor);
    const double fj[3] = {-f[0], -f[1], -f[2]}, lever_j[3] = {rj * tor[0], rj * tor[1], rj * tor[2]};
    out_forces.add(static_cast<std::uint32_t>(j), fj, lever_j);
    ++st.contacts;
    st.free_contacts += !wall_i && !wall_j;
    st.max_overlap = std::max(st.max_overlap, out.overlap);
    st.sliding += out.capped != 0.0;
    if (kept != nullptr)
      kept->push_back({static_cast<std::uint32_t>(k), {out.fx, out.fy, out.fz}, {in.g.dx, in.g.dy, in.g.dz}});
  }
}

}  // namespace sfs::sim
