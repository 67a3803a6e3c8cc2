#include "cg/coarse_grainer.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <omp.h>
#include <sstream>

#include "core/errors.hpp"
#include "cg/geometry.hpp"

namespace sfs::cg {

namespace {
/// Symmetrised outer product f (x) d in the order xx, yy, zz, xy, xz, yz.
void sym_outer(const double f[3], const double d[3], double out[6]) {
  out[0] = f[0] * d[0];
  out[1] = f[1] * d[1];
  out[2] = f[2] * d[2];
  out[3] = 0.5 * (f[0] * d[1] + f[1] * d[0]);
  out[4] = 0.5 * (f[0] * d[2] + f[2] * d[0]);
  out[5] = 0.5 * (f[1] * d[2] + f[2] * d[1]);
}
constexpr int vv_index[3][3] = {{0, 3, 4}, {3, 1, 5}, {4, 5, 2}};
}  // namespace

std::size_t BlockPlan::block_of(std::int64_t i) const {
  if (samples <= 0 || blocks <= 1) return 0;
  const std::int64_t b = i * blocks / samples;
  return static_cast<std::size_t>(std::clamp<std::int64_t>(b, 0, blocks - 1));
}

CoarseGrainer::Sums::Sums(std::size_t n)
    : w(n, 0), m(n, 0), mv(3 * n, 0), mvv(6 * n, 0), mr(n, 0), mrr(n, 0), mvr(3 * n, 0), vol(n, 0),
      contact(6 * n, 0), ncontact(n, 0) {}

std::vector<std::vector<double>*> CoarseGrainer::Sums::arrays() {
  return {&w, &m, &mv, &mvv, &mr, &mrr, &mvr, &vol, &contact, &ncontact};
}
std::vector<const std::vector<double>*> CoarseGrainer::Sums::arrays() const {
  return {&w, &m, &mv, &mvv, &mr, &mrr, &mvr, &vol, &contact, &ncontact};
}

void CoarseGrainer::Sums::add(const Sums& o) {
  auto mine = arrays();
  const auto theirs = o.arrays();
  for (std::size_t a = 0; a < mine.size(); ++a)
    for (std::size_t k = 0; k < mine[a]->size(); ++k) (*mine[a])[k] += (*theirs[a])[k];
  if (o.samples > 0) {
    t_first = samples > 0 ? std::min(t_first, o.t_first) : o.t_first;
    t_last = samples > 0 ? std::max(t_last, o.t_last) : o.t_last;
  }
  samples += o.samples;
}

CoarseGrainer::CoarseGrainer(GeometryType g, Axis u, Axis z, double extent_y, KernelType k, double width,
                             BlockPlan plan)
    : g_(g), u_(u), z_(z), extent_y_(extent_y), kernel_(k, width), plan_(plan), nbins_(u.n * z.n), balance_(z.n) {
  // At most one block per sample; without a known sample count, one block.
  plan_.blocks = plan_.samples > 0 ? std::clamp<std::int64_t>(plan_.blocks, 1, plan_.samples) : 1;
  blocks_.assign(static_cast<std::size_t>(plan_.blocks), Sums(nbins_));
}

CoarseGrainer CoarseGrainer::for_preset(const Preset& p, double top, BlockPlan plan) {
  const double b = p.sampling.bin;
  Axis u, z;
  z.origin = 0.0, z.spacing = b, z.n = static_cast<std::size_t>(std::max(1.0, std::ceil(top / b)));
  u.spacing = b;
  double extent;
  if (p.geometry.type == GeometryType::linear) {
    // An even number of bins: the split x = 0 is a bin edge and the grid is symmetric.
    const auto half = static_cast<std::size_t>(std::ceil(0.5 * p.geometry.linear.width_x / b));
    u.n = 2 * half, u.origin = -b * static_cast<double>(half);
    extent = p.geometry.linear.length_y;
  } else {
    u.n = static_cast<std::size_t>(std::ceil(p.geometry.cylindrical.outer_radius / b));
    u.origin = 0.0;
    extent = p.geometry.cylindrical.sector_angle();  // the sector averaged over [rad]
  }
  return {p.geometry.type, u, z, extent, p.sampling.kernel, p.sampling.kernel_width, plan};
}

double CoarseGrainer::bin_volume(std::size_t iu, std::size_t /*iz: bins are alike along z*/) const {
  if (g_ == GeometryType::linear) return u_.spacing * z_.spacing * extent_y_;
  // An annulus of the sector averaged over (extent_y_ radians; 2 pi: the full ring).
  const double r0 = u_.edge(iu), r1 = u_.edge(iu + 1);
  return 0.5 * extent_y_ * (r1 * r1 - r0 * r0) * z_.spacing;
}

CoarseGrainer::Local CoarseGrainer::local_at(double x, double y) const {
  if (g_ == GeometryType::linear) return {x, {1, 0, 0}, {0, 1, 0}};
  const double r = std::hypot(x, y);
  if (r == 0.0) return {0.0, {1, 0, 0}, {0, 1, 0}};
  return {r, {x / r, y / r, 0}, {-y / r, x / r, 0}};
}

void CoarseGrainer::add_sample(std::span<const GrainPoint> grains, std::span<const ContactSegment> contacts,
                               double t) {
  const std::size_t nu = u_.n, nz = z_.n;
  Sums& S = blocks_[plan_.block_of(samples_)];
  const bool heaviside = kernel_.type() == KernelType::heaviside;
  // In parallel by rows of bins: each thread owns a contiguous range of z rows and adds, item
  // by item in the order given, only what falls in its rows. Every bin then sums its terms in
  // the same order whatever the thread count and wherever the ranges' borders lie: the same
  // bits on 1 or N threads. The borders follow the rows' work (RowBalance); they are set
  // before the threads start counting this sample's work into it.
  const int threads = std::max(1, std::min(omp_get_max_threads(), static_cast<int>(nz)));
  const std::vector<std::size_t> borders = balance_.borders(static_cast<std::size_t>(threads));
  std::vector<RowBalance::Tally> tallies(static_cast<std::size_t>(threads));
  item_rows_.resize(grains.size() + contacts.size());
#pragma omp parallel num_threads(threads)
  {
    const auto nt = static_cast<std::size_t>(omp_get_num_threads()), tid = static_cast<std::size_t>(omp_get_thread_num());
    // Fewer threads than asked for (a nested or limited region): even rows.
    const bool planned = nt == static_cast<std::size_t>(threads);
    const std::size_t r0 = planned ? borders[tid] : nz * tid / nt;  // my rows [r0, r1)
    const std::size_t r1 = planned ? borders[tid + 1] : nz * (tid + 1) / nt;
    const auto mine = [&](std::size_t iz) { return iz >= r0 && iz < r1; };
    RowBalance::Tally& tally = tallies[tid];
    tally.start(r0, r1);
    // First the rows each item reaches, over an even share of the items: each thread then
    // reads only its own items whole, not every grain and contact of the sample.
    const double grain_reach = kernel_.support(), contact_reach = heaviside ? 0.0 : kernel_.support();
#pragma omp for schedule(static)
    for (std::size_t i = 0; i < grains.size(); ++i) {
      const GrainPoint& g = grains[i];
      item_rows_[i] = {z_.bin(g.z - std::max(g.r, grain_reach)), z_.bin(g.z + std::max(g.r, grain_reach))};
    }
#pragma omp for schedule(static)
    for (std::size_t i = 0; i < contacts.size(); ++i) {
      const ContactSegment& c = contacts[i];
      item_rows_[grains.size() + i] = {z_.bin(std::min(c.a[2], c.b[2]) - contact_reach),
                                       z_.bin(std::max(c.a[2], c.b[2]) + contact_reach)};
    }
    AxisWeights wu, wz;
    std::vector<BranchPiece> pieces;
    std::vector<double> corner;  // a grain's ball quadrants at its bins' corners (linear cell), or its parts within each annulus edge (cylinder)
    double clock = omp_get_wtime();
    for (std::size_t item = 0; item < grains.size(); ++item) {
      const auto [zlo, zhi] = item_rows_[item];
      if (zhi < r0 || zlo >= r1) continue;  // touches none of my rows
      const GrainPoint& g = grains[item];
      tally.count_grain(std::max(zlo, r0));
      const Local L = local_at(g.x, g.y);
      const double v[3] = {g.vx * L.e1[0] + g.vy * L.e1[1], g.vx * L.e2[0] + g.vy * L.e2[1], g.vz};
      kernel_.weights(z_, g.z, wz);
      if (wz.first < r1 && wz.first + wz.w.size() > r0) {
        kernel_.weights(u_, L.u, wu);
        for (std::size_t a = 0; a < wz.w.size(); ++a) {
          if (!mine(wz.first + a)) continue;
          for (std::size_t b = 0; b < wu.w.size(); ++b) {
            const double w = wz.w[a] * wu.w[b];
            if (w == 0.0) continue;
            const std::size_t k = (wz.first + a) * nu + (wu.first + b);
            const double mw = g.m * w;
            S.w[k] += w, S.m[k] += mw;
            S.mr[k] += mw * L.u, S.mrr[k] += mw * L.u * L.u;
            for (int c = 0; c < 3; ++c) {
              S.mv[3 * k + c] += mw * v[c];
              S.mvr[3 * k + c] += mw * v[c] * L.u;
            }
            for (int c = 0; c < 3; ++c)
              for (int d = c; d < 3; ++d) S.mvv[6 * k + vv_index[c][d]] += mw * v[c] * v[d];
            if (!heaviside) S.vol[k] += w * std::numbers::pi / 6.0 * 8.0 * g.r * g.r * g.r;
          }
        }
      }
      if (heaviside) {
        // Exact: the part of the sphere inside each bin it reaches.
        const std::size_t u0 = u_.bin(L.u - g.r), u1 = u_.bin(L.u + g.r);
        const std::size_t z0 = std::max(z_.bin(g.z - g.r), r0), z1 = std::min(z_.bin(g.z + g.r), r1 - 1);
        // Outermost bins extend to infinity, as for the weights.
        const auto u_edge = [&](std::size_t i) { return i == 0 ? -1e300 : i == nu ? 1e300 : u_.edge(i); };
        const auto z_edge = [&](std::size_t i) { return i == 0 ? -1e300 : i == nz ? 1e300 : z_.edge(i); };
        if (g_ == GeometryType::linear && z0 <= z1) {
          // Neighbouring bins share corners: each corner's quadrant once, combined per bin
          // by sphere_volume_in_bin's own expression (the same bits).
          const std::size_t cu = u1 - u0 + 2, cz = z1 - z0 + 2;
          corner.resize(cu * cz);
          for (std::size_t j = 0; j < cz; ++j)
            for (std::size_t i = 0; i < cu; ++i)
              corner[j * cu + i] = ball_quadrant(u_edge(u0 + i) - L.u, z_edge(z0 + j) - g.z, g.r);
          for (std::size_t j = 0; j + 1 < cz; ++j)
            for (std::size_t i = 0; i + 1 < cu; ++i) {
              const double* c0 = &corner[j * cu + i];
              const double* c1 = c0 + cu;
              S.vol[(z0 + j) * nu + u0 + i] += bin_from_quadrants(c0[0], c0[1], c1[0], c1[1]);
            }
        } else if (g_ == GeometryType::cylindrical) {
          // Neighbouring annuli share an edge: each edge's part of the ball once per row,
          // combined per bin by sphere_volume_in_bin's own expression (the same bits).
          const std::size_t cu = u1 - u0 + 2;
          corner.resize(cu);
          for (std::size_t iz = z0; iz <= z1; ++iz) {
            for (std::size_t i = 0; i < cu; ++i)
              corner[i] = ball_within_radius(L.u, g.z, g.r, u_edge(u0 + i), z_edge(iz), z_edge(iz + 1));
            for (std::size_t i = 0; i + 1 < cu; ++i) S.vol[iz * nu + u0 + i] += annulus_from_radii(corner[i], corner[i + 1]);
          }
        }
      }
    }

    tally.grain_seconds = omp_get_wtime() - clock;
    clock = omp_get_wtime();
    for (std::size_t item = 0; item < contacts.size(); ++item) {
      const auto [zlo, zhi] = item_rows_[grains.size() + item];
      if (zhi < r0 || zlo >= r1) continue;
      const ContactSegment& c = contacts[item];
      tally.count_contact(std::max(zlo, r0));
      const Local L = local_at(c.c[0], c.c[1]);
      const double d[3] = {c.a[0] - c.b[0], c.a[1] - c.b[1], c.a[2] - c.b[2]};
      const double fl[3] = {c.f[0] * L.e1[0] + c.f[1] * L.e1[1], c.f[0] * L.e2[0] + c.f[1] * L.e2[1], c.f[2]};
      const double dl[3] = {d[0] * L.e1[0] + d[1] * L.e1[1], d[0] * L.e2[0] + d[1] * L.e2[1], d[2]};
      double T[6];
      sym_outer(fl, dl, T);
      auto deposit = [&](std::size_t k, double w) {
        S.ncontact[k] += w;
        for (int q = 0; q < 6; ++q) S.contact[6 * k + q] += w * T[q];
      };
      if (heaviside) {
        clip_branch(g_, u_, z_, c.a, c.b, pieces);
        for (const auto& p : pieces)
          if (mine(p.iz)) deposit(p.iz * nu + p.iu, p.fraction);
      } else {
        for (int q = 0; q < 16; ++q) {
          const double s = GaussLegendre16::node[q];
          const double px = c.b[0] + s * d[0], py = c.b[1] + s * d[1], pz = c.b[2] + s * d[2];
          const double u = g_ == GeometryType::linear ? px : std::hypot(px, py);
          kernel_.weights(z_, pz, wz);
          kernel_.weights(u_, u, wu);
          for (std::size_t a = 0; a < wz.w.size(); ++a) {
            if (!mine(wz.first + a)) continue;
            for (std::size_t b = 0; b < wu.w.size(); ++b) {
              const double w = GaussLegendre16::weight[q] * wz.w[a] * wu.w[b];
              if (w != 0.0) deposit((wz.first + a) * nu + (wu.first + b), w);
            }
          }
        }
      }
    }
    tally.contact_seconds = omp_get_wtime() - clock;
  }
  balance_.update(tallies);
  if (S.samples == 0) S.t_first = t;
  S.t_last = t;
  ++S.samples;
  ++samples_;
}

void CoarseGrainer::fill(const Sums& S, std::map<std::string, CellArray, std::less<>>& out) const {
  const std::size_t nz = z_.n, nu = u_.n;
  auto add = [&](const char* name) -> CellArray& {
    return out.insert_or_assign(name, CellArray(nz, nu, field_spec(name).ncomp)).first->second;
  };
  auto& gs = add("grain_samples");
  auto& nc = add("contacts");
  auto& phi = add("packing_fraction");
  auto& vel = add("velocity");
  auto& sc = add("stress_contact");
  auto& sk = add("stress_kinetic");
  CellArray* om = g_ == GeometryType::cylindrical ? &add("omega") : nullptr;
  const double ns = std::max<double>(1.0, static_cast<double>(S.samples));
  for (std::size_t iz = 0; iz < nz; ++iz)
    for (std::size_t iu = 0; iu < nu; ++iu) {
      const std::size_t k = iz * nu + iu;
      const double V = bin_volume(iu, iz) * ns;  // bin volume x samples
      gs(iz, iu) = S.w[k];
      nc(iz, iu) = S.ncontact[k];
      phi(iz, iu) = S.vol[k] / V;
      for (int q = 0; q < 6; ++q) sc(iz, iu, q) = S.contact[6 * k + q] / V;
      const double M = S.m[k];
      if (M > 0.0) {
        double U[3];
        for (int c = 0; c < 3; ++c) U[c] = S.mv[3 * k + c] / M;
        for (int c = 0; c < 3; ++c) vel(iz, iu, c) = U[c];
        // Mean-flow removal from the sums: sum m (v_a - U_a)(v_b - U_b).
        double kin[6];
        for (int c = 0; c < 3; ++c)
          for (int d = c; d < 3; ++d) kin[vv_index[c][d]] = S.mvv[6 * k + vv_index[c][d]] - M * U[c] * U[d];
        if (g_ == GeometryType::cylindrical && S.mrr[k] > 0.0) {
          // Mean flow (U_r, omega r, U_z): the phi components relative to the bin's rotation.
          const double omega = S.mvr[3 * k + 1] / S.mrr[k];
          (*om)(iz, iu) = omega;
          kin[1] = S.mvv[6 * k + 1] - S.mvr[3 * k + 1] * S.mvr[3 * k + 1] / S.mrr[k];
          for (int a : {0, 2}) {
            const int q = vv_index[a][1];
            kin[q] = S.mvv[6 * k + q] - omega * S.mvr[3 * k + a] - U[a] * S.mv[3 * k + 1] + U[a] * omega * S.mr[k];
          }
        }
        for (int q = 0; q < 6; ++q) sk(iz, iu, q) = kin[q] / V;
      }
    }
}

Fields CoarseGrainer::fields() const {
  Fields f;
  f.grid.geometry = g_;
  for (std::size_t i = 0; i < u_.n; ++i) f.grid.x.push_back(u_.centre(i));
  for (std::size_t i = 0; i < z_.n; ++i) f.grid.z.push_back(z_.centre(i));
  f.grid.spacing = u_.spacing;
  f.grid.extent_y = extent_y_;
  f.samples = samples_;
  f.kernel = kernel_.type();
  Sums total(nbins_);
  for (const auto& b : blocks_) total.add(b);  // block order: the same bits on every run
  fill(total, f.arrays);
  for (const auto& b : blocks_) {
    FieldBlock fb;
    fb.samples = b.samples, fb.t_start = b.t_first, fb.t_end = b.t_last;
    fill(b, fb.arrays);
    f.blocks.push_back(std::move(fb));
  }
  return f;
}

std::string CoarseGrainer::save_state() const {
  std::ostringstream o;
  o << "cg2 " << nbins_ << " " << samples_ << " " << blocks_.size() << "\n";
  char buf[32];
  auto hex = [&](double x) {
    std::snprintf(buf, sizeof buf, "%a ", x);  // hex: exact round trip
    o << buf;
  };
  for (const auto& b : blocks_) {
    o << b.samples << " ";
    hex(b.t_first), hex(b.t_last);
    o << "\n";
    for (const auto* v : b.arrays()) {
      for (double x : *v) hex(x);
      o << "\n";
    }
  }
  return o.str();
}

void CoarseGrainer::restore_state(const std::string& s) {
  std::istringstream in(s);
  std::string tag;
  std::size_t nb = 0, nblocks = 0;
  in >> tag >> nb >> samples_ >> nblocks;
  if (tag != "cg2")
    throw RuntimeError("checkpoint's sampler state is of an older format ('" + tag +
                       "', without time blocks): start the run again without --resume");
  if (nb != nbins_ || nblocks != blocks_.size())
    throw RuntimeError("checkpoint's sampler state does not match the grid (" + std::to_string(nb) + " bins in " +
                       std::to_string(nblocks) + " blocks, expected " + std::to_string(nbins_) + " in " +
                       std::to_string(blocks_.size()) + ")");
  auto read_hex = [&]() {
    std::string t;
    in >> t;
    return std::strtod(t.c_str(), nullptr);
  };
  for (auto& b : blocks_) {
    in >> b.samples;
    b.t_first = read_hex(), b.t_last = read_hex();
    for (auto* v : b.arrays())
      for (double& x : *v) x = read_hex();
  }
  if (!in) throw RuntimeError("checkpoint's sampler state is truncated");
}

}  // namespace sfs::cg
