#pragma once
// The DEM system: grains, walls, neighbour list, contact law and the velocity-Verlet
// step of LAMMPS `fix nve/sphere` (half kick, drift, forces from half-step
// velocities, half kick; moment of inertia 0.4 m R^2). The integrator knows nothing
// of the contact law; the force loop knows nothing of the integrator.
#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/units.hpp"
#include "sim/domain.hpp"
#include "sim/force_loop.hpp"
#include "sim/hertz_mindlin.hpp"
#include "sim/neighbor_list.hpp"
#include "sim/particles.hpp"
#include "sim/plane_wall.hpp"
#include "sim/seam_forces.hpp"
#include "sim/vec3.hpp"
#include "sim/wall_contact_batch.hpp"
#include "sim/walls.hpp"

namespace sfs::sim {

/// fix nve/sphere's half kicks of a free grain: v += kick * f and w += spin_kick * torque.
[[nodiscard]] inline double nve_sphere_kick(double dt, double mass) { return 0.5 * dt / mass; }
[[nodiscard]] inline double nve_sphere_spin_kick(double dt, double mass, double radius) {
  return 0.5 * dt / units::sphere_inertia_factor / (radius * radius * mass);
}

struct SystemConfig {
  Domain domain;
  HertzMindlinParams law;
  double dt = 1.0e-4;
  double skin = 0.3;
  double gravity = 1.0;              ///< along -z [g]
  std::int64_t sort_every = 1000;    ///< steps between spatial sorts (at a rebuild), 0 = never
  double max_overlap = 0.05;         ///< abort above this [d]
};

/// Wall-clock seconds spent in each part of the step (for benchmarks and the log):
/// first_half = half kick, drift, wall motion, displacement check and packing of the
/// first step of a run (System::run); forces = the force loop's region, with the second
/// half kick and the next step's first half it does grain range by grain range.
struct StepTimers {
  double first_half = 0, rebuild = 0, filter = 0, forces = 0;
  std::int64_t rebuilds = 0, filters = 0;
};

/// What thermo lines and outputs report.
struct Diagnostics {
  std::int64_t step = 0;
  double time = 0.0;
  double kinetic_energy_per_grain = 0.0;  ///< translational + rotational, free grains [m g d]
  double max_overlap = 0.0;
  std::int64_t contacts = 0;
  double coordination = 0.0;              ///< mean contacts per free grain
  std::int64_t sliding = 0;
  std::vector<Vec3> wall_force;           ///< force of the grains on each wall part [m g]
  std::vector<Vec3> plane_force;          ///< force of the grains on each plane wall [m g]
};

class System {
public:
  explicit System(SystemConfig c);

  [[nodiscard]] Particles& particles() { return p_; }
  [[nodiscard]] const Particles& particles() const { return p_; }
  [[nodiscard]] const SystemConfig& config() const { return c_; }
  [[nodiscard]] const Domain& domain() const { return c_.domain; }
  [[nodiscard]] const HertzMindlin& law() const { return law_; }
  [[nodiscard]] NeighborList& neighbors() { return nl_; }
  [[nodiscard]] const NeighborList& neighbors() const { return nl_; }
  /// Wall motions, indexed by wall part (entry 0 unused).
  std::vector<WallMotion>& walls() { return walls_; }
  [[nodiscard]] const std::vector<WallMotion>& walls() const { return walls_; }
  /// Flat walls; add them before setup().
  std::vector<PlaneWall>& planes() { return planes_; }
  [[nodiscard]] const std::vector<PlaneWall>& planes() const { return planes_; }

  /// Viscous damping rate of the settling quench (0 = off) [1/t0].
  void set_damping(double rate) { damping_ = rate; }
  [[nodiscard]] double damping() const { return damping_; }

  /// Builds the list and computes forces without advancing history (LAMMPS setup).
  void setup();
  /// One velocity-Verlet step. Throws RuntimeError when a grain leaves the domain or
  /// an overlap exceeds the bound.
  void step();
  /// `steps` steps, the same bits as as many calls of step(), but each step's second half
  /// kick and the next step's first half run in the force loop's parallel region, grain
  /// range by grain range (no barrier between the steps). Use it between the steps where
  /// anything reads the state. After a throw the state is not that of a step's end.
  void run(std::int64_t steps);
  /// Starts driven time at 0: wall reference positions become their current ones.
  void reset_time();

  [[nodiscard]] std::int64_t steps() const { return step_; }
  [[nodiscard]] double time() const { return static_cast<double>(step_) * c_.dt; }
  [[nodiscard]] const ForceStats& last_stats() const { return stats_; }
  [[nodiscard]] const StepTimers& timers() const { return timers_; }
  [[nodiscard]] Diagnostics diagnostics() const;
  [[nodiscard]] double kinetic_energy_per_grain() const;
  [[nodiscard]] std::size_t free_grains() const;

  /// Whether force evaluations keep each contact's force for for_each_contact (default on).
  /// A run turns it off except before the steps it samples: it costs a store per contact.
  void keep_contact_forces(bool on) { scratch_.keep_pair_results = on; }
  /// The force loop's position records as the last first half packed them: the grains'
  /// positions after run() (the last step's second half kick moves no grain).
  [[nodiscard]] const std::vector<PackedPosition>& packed_positions() const { return scratch_.pos; }

  /// Calls f(i, j, force on i, x_i - x_j) for every pair that touched at the last force
  /// evaluation (i the owner; x_i - x_j with the periodic image applied), in owner order;
  /// with a range, for the owners i in [first_owner, end_owner) only (end clamped to
  /// contact_owners()), so that threads can share the pairs and keep their order. The
  /// evaluation must have kept its contact forces (keep_contact_forces): std::logic_error
  /// otherwise.
  template <class F>
  void for_each_contact(F&& f, std::size_t first_owner = 0, std::size_t end_owner = SIZE_MAX) const {
    require_contact_forces();
    const auto& a = nl_.active;
    for (std::size_t i = first_owner; i < std::min(end_owner, contact_owners()); ++i)
      for (auto k = a.offset[i]; k < a.offset[i + 1]; ++k) {
        if (!touched(k)) continue;
        const auto j = a.partner[k];
        const PairRecord& r = scratch_.pair_result[k];
        const double del[3] = {c_.domain.wrap_dx(p_.x[i] - p_.x[j]), c_.domain.wrap_dy(p_.y[i] - p_.y[j]), p_.z[i] - p_.z[j]};
        f(i, static_cast<std::size_t>(j), r.f, del);
      }
  }
  /// std::logic_error unless the last force evaluation kept its contact forces: what
  /// for_each_contact checks, for a caller to check before it shares the pairs among
  /// threads (an exception must not leave an OpenMP region).
  void require_contact_forces() const {
    if (!scratch_.pair_results_valid)
      throw std::logic_error("for_each_contact: the last step did not keep its contact forces (keep_contact_forces)");
  }
  /// The owners for_each_contact can visit: grains [0, contact_owners()).
  [[nodiscard]] std::size_t contact_owners() const {
    return nl_.active.offset.empty() ? 0 : nl_.active.offset.size() - 1;
  }
  /// How many pairs for_each_contact(f, first_owner, end_owner) visits.
  [[nodiscard]] std::size_t contacts_of(std::size_t first_owner, std::size_t end_owner) const {
    const auto& a = nl_.active;
    std::size_t n = 0;
    for (std::size_t i = first_owner; i < std::min(end_owner, contact_owners()); ++i)
      for (auto k = a.offset[i]; k < a.offset[i + 1]; ++k) n += touched(k);
    return n;
  }

  /// The seam pairs of a sector that touched at the last force evaluation (kept, like
  /// for_each_contact's forces, only when keep_contact_forces is on): pair (the index into
  /// neighbors().seam), the force on its owner and x_owner - R(image) x_partner.
  [[nodiscard]] const std::vector<SeamContact>& seam_contacts() const { return seam_contacts_; }

  /// A grain touching a plane wall at the last force evaluation.
  struct PlaneContact {
    std::size_t grain, plane;
    double f[3];  ///< force of the plane on the grain
  };
  /// The plane-wall contacts of the last force evaluation (kept, like for_each_contact's
  /// forces, only when keep_contact_forces is on).
  [[nodiscard]] const std::vector<PlaneContact>& plane_contacts() const { return plane_contacts_; }

  /// Binary checkpoint (atomic write) of everything a bit-identical continuation needs.
  void save(const std::filesystem::path& path, const std::string& metadata) const;
  /// Restores a checkpoint; returns its metadata text. Throws RuntimeError naming the file.
  std::string load(const std::filesystem::path& path);

private:
  /// Whether active pair k touched at the last force evaluation (for_each_contact, contacts_of).
  [[nodiscard]] bool touched(std::size_t k) const { return k < scratch_.touch.size() && scratch_.touch[k]; }
  void rebuild();
  void update_kicks();
  /// Drag of the settling quench, on final forces of grains r (nothing without it).
  void drag(GrainRange r);
  /// Drag and the second half kick, for grains r.
  void complete_step(GrainRange r);
  /// Half kick, drift, wall motion and packing for the step after step_, for grains r;
  /// returns their largest displacements since the last build and filter. With
  /// second_half_kick_first, the last step's second half kick comes first, in the same pass.
  NeighborList::Moved first_half(GrainRange r, bool second_half_kick_first = false);
  /// The flat walls' and the seam pairs' forces of this step into extras_ (and their
  /// statistics into extra_stats_), before the force loop.
  template <bool Update>
  void extra_forces();
  template <bool Update>
  void plane_forces();
  [[nodiscard]] ForceStats with_extra_stats(ForceStats s) const;
  void spatial_sort();
  void check_bounds() const;
  /// The checkpoint's contents after its metadata, one list for writing (IO a writer,
  /// Self const System) and reading (a reader, System); defined in system.cpp.
  template <class IO, class Self>
  static void checkpoint_fields(IO& io, Self& self, NeighborList::State& list);

  SystemConfig c_;
  HertzMindlin law_;
  Particles p_;
  NeighborList nl_;
  ForceScratch scratch_;
  ForceStats stats_;
  StepTimers timers_;
  std::vector<WallMotion> walls_;
  std::vector<PlaneWall> planes_;
  std::vector<double> plane_hist_;    ///< 3 per (grain id, plane): tangential history
  /// The grains that can touch a plane wall before the next neighbour-list build (within R +
  /// skin of one at the last build, in grain order), and the build and planes they are for.
  struct PlaneCandidates {
    std::vector<std::uint32_t> grains;
    std::int64_t build = -1;
    std::vector<PlaneWall> planes;
  } plane_candidates_;
  const std::vector<std::uint32_t>& plane_candidates();
  WallContactBatch wall_batch_;       ///< the step's flat-wall contacts (plane_forces)
  std::vector<Vec3> plane_reaction_;  ///< force of the grains on each plane, last step
  std::vector<PlaneContact> plane_contacts_;  ///< the last evaluation's, when kept
  std::vector<SeamContact> seam_contacts_;    ///< likewise
  GrainExtras extras_;      ///< this step's flat-wall and seam forces, added at each grain's completion
  std::vector<SeamPart> seam_parts_;  ///< the seam pass's per-thread buffers (sim/seam_forces.hpp)
  ForceStats extra_stats_;  ///< their statistics
  // Per-grain integration factors, 0 for wall grains (so the loops need no branch):
  // dt/2m, dt/(2 I/(m R^2) m R^2) as LAMMPS computes them, and dt.
  std::vector<double> kick_, rkick_, drift_;
  std::vector<std::uint32_t> wall_grains_;  ///< wall_grains(p_), with the factors
  double damping_ = 0.0;
  std::int64_t step_ = 0;
  std::int64_t last_sort_ = 0;
};

}  // namespace sfs::sim
