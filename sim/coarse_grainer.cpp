#include "sim/coarse_grainer.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <sstream>

#include "core/errors.hpp"
#include "sim/cg_geometry.hpp"

namespace sfs::sim {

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

CoarseGrainer::CoarseGrainer(GeometryType g, Axis u, Axis z, double extent_y, KernelType k, double width)
    : g_(g), u_(u), z_(z), extent_y_(extent_y), kernel_(k, width), nbins_(u.n * z.n) {
  w_.assign(nbins_, 0), m_.assign(nbins_, 0), mv_.assign(3 * nbins_, 0), mvv_.assign(6 * nbins_, 0);
  mr_.assign(nbins_, 0), mrr_.assign(nbins_, 0), mvr_.assign(3 * nbins_, 0), vol_.assign(nbins_, 0);
  contact_.assign(6 * nbins_, 0), ncontact_.assign(nbins_, 0);
  vs_.assign(3 * nbins_, 0), vs2_.assign(3 * nbins_, 0), ss_.assign(6 * nbins_, 0);
  ss2_.assign(6 * nbins_, 0), vcount_.assign(nbins_, 0);
}

CoarseGrainer CoarseGrainer::for_preset(const Preset& p, double top) {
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
    extent = 2.0 * std::numbers::pi;
  }
  return {p.geometry.type, u, z, extent, p.sampling.kernel, p.sampling.kernel_width};
}

double CoarseGrainer::bin_volume(std::size_t iu, std::size_t /*iz: bins are alike along z*/) const {
  if (g_ == GeometryType::linear) return u_.spacing * z_.spacing * extent_y_;
  const double r0 = u_.edge(iu), r1 = u_.edge(iu + 1);
  return std::numbers::pi * (r1 * r1 - r0 * r0) * z_.spacing;
}

CoarseGrainer::Local CoarseGrainer::local_at(double x, double y) const {
  if (g_ == GeometryType::linear) return {x, {1, 0, 0}, {0, 1, 0}};
  const double r = std::hypot(x, y);
  if (r == 0.0) return {0.0, {1, 0, 0}, {0, 1, 0}};
  return {r, {x / r, y / r, 0}, {-y / r, x / r, 0}};
}

void CoarseGrainer::weights_at(double u, double z) {
  kernel_.weights(u_, u, wu_);
  kernel_.weights(z_, z, wz_);
}

void CoarseGrainer::add_sample(std::span<const GrainPoint> grains, std::span<const ContactSegment> contacts) {
  const std::size_t nu = u_.n;
  sm_.assign(nbins_, 0), smv_.assign(3 * nbins_, 0), smvv_.assign(6 * nbins_, 0), sc_.assign(6 * nbins_, 0);
  const bool heaviside = kernel_.type() == KernelType::heaviside;
  for (const auto& g : grains) {
    const Local L = local_at(g.x, g.y);
    const double v[3] = {g.vx * L.e1[0] + g.vy * L.e1[1], g.vx * L.e2[0] + g.vy * L.e2[1], g.vz};
    weights_at(L.u, g.z);
    for (std::size_t a = 0; a < wz_.w.size(); ++a)
      for (std::size_t b = 0; b < wu_.w.size(); ++b) {
        const double w = wz_.w[a] * wu_.w[b];
        if (w == 0.0) continue;
        const std::size_t k = (wz_.first + a) * nu + (wu_.first + b);
        const double mw = g.m * w;
        w_[k] += w, m_[k] += mw, sm_[k] += mw;
        mr_[k] += mw * L.u, mrr_[k] += mw * L.u * L.u;
        for (int c = 0; c < 3; ++c) {
          mv_[3 * k + c] += mw * v[c], smv_[3 * k + c] += mw * v[c];
          mvr_[3 * k + c] += mw * v[c] * L.u;
        }
        for (int c = 0; c < 3; ++c)
          for (int d = c; d < 3; ++d) {
            mvv_[6 * k + vv_index[c][d]] += mw * v[c] * v[d];
            smvv_[6 * k + vv_index[c][d]] += mw * v[c] * v[d];
          }
        if (!heaviside) vol_[k] += w * std::numbers::pi / 6.0 * 8.0 * g.r * g.r * g.r;
      }
    if (heaviside) {
      // Exact: the part of the sphere inside each bin it reaches.
      const std::size_t u0 = u_.bin(L.u - g.r), u1 = u_.bin(L.u + g.r);
      const std::size_t z0 = z_.bin(g.z - g.r), z1 = z_.bin(g.z + g.r);
      for (std::size_t iz = z0; iz <= z1; ++iz)
        for (std::size_t iu = u0; iu <= u1; ++iu) {
          // Outermost bins extend to infinity, as for the weights.
          const double e0 = iu == 0 ? -1e300 : u_.edge(iu), e1 = iu + 1 == nu ? 1e300 : u_.edge(iu + 1);
          const double f0 = iz == 0 ? -1e300 : z_.edge(iz), f1 = iz + 1 == z_.n ? 1e300 : z_.edge(iz + 1);
          vol_[iz * nu + iu] += sphere_volume_in_bin(g_, L.u, g.z, g.r, e0, e1, f0, f1);
        }
    }
  }

  for (const auto& c : contacts) {
    const Local L = local_at(c.c[0], c.c[1]);
    const double d[3] = {c.a[0] - c.b[0], c.a[1] - c.b[1], c.a[2] - c.b[2]};
    const double fl[3] = {c.f[0] * L.e1[0] + c.f[1] * L.e1[1], c.f[0] * L.e2[0] + c.f[1] * L.e2[1], c.f[2]};
    const double dl[3] = {d[0] * L.e1[0] + d[1] * L.e1[1], d[0] * L.e2[0] + d[1] * L.e2[1], d[2]};
    double T[6];
    sym_outer(fl, dl, T);
    auto deposit = [&](std::size_t k, double w) {
      ncontact_[k] += w;
      for (int q = 0; q < 6; ++q) contact_[6 * k + q] += w * T[q], sc_[6 * k + q] += w * T[q];
    };
    if (heaviside) {
      clip_branch(g_, u_, z_, c.a, c.b, pieces_);
      for (const auto& p : pieces_) deposit(p.iz * nu + p.iu, p.fraction);
    } else {
      for (int q = 0; q < 16; ++q) {
        const double s = GaussLegendre16::node[q];
        const double px = c.b[0] + s * d[0], py = c.b[1] + s * d[1], pz = c.b[2] + s * d[2];
        const double u = g_ == GeometryType::linear ? px : std::hypot(px, py);
        weights_at(u, pz);
        for (std::size_t a = 0; a < wz_.w.size(); ++a)
          for (std::size_t b = 0; b < wu_.w.size(); ++b) {
            const double w = GaussLegendre16::weight[q] * wz_.w[a] * wu_.w[b];
            if (w != 0.0) deposit((wz_.first + a) * nu + (wu_.first + b), w);
          }
      }
    }
  }

  // Per-sample statistics for error bars: velocity and total stress of this sample.
  for (std::size_t iz = 0; iz < z_.n; ++iz)
    for (std::size_t iu = 0; iu < nu; ++iu) {
      const std::size_t k = iz * nu + iu;
      const double V = bin_volume(iu, iz);
      double vel[3] = {0, 0, 0};
      if (sm_[k] > 0.0) {
        vcount_[k] += 1.0;
        for (int c = 0; c < 3; ++c) {
          vel[c] = smv_[3 * k + c] / sm_[k];
          vs_[3 * k + c] += vel[c], vs2_[3 * k + c] += vel[c] * vel[c];
        }
      }
      for (int c = 0; c < 3; ++c)
        for (int d = c; d < 3; ++d) {
          const int q = vv_index[c][d];
          const double kin = sm_[k] > 0.0 ? smvv_[6 * k + q] - sm_[k] * vel[c] * vel[d] : 0.0;
          const double s = (sc_[6 * k + q] + kin) / V;
          ss_[6 * k + q] += s, ss2_[6 * k + q] += s * s;
        }
    }
  ++samples_;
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
  auto& gs = f.add("grain_samples");
  auto& nc = f.add("contacts");
  auto& phi = f.add("packing_fraction");
  auto& vel = f.add("velocity");
  auto& sc = f.add("stress_contact");
  auto& sk = f.add("stress_kinetic");
  auto& vv = f.add("velocity_variance");
  auto& sv = f.add("stress_variance");
  CellArray* om = g_ == GeometryType::cylindrical ? &f.add("omega") : nullptr;
  const double ns = std::max<double>(1.0, static_cast<double>(samples_));
  for (std::size_t iz = 0; iz < z_.n; ++iz)
    for (std::size_t iu = 0; iu < u_.n; ++iu) {
      const std::size_t k = iz * u_.n + iu;
      const double V = bin_volume(iu, iz) * ns;  // bin volume x samples
      gs(iz, iu) = w_[k];
      nc(iz, iu) = ncontact_[k];
      phi(iz, iu) = vol_[k] / V;
      for (int q = 0; q < 6; ++q) sc(iz, iu, q) = contact_[6 * k + q] / V;
      const double M = m_[k];
      if (M > 0.0) {
        double U[3];
        for (int c = 0; c < 3; ++c) U[c] = mv_[3 * k + c] / M;
        for (int c = 0; c < 3; ++c) vel(iz, iu, c) = U[c];
        // Mean-flow removal from the sums: sum m (v_a - U_a)(v_b - U_b).
        double kin[6];
        for (int c = 0; c < 3; ++c)
          for (int d = c; d < 3; ++d) kin[vv_index[c][d]] = mvv_[6 * k + vv_index[c][d]] - M * U[c] * U[d];
        if (g_ == GeometryType::cylindrical && mrr_[k] > 0.0) {
          // Mean flow (U_r, omega r, U_z): the phi components relative to the bin's rotation.
          const double omega = mvr_[3 * k + 1] / mrr_[k];
          (*om)(iz, iu) = omega;
          kin[1] = mvv_[6 * k + 1] - mvr_[3 * k + 1] * mvr_[3 * k + 1] / mrr_[k];
          for (int a : {0, 2}) {
            const int q = vv_index[a][1];
            kin[q] = mvv_[6 * k + q] - omega * mvr_[3 * k + a] - U[a] * mv_[3 * k + 1] + U[a] * omega * mr_[k];
          }
        }
        for (int q = 0; q < 6; ++q) sk(iz, iu, q) = kin[q] / V;
      }
      if (vcount_[k] > 0.0)
        for (int c = 0; c < 3; ++c) {
          const double mean = vs_[3 * k + c] / vcount_[k];
          vv(iz, iu, c) = std::max(0.0, vs2_[3 * k + c] / vcount_[k] - mean * mean);
        }
      for (int q = 0; q < 6; ++q) {
        const double mean = ss_[6 * k + q] / ns;
        sv(iz, iu, q) = std::max(0.0, ss2_[6 * k + q] / ns - mean * mean);
      }
    }
  return f;
}

std::string CoarseGrainer::save_state() const {
  std::ostringstream o;
  o << "cg1 " << nbins_ << " " << samples_ << "\n";
  char buf[32];
  for (const auto* v : {&w_, &m_, &mv_, &mvv_, &mr_, &mrr_, &mvr_, &vol_, &contact_, &ncontact_, &vs_,
                        &vs2_, &ss_, &ss2_, &vcount_}) {
    for (double x : *v) {
      std::snprintf(buf, sizeof buf, "%a ", x);  // hex: exact round trip
      o << buf;
    }
    o << "\n";
  }
  return o.str();
}

void CoarseGrainer::restore_state(const std::string& s) {
  std::istringstream in(s);
  std::string tag;
  std::size_t nb = 0;
  in >> tag >> nb >> samples_;
  if (tag != "cg1" || nb != nbins_)
    throw RuntimeError("checkpoint's sampler state does not match the grid (" + std::to_string(nb) +
                       " bins, expected " + std::to_string(nbins_) + ")");
  for (auto* v : {&w_, &m_, &mv_, &mvv_, &mr_, &mrr_, &mvr_, &vol_, &contact_, &ncontact_, &vs_, &vs2_,
                  &ss_, &ss2_, &vcount_})
    for (double& x : *v) {
      std::string t;
      in >> t;
      x = std::strtod(t.c_str(), nullptr);
    }
  if (!in) throw RuntimeError("checkpoint's sampler state is truncated");
}

}  // namespace sfs::sim
