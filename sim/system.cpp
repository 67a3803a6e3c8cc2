#include "sim/system.hpp"

#include "core/units.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <numeric>
#include <omp.h>
#include <sstream>

#include "core/atomic_file.hpp"
#include "core/errors.hpp"
#include "core/sha256.hpp"
#include "sim/seam_forces.hpp"
#include "sim/thread_ranges.hpp"

namespace sfs::sim {

namespace {
constexpr double inertia_factor = units::sphere_inertia_factor;

std::string where(const Particles& p, std::size_t i) {
  std::ostringstream s;
  s.precision(6);
  s << "grain id " << p.id[i] << " at (" << p.x[i] << ", " << p.y[i] << ", " << p.z[i] << ")";
  return s.str();
}
}  // namespace

System::System(SystemConfig c) : c_(std::move(c)), law_(c_.law), walls_(1) {}

std::size_t System::free_grains() const {
  return static_cast<std::size_t>(std::count(p_.part.begin(), p_.part.end(), std::uint8_t{0}));
}

void System::check_bounds() const {
  const auto& d = c_.domain;
  for (std::size_t i = 0; i < p_.size(); ++i) {
    if (p_.part[i] != 0) continue;
    const double c[3] = {p_.x[i], p_.y[i], p_.z[i]};
    for (int a = 0; a < 3; ++a) {
      if ((a == 0 && d.periodic_x) || (a == 1 && d.periodic_y)) continue;
      if (!(c[a] >= d.lo[a] && c[a] <= d.hi[a]))  // also catches NaN
        throw RuntimeError(where(p_, i) + " left the domain at step " + std::to_string(step_) +
                           " (t = " + std::to_string(time()) +
                           " t0): the time step is too large or the preset is inconsistent");
    }
  }
}

void System::spatial_sort() {
  // Order grains along a coarse cell grid (z slowest, then y, then x) so that neighbours
  // are near in memory; ties keep id order, so the order is reproducible. Layers one
  // diameter thick along z: a thread range ends within a layer, so the grains another
  // range's owners reach (and wait for, force_loop.hpp) are about two layers, not four.
  const std::size_t n = p_.size();
  const double cs = 2.0, cs_z = 1.0;
  double lo[3] = {1e300, 1e300, 1e300};
  for (std::size_t i = 0; i < n; ++i)
    lo[0] = std::min(lo[0], p_.x[i]), lo[1] = std::min(lo[1], p_.y[i]), lo[2] = std::min(lo[2], p_.z[i]);
  std::vector<std::uint64_t> key(n);
  for (std::size_t i = 0; i < n; ++i) {
    const auto ix = static_cast<std::uint64_t>((p_.x[i] - lo[0]) / cs);
    const auto iy = static_cast<std::uint64_t>((p_.y[i] - lo[1]) / cs);
    const auto iz = static_cast<std::uint64_t>((p_.z[i] - lo[2]) / cs_z);
    key[i] = (iz << 42) | (iy << 21) | ix;
  }
  std::vector<std::size_t> perm(n);
  std::iota(perm.begin(), perm.end(), 0);
  std::sort(perm.begin(), perm.end(), [&](std::size_t a, std::size_t b) {
    return key[a] != key[b] ? key[a] < key[b] : p_.id[a] < p_.id[b];
  });
  p_.permute(perm);
  // History is kept by id; the build that follows re-attaches it to the new indices.
  nl_.note_permutation();
  last_sort_ = step_;
}

void System::rebuild() {
  // Back into the periodic box at reneighbouring only, as LAMMPS does.
  if (c_.domain.periodic_x)
    for (std::size_t i = 0; i < p_.size(); ++i) p_.x[i] = c_.domain.remap_x(p_.x[i]);
  if (c_.domain.periodic_y)
    for (std::size_t i = 0; i < p_.size(); ++i) p_.y[i] = c_.domain.remap_y(p_.y[i]);
  // Back into a sector through its faces likewise; the list carries the springs the folded
  // grains own into their new frames.
  const std::vector<std::int16_t> folds = fold_into_sector(p_, c_.domain);
  check_bounds();
  if (c_.sort_every > 0 && (step_ - last_sort_ >= c_.sort_every || !nl_.valid())) spatial_sort();
  nl_.build(p_, c_.domain, c_.skin, c_.dt, folds);
  update_kicks();
}

namespace {
/// v += dt/(2m) f, w += dt/(2 I) T for grain i, given its two kick factors.
inline void kick_grain(Particles& p, double kick, double rkick, std::int64_t i) {
  p.vx[i] += kick * p.fx[i];
  p.vy[i] += kick * p.fy[i];
  p.vz[i] += kick * p.fz[i];
  p.wx[i] += rkick * p.tx[i];
  p.wy[i] += rkick * p.ty[i];
  p.wz[i] += rkick * p.tz[i];
}
/// A half kick and the drift of grains r, after another half kick when Twice (the last
/// step's second and this step's first: the order of two passes, in one), and their
/// records for the pair loop packed from the new state.
template <bool Twice>
void kick_drift_and_pack(Particles& p, const double* kick, const double* rkick, const double* drift, GrainRange r,
                         ForceScratch& s) {
  PackedPosition* pos = s.pos.data();
  PackedMotion* mot = s.mot.data();
  std::int64_t i = r.begin;
#ifdef SFS_AVX512_KERNELS
  // Eight grains at a time, packed from the registers (the scalar loop's operations in
  // its order): the packing does not read the new state back from the arrays.
  const auto kick8 = [](__m512d& a, __m512d k, const double* f) { a = _mm512_add_pd(a, _mm512_mul_pd(k, _mm512_loadu_pd(f))); };
  for (; i + 8 <= r.end; i += 8) {
    const __m512d k = _mm512_loadu_pd(kick + i), rk = _mm512_loadu_pd(rkick + i), d = _mm512_loadu_pd(drift + i);
    __m512d vx = _mm512_loadu_pd(&p.vx[i]), vy = _mm512_loadu_pd(&p.vy[i]), vz = _mm512_loadu_pd(&p.vz[i]);
    __m512d wx = _mm512_loadu_pd(&p.wx[i]), wy = _mm512_loadu_pd(&p.wy[i]), wz = _mm512_loadu_pd(&p.wz[i]);
    for (int pass = 0; pass < (Twice ? 2 : 1); ++pass) {
      kick8(vx, k, &p.fx[i]), kick8(vy, k, &p.fy[i]), kick8(vz, k, &p.fz[i]);
      kick8(wx, rk, &p.tx[i]), kick8(wy, rk, &p.ty[i]), kick8(wz, rk, &p.tz[i]);
    }
    const __m512d x = _mm512_add_pd(_mm512_loadu_pd(&p.x[i]), _mm512_mul_pd(d, vx));
    const __m512d y = _mm512_add_pd(_mm512_loadu_pd(&p.y[i]), _mm512_mul_pd(d, vy));
    const __m512d z = _mm512_add_pd(_mm512_loadu_pd(&p.z[i]), _mm512_mul_pd(d, vz));
    _mm512_storeu_pd(&p.vx[i], vx), _mm512_storeu_pd(&p.vy[i], vy), _mm512_storeu_pd(&p.vz[i], vz);
    _mm512_storeu_pd(&p.wx[i], wx), _mm512_storeu_pd(&p.wy[i], wy), _mm512_storeu_pd(&p.wz[i], wz);
    _mm512_storeu_pd(&p.x[i], x), _mm512_storeu_pd(&p.y[i], y), _mm512_storeu_pd(&p.z[i], z);
    pack_eight(p, i, x, y, z, vx, vy, vz, wx, wy, wz, pos, mot);
  }
#endif
  // The rest (all of r without AVX-512): kick and drift as one vectorised loop, then the
  // packing, each grain from its new state.
  const std::int64_t rest = i;
#pragma omp simd
  for (std::int64_t g = rest; g < r.end; ++g) {
    if constexpr (Twice) kick_grain(p, kick[g], rkick[g], g);
    kick_grain(p, kick[g], rkick[g], g);
    p.x[g] += drift[g] * p.vx[g];
    p.y[g] += drift[g] * p.vy[g];
    p.z[g] += drift[g] * p.vz[g];
  }
  for (std::int64_t g = rest; g < r.end; ++g) pack_grain(p, g, pos, mot);
}
}  // namespace

void System::drag(GrainRange r) {
  // The settling quench's drag (not in the paper's dynamics; used only before driving
  // starts), on forces that are final.
  if (damping_ <= 0.0) return;
  Particles& p = p_;
  for (std::int64_t i = r.begin; i < r.end; ++i) {
    if (p.part[i] != 0) continue;
    const double c = damping_ * p.mass[i];
    p.fx[i] -= c * p.vx[i], p.fy[i] -= c * p.vy[i], p.fz[i] -= c * p.vz[i];
    const double ci = c * inertia_factor * p.radius[i] * p.radius[i];
    p.tx[i] -= ci * p.wx[i], p.ty[i] -= ci * p.wy[i], p.tz[i] -= ci * p.wz[i];
  }
}

void System::complete_step(GrainRange r) {
  // The second half kick of grains whose forces are final, after the drag. Wall grains
  // have zero factors.
  drag(r);
  Particles& p = p_;
  const double* kick = kick_.data();
  const double* rkick = rkick_.data();
#pragma omp simd
  for (std::int64_t i = r.begin; i < r.end; ++i) kick_grain(p, kick[i], rkick[i], i);
}

void System::update_kicks() {
  const std::size_t n = p_.size();
  kick_.resize(n), rkick_.resize(n), drift_.resize(n);
  wall_grains_ = wall_grains(p_);
  for (std::size_t i = 0; i < n; ++i) {
    const bool free = p_.part[i] == 0;
    kick_[i] = free ? nve_sphere_kick(c_.dt, p_.mass[i]) : 0.0;
    rkick_[i] = free ? nve_sphere_spin_kick(c_.dt, p_.mass[i], p_.radius[i]) : 0.0;
    drift_[i] = free ? c_.dt : 0.0;
  }
}

void System::setup() {
  move_walls(p_, walls_, c_.domain, time(), wall_grains(p_));
  last_sort_ = step_ - c_.sort_every;  // sort at the first build
  rebuild();
  extra_forces<false>();
  stats_ = with_extra_stats(compute_forces(law_, p_, nl_, c_.domain, c_.dt, c_.gravity, false, scratch_));
  extras_.apply(p_, GrainRange{0, static_cast<std::int64_t>(p_.size())});
}

const std::vector<std::uint32_t>& System::plane_candidates() {
  auto& c = plane_candidates_;
  const auto same = [](const PlaneWall& a, const PlaneWall& b) {
    return a.axis == b.axis && a.position == b.position && a.side == b.side;
  };
  const bool fresh = c.build == nl_.builds() && c.planes.size() == planes_.size() &&
                     std::equal(planes_.begin(), planes_.end(), c.planes.begin(), same);
  if (fresh) return c.grains;
  // A grain farther than R + skin from every plane at a build moves less than skin/2 before
  // the next one (NeighborList::update_for), so it cannot reach a plane meanwhile.
  c.grains.clear();
  for (std::size_t i = 0; i < p_.size(); ++i) {
    if (p_.part[i] != 0) continue;
    const double pos[3] = {p_.x[i], p_.y[i], p_.z[i]};
    for (const PlaneWall& w : planes_)
      if (w.side * (pos[w.axis] - w.position) < p_.radius[i] + c_.skin) {
        c.grains.push_back(static_cast<std::uint32_t>(i));
        break;
      }
  }
  c.build = nl_.builds();
  c.planes = planes_;
  return c.grains;
}

template <bool Update>
void System::extra_forces() {
  // Flat walls first, then the seam pairs (in parallel, joined in pair order): each grain's
  // extras are added in this order, as a serial pass after the force loop would add them.
  extras_.clear();
  extra_stats_ = ForceStats{};
  plane_forces<Update>();
  const bool keep = scratch_.keep_pair_results;
  if (!keep) seam_contacts_.clear();
  seam_forces<Update>(law_, p_, nl_.seam, c_.domain.sector, c_.dt, extra_stats_, extras_, keep ? &seam_contacts_ : nullptr,
                      seam_parts_);
  extras_.finish();
}

ForceStats System::with_extra_stats(ForceStats s) const { return s += extra_stats_; }

template <bool Update>
void System::plane_forces() {
  plane_reaction_.assign(planes_.size(), Vec3{});
  plane_contacts_.clear();
  if (planes_.empty()) return;
  const bool keep = scratch_.keep_pair_results;
  const std::size_t nplane = planes_.size();
  // History is indexed by grain id; ids are the creation order, so they are dense and the
  // slab is sized once (not rescanned every step).
  if (plane_hist_.size() < 3 * nplane * p_.size()) {
    std::int64_t max_id = 0;
    for (auto id : p_.id) max_id = std::max(max_id, id);
    plane_hist_.resize(3 * nplane * static_cast<std::size_t>(max_id + 1), 0.0);
  }
  // Serial and in grain order: few grains touch a plane, and the reaction sums stay
  // the same bits for any thread count. Only the grains near a plane are looked at (the
  // others cannot touch one before the next build, and their springs are zero). Three
  // passes: which candidates touch which plane (the springs of those that do not are
  // forgotten), the law over those contacts as one vectorised loop (sim/wall_contact_batch.hpp),
  // then their results in the same order.
  const std::vector<std::uint32_t>& candidates = plane_candidates();
  WallContactBatch& B = wall_batch_;
  B.clear(candidates.size() * nplane);
  for (const std::uint32_t i : candidates) {
    const double pos[3] = {p_.x[i], p_.y[i], p_.z[i]};
    for (std::size_t k = 0; k < nplane; ++k) {
      const PlaneWall& w = planes_[k];
      const double h = pos[w.axis] - w.position;  // signed distance, grain centre minus foot
      const std::size_t at = 3 * (static_cast<std::size_t>(p_.id[i]) * nplane + k);
      double* xi = &plane_hist_[at];
      if (!(w.side * h < p_.radius[i])) {
        xi[0] = xi[1] = xi[2] = 0.0;
        continue;
      }
      double d[3] = {0.0, 0.0, 0.0};
      d[w.axis] = h;
      const double r = p_.radius[i];
      const WallGeometry g{.dx = d[0], .dy = d[1], .dz = d[2], .ri = r};
      const PairMotion m{.dvx = p_.vx[i] - w.velocity[0], .dvy = p_.vy[i] - w.velocity[1],
                         .dvz = p_.vz[i] - w.velocity[2], .wsx = r * p_.wx[i], .wsy = r * p_.wy[i],
                         .wsz = r * p_.wz[i], .meff = p_.mass[i]};
      B.add(i, static_cast<std::uint32_t>(k), at, g, m, Spring{xi[0], xi[1], xi[2]}, r - w.side * h);
    }
  }
  run_wall_law<Update>(law_, B, c_.dt);
  for (std::size_t c = 0; c < B.size; ++c) {
    if constexpr (Update) {
      double* xi = &plane_hist_[B.spring_at[c]];
      xi[0] = B.h0[c], xi[1] = B.h1[c], xi[2] = B.h2[c];
    }
    const std::uint32_t i = B.grain[c], k = B.plane[c];
    const double f[3] = {B.fx[c], B.fy[c], B.fz[c]};
    const double r = p_.radius[i];
    const double lever[3] = {r * B.tx[c], r * B.ty[c], r * B.tz[c]};
    extras_.add(i, f, lever);
    plane_reaction_[k].x -= f[0], plane_reaction_[k].y -= f[1], plane_reaction_[k].z -= f[2];
    if (keep) plane_contacts_.push_back({i, k, {f[0], f[1], f[2]}});
    extra_stats_.max_overlap = std::max(extra_stats_.max_overlap, B.overlap[c]);
    ++extra_stats_.contacts;
    extra_stats_.sliding += B.capped[c] != 0.0;
  }
}

void System::reset_time() {
  step_ = 0;
  last_sort_ = 0;
  p_.x0 = p_.x;
  p_.y0 = p_.y;
  p_.z0 = p_.z;
}

namespace {
using clock = std::chrono::steady_clock;
double since(clock::time_point& t) {
  const auto now = clock::now();
  const double s = std::chrono::duration<double>(now - t).count();
  t = now;
  return s;
}
}  // namespace

NeighborList::Moved System::first_half(GrainRange r, bool second_half_kick_first) {
  // Half kick and drift; wall grains have zero factors (their v and w stay), and their x
  // is set by move_walls right after, for the step's end time. With the last step's
  // second half kick first, the two kicks are those of two passes, in the same order:
  // the same bits in one pass over the grains' arrays instead of two (1.5-4 % faster, measured).
  if (second_half_kick_first)
    kick_drift_and_pack<true>(p_, kick_.data(), rkick_.data(), drift_.data(), r, scratch_);
  else
    kick_drift_and_pack<false>(p_, kick_.data(), rkick_.data(), drift_.data(), r, scratch_);
  // The wall grains move as they are told (their kicks are zero), and are packed again.
  const auto walls = walls_in(wall_grains_, r);
  move_walls(p_, walls_, c_.domain, static_cast<double>(step_ + 1) * c_.dt, walls);
  for (const std::uint32_t i : walls) pack_grain(p_, i, scratch_.pos.data(), scratch_.mot.data());
  return nl_.moved(p_, c_.domain, r);
}

void System::step() { run(1); }

void System::run(std::int64_t steps) {
  if (steps <= 0) return;
  auto tick = clock::now();
  const auto n = static_cast<std::int64_t>(p_.size());
  if (kick_.size() != p_.size()) update_kicks();
  size_packing(p_, scratch_);
  // Each thread's largest displacements of the step about to start (its first half).
  std::vector<NeighborList::Moved> moved(static_cast<std::size_t>(omp_get_max_threads()));
  const auto note_moved = [&moved](const NeighborList::Moved& m) {
    auto& slot = moved[static_cast<std::size_t>(omp_get_thread_num())];
    slot.build = std::max(slot.build, m.build), slot.filter = std::max(slot.filter, m.filter);
  };
  const auto total_moved = [&moved] {
    NeighborList::Moved all;
    for (auto& m : moved) {
      all.build = std::max(all.build, m.build), all.filter = std::max(all.filter, m.filter);
      m = {};
    }
    return all;
  };
  {
    // The first half of the first step: one pass per thread over its grains, in the
    // ranges the force loop uses (sim/thread_ranges.hpp).
    const GrainSplit split = scratch_.balance.split(nl_.active.work, n, omp_get_max_threads());
#pragma omp parallel
    note_moved(first_half(split.mine()));
    timers_.first_half += since(tick);
  }

  for (std::int64_t left = steps; left > 0; --left) {
    ++step_;
    const auto update = nl_.update_for(p_, total_moved());
    if (update == NeighborList::Update::rebuild) {
      rebuild();  // may re-order the grains and wraps them into the box: packed again below
      ++timers_.rebuilds;
      timers_.rebuild += since(tick);
    } else if (update == NeighborList::Update::refilter) {
      nl_.refilter(p_, c_.domain, c_.dt, scratch_.pos.data());  // packed by the first half just run
      ++timers_.filters;
      timers_.filter += since(tick);
    }

    // Forces; then, on each thread as soon as its grains' forces are final, their flat walls'
    // and seam pairs' forces (evaluated before, in one serial pass), their second half kick and
    // (unless this is the last step) the first half of the next step, in the force loop's
    // region: a thread that finishes its forces early goes on with its grains instead of
    // waiting at a barrier.
    const bool packed = update != NeighborList::Update::rebuild;
    const bool next = left > 1;
    extra_forces<true>();
    const auto complete = [&](GrainRange r) {
      extras_.apply(p_, r);
      if (next) {
        drag(r);
        note_moved(first_half(r, true));
      } else {
        complete_step(r);
      }
    };
    stats_ = with_extra_stats(compute_forces(law_, p_, nl_, c_.domain, c_.dt, c_.gravity, true, scratch_, packed, complete));
    timers_.forces += since(tick);
    if (stats_.max_overlap > c_.max_overlap) {
      std::ostringstream s;
      s << "an overlap of " << stats_.max_overlap << " d exceeds integration.max_overlap = "
        << c_.max_overlap << " at step " << step_ << " (t = " << time()
        << " t0): the time step is too large for the contact stiffness, or grains were inserted "
           "overlapping";
      throw RuntimeError(s.str());
    }
  }
}

double System::kinetic_energy_per_grain() const {
  double ke = 0.0;
  std::size_t nfree = 0;
  for (std::size_t i = 0; i < p_.size(); ++i) {
    if (p_.part[i] != 0) continue;
    ++nfree;
    const double m = p_.mass[i];
    const double inertia = inertia_factor * m * p_.radius[i] * p_.radius[i];
    ke += 0.5 * m * (p_.vx[i] * p_.vx[i] + p_.vy[i] * p_.vy[i] + p_.vz[i] * p_.vz[i]) +
          0.5 * inertia * (p_.wx[i] * p_.wx[i] + p_.wy[i] * p_.wy[i] + p_.wz[i] * p_.wz[i]);
  }
  return nfree ? ke / static_cast<double>(nfree) : 0.0;
}

Diagnostics System::diagnostics() const {
  Diagnostics d;
  d.step = step_;
  d.time = time();
  d.kinetic_energy_per_grain = kinetic_energy_per_grain();
  d.max_overlap = stats_.max_overlap;
  d.contacts = stats_.contacts;
  const auto nfree = free_grains();
  // Each free-free contact counts for both grains, a free-wall contact for one.
  d.coordination = nfree ? static_cast<double>(stats_.free_contacts + stats_.contacts) /
                               static_cast<double>(nfree)
                         : 0.0;
  d.sliding = stats_.sliding;
  d.plane_force = plane_reaction_;
  d.wall_force.assign(walls_.size(), Vec3{});
  for (std::size_t i = 0; i < p_.size(); ++i) {
    const auto k = p_.part[i];
    if (k == 0) continue;
    d.wall_force[k].x += p_.fx[i];
    d.wall_force[k].y += p_.fy[i];
    d.wall_force[k].z += p_.fz[i];
  }
  return d;
}

// --- checkpoints ---------------------------------------------------------------

namespace {

// Version 4: the payload's SHA-256 before the trailer, so a flipped byte is refused.
// Version 5: the seam pairs of a sector.
constexpr char magic[8] = {'S', 'F', 'S', 'C', 'K', 'P', 'T', '5'};
constexpr std::size_t digest_chars = 64;  // hex SHA-256

class Writer {
public:
  explicit Writer(std::ostream& o) : o_(o) {}
  template <class T>
  void pod(const T& v) { o_.write(reinterpret_cast<const char*>(&v), sizeof(T)); }
  template <class T, class Allocator>
  void vec(const std::vector<T, Allocator>& v) {
    pod(static_cast<std::uint64_t>(v.size()));
    o_.write(reinterpret_cast<const char*>(v.data()), static_cast<std::streamsize>(v.size() * sizeof(T)));
  }
  void str(const std::string& s) {
    pod(static_cast<std::uint64_t>(s.size()));
    o_.write(s.data(), static_cast<std::streamsize>(s.size()));
  }

private:
  std::ostream& o_;
};

class Reader {
public:
  Reader(std::istream& i, std::string name) : i_(i), name_(std::move(name)) {}
  template <class T>
  void pod(T& v) {
    i_.read(reinterpret_cast<char*>(&v), sizeof(T));
    if (!i_) fail();
  }
  template <class T, class Allocator>
  void vec(std::vector<T, Allocator>& v) {
    std::uint64_t n = 0;
    pod(n);
    if (n > (1ull << 34)) fail();
    v.resize(n);
    i_.read(reinterpret_cast<char*>(v.data()), static_cast<std::streamsize>(n * sizeof(T)));
    if (!i_) fail();
  }
  void str(std::string& s) {
    std::uint64_t n = 0;
    pod(n);
    if (n > (1ull << 30)) fail();
    s.resize(n);
    i_.read(s.data(), static_cast<std::streamsize>(n));
    if (!i_) fail();
  }
  [[noreturn]] void fail() const {
    throw RuntimeError("checkpoint '" + name_ + "' is truncated or corrupt");
  }

private:
  std::istream& i_;
  std::string name_;
};

template <class IO, class P>  // P: Particles (reading) or const Particles (writing)
void particle_arrays(IO& io, P& p) {
  for (auto* v : {&p.x, &p.y, &p.z, &p.vx, &p.vy, &p.vz, &p.wx, &p.wy, &p.wz, &p.fx, &p.fy, &p.fz,
                  &p.tx, &p.ty, &p.tz, &p.radius, &p.mass, &p.x0, &p.y0, &p.z0})
    io.vec(*v);
  io.vec(p.id);
  io.vec(p.part);
}

}  // namespace

template <class IO, class Self>
void System::checkpoint_fields(IO& io, Self& self, NeighborList::State& s) {
  io.pod(self.step_);
  io.pod(self.last_sort_);
  io.pod(self.damping_);
  particle_arrays(io, self.p_);
  io.vec(s.offset), io.vec(s.partner), io.vec(s.rev_offset), io.vec(s.rev_pair);
  io.vec(s.history), io.vec(s.xb), io.vec(s.yb), io.vec(s.zb);
  io.pod(s.skin), io.pod(s.builds);
  auto& a = s.active;
  io.vec(a.offset), io.vec(a.partner), io.vec(a.pair), io.vec(a.rev_offset), io.vec(a.rev_pos);
  io.vec(a.xf), io.vec(a.yf), io.vec(a.zf), io.pod(a.skin), io.pod(a.filters), io.vec(a.work);
  io.pod(self.stats_);
  io.vec(self.plane_hist_);
  io.vec(s.seam.owner), io.vec(s.seam.partner), io.vec(s.seam.image), io.vec(s.seam.history);
}

void System::save(const std::filesystem::path& path, const std::string& metadata) const {
  std::ostringstream buf(std::ios::binary);
  Writer w(buf);
  w.str(metadata);
  NeighborList::State s = nl_.state();
  checkpoint_fields(w, *this, s);
  const std::string payload = std::move(buf).str();
  const std::string digest = sha256_hex(payload);
  AtomicFile out(path);
  {
    std::ofstream o(out.temp_path(), std::ios::binary | std::ios::trunc);
    if (!o) throw RuntimeError("cannot write checkpoint '" + out.temp_path().string() + "'");
    o.write(magic, sizeof magic);
    o.write(payload.data(), static_cast<std::streamsize>(payload.size()));
    o.write(digest.data(), static_cast<std::streamsize>(digest.size()));
    o.write(magic, sizeof magic);  // trailer: a cut file fails here
    o.flush();
    o.close();
    if (!o) throw RuntimeError("error while writing checkpoint '" + out.temp_path().string() + "' (disk full?)");
  }
  out.commit();
}

std::string System::load(const std::filesystem::path& path) {
  std::string file;
  try {
    file = read_text(path);
  } catch (const RuntimeError&) {
    throw RuntimeError("cannot read checkpoint '" + path.string() + "'");
  }
  if (file.size() >= sizeof magic && std::equal(magic, magic + 7, file.data()) && file[7] != magic[7])
    throw RuntimeError("checkpoint '" + path.string() + "' is of another checkpoint version (" + std::string(1, file[7]) +
                       ") than this sfsreport reads (" + std::string(1, magic[7]) +
                       "): it was made by another revision; start the run again without --resume");
  if (file.size() < 2 * sizeof magic + digest_chars || !std::equal(magic, magic + 8, file.data()))
    throw RuntimeError("'" + path.string() + "' is not an sfsreport checkpoint (version 5)");
  if (!std::equal(magic, magic + 8, file.data() + file.size() - sizeof magic))
    throw RuntimeError("checkpoint '" + path.string() + "' is truncated or corrupt");
  const std::string_view payload(file.data() + sizeof magic, file.size() - 2 * sizeof magic - digest_chars);
  const std::string_view digest(file.data() + file.size() - sizeof magic - digest_chars, digest_chars);
  if (sha256_hex(payload) != digest)
    throw RuntimeError("checkpoint '" + path.string() + "' is corrupt: its contents do not match their SHA-256");
  std::istringstream in{std::string(payload), std::ios::binary};
  Reader r(in, path.string());
  std::string metadata;
  r.str(metadata);
  NeighborList::State s;
  checkpoint_fields(r, *this, s);
  if (in.peek() != std::char_traits<char>::eof()) r.fail();
  nl_.restore(std::move(s), p_);
  plane_candidates_ = {};  // they were for the grains before the load
  update_kicks();
  // The force loop's caches describe the list it last ran on, keyed by filter count, which
  // the restored list may repeat: start them afresh.
  const bool keep = scratch_.keep_pair_results;
  scratch_ = ForceScratch{};
  scratch_.keep_pair_results = keep;
  return metadata;
}

}  // namespace sfs::sim
