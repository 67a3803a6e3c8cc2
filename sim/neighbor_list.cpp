#include "sim/neighbor_list.hpp"

#include "sim/distance_test.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <omp.h>

namespace sfs::sim {

namespace {

struct CellGrid {
  double lo[3], inv[3];
  int n[3];
  bool periodic_x, periodic_y;
  std::vector<std::uint32_t> start, items;

  [[nodiscard]] int coord(int axis, double v) const {
    int c = static_cast<int>((v - lo[axis]) * inv[axis]);
    return std::clamp(c, 0, n[axis] - 1);
  }
  [[nodiscard]] std::size_t index(int cx, int cy, int cz) const {
    return (static_cast<std::size_t>(cz) * n[1] + cy) * n[0] + cx;
  }
};

CellGrid bin_particles(const Particles& p, const Domain& d, double cutoff) {
  CellGrid g{};
  double lo[3] = {1e300, 1e300, 1e300}, hi[3] = {-1e300, -1e300, -1e300};
  const std::size_t n = p.size();
  for (std::size_t i = 0; i < n; ++i) {
    const double c[3] = {p.x[i], p.y[i], p.z[i]};
    for (int a = 0; a < 3; ++a) lo[a] = std::min(lo[a], c[a]), hi[a] = std::max(hi[a], c[a]);
  }
  g.periodic_x = d.periodic_x;
  g.periodic_y = d.periodic_y;
  if (d.periodic_x) lo[0] = 0.0, hi[0] = d.lx;
  if (d.periodic_y) lo[1] = 0.0, hi[1] = d.ly;
  for (int a = 0; a < 3; ++a) {
    const double len = std::max(hi[a] - lo[a], 1e-9);
    g.n[a] = std::max(1, static_cast<int>(std::floor(len / cutoff)));
    g.lo[a] = lo[a];
    const bool periodic = (a == 0 && d.periodic_x) || (a == 1 && d.periodic_y);
    g.inv[a] = g.n[a] / (periodic ? (a == 0 ? d.lx : d.ly) : len * (1.0 + 1e-12));
  }
  const std::size_t ncell = static_cast<std::size_t>(g.n[0]) * g.n[1] * g.n[2];
  std::vector<std::uint32_t> cell_of(n);
  g.start.assign(ncell + 1, 0);
  for (std::size_t i = 0; i < n; ++i) {
    const auto c = g.index(g.coord(0, p.x[i]), g.coord(1, p.y[i]), g.coord(2, p.z[i]));
    cell_of[i] = static_cast<std::uint32_t>(c);
    ++g.start[c + 1];
  }
  for (std::size_t c = 0; c < ncell; ++c) g.start[c + 1] += g.start[c];
  g.items.resize(n);
  std::vector<std::uint32_t> fill(g.start.begin(), g.start.end() - 1);
  for (std::size_t i = 0; i < n; ++i) g.items[fill[cell_of[i]]++] = static_cast<std::uint32_t>(i);
  return g;
}

}  // namespace

void NeighborList::carry_history(const Particles& p, const Domain& d, std::span<const std::int16_t> folds,
                                 std::vector<double>& new_history, SeamPairs& new_seam) const {
  // Old touching pairs keyed by (lower id, higher id), xi oriented for the lower id and in its
  // frame after this build's folds. A fold by m sector angles rotates the springs a grain owns
  // by m; a spring oriented for the higher id q' of a pair seen from q' through image s (its
  // partner at R(s) x) is, in the lower id's frame after the folds k, -R(k_lower - s) of it
  // (docs/design.md §17). Without a seam every rotation is the identity: xi or -xi.
  struct Entry {
    std::int64_t a, b;
    double xi[3];
  };
  const Sector& sec = d.sector;
  const auto fold_of = [&](std::int64_t id) {
    return static_cast<std::size_t>(id) < folds.size() ? int{folds[static_cast<std::size_t>(id)]} : 0;
  };
  std::vector<Entry> old;
  const auto keep_old = [&](std::int64_t o, std::int64_t q, int image, const double* h) {
    if (h[0] == 0.0 && h[1] == 0.0 && h[2] == 0.0) return;
    Entry e{std::min(o, q), std::max(o, q), {h[0], h[1], h[2]}};
    if (o < q) {
      sec.rotation(fold_of(o)).apply(e.xi);
    } else {
      sec.rotation(fold_of(q) - image).apply(e.xi);
      for (double& c : e.xi) c = -c;
    }
    old.push_back(e);
  };
  for (std::size_t k = 0; k < owner_id_.size(); ++k) keep_old(owner_id_[k], partner_id_[k], 0, &history[3 * k]);
  for (std::size_t k = 0; k < seam_owner_id_.size(); ++k)
    keep_old(seam_owner_id_[k], seam_partner_id_[k], seam.image[k], &seam.history[3 * k]);
  std::sort(old.begin(), old.end(),
            [](const Entry& u, const Entry& v) { return u.a != v.a ? u.a < v.a : u.b < v.b; });
  new_history.assign(3 * partner.size(), 0.0);
  if (old.empty()) return;
  // Where each lower id's entries start (ids are dense: the creation order), so that a
  // listed pair looks among its lower grain's few entries instead of searching them all.
  const auto ids = static_cast<std::size_t>(old.back().a) + 1;
  std::vector<std::uint32_t> first(ids + 1, 0);
  for (const Entry& e : old) ++first[static_cast<std::size_t>(e.a) + 1];
  for (std::size_t a = 0; a < ids; ++a) first[a + 1] += first[a];
  // The spring of a new pair (owner id I, partner id J, partner seen through image s).
  const auto spring_of = [&](std::int64_t I, std::int64_t J, int image, double* out) {
    const auto a = static_cast<std::size_t>(std::min(I, J));
    const auto b = std::max(I, J);
    if (a >= ids) return;
    for (auto e = first[a]; e < first[a + 1]; ++e) {
      if (old[e].b != b) continue;
      double xi[3] = {old[e].xi[0], old[e].xi[1], old[e].xi[2]};
      if (I > J) {
        sec.rotation(image).apply(xi);
        for (double& c : xi) c = -c;
      }
      for (int c = 0; c < 3; ++c) out[c] = xi[c];
      return;
    }
  };
  const auto n = static_cast<std::int64_t>(offset.size()) - 1;
#pragma omp parallel for schedule(static)
  for (std::int64_t i = 0; i < n; ++i)
    for (auto k = offset[i]; k < offset[i + 1]; ++k) spring_of(p.id[i], p.id[partner[k]], 0, &new_history[3 * k]);
  for (std::size_t k = 0; k < new_seam.size(); ++k)
    spring_of(p.id[new_seam.owner[k]], p.id[new_seam.partner[k]], new_seam.image[k], &new_seam.history[3 * k]);
}

void NeighborList::store_active_history() {
  const auto& a = active;
  if (a.pair.empty()) return;  // no filter yet
  if (a.history.size() != 3 * a.pair.size() || history.size() != 3 * partner.size())
    throw std::logic_error("NeighborList: the active history does not match the active list");
  write_active_history(history);
}

void NeighborList::write_active_history(std::vector<double>& h) const {
  const auto& a = active;
  for (std::size_t k = 0; k < a.pair.size(); ++k)
    for (int c = 0; c < 3; ++c) h[3 * a.pair[k] + c] = a.history[3 * k + c];
}

void NeighborList::load_active_history() {
  auto& a = active;
  a.history.resize(3 * a.pair.size());
  for (std::size_t k = 0; k < a.pair.size(); ++k)
    for (int c = 0; c < 3; ++c) a.history[3 * k + c] = history[3 * a.pair[k] + c];
}

void NeighborList::build(const Particles& p, const Domain& d, double skin, double dt,
                         std::span<const std::int16_t> folds) {
  store_active_history();
  skin_ = skin;
  const std::size_t n = p.size();
  double rmax = 0.0;
  for (std::size_t i = 0; i < n; ++i) rmax = std::max(rmax, p.radius[i]);
  const double cutoff = 2.0 * rmax + skin;
  const CellGrid g = bin_particles(p, d, cutoff);

  // Each thread lists the partners of a contiguous block of owners; blocks are then
  // concatenated in owner order, so the list is identical for any thread count.
  const int nthreads = omp_get_max_threads();
  std::vector<std::vector<std::uint32_t>> part_partner(nthreads);
  std::vector<std::uint32_t> count(n, 0);
#pragma omp parallel num_threads(nthreads)
  {
    const int t = omp_get_thread_num();
    const int nt = omp_get_num_threads();
    const std::size_t begin = n * t / nt, end = n * (t + 1) / nt;
    auto& out = part_partner[t];
    out.reserve((end - begin) * 12);
    std::vector<std::uint32_t> mine;
    for (std::size_t i = begin; i < end; ++i) {
      mine.clear();
      const int cx = g.coord(0, p.x[i]), cy = g.coord(1, p.y[i]), cz = g.coord(2, p.z[i]);
      for (int oz = -1; oz <= 1; ++oz) {
        const int z = cz + oz;
        if (z < 0 || z >= g.n[2]) continue;
        for (int oy = -1; oy <= 1; ++oy) {
          int y = cy + oy;
          if (g.periodic_y) {
            // With fewer than 3 cells along y the wrapped offsets repeat a cell: skip repeats.
            if (g.n[1] < 3 && ((g.n[1] == 1 && oy != 0) || (g.n[1] == 2 && oy == 1))) continue;
            y = (y + g.n[1]) % g.n[1];
          } else if (y < 0 || y >= g.n[1]) {
            continue;
          }
          for (int ox = -1; ox <= 1; ++ox) {
            int x = cx + ox;
            if (g.periodic_x) {
              if (g.n[0] < 3 && ((g.n[0] == 1 && ox != 0) || (g.n[0] == 2 && ox == 1))) continue;
              x = (x + g.n[0]) % g.n[0];
            } else if (x < 0 || x >= g.n[0]) {
              continue;
            }
            const auto c = g.index(x, y, z);
            for (auto s = g.start[c]; s < g.start[c + 1]; ++s) {
              const auto j = g.items[s];
              if (j <= i) continue;
              if (p.part[i] != 0 && p.part[j] != 0) continue;  // glued grains never interact
              const double dx = d.wrap_dx(p.x[i] - p.x[j]);
              const double dy = d.wrap_dy(p.y[i] - p.y[j]);
              const double dz = p.z[i] - p.z[j];
              const double rc = p.radius[i] + p.radius[j] + skin;
              if (dx * dx + dy * dy + dz * dz < rc * rc) mine.push_back(j);
            }
          }
        }
      }
      std::sort(mine.begin(), mine.end());
      count[i] = static_cast<std::uint32_t>(mine.size());
      out.insert(out.end(), mine.begin(), mine.end());
    }
  }
  std::vector<std::uint32_t> new_offset(n + 1, 0);
  for (std::size_t i = 0; i < n; ++i) new_offset[i + 1] = new_offset[i] + count[i];
  std::vector<std::uint32_t> new_partner;
  new_partner.reserve(new_offset[n]);
  for (auto& v : part_partner) new_partner.insert(new_partner.end(), v.begin(), v.end());

  // Carry history from the old lists (keyed by id), then adopt the new ones.
  offset.swap(new_offset);
  partner.swap(new_partner);
  SeamPairs new_seam = find_seam_pairs(p, d, skin);
  std::vector<double> new_history;
  carry_history(p, d, folds, new_history, new_seam);
  history.swap(new_history);
  seam = std::move(new_seam);

  // Reverse CSR, pairs in increasing index for each partner (fixed summation order).
  rev_offset.assign(n + 1, 0);
  for (auto j : partner) ++rev_offset[j + 1];
  for (std::size_t j = 0; j < n; ++j) rev_offset[j + 1] += rev_offset[j];
  rev_pair.resize(partner.size());
  std::vector<std::uint32_t> fill(rev_offset.begin(), rev_offset.end() - 1);
  for (std::uint32_t k = 0; k < partner.size(); ++k) rev_pair[fill[partner[k]]++] = k;

  record_ids(p);
  xb = p.x;
  yb = p.y;
  zb = p.z;
  valid_ = true;
  ++builds_;
  filter(p, d, dt);
}

void NeighborList::refilter(const Particles& p, const Domain& d, double dt, const PackedPosition* packed) {
  store_active_history();
  filter(p, d, dt, packed);
}

namespace {
#ifdef SFS_AVX512_KERNELS
/// Which of eight listed pairs carry history (any of its three components nonzero, NaN
/// included), from the 24 doubles at h (the first 3 * pairs of them read).
inline __mmask8 carries_history(const double* h, std::uint32_t pairs) {
  std::uint32_t lanes = 0;  // bit 3p + c: pair p's component c is nonzero
  for (std::uint32_t v = 0; v < 3; ++v) {
    const __mmask8 m = simd::first_lanes(3 * pairs > 8 * v ? 3 * pairs - 8 * v : 0u);
    const __m512d x = _mm512_maskz_loadu_pd(m, h + 8 * v);
    lanes |= static_cast<std::uint32_t>(_mm512_mask_cmp_pd_mask(m, x, _mm512_setzero_pd(), _CMP_NEQ_UQ)) << (8 * v);
  }
  const std::uint32_t any = lanes | (lanes >> 1) | (lanes >> 2);
  __mmask8 out = 0;
  for (std::uint32_t q = 0; q < 8; ++q) out |= static_cast<__mmask8>(((any >> (3 * q)) & 1u) << q);
  return out;
}
#endif
}  // namespace

void NeighborList::filter(const Particles& p, const Domain& d, double dt, const PackedPosition* packed) {
  const std::size_t n = p.size();
  double vmax2 = 0.0;
  const auto ni = static_cast<std::int64_t>(n);
#pragma omp parallel for schedule(static) reduction(max : vmax2)
  for (std::int64_t i = 0; i < ni; ++i)
    vmax2 = std::max(vmax2, p.vx[i] * p.vx[i] + p.vy[i] * p.vy[i] + p.vz[i] * p.vz[i]);
  constexpr double target_steps = 50.0;
  const double s_act = std::clamp(2.0 * std::sqrt(vmax2) * dt * target_steps, skin_ / 100.0, skin_ / 4.0);
  auto& a = active;
  a.skin = s_act;
  // Two passes over the owners, both parallel with the same static split, so that the
  // list comes out the same for any thread count: which pairs stay (and each owner's count
  // and work), then, after the prefix sums, where they go.
  a.offset.resize(n + 1);
  a.work.resize(n + 1);
  keep_.resize(partner.size());
  a.offset[0] = a.work[0] = 0;
#ifdef SFS_AVX512_KERNELS
  const Domain::MinimumImage ix = d.image_x(), iy = d.image_y();
  const __m512d hx = _mm512_set1_pd(ix.half), nhx = _mm512_set1_pd(-ix.half), lx = _mm512_set1_pd(ix.period);
  const __m512d hy = _mm512_set1_pd(iy.half), nhy = _mm512_set1_pd(-iy.half), ly = _mm512_set1_pd(iy.period);
#endif
#pragma omp parallel for schedule(static)
  for (std::int64_t i = 0; i < ni; ++i) {
    std::uint32_t kept = 0, work = owner_work_weight;
    auto k = offset[i];
#ifdef SFS_AVX512_KERNELS
    // Eight of the owner's pairs at a time, the partners' positions from their records
    // (sim/distance_test.hpp), the scalar loop's operations below lane by lane.
    if (packed != nullptr) {
      const __m512d xi = _mm512_set1_pd(p.x[i]), yi = _mm512_set1_pd(p.y[i]), zi = _mm512_set1_pd(p.z[i]);
      const __m512d ri = _mm512_set1_pd(p.radius[i]), skin = _mm512_set1_pd(s_act);
      const __m128i one = _mm_set1_epi8(1);
      for (const auto end = offset[i + 1]; k < end; k += 8) {
        const std::uint32_t left = end - k < 8 ? end - k : 8;
        const __mmask8 live = simd::first_lanes(left);
        __m512d xj, yj, zj, rj;
        detail::load_positions(packed, _mm256_maskz_loadu_epi32(live, partner.data() + k), xj, yj, zj, rj);
        const __m512d dx = simd::minimum_image(_mm512_sub_pd(xi, xj), hx, nhx, lx);
        const __m512d dy = simd::minimum_image(_mm512_sub_pd(yi, yj), hy, nhy, ly);
        const __m512d dz = _mm512_sub_pd(zi, zj);
        const __m512d rsq = _mm512_add_pd(_mm512_add_pd(_mm512_mul_pd(dx, dx), _mm512_mul_pd(dy, dy)),
                                          _mm512_mul_pd(dz, dz));
        const __m512d rc = _mm512_add_pd(_mm512_add_pd(ri, rj), skin);
        const __mmask8 touching = carries_history(&history[3 * std::size_t{k}], left);
        const auto keep = static_cast<__mmask8>(
            (_mm512_mask_cmp_pd_mask(live, rsq, _mm512_mul_pd(rc, rc), _CMP_LT_OQ) | touching) & live);
        _mm_mask_storeu_epi8(keep_.data() + k, live, _mm_maskz_mov_epi8(keep, one));
        kept += static_cast<std::uint32_t>(__builtin_popcount(keep));
        work += static_cast<std::uint32_t>(__builtin_popcount(keep)) +
                contact_work_weight * static_cast<std::uint32_t>(__builtin_popcount(keep & touching));
      }
    }
#else
    (void)packed;
#endif
    for (; k < offset[i + 1]; ++k) {
      const auto j = partner[k];
      const double dx = d.wrap_dx(p.x[i] - p.x[j]);
      const double dy = d.wrap_dy(p.y[i] - p.y[j]);
      const double dz = p.z[i] - p.z[j];
      const double rc = p.radius[i] + p.radius[j] + s_act;
      const double* h = &history[3 * k];
      const bool touching = h[0] != 0.0 || h[1] != 0.0 || h[2] != 0.0;  // carries history
      // A pair with history is kept even if it drifted apart: the force loop then
      // sees it separate and clears the history, exactly as without the filter.
      const bool keep = dx * dx + dy * dy + dz * dz < rc * rc || touching;
      keep_[k] = keep;
      kept += keep;
      work += keep ? 1 + (touching ? contact_work_weight : 0) : 0;
    }
    a.offset[i + 1] = kept;
    a.work[i + 1] = work;
  }
  for (std::size_t i = 0; i < n; ++i) a.offset[i + 1] += a.offset[i], a.work[i + 1] += a.work[i];
  const std::uint32_t np = a.offset[n];
  a.partner.resize(np);
  a.pair.resize(np);
  a.owner.resize(np);
#pragma omp parallel for schedule(static)
  for (std::int64_t i = 0; i < ni; ++i) {
    auto at = a.offset[i];
    for (auto k = offset[i]; k < offset[i + 1]; ++k)
      if (keep_[k]) {
        a.partner[at] = partner[k];
        a.pair[at] = k;
        a.owner[at] = static_cast<std::uint32_t>(i);
        ++at;
      }
  }
  weigh_borders(omp_get_max_threads());
  // Reverse CSR of the active pairs, in increasing active index per partner.
  a.rev_offset.assign(n + 1, 0);
  for (auto j : a.partner) ++a.rev_offset[j + 1];
  for (std::size_t j = 0; j < n; ++j) a.rev_offset[j + 1] += a.rev_offset[j];
  a.rev_pos.resize(a.partner.size());
  fill_.assign(a.rev_offset.begin(), a.rev_offset.end() - 1);
  for (std::uint32_t k = 0; k < a.partner.size(); ++k) a.rev_pos[k] = fill_[a.partner[k]]++;
  a.xf = p.x;
  a.yf = p.y;
  a.zf = p.z;
  load_active_history();
  ++a.filters;
}

void NeighborList::weigh_borders(int nparts) {
  // A pair whose partner lies in the next thread's range costs its owner's thread more
  // than others: the partner's records were last written by the other core. Such pairs
  // (at the split by the work so far) weigh extra, and the split is taken again.
  if (nparts < 2) return;
  auto& a = active;
  const auto n = static_cast<std::int64_t>(a.offset.size()) - 1;
  const GrainSplit split = grain_split(a.work, n);
  std::vector<std::uint32_t> extra(static_cast<std::size_t>(n), 0);
  for (int t = 0; t + 1 < nparts; ++t) {
    const GrainRange r = split.part(t, nparts);
    for (std::int64_t i = r.begin; i < r.end; ++i)
      for (auto k = a.offset[i]; k < a.offset[i + 1]; ++k)
        extra[static_cast<std::size_t>(i)] += a.partner[k] >= r.end ? border_work_weight : 0;
  }
  std::uint32_t added = 0;
  for (std::int64_t i = 0; i < n; ++i) {
    added += extra[static_cast<std::size_t>(i)];
    a.work[static_cast<std::size_t>(i) + 1] += added;
  }
}

void NeighborList::index_owners() {
  auto& a = active;
  a.owner.resize(a.partner.size());
  for (std::size_t i = 0; i + 1 < a.offset.size(); ++i)
    for (auto k = a.offset[i]; k < a.offset[i + 1]; ++k) a.owner[k] = static_cast<std::uint32_t>(i);
}

NeighborList::Moved NeighborList::moved(const Particles& p, const Domain& d, GrainRange r) const {
  // Until a list and a filter exist for these grains there is nothing to measure:
  // update_for asks for them.
  if (xb.size() != p.size() || active.xf.size() != p.size()) return {};
  // Raw pointers and the minimum images as values: through the references GCC either
  // used gathers or did not vectorise the pass at all.
  const Domain::MinimumImage wx = d.image_x(), wy = d.image_y();
  const double *x = p.x.data(), *y = p.y.data(), *z = p.z.data();
  const double *x_b = xb.data(), *y_b = yb.data(), *z_b = zb.data();
  const double *x_f = active.xf.data(), *y_f = active.yf.data(), *z_f = active.zf.data();
  double moved_build = 0.0, moved_filter = 0.0;
#pragma omp simd reduction(max : moved_build, moved_filter)
  for (std::int64_t i = r.begin; i < r.end; ++i) {
    const double bx = wx(x[i] - x_b[i]), by = wy(y[i] - y_b[i]);
    const double bz = z[i] - z_b[i];
    const double fx = wx(x[i] - x_f[i]), fy = wy(y[i] - y_f[i]);
    const double fz = z[i] - z_f[i];
    moved_build = std::max(moved_build, bx * bx + by * by + bz * bz);
    moved_filter = std::max(moved_filter, fx * fx + fy * fy + fz * fz);
  }
  return {moved_build, moved_filter};
}

NeighborList::Update NeighborList::update_for(const Particles& p, Moved m) const {
  if (!valid_ || xb.size() != p.size()) return Update::rebuild;
  if (active.xf.size() != p.size()) return Update::refilter;
  if (m.build > 0.25 * skin_ * skin_) return Update::rebuild;
  if (m.filter > 0.25 * active.skin * active.skin) return Update::refilter;
  return Update::none;
}

NeighborList::State NeighborList::state() const {
  return {offset, partner, rev_offset, rev_pair, current_history(), xb, yb, zb, skin_, builds_, active, seam};
}

void NeighborList::record_ids(const Particles& p) {
  owner_id_.resize(partner.size());
  partner_id_.resize(partner.size());
  for (std::size_t i = 0; i + 1 < offset.size(); ++i)
    for (auto k = offset[i]; k < offset[i + 1]; ++k) {
      owner_id_[k] = p.id[i];
      partner_id_[k] = p.id[partner[k]];
    }
  seam_owner_id_.resize(seam.size());
  seam_partner_id_.resize(seam.size());
  for (std::size_t k = 0; k < seam.size(); ++k) {
    seam_owner_id_[k] = p.id[seam.owner[k]];
    seam_partner_id_[k] = p.id[seam.partner[k]];
  }
}

std::vector<double> NeighborList::current_history() const {
  std::vector<double> h = history;
  if (active.history.size() == 3 * active.pair.size()) write_active_history(h);
  return h;
}

void NeighborList::restore(State s, const Particles& p) {
  offset = std::move(s.offset);
  partner = std::move(s.partner);
  rev_offset = std::move(s.rev_offset);
  rev_pair = std::move(s.rev_pair);
  history = std::move(s.history);
  xb = std::move(s.xb);
  yb = std::move(s.yb);
  zb = std::move(s.zb);
  skin_ = s.skin;
  builds_ = s.builds;
  // The active list as it was (its pairs are what the force loop tests; its work is where
  // the thread ranges start).
  active = std::move(s.active);
  index_owners();
  load_active_history();
  seam = std::move(s.seam);
  record_ids(p);
  valid_ = true;
}

}  // namespace sfs::sim
