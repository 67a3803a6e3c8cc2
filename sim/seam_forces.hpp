#pragma once
// The forces of the pairs across a sector's seam (docs/design.md §17), after the interior
// pairs' force loop. Each pair is the interior pair of its owner i and the image of its
// partner j (sim/sector.hpp): the partner's position, velocity and angular velocity are
// rotated by the pair's image into i's frame, the law runs on them exactly as in the force
// loop, and j's share (the opposite force and its torque) is rotated back into j's frame.
// The pairs are split into one contiguous chunk per thread, each into its own buffers, which
// are then joined in chunk order: the extras come out in pair order, as from one serial pass,
// and the sums are the same bits on any thread count.
#include <algorithm>
#include <cstdint>
#include <omp.h>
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

/// The fewest seam pairs per thread of the pass: a parallel region costs a few microseconds,
/// about as much as 50 pairs, so a seam of a few pairs stays on one thread.
inline constexpr std::size_t seam_pairs_per_thread = 48;

/// One thread's buffers of the seam pass, kept from step to step (nothing is allocated once
/// they have grown); each on its own cache lines, as its thread appends to it.
struct alignas(64) SeamPart {
  ForceStats st;
  GrainExtras extras;
  std::vector<SeamContact> kept;
};

/// Seam pairs k in [begin, end) into part: their forces and torques, statistics and (when
/// keep) touching pairs; advances their springs when Update.
template <bool Update, ContactLaw Law>
void seam_chunk(const Law& law, const Particles& p, SeamPairs& seam, const Sector& sec, double dt, std::size_t begin,
                std::size_t end, bool keep, SeamPart& part) {
  ForceStats st;
  part.extras.clear();
  part.kept.clear();
  for (std::size_t k = begin; k < end; ++k) {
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
    part.extras.add(static_cast<std::uint32_t>(i), fi, lever_i);
    // j's share in j's frame (the opposite force; the same torque's sign, as the force loop's).
    const Sector::Rotation to_j = sec.rotation(-seam.image[k]);
    double f[3] = {out.fx, out.fy, out.fz}, tor[3] = {out.tx, out.ty, out.tz};
    to_j.apply(f), to_j.apply(tor);
    const double fj[3] = {-f[0], -f[1], -f[2]}, lever_j[3] = {rj * tor[0], rj * tor[1], rj * tor[2]};
    part.extras.add(static_cast<std::uint32_t>(j), fj, lever_j);
    ++st.contacts;
    st.free_contacts += !wall_i && !wall_j;
    st.max_overlap = std::max(st.max_overlap, out.overlap);
    st.sliding += out.capped != 0.0;
    if (keep) part.kept.push_back({static_cast<std::uint32_t>(k), {out.fx, out.fy, out.fz}, {in.g.dx, in.g.dy, in.g.dz}});
  }
  part.st = st;
}

/// The seam pairs' forces and torques, into out (added to the grains as their forces become
/// final), and their statistics into st; advances their springs when Update. A pair that does not
/// touch forgets its spring, as in the force loop. kept (if not null) receives the touching
/// pairs. parts holds the threads' buffers between calls.
template <bool Update, ContactLaw Law>
void seam_forces(const Law& law, const Particles& p, SeamPairs& seam, const Sector& sec, double dt, ForceStats& st,
                 GrainExtras& out_forces, std::vector<SeamContact>* kept, std::vector<SeamPart>& parts) {
  if (kept != nullptr) kept->clear();
  const std::size_t n = seam.size();
  if (n == 0) return;
  const int team =
      static_cast<int>(std::clamp<std::size_t>(n / seam_pairs_per_thread, 1, static_cast<std::size_t>(omp_get_max_threads())));
  if (parts.size() < static_cast<std::size_t>(team)) parts.resize(static_cast<std::size_t>(team));
  const bool keep = kept != nullptr;
  const auto nt = static_cast<std::size_t>(team);
  if (team == 1) {
    seam_chunk<Update>(law, p, seam, sec, dt, 0, n, keep, parts[0]);
  } else {
#pragma omp parallel num_threads(team)
    {
      const auto t = static_cast<std::size_t>(omp_get_thread_num());
      if (t < nt) seam_chunk<Update>(law, p, seam, sec, dt, n * t / nt, n * (t + 1) / nt, keep, parts[t]);
    }
  }
  // Joined in chunk order: pair order, whatever the team.
  for (std::size_t t = 0; t < nt; ++t) {
    const SeamPart& part = parts[t];
    out_forces.append(part.extras);
    st += part.st;
    if (keep) kept->insert(kept->end(), part.kept.begin(), part.kept.end());
  }
}

}  // namespace sfs::sim
