#include "sim/sampler.hpp"

#include <algorithm>
#include <cmath>
#include <omp.h>
#include <utility>

#include "sim/simulation.hpp"

namespace sfs::sim {

namespace {
// contact_segment's body, inlined into collect_sample's loop over every contact.
[[gnu::always_inline]] inline cg::ContactSegment segment_of(const double xi[3], double ri, double rj, bool wall_i,
                                                            bool wall_j, const double f[3], const double del[3]) {
  const double r = std::sqrt(del[0] * del[0] + del[1] * del[1] + del[2] * del[2]);
  const double n[3] = {del[0] / r, del[1] / r, del[2] / r};
  const double delta = ri + rj - r;
  // Contact point: the middle of the overlap, R_i - delta/2 from i's centre towards j.
  const double arm = ri - 0.5 * delta;
  const double c[3] = {xi[0] - arm * n[0], xi[1] - arm * n[1], xi[2] - arm * n[2]};
  cg::ContactSegment seg{};
  if (!wall_i && !wall_j) {
    for (int k = 0; k < 3; ++k) seg.a[k] = xi[k], seg.b[k] = xi[k] - del[k], seg.c[k] = c[k], seg.f[k] = f[k];
  } else if (!wall_i) {
    for (int k = 0; k < 3; ++k) seg.a[k] = xi[k], seg.b[k] = c[k], seg.c[k] = c[k], seg.f[k] = f[k];
  } else {
    // j is the free grain: from its centre to the contact point, with the force on j.
    const double xj[3] = {xi[0] - del[0], xi[1] - del[1], xi[2] - del[2]};
    for (int k = 0; k < 3; ++k) seg.a[k] = xj[k], seg.b[k] = c[k], seg.c[k] = c[k], seg.f[k] = -f[k];
  }
  return seg;
}
}  // namespace

cg::ContactSegment contact_segment(const double xi[3], double ri, double rj, bool wall_i, bool wall_j, const double f[3],
                               const double del[3]) {
  return segment_of(xi, ri, rj, wall_i, wall_j, f, del);
}

namespace {

/// Fills `out` with the items of the indices [0, n) in index order, in parallel: each thread
/// takes a contiguous range of indices and counts its items (count(first, end)); after the
/// prefix sums, each writes them from its offset (fill(first, end, destination)). The same
/// vector, element for element, as a serial loop, for any thread count. The vector is sized
/// between the two parallel regions, so that a bad_alloc reaches the caller.
template <class T, class Count, class Fill>
void fill_in_order(std::size_t n, std::vector<T>& out, Count count, Fill fill) {
  const auto threads = static_cast<std::size_t>(omp_get_max_threads());
  const auto range = [&](std::size_t tid, std::size_t nt) { return std::pair{n * tid / nt, n * (tid + 1) / nt}; };
  std::vector<std::size_t> start(threads + 1, 0);
  std::size_t team = 1;
#pragma omp parallel num_threads(threads)
  {
    const auto nt = static_cast<std::size_t>(omp_get_num_threads()), tid = static_cast<std::size_t>(omp_get_thread_num());
    const auto [first, end] = range(tid, nt);
    start[tid + 1] = count(first, end);
    if (tid == 0) team = nt;
  }
  for (std::size_t t = 0; t < team; ++t) start[t + 1] += start[t];
  out.resize(start[team]);
#pragma omp parallel num_threads(team)
  {
    const auto tid = static_cast<std::size_t>(omp_get_thread_num());
    // A smaller team than the first region's is possible only in principle: then one
    // thread writes every range.
    for (std::size_t t = tid; t < team; t += static_cast<std::size_t>(omp_get_num_threads())) {
      const auto [first, end] = range(t, team);
      fill(first, end, out.data() + start[t]);
    }
  }
}

}  // namespace

void collect_sample(const System& s, std::vector<cg::GrainPoint>& grains, std::vector<cg::ContactSegment>& contacts) {
  // Checked here, before anything is written: for_each_contact's throw inside the threads
  // would end the program.
  s.require_contact_forces();
  const auto& p = s.particles();
  fill_in_order(
      p.size(), grains,
      [&](std::size_t first, std::size_t end) {
        return static_cast<std::size_t>(std::count(p.part.begin() + static_cast<std::ptrdiff_t>(first),
                                                   p.part.begin() + static_cast<std::ptrdiff_t>(end), 0));
      },
      [&](std::size_t first, std::size_t end, cg::GrainPoint* out) {
        for (std::size_t i = first; i < end; ++i)
          if (p.part[i] == 0) *out++ = {p.x[i], p.y[i], p.z[i], p.vx[i], p.vy[i], p.vz[i], p.mass[i], p.radius[i]};
      });
  fill_in_order(
      s.contact_owners(), contacts, [&](std::size_t first, std::size_t end) { return s.contacts_of(first, end); },
      [&](std::size_t first, std::size_t end, cg::ContactSegment* out) {
        s.for_each_contact(
            [&](std::size_t i, std::size_t j, const double* f, const double* del) {
              const double xi[3] = {p.x[i], p.y[i], p.z[i]};
              *out++ = segment_of(xi, p.radius[i], p.radius[j], p.part[i] != 0, p.part[j] != 0, f, del);
            },
            first, end);
      });
  // A contact across a sector's seam: its branch runs to the partner's image (del), in the
  // owner's frame; the partner's own end of it lies outside the sector, where its image's
  // (r, z) is the partner's.
  const auto& seam = s.neighbors().seam;
  for (const auto& c : s.seam_contacts()) {
    const std::size_t i = seam.owner[c.pair], j = seam.partner[c.pair];
    const double xi[3] = {p.x[i], p.y[i], p.z[i]};
    contacts.push_back(contact_segment(xi, p.radius[i], p.radius[j], p.part[i] != 0, p.part[j] != 0, c.f, c.del));
  }
  // A flat wall contact as a wall-grain contact with the grain's mirror image: its branch
  // runs from the grain's centre to the plane.
  for (const auto& c : s.plane_contacts()) {
    const auto& w = s.planes()[c.plane];
    const std::size_t i = c.grain;
    const double xi[3] = {p.x[i], p.y[i], p.z[i]};
    const double h = xi[w.axis] - w.position;  // signed; |h| < r
    double del[3] = {0.0, 0.0, 0.0};
    del[w.axis] = 2.0 * h;  // the mirror grain's centre lies at 2h
    contacts.push_back(contact_segment(xi, p.radius[i], p.radius[i], false, true, c.f, del));
  }
}

cg::BlockPlan block_plan(const Preset& p) { return {sampling_steps(p).count(), p.sampling.blocks}; }

double pile_top(const System& s) {
  const auto& p = s.particles();
  double top = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i)
    if (p.part[i] == 0) top = std::max(top, p.z[i] + p.radius[i]);
  return top;
}

}  // namespace sfs::sim
