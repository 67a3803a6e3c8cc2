#include "lammps/import.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <filesystem>
#include <memory>
#include <sstream>
#include <unordered_set>

#include <nlohmann/json.hpp>

#include "core/atomic_file.hpp"
#include "core/errors.hpp"
#include "core/fields.hpp"
#include "core/json_text.hpp"
#include "core/log.hpp"
#include "core/provenance.hpp"
#include "core/strict_json.hpp"
#include "core/units.hpp"
#include "sim/cell_builder.hpp"
#include "cg/coarse_grainer.hpp"
#include "sim/hertz_mindlin.hpp"
#include "core/sha256.hpp"
#include "lammps/deck.hpp"
#include "lammps/dump.hpp"
#include "lammps/start_frame.hpp"
#include "lammps/touching_pairs.hpp"
#include "lammps/io.hpp"
#include "sim/walls.hpp"
#include "sim/sampler.hpp"
#include "sim/system.hpp"

namespace sfs::lammps {

using namespace sfs::sim;  // the bridge speaks the engine's types throughout

namespace {

namespace fs = std::filesystem;

/// The dump the deck writes at `relative` (plain or gzipped, not both). When it is missing, what dumps/
/// holds instead is named: the folders of other data files' decks (deck_files_for_data).
fs::path find_dump(const RunFolder& run, const std::string& relative) {
  const fs::path plain = run.dir() / relative, gzipped = run.dir() / (relative + ".gz");
  std::error_code ec;
  const bool has_plain = fs::exists(fs::symlink_status(plain, ec)), has_gzipped = fs::exists(fs::symlink_status(gzipped, ec));
  // Both: which one is the run's cannot be told (the twelfth review's G4b: the plain one was
  // read, a .gz beside it silently left).
  if (has_plain && has_gzipped)
    throw RuntimeError("lammps import: " + plain.string() + " and " + gzipped.string() + " are both there: which is the deck's run " +
                       "cannot be told; keep the one LAMMPS wrote (or gzipped) and remove the other");
  if (has_plain) return plain;
  if (has_gzipped) return gzipped;
  std::vector<std::string> found;
  const fs::path own = fs::path(relative).parent_path().filename();
  for (fs::directory_iterator it(run.dir() / "dumps", ec), end; !ec && it != end; it.increment(ec))
    if (it->path().filename() != own) found.push_back("dumps/" + it->path().filename().string());
  std::sort(found.begin(), found.end());
  std::string others;
  for (const auto& f : found) others += (others.empty() ? "" : ", ") + f;
  throw RuntimeError("lammps import: no " + (run.dir() / relative).string() + "[.gz]" +
                     (others.empty() ? std::string()
                                     : " (dumps/ holds " + others + ": not this deck's run, whose dumps go to a folder named for " +
                                           "its data file's SHA-256; the dumps of another deck or packing)") +
                     "; run the deck first (cd " + run.dir().string() + " && mpirun -np N lmp -in deck.in)");
}

/// A dumped tangential force within this relative distance of mu |F_n| was capped by
/// LAMMPS's single(): the dump's text keeps about 15 digits, and a capped force's ratio
/// to the cap comes back as 1 to within a few ulps of that.
constexpr double at_cap_tolerance = 1e-12;

/// One frame's atoms, indexed by LAMMPS id (1-based, as written by lammps/io.hpp).
struct Atoms {
  std::vector<std::int64_t> index;  // id -> row, -1 when absent
  std::vector<double> x, y, z, r, m;
  std::vector<double> vx, vy, vz, wx, wy, wz;  // end of step, as dumped
  std::vector<double> hx, hy, hz, hwx, hwy, hwz;  // half step: what the step's forces saw
  std::vector<char> wall;
  /// Per atom and flat wall (atom i, wall k at 7 i K + 7 k): the wall fix's contact output,
  /// touching (0 or 1), the wall's force on the atom and the contact point (lammps/io.hpp).
  std::vector<double> plane;
};

/// What a frame of the deck's dumps must hold, known from the preset before any of it is
/// read: the atoms of the cell the deck was written from (free grains, type 1, and glued wall
/// grains, types 2.., each id with its radius and mass), and where a grain centre may lie.
struct ExpectedCell {
  std::int64_t atoms = 0, grains = 0, types = 1;
  std::vector<double> radius, mass;  ///< by LAMMPS id - 1
  std::vector<int> type;
  /// A wall grain's height and its coordinate that its part's motion keeps (x in the linear
  /// cell, whose plates move along y; the radius in the cylinder, whose parts turn about z):
  /// the preset's own cell, seed and all (NaN for free grains).
  std::vector<double> wall_z, wall_kept;
  /// A wall grain's reference position at driven time 0 and its part, by id - 1, and the
  /// parts' motions and the domain: where the drive has it at a frame's time (sim/walls.hpp).
  std::vector<double> wall_x0, wall_y0, wall_z0;
  std::vector<std::uint8_t> wall_part;
  std::vector<WallMotion> motions;
  Domain domain;
  bool radial = false;
  double lo[3] = {}, hi[3] = {};     ///< a centre's bounds, one skin beyond the engine's domain
};

ExpectedCell expected_cell(const Preset& p, const System& s) {
  const auto& q = s.particles();
  ExpectedCell c;
  c.atoms = static_cast<std::int64_t>(q.size());
  c.grains = static_cast<std::int64_t>(s.free_grains());
  c.types = lammps_atom_types(s);
  c.radius.assign(q.size(), 0.0), c.mass.assign(q.size(), 0.0), c.type.assign(q.size(), 1);
  c.wall_z.assign(q.size(), std::nan("")), c.wall_kept.assign(q.size(), std::nan(""));
  c.radial = p.geometry.type == GeometryType::cylindrical;
  for (std::size_t i = 0; i < q.size(); ++i) {  // ids and types as write_lammps_data writes them
    const auto id = static_cast<std::size_t>(q.id[i]);
    c.radius[id] = q.radius[i], c.mass[id] = q.mass[i], c.type[id] = 1 + static_cast<int>(q.part[i]);
    if (q.is_wall(i)) c.wall_z[id] = q.z[i], c.wall_kept[id] = c.radial ? std::hypot(q.x[i], q.y[i]) : q.x[i];
  }
  c.wall_x0.assign(q.size(), 0.0), c.wall_y0.assign(q.size(), 0.0), c.wall_z0.assign(q.size(), 0.0), c.wall_part.assign(q.size(), 0);
  for (std::size_t i = 0; i < q.size(); ++i)
    if (q.is_wall(i)) {
      const auto id = static_cast<std::size_t>(q.id[i]);
      c.wall_x0[id] = q.x0[i], c.wall_y0[id] = q.y0[i], c.wall_z0[id] = q.z0[i], c.wall_part[id] = q.part[i];
    }
  c.motions = s.walls();
  c.domain = s.domain();
  // LAMMPS moves a grain back into a periodic box, and checks a fixed boundary, only when it
  // rebuilds its neighbour lists, i.e. before any grain moved a skin's half: one skin of slack.
  const Domain& d = s.domain();
  const double slack = p.integration.skin;
  for (int a = 0; a < 3; ++a) {
    const bool periodic = (a == 0 && d.periodic_x) || (a == 1 && d.periodic_y);
    const double period = a == 0 ? d.lx : d.ly;
    c.lo[a] = (periodic ? 0.0 : d.lo[a]) - slack;
    c.hi[a] = (periodic ? period : d.hi[a]) + slack;
  }
  return c;
}

/// How far a dumped wall grain may lie from the preset's cell's [d]: the round-off of a turned
/// part's radius over a run, far below any packing's differences (wall_jitter, a seed).
constexpr double wall_tolerance = 1e-6;

/// A contact dump lists the touching pairs once each: far fewer than this many per atom (a
/// dense packing has 3 per grain). More is not a dump of sfsreport's deck.
constexpr std::int64_t max_contacts_per_atom = 16;

/// The LAMMPS id a dumped value names, checked to be a whole number from 1 to the cell's atoms.
std::int64_t atom_id(const DumpReader& in, double v, const ExpectedCell& cell) {
  if (!(v >= 1.0 && v <= static_cast<double>(cell.atoms) && v == std::floor(v)))
    in.fail("atom id " + (std::fabs(v) < 1e15 ? format_number(v, 17) : format_number(v, 3) + " (out of range)") +
            " is not one of the preset's cell (1 to " + std::to_string(cell.atoms) + ")");
  return static_cast<std::int64_t>(v);
}

bool close_to(double a, double b) { return std::fabs(a - b) <= 1e-9 * std::fabs(b); }

/// A grain of a stable run moves less than its radius in one time step: by its velocity, by the
/// kick of its force, by its spin at its surface, and by the kick of its torque. A dumped value
/// past that is no state of a run of this deck, whatever made it, and would make the fields
/// meaningless (a force of 1e300 gives stresses of 1e295): it is refused, named.
struct StepBound {
  double speed, force, spin, torque;
};

StepBound step_bound(double r, double m, double dt) {
  const double inertia = units::sphere_inertia_factor * m * r * r;
  return {r / dt, r * m / (dt * dt), 1.0 / dt, inertia / (dt * dt)};
}

void check_bound(const DumpReader& in, const std::string& what, const std::string& name, const double (&v)[3], double bound) {
  const double size = std::hypot(v[0], v[1], v[2]);  // 1e300 is a finite size: the squares are not
  if (!(size <= bound))
    in.fail(what + ": |" + name + "| = " + (std::isfinite(size) ? format_number(size, 6) : std::string("beyond a double's range")) + " would move a grain by more than its radius in one time " +
            "step (at most " + format_number(bound, 6) + "): not a state of a run of this deck");
}

void read_atoms(DumpReader& in, const DumpFrame& f, double dt, const ExpectedCell& cell, std::size_t planes, Atoms& a) {
  const char* names[] = {"id", "type", "radius", "mass", "x", "y", "z", "vx", "vy", "vz",
                         "fx", "fy", "fz", "omegax", "omegay", "omegaz", "tqx", "tqy", "tqz"};
  std::size_t col[19];
  for (int k = 0; k < 19; ++k) col[k] = in.column(names[k]);
  const auto n = static_cast<std::size_t>(f.rows);  // the cell's atoms: checked by the caller
  for (auto* v : {&a.x, &a.y, &a.z, &a.r, &a.m, &a.vx, &a.vy, &a.vz, &a.wx, &a.wy, &a.wz, &a.hx, &a.hy, &a.hz, &a.hwx,
                 &a.hwy, &a.hwz})
    v->resize(n);
  a.wall.resize(n);
  a.index.assign(static_cast<std::size_t>(cell.atoms) + 1, -1);
  // Each flat wall's contact columns (a deck of a cell with flat walls dumps them).
  constexpr auto per_plane = static_cast<std::size_t>(lammps_plane_contact_columns);
  std::vector<std::size_t> plane_col(planes * per_plane);
  for (std::size_t k = 0; k < planes; ++k)
    for (std::size_t c = 0; c < per_plane; ++c)
      plane_col[k * per_plane + c] = in.column("f_" + lammps_plane_fix_id(k) + "[" + std::to_string(c + 1) + "]");
  a.plane.resize(n * planes * per_plane);
  std::vector<double> v;
  std::int64_t grains = 0;
  for (std::size_t i = 0; i < n; ++i) {
    in.read_row(v);  // every value finite
    const auto id = atom_id(in, v[col[0]], cell);
    const std::string atom = "atom " + std::to_string(id);
    if (a.index[static_cast<std::size_t>(id)] >= 0) in.fail(atom + " appears twice");
    a.index[static_cast<std::size_t>(id)] = static_cast<std::int64_t>(i);
    const auto k = static_cast<std::size_t>(id - 1);
    const double m = v[col[3]], r = v[col[2]];
    if (v[col[1]] != cell.type[k])
      in.fail(atom + " has type " + format_number(v[col[1]], 17) + ", the preset's cell " + std::to_string(cell.type[k]));
    if (!close_to(r, cell.radius[k]) || !close_to(m, cell.mass[k]))
      in.fail(atom + " has radius " + format_number(r, 17) + " and mass " + format_number(m, 17) + ", the preset's cell " +
              format_number(cell.radius[k], 17) + " and " + format_number(cell.mass[k], 17) + " (a dump of another preset?)");
    for (int c = 0; c < 3; ++c) {
      const double x = v[col[4 + c]];
      if (!(x >= cell.lo[c] && x <= cell.hi[c]))
        in.fail(atom + " lies outside the cell: " + names[4 + c] + " = " + format_number(x, 17) + " is not in [" +
                format_number(cell.lo[c]) + ", " + format_number(cell.hi[c]) + "]");
    }
    // A wall grain is where the preset's cell has it (the seventh review's 6.32: the dumps of
    // another seed's run, copied in, were imported as this one's): its parts only translate
    // along y or turn about z, and the dump keeps 17 digits.
    if (cell.type[k] != 1) {
      const double kept = cell.radial ? std::hypot(v[col[4]], v[col[5]]) : v[col[4]];
      if (std::abs(v[col[6]] - cell.wall_z[k]) > wall_tolerance || std::abs(kept - cell.wall_kept[k]) > wall_tolerance)
        in.fail(atom + ", a wall grain, is at " + (cell.radial ? "r = " : "x = ") + format_number(kept, 17) + ", z = " +
                format_number(v[col[6]], 17) + ", where the preset's cell has it at " + format_number(cell.wall_kept[k], 17) + ", " +
                format_number(cell.wall_z[k], 17) + " (a dump of another seed's or preset's run?)");
    }
    const StepBound b = step_bound(r, m, dt);
    check_bound(in, atom, "v", {v[col[7]], v[col[8]], v[col[9]]}, b.speed);
    check_bound(in, atom, "f", {v[col[10]], v[col[11]], v[col[12]]}, b.force);
    check_bound(in, atom, "omega", {v[col[13]], v[col[14]], v[col[15]]}, b.spin);
    check_bound(in, atom, "tq", {v[col[16]], v[col[17]], v[col[18]]}, b.torque);
    // And where the drive has it at the frame's time: a deck whose walls stood still, or moved
    // another way, is not the run of this preset (the eleventh review's D5).
    if (cell.type[k] != 1) {
      const WallMotion& w = cell.motions.at(cell.wall_part[k]);
      const double t = static_cast<double>(f.step) * dt;
      double ex = 0, ey = 0, ez = 0;
      wall_position(w, cell.domain, cell.wall_x0[k], cell.wall_y0[k], cell.wall_z0[k], t,
                    {std::cos(w.omega * t), std::sin(w.omega * t)}, ex, ey, ez);
      const double off = std::hypot(cell.domain.wrap_dx(v[col[4]] - ex), cell.domain.wrap_dy(v[col[5]] - ey), v[col[6]] - ez);
      // And it moves as the drive moves it (the twelfth review's T5): fix move sets its velocity.
      const auto [evx, evy, evz] = wall_velocity(w, ex - w.cx, ey - w.cy);
      const double dv = std::hypot(v[col[7]] - evx, v[col[8]] - evy, v[col[9]] - evz);
      if (!(dv <= wall_tolerance))
        in.fail(atom + ", a wall grain, moves at (" + format_number(v[col[7]], 17) + ", " + format_number(v[col[8]], 17) + ", " +
                format_number(v[col[9]], 17) + "), where the drive moves it at (" + format_number(evx, 17) + ", " +
                format_number(evy, 17) + ", " + format_number(evz, 17) + "): its wall did not move with the preset's drive " +
                "(a deck run with other walls or driving?)");
      if (!(off <= wall_tolerance))
        in.fail(atom + ", a wall grain, is at (" + format_number(v[col[4]], 17) + ", " + format_number(v[col[5]], 17) + ", " +
                format_number(v[col[6]], 17) + "), " + format_number(off) + " d from where the drive has it at t = " +
                format_number(t) + ", (" + format_number(ex, 17) + ", " + format_number(ey, 17) + ", " + format_number(ez, 17) +
                "): its wall did not move with the preset's drive (a deck run with other walls or driving?)");
    }
    a.wall[i] = cell.type[k] != 1;
    grains += !a.wall[i];
    a.r[i] = r, a.m[i] = m;
    a.x[i] = v[col[4]], a.y[i] = v[col[5]], a.z[i] = v[col[6]];
    a.vx[i] = v[col[7]], a.vy[i] = v[col[8]], a.vz[i] = v[col[9]];
    a.wx[i] = v[col[13]], a.wy[i] = v[col[14]], a.wz[i] = v[col[15]];
    // Undo fix nve/sphere's final half kick (frozen wall grains have f = tau = 0).
    const double dtfm = nve_sphere_kick(dt, m);
    const double dtirotate = nve_sphere_spin_kick(dt, m, r);
    a.hx[i] = a.vx[i] - dtfm * v[col[10]];
    a.hy[i] = a.vy[i] - dtfm * v[col[11]];
    a.hz[i] = a.vz[i] - dtfm * v[col[12]];
    a.hwx[i] = a.wx[i] - dtirotate * v[col[16]];
    a.hwy[i] = a.wy[i] - dtirotate * v[col[17]];
    a.hwz[i] = a.wz[i] - dtirotate * v[col[18]];
    for (std::size_t q = 0; q < plane_col.size(); ++q) a.plane[i * planes * per_plane + q] = v[plane_col[q]];
  }
  if (grains != cell.grains)
    in.fail("the frame holds " + std::to_string(grains) + " free grains, the preset " + std::to_string(cell.grains));
}

/// The flat walls' contacts of a frame (read by read_atoms), as the engine's sampler makes them
/// (sim/sampler.cpp): a branch from the grain's centre to its contact point on the wall, with
/// the wall's force on the grain, in atom order. Each value is checked: a touching flag of 0 or
/// 1, a contact point on the wall, a grain within its radius of it.
void add_plane_contacts(const DumpReader& in, const DumpFrame& f, const std::vector<PlaneWall>& planes, const Atoms& a,
                        double dt, std::vector<cg::ContactSegment>& segs) {
  constexpr auto per_plane = static_cast<std::size_t>(lammps_plane_contact_columns);
  const std::size_t n = a.x.size(), np = planes.size();
  for (std::size_t i = 0; i < n && np > 0; ++i)
    for (std::size_t k = 0; k < np; ++k) {
      const double* c = &a.plane[(i * np + k) * per_plane];
      if (c[0] == 0.0) continue;
      const std::string what = "step " + std::to_string(f.step) + ", wall " + lammps_plane_fix_id(k) + ": ";
      if (c[0] != 1.0) in.fail(what + "a touching flag of " + format_number(c[0], 17) + " (0 or 1)");
      if (a.wall[i]) in.fail(what + "a glued wall grain touches a flat wall");
      const PlaneWall& w = planes[k];
      const double xi[3] = {a.x[i], a.y[i], a.z[i]}, foot[3] = {c[4], c[5], c[6]};
      const double h = xi[w.axis] - w.position;
      if (std::fabs(foot[w.axis] - w.position) > 1e-9 * (1.0 + std::fabs(w.position)) || !(w.side * h < a.r[i]) ||
          !(w.side * h > 0.0))
        in.fail(what + "a contact at " + format_number(foot[w.axis], 17) + " of a grain " + format_number(h, 17) +
                " from the wall (radius " + format_number(a.r[i], 17) + "): not a contact of this cell's wall");
      double del[3] = {0.0, 0.0, 0.0};
      del[w.axis] = 2.0 * h;  // to the grain's mirror image, as the engine's sampler
      const double force[3] = {c[1], c[2], c[3]};
      check_bound(in, what + "atom " + std::to_string(i + 1), "the wall's force", force, step_bound(a.r[i], a.m[i], dt).force);
      segs.push_back(contact_segment(xi, a.r[i], a.r[i], false, true, force, del));
    }
}

/// What LAMMPS's log says of the run (log.lammps beside the deck, when there): its
/// version, the steps and seconds of each `run`, and the step at which settling halted.
nlohmann::json read_lammps_log(const fs::path& path) {
  nlohmann::json out = nlohmann::json::object();
  std::error_code ec;
  if (!fs::exists(fs::symlink_status(path, ec))) return out;
  // Trusted for nothing, as the dumps: a FIFO or a device would never end.
  if (!fs::is_regular_file(path, ec))
    throw RuntimeError("lammps import: " + path.string() + " is not a regular file (a FIFO or a device could never end); " +
                       "remove it or put LAMMPS's log there");
  std::ifstream in(path);
  if (!in) return out;
  double seconds = 0.0;
  std::int64_t steps = 0, procs = 0;
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("LAMMPS (", 0) == 0 && !out.contains("lammps_version"))
      out["lammps_version"] = utf8_text(line.substr(8, line.find(')') - 8));  // a label: any bytes become text
    double t = 0;
    long long np = 0, ns = 0, na = 0;
    if (std::sscanf(line.c_str(), "Loop time of %lf on %lld procs for %lld steps with %lld atoms", &t, &np, &ns, &na) == 4 &&
        std::isfinite(t) && t >= 0.0 && ns >= 0)
      seconds += t, steps += ns, procs = np;
    long long halt = 0;
    const auto on_step = line.find("on step");
    if (line.rfind("Fix halt condition", 0) == 0 && on_step != std::string::npos &&
        std::sscanf(line.c_str() + on_step, "on step %lld", &halt) == 1)
      out["settle_steps"] = halt;
  }
  if (steps > 0) out["wall_seconds"] = seconds, out["steps"] = steps, out["processes"] = procs;
  return out;
}

}  // namespace

/// A frame's box is the preset's cell as the deck's data file gave it: its boundary flags
/// ("pp pp ff" for the periodic linear cell), a periodic axis's bounds its period [0, L], a
/// fixed axis's inside the cell's walls (the data file's box is the grains' extent, clipped to
/// them). LAMMPS never changes it (no shrink-wrapped boundary).
/// Every pair of the frame's atoms that touches is one of the contacts dump's entries (its
/// pair/local lists every touching pair but those of two wall grains), and none overlaps by more
/// than the preset's integration.max_overlap, at which the engine stops a run (coincident
/// grains, or a grain moved into another).
void check_touching_pairs(const DumpReader& contacts, const Atoms& a, const Domain& dom, const std::unordered_set<std::uint64_t>& listed,
                          double max_overlap) {
  std::vector<std::uint64_t> id(a.x.size(), 0);
  for (std::size_t t = 0; t < a.index.size(); ++t)
    if (a.index[t] >= 0) id[static_cast<std::size_t>(a.index[t])] = t;
  // Positions are dumped to the last digit (%.17g): a pair at contact to round-off may be
  // listed or not, as in the contact loop's own test.
  // The overlaps first, so that a grain moved onto another is named as such, not by the
  // contacts its new neighbours miss.
  const auto pairs = touching_pairs(a.x, a.y, a.z, a.r, a.wall, dom, 1e-9);
  const auto named = [&](const TouchingPair& t) {
    return "atoms " + std::to_string(std::min(id[t.i], id[t.j])) + " and " + std::to_string(std::max(id[t.i], id[t.j]));
  };
  for (const auto& t : pairs)
    if (t.overlap > max_overlap)
      contacts.fail(named(t) + " overlap by " + format_number(t.overlap) + " d, beyond integration.max_overlap = " +
                    format_number(max_overlap) + " d, at which the engine stops a run of this preset: not a run of it "
                    "(coincident grains, or a grain moved into another?)");
  for (const auto& t : pairs)
    if (!listed.count(std::min(id[t.i], id[t.j]) << 32 | std::max(id[t.i], id[t.j])))
      contacts.fail(named(t) + " touch (overlap " + format_number(t.overlap) + " d) but the frame lists no contact of theirs: "
                    "the deck's pair/local lists every touching pair, so a force is missing from this dump");
}

void check_box(const DumpReader& in, const DumpFrame& f, const Domain& d) {
  const bool periodic[3] = {d.periodic_x, d.periodic_y, false};
  const double period[3] = {d.lx, d.ly, 0.0};
  const std::string flags = box_flags_of(periodic);
  if (f.box_flags != flags)
    in.fail_at(f.flags_line, "the box's boundaries are '" + f.box_flags + "', the deck's '" + flags + "': a dump of another cell");
  static constexpr const char* axis[3] = {"x", "y", "z"};
  for (int a = 0; a < 3; ++a) {
    const double lo = f.box[a][0], hi = f.box[a][1];
    // (A periodic axis's lo and hi in Domain are not its period's: only the period counts.)
    const double tol = 1e-9 * (periodic[a] ? std::max(1.0, period[a]) : std::max({1.0, std::fabs(d.lo[a]), std::fabs(d.hi[a])}));
    const bool fits = periodic[a] ? std::fabs(lo) <= tol && std::fabs(hi - period[a]) <= tol : lo >= d.lo[a] - tol && hi <= d.hi[a] + tol;
    if (!fits)
      in.fail_at(f.box_line + a, "the box's " + std::string(axis[a]) + " bounds " + format_number(lo) + " " + format_number(hi) + " are not the preset's cell (" +
              (periodic[a] ? "its period 0 " + format_number(period[a]) : "inside its walls " + format_number(d.lo[a]) + " " + format_number(d.hi[a])) +
              "): a dump of another cell");
  }
}

/// A frame's box is the run's: LAMMPS changes no bound of the deck's box (periodic or fixed,
/// never shrink-wrapped) during a run, so every frame of both dumps repeats the start frame's,
/// which is the data file's, to the digit (the fifteenth review's 106: one frame's z bounds
/// edited inside the walls; the sixteenth's 74: every frame's).
void check_box_of_the_run(const DumpReader& in, const DumpFrame& f, const RunBox& run) {
  static constexpr const char* axis[3] = {"x", "y", "z"};
  for (int a = 0; a < 3; ++a)
    if (f.box[a][0] != run.bounds[a][0] || f.box[a][1] != run.bounds[a][1])
      in.fail_at(f.box_line + a, "the box's " + std::string(axis[a]) + " bounds " + exact_bound(f.box[a][0]) + " " +
                                     exact_bound(f.box[a][1]) + " are not the run's (" + exact_bound(run.bounds[a][0]) + " " +
                                     exact_bound(run.bounds[a][1]) +
                                     ", its data file's and start frame's): LAMMPS keeps the deck's box for the whole run, so this "
                                     "frame is not of the run (edited?)");
}

/// A frame's columns are those the deck's dump command names, in its order.
void check_columns(const DumpReader& in, const DumpFrame& f, const std::vector<std::string>& want) {
  if (f.columns == want) return;
  std::size_t k = 0;
  while (k < f.columns.size() && k < want.size() && f.columns[k] == want[k]) ++k;
  const std::string which = k < want.size() ? "no column '" + want[k] + "' (column " + std::to_string(k + 1) + " of the deck's)"
                                            : "an extra column '" + f.columns[k] + "'";
  in.fail_at(f.columns_line, "the frame's columns are not the deck's dump command's: " + which + "; a dump of another deck");
}

ImportSummary lammps_import(const Preset& p, const RunFolder& run) {
  // The dumps are the run of deck.in: the folder's preset.json must still be the preset it was
  // exported from (the seventh review's 6.33: a preset.json edited after the export was
  // recorded in fields.h5 as the run's settings).
  const fs::path deck = run.dir() / "deck.in";
  const std::string deck_in = read_text(deck, 16u << 20);
  // The data file the deck read is the one exported with it (the eleventh review's D13): an
  // edited or replaced packing.data would make the dumps the run of another packing.
  std::string data_sha256;
  {
    const fs::path data = run.dir() / LammpsDeckFiles{}.data;
    const std::string recorded = deck_data_sha256(deck_in);
    if (recorded.empty())
      throw ConfigError("lammps import: " + deck.string() + " records no hash of its data file (its '# sfsreport data file sha256:' " +
                        "line is missing, as in a deck of an earlier sfsreport): the packing it ran from cannot be checked; export " +
                        "the deck again and run it");
    std::error_code ec;
    if (!fs::is_regular_file(data, ec))
      throw ConfigError("lammps import: " + data.string() + ", the data file deck.in reads (read_data), is missing or not a " +
                        "regular file: the packing the dumps ran from cannot be checked; export the deck again and run it");
    data_sha256 = sha256_file(data);
    if (data_sha256 != recorded)
      throw ConfigError("lammps import: " + data.string() + " is not the data file exported with " + deck.string() +
                        " (its SHA-256 differs from the deck's record: edited or replaced since): the dumps would be the run of " +
                        "another packing; export the deck again and run it");
  }
  // The deck's dumps go to the folder named for that data file (deck_files_for_data); a deck that
  // names another was exported with another data file, its record edited to match this one
  // (the twelfth review's P5).
  const LammpsDeckFiles files = deck_files_for_data(data_sha256);
  for (const std::string& c : deck_commands(deck_in)) {
    const std::string dump_atoms = "dump atoms all custom ";
    if (!c.starts_with(dump_atoms)) continue;
    std::istringstream words(c.substr(dump_atoms.size()));
    std::string every, path;
    words >> every >> path;
    if (path != files.atoms_dump)
      throw ConfigError("lammps import: " + deck.string() + " writes its dumps to " + fs::path(path).parent_path().string() +
                        "/, the folder named for the data file it was exported with, and " + (run.dir() / files.data).string() +
                        " is another (its SHA-256 names " + fs::path(files.atoms_dump).parent_path().string() +
                        "/): replaced since the export, with the deck's hash record edited to match; the dumps would be the " +
                        "run of another packing; export the deck again and run it");
  }
  // And the deck ran what was exported: an edited command (a stiffer pair_style) would be
  // recorded as the preset's physics (the eighth review's 6.44). The deck is compared with the
  // decks the export writes for this preset (from a settled packing or from the poured cell),
  // command by command as LAMMPS reads them: nothing the deck's header says is trusted for it
  // (the ninth review's F2, F3: a header's record could be rewritten or deleted with the edit).
  // (The same cell gives the counts, ids and wall grains the dumps are checked against, and the
  // flat walls as the deck ran them: sim/cell_builder.hpp makes them with the driving.)
  System exported_cell = build_cell(p);
  set_driving(exported_cell, p);
  if (const std::string why = deck_commands_differ(deck_in, {lammps_deck(p, exported_cell, true, files), lammps_deck(p, exported_cell, false, files)});
      !why.empty())
    throw ConfigError("lammps import: " + deck.string() + ": " + why + "; the dumps are not a run of the folder's preset: export " +
                      "the deck again and run it");
  // The keys a deck's commands do not show (the seed and the pour, whose packing the data file
  // holds) are those of the folder's preset at the export: its header records them, and a deck
  // without the record is not taken.
  const nlohmann::json deck_keys = deck_simulation_keys(deck_in, deck.string());
  if (deck_keys.is_null())
    throw ConfigError("lammps import: " + deck.string() + " records no simulation keys (its '# sfsreport simulation keys:' line " +
                      "is missing, as in a deck of an earlier sfsreport): the seed and the pour its packing was made with cannot be checked " +
                      "against preset.json; export the deck again and run it");
  if (const auto diff = differing_keys(deck_keys, simulation_part(p.to_json())); !diff.empty()) {
    std::string keys;
    for (const auto& k : diff) keys += (keys.empty() ? "" : ", ") + k;
    throw ConfigError("lammps import: " + run.preset().string() + " is not the preset " + deck.string() + " was exported from (" + keys +
                      " differ): the dumps are that deck's run; export the deck again, or restore preset.json");
  }
  const fs::path atoms_path = find_dump(run, files.atoms_dump), contacts_path = find_dump(run, files.contacts_dump);
  // Ids and types are integer text in a dump LAMMPS wrote (the twelfth review's V16: "400.0").
  const std::vector<std::string> contact_columns_all = lammps_contact_dump_columns();
  DumpReader atoms_in(atoms_path, "ATOMS", {"id", "type"}),
      contacts_in(contacts_path, "ENTRIES", {contact_columns_all[0], contact_columns_all[1]});
  const auto steps = sampling_steps(p);
  const double dt = p.integration.dt;
  const SystemConfig cfg = system_config(p);
  const HertzMindlin law(cfg.law);
  const Domain& dom = cfg.domain;
  const double mu = cfg.law.mu;
  // Counts and ids are checked against this before anything of a frame is allocated.
  const ExpectedCell cell = expected_cell(p, exported_cell);
  // The drive's first frame is the packing it started from (lammps/start_frame.hpp): the data
  // file of a deck from a settled packing, the settled.data of one that settles the poured cell.
  RunBox run_box;
  {
    const bool from_settled = deck_commands_differ(deck_in, {lammps_deck(p, exported_cell, true, files)}).empty();
    const bool periodic[3] = {dom.periodic_x, dom.periodic_y, false};
    run_box = check_start_frame(find_dump(run, files.start_dump), run.dir() / (from_settled ? files.data : std::string("settled.data")),
                                cell.atoms, periodic);
  }
  // The cell's flat walls, as the deck ran them (sim/cell_builder.hpp makes them with the driving).
  const std::vector<PlaneWall> planes = exported_cell.planes();
  // The columns the deck's dump commands name, no more (the eleventh review's D7).
  const std::vector<std::string> atom_columns = lammps_atom_dump_columns(planes.size()), contact_columns = lammps_contact_dump_columns();

  ImportSummary sum;
  std::unique_ptr<cg::CoarseGrainer> grainer;
  Atoms a;
  std::vector<cg::GrainPoint> grains;
  std::vector<cg::ContactSegment> segs;
  std::unordered_set<std::uint64_t> listed;  // a frame's contacts, each pair of ids once
  std::vector<double> row;
  DumpFrame fa, fc;
  std::int64_t last_step = -1, grains_seen = 0, walls_seen = 0;
  log::Progress progress("import  ", steps.count());
  while (atoms_in.next_frame(fa)) {
    if (fa.step > steps.last || fa.step < 1)
      atoms_in.fail_at(fa.step_line, "step " + std::to_string(fa.step) + " is outside the preset's sampling window (steps to " +
                    std::to_string(steps.last) + "): a dump of another preset, or of a deck that runs on?");
    if (fa.step <= last_step)
      atoms_in.fail_at(fa.step_line, "step " + std::to_string(fa.step) + " follows step " + std::to_string(last_step) +
                                         " (two runs in one dump, or a frame repeated?)");
    // The deck dumps exactly the sampled steps, in order: a frame of another step, or one after
    // a gap, is named where it is (not as a truncated run at the end).
    if (!steps.sampled(fa.step))
      atoms_in.fail_at(fa.step_line, "step " + std::to_string(fa.step) + " is not a step the deck dumps (every " + std::to_string(steps.every) +
                    " steps of the window): a dump of another preset, or edited?");
    if (const std::int64_t expected = last_step < 0 ? steps.next_after(0) : steps.next_after(last_step); fa.step != expected)
      atoms_in.fail_at(fa.step_line, "step " + std::to_string(fa.step) + " comes where the deck dumps step " + std::to_string(expected) +
                    ": the frames between are missing (a spliced or cut dump?)");
    if (fa.rows != cell.atoms)
      atoms_in.fail_at(fa.rows_line, "the frame holds " + std::to_string(fa.rows) + " atoms, the preset's cell " + std::to_string(cell.atoms) +
                    " (a dump of another preset?)");
    if (!contacts_in.next_frame(fc))
      throw RuntimeError("lammps import: " + contacts_path.string() + " ends before step " + std::to_string(fa.step) +
                         " of " + atoms_path.string() + " (truncated run?)");
    if (fc.step != fa.step)
      throw RuntimeError("lammps import: inconsistent dumps: " + atoms_path.string() + " has step " + std::to_string(fa.step) +
                         " where " + contacts_path.string() + " has step " + std::to_string(fc.step));
    last_step = fa.step;
    check_box(atoms_in, fa, dom);
    check_box(contacts_in, fc, dom);
    check_box_of_the_run(atoms_in, fa, run_box);
    check_box_of_the_run(contacts_in, fc, run_box);
    check_columns(atoms_in, fa, atom_columns);
    check_columns(contacts_in, fc, contact_columns);
    if (fc.rows > max_contacts_per_atom * cell.atoms)
      contacts_in.fail_at(fc.rows_line, "the frame lists " + std::to_string(fc.rows) + " contacts, more than " +
                       std::to_string(max_contacts_per_atom) + " per atom of the preset's cell: not a dump of its deck");
    ++sum.frames_read;
    read_atoms(atoms_in, fa, dt, cell, planes.size(), a);
    // Grains carry their end-of-step velocities, as the engine's sampler.
    grains.clear();
    double top = 0.0;
    const std::size_t n = a.x.size();
    grains_seen = walls_seen = 0;
    for (std::size_t i = 0; i < n; ++i) {
      if (a.wall[i]) {
        ++walls_seen;
        continue;
      }
      ++grains_seen;
      top = std::max(top, a.z[i] + a.r[i]);
      grains.push_back({a.x[i], a.y[i], a.z[i], a.vx[i], a.vy[i], a.vz[i], a.m[i], a.r[i]});
    }
    // Contacts.
    const std::size_t ci = contacts_in.column(std::string("c_") + lammps_contact_ids_compute + "[1]");
    const std::size_t cj = contacts_in.column(std::string("c_") + lammps_contact_ids_compute + "[2]");
    const std::size_t cf = contacts_in.column(std::string("c_") + lammps_contact_force_compute + "[1]");
    const std::size_t c1 = contacts_in.column(std::string("c_") + lammps_contact_force_compute + "[2]");
    const std::size_t c2 = contacts_in.column(std::string("c_") + lammps_contact_force_compute + "[3]");
    const std::size_t c3 = contacts_in.column(std::string("c_") + lammps_contact_force_compute + "[4]");
    segs.clear();
    listed.clear();
    for (std::int64_t k = 0; k < fc.rows; ++k) {
      contacts_in.read_row(row);
      const auto lookup = [&](double id) -> std::size_t {
        const auto t = static_cast<std::size_t>(atom_id(contacts_in, id, cell));  // every id is in the frame
        return static_cast<std::size_t>(a.index[t]);
      };
      const std::size_t i = lookup(row[ci]), j = lookup(row[cj]);
      const auto id_i = static_cast<std::uint64_t>(row[ci]), id_j = static_cast<std::uint64_t>(row[cj]);
      if (id_i == id_j) contacts_in.fail("atom " + std::to_string(id_i) + " is listed in contact with itself");
      if (!listed.insert(std::min(id_i, id_j) << 32 | std::max(id_i, id_j)).second)
        contacts_in.fail("the contact of atoms " + std::to_string(std::min(id_i, id_j)) + " and " + std::to_string(std::max(id_i, id_j)) +
                         " is listed twice in step " + std::to_string(fc.step) + " (it would count twice in the stress)");
      {
        // The contact's force moves neither of its grains by more than its radius in a step.
        const double bound = std::min(step_bound(a.r[i], a.m[i], dt).force, step_bound(a.r[j], a.m[j], dt).force);
        const std::string pair = "the contact of atoms " + std::to_string(id_i) + " and " + std::to_string(id_j);
        check_bound(contacts_in, pair, "its normal force", {row[cf], 0.0, 0.0}, bound);
        check_bound(contacts_in, pair, "its tangential force", {row[c1], row[c2], row[c3]}, bound);
      }
      // The deck excludes pairs of glued wall grains (neigh_modify exclude), and its
      // pair/local lists touching pairs only ("cutoff radius"): a pair of either other kind is
      // no entry of its dump.
      if (a.wall[i] && a.wall[j])
        contacts_in.fail("the contact of atoms " + std::to_string(id_i) + " and " + std::to_string(id_j) +
                         " joins two wall grains, which the deck excludes: not a dump of its deck");
      const double dx = dom.wrap_dx(a.x[i] - a.x[j]), dy = dom.wrap_dy(a.y[i] - a.y[j]), dz = a.z[i] - a.z[j];
      const double rsq = dx * dx + dy * dy + dz * dz;
      if (std::sqrt(rsq) >= a.r[i] + a.r[j]) {
        // Positions are written to the last digit (%.17g): only a pair at contact to round-off
        // is a pair/local entry with no overlap here.
        if (std::sqrt(rsq) > (a.r[i] + a.r[j]) * (1.0 + 1e-9))
          contacts_in.fail("the contact of atoms " + std::to_string(id_i) + " and " + std::to_string(id_j) + ": they are " +
                           format_number(std::sqrt(rsq)) + " apart, beyond the sum of their radii " + format_number(a.r[i] + a.r[j]) +
                           " (pair/local lists touching pairs only): not a contact of this step");
        continue;
      }
      const double meff = HertzMindlin::effective_mass(a.m[i], a.m[j], a.wall[i] != 0, a.wall[j] != 0);
      // single()'s tangential force used end-of-step velocities: the history it implies.
      const double fs[3] = {row[c1], row[c2], row[c3]};
      const PairGeometry g{.dx = dx, .dy = dy, .dz = dz, .rsq = rsq, .ri = a.r[i], .rj = a.r[j]};
      const PairMotion end_of_step{.dvx = a.vx[i] - a.vx[j], .dvy = a.vy[i] - a.vy[j], .dvz = a.vz[i] - a.vz[j],
                                   .wsx = a.r[i] * a.wx[i] + a.r[j] * a.wx[j],
                                   .wsy = a.r[i] * a.wy[i] + a.r[j] * a.wy[j],
                                   .wsz = a.r[i] * a.wz[i] + a.r[j] * a.wz[j], .meff = meff};
      Spring s = law.history_from_tangential(g, end_of_step, fs);
      // The step's force: the law on the half-step velocities with that history.
      const PairMotion half_step{.dvx = a.hx[i] - a.hx[j], .dvy = a.hy[i] - a.hy[j], .dvz = a.hz[i] - a.hz[j],
                                 .wsx = a.r[i] * a.hwx[i] + a.r[j] * a.hwx[j],
                                 .wsy = a.r[i] * a.hwy[i] + a.r[j] * a.hwy[j],
                                 .wsz = a.r[i] * a.hwz[i] + a.r[j] * a.hwz[j], .meff = meff};
      PairForce out{};
      const double fs_mag = std::sqrt(fs[0] * fs[0] + fs[1] * fs[1] + fs[2] * fs[2]);
      const double fn_single = mu * std::fabs(row[cf]);
      if (fs_mag > 0.0 && fs_mag >= fn_single * (1.0 - at_cap_tolerance)) {
        // single() capped F_t at mu |F_n(end of step)|, so the history above is sized to
        // that cap: size it to the step's own cap instead (exact when the step slid too).
        ++sum.capped_in_single;
        Spring none{0.0, 0.0, 0.0};  // the normal force alone (no history)
        law.kernel<false>(g, half_step, dt, none, out);
        const double fn = mu * std::sqrt(out.fx * out.fx + out.fy * out.fy + out.fz * out.fz);
        if (fn > fn_single) ++sum.ambiguous;  // the step's cap is the higher: |F_t| lay between the two
        s.x *= fn / fs_mag, s.y *= fn / fs_mag, s.z *= fn / fs_mag;
      }
      law.kernel<false>(g, half_step, dt, s, out);
      const double f[3] = {out.fx, out.fy, out.fz};
      const double del[3] = {dx, dy, dz}, xi[3] = {a.x[i], a.y[i], a.z[i]};
      segs.push_back(contact_segment(xi, a.r[i], a.r[j], a.wall[i] != 0, a.wall[j] != 0, f, del));
    }
    check_touching_pairs(contacts_in, a, dom, listed, p.integration.max_overlap);
    add_plane_contacts(atoms_in, fa, planes, a, dt, segs);
    if (!grainer) grainer = std::make_unique<cg::CoarseGrainer>(cg::CoarseGrainer::for_preset(p, top + p.sampling.bin, block_plan(p)));
    grainer->add_sample(grains, segs, static_cast<double>(fa.step) * dt);
    sum.contacts += static_cast<std::int64_t>(segs.size());
    ++sum.frames_sampled;
    progress.update(sum.frames_sampled, "step " + std::to_string(fa.step));
  }
  progress.finish();
  if (sum.frames_sampled != steps.count())
    throw RuntimeError("lammps import: " + atoms_path.string() + " holds " + std::to_string(sum.frames_sampled) + " of the " +
                       std::to_string(steps.count()) + " sampled steps of the window (its last step is " +
                       std::to_string(last_step) + "; truncated run, or a deck of another preset?)");
  if (DumpFrame extra; contacts_in.next_frame(extra))
    throw RuntimeError("lammps import: inconsistent dumps: " + contacts_path.string() + " has step " +
                       std::to_string(extra.step) + " beyond the last of " + atoms_path.string());

  Fields f = grainer->fields();
  f.t_start = p.sampling.t_start, f.t_end = p.sampling.t_end, f.kernel_width = p.sampling.kernel_width;
  f.preset = p.to_json();
  auto prov = provenance();
  prov["seed"] = p.seed;
  prov["preset"] = p.name;
  prov["engine"] = "LAMMPS (gran/hertz/history), dumps imported by sfsreport";
  prov["dumps"] = {atoms_path.filename().string(), contacts_path.filename().string()};
  nlohmann::json run_block = {{"grains", grains_seen}, {"wall_grains", walls_seen}, {"drive_steps", steps.total},
                              {"drive_time", static_cast<double>(steps.total) * dt}, {"resumed", false}};
  const auto lmp_log = read_lammps_log(run.dir() / "log.lammps");
  if (lmp_log.contains("lammps_version")) prov["lammps_version"] = lmp_log.at("lammps_version");
  if (lmp_log.contains("settle_steps")) {
    const std::int64_t s_steps = lmp_log.at("settle_steps");
    run_block["settle_steps"] = s_steps, run_block["settle_time"] = static_cast<double>(s_steps) * dt;
  }
  if (lmp_log.contains("wall_seconds")) {
    const double secs = lmp_log.at("wall_seconds");
    const std::int64_t all_steps = lmp_log.at("steps");
    run_block["wall_seconds"] = secs;
    run_block["processes"] = lmp_log.at("processes");
    if (secs > 0) run_block["grain_steps_per_second"] = static_cast<double>(grains_seen) * static_cast<double>(all_steps) / secs;
  }
  prov["run"] = run_block;
  prov["import"] = {{"frames_read", sum.frames_read}, {"frames_sampled", sum.frames_sampled},
                    {"contacts", sum.contacts}, {"capped_in_single", sum.capped_in_single},
                    {"ambiguous_at_cap", sum.ambiguous}};
  f.provenance = prov;
  write_fields(run.fields(), f);
  log::info("lammps import: " + std::to_string(sum.frames_sampled) + " frames, " + std::to_string(sum.contacts) +
            " contacts (" + std::to_string(sum.capped_in_single) + " at the Coulomb cap in LAMMPS's dump; for " +
            std::to_string(sum.ambiguous) + " of them the step's own cap was higher, exact where the step slid too) -> " +
            run.fields().string());
  return sum;
}

}  // namespace sfs::lammps
