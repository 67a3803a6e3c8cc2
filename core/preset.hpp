#pragma once
// A run preset: the typed form of presets/*.json. Every field has the paper's value
// as its default (core/paper.hpp, the one place those numbers are written; design
// document §8), so a preset file only states its departures. The effective preset (to_json) is complete and is
// written into every output file.
#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <vector>

#include "core/paper.hpp"
#include "core/units.hpp"

namespace sfs {

enum class GeometryType { linear, cylindrical };
enum class KernelType { heaviside, lucy, gaussian };

[[nodiscard]] std::string to_string(GeometryType g);
[[nodiscard]] std::string to_string(KernelType k);

/// Grain material and contact law (Silbert et al. 2001 parameters, as in the paper).
struct MaterialParams {
  double diameter = 1.0;           ///< mean grain diameter [d]
  double polydispersity = paper::polydispersity;  ///< diameters uniform in [d(1-p), d(1+p)]
  double density = units::grain_density;  ///< grain material density [m/d^3]
  double kn = paper::kn;           ///< normal stiffness [m g/d]
  double kt_over_kn = paper::kt_over_kn;  ///< tangential stiffness ratio
  double gamma_n = paper::gamma_n; ///< normal damping [sqrt(g/d)]
  double gamma_t = paper::gamma_t; ///< tangential damping [sqrt(g/d)]
  double friction = paper::friction;  ///< microscopic Coulomb coefficient mu_m
};

struct IntegrationParams {
  double dt = paper::dt;          ///< time step [t0]
  double skin = 0.3;              ///< Verlet-list skin [d]
  std::int64_t sort_every = 1000; ///< steps between spatial sorts (0 = never)
  double overlap_scale = 1.0e-3;  ///< overlap at which the collision time is evaluated [d]
  double max_overlap = 0.05;      ///< abort when any overlap exceeds this [d]
};

struct LinearGeometry {
  double length_y = paper::linear_length_y;  ///< periodic length along the split (flow direction) [d]
  double width_x = paper::linear_width_x;    ///< distance between the side walls [d]
};

struct CylindricalGeometry {
  double split_radius = 28.0;    ///< R_s, radius of the bottom disc [d]
  double outer_radius = 37.0;    ///< radius of the container wall [d]
  std::string rotating = "disc"; ///< "disc": disc turns, rest at rest; "outer": the converse
  double sector = 360.0;         ///< the cell is the sector 0 <= phi < sector about the axis, with
                                 ///< angular periodic faces [degrees]; must divide 360
  double inner_radius = 0.0;     ///< an inner wall of glued grains turning with the disc at this
                                 ///< radius [d]; 0: none (a sector needs one, sim::check_preset)
  double tiled_from = 0.0;       ///< the cell is built as the turned copies of the cell of this
                                 ///< sector [degrees] (how `lammps export` writes a sector's full
                                 ///< cell, which LAMMPS runs); 0: built as itself
  [[nodiscard]] bool has_inner_wall() const { return inner_radius > 0.0; }
  /// The sector in radians, 2 pi over the copies that tile the full cell (sim::Sector's).
  [[nodiscard]] double sector_angle() const;
};

/// Whether a sector of `degrees` tiles the full cell: 0 < degrees <= 360 and 360 / degrees an
/// integer (to 1e-9).
[[nodiscard]] bool sector_divides_full_turn(double degrees);

struct GeometryParams {
  GeometryType type = GeometryType::linear;
  std::int64_t grains = 90000;        ///< number of free grains
  double box_height = 110.0;          ///< top of the pouring region [d]
  double wall_grain_diameter = 1.0;   ///< diameter of the glued wall grains [d]
  std::string base_lattice = "triangular";  ///< the floor's glued grains: "triangular" or "square"
  double wall_jitter = 0.1;           ///< glued grains jittered by up to this fraction of d_w
                                      ///< normal to their wall (floor: in height)
  std::string side_walls = "glued";   ///< linear cell: "glued" grains moving with their plate,
                                      ///< or "flat" frictional walls sliding with it (LAMMPS
                                      ///< fix wall/gran hertz/history ... shear)
  LinearGeometry linear;
  CylindricalGeometry cylindrical;
  /// Whether the cell is a sector of a cylinder with angular periodic faces (what LAMMPS cannot
  /// run as it is: `lammps export` writes its full cell).
  [[nodiscard]] bool is_sector() const { return type == GeometryType::cylindrical && cylindrical.sector < 360.0; }
};

struct PreparationParams {
  double settle_ke = 1.0e-5;       ///< settled when kinetic energy per grain < this [m g d];
                                   ///< a pile under drag still creeps at ~1e-5..1e-4, so lower
                                   ///< values may never be reached
  double max_settle_time = 400.0;  ///< give up settling after this [t0]
  double quench_after = 0.0;       ///< start the damped quench after this [t0] (docs/design.md §5);
                                   ///< 0: grains settle under drag from the start, which also
                                   ///< caps the impact speed of the pour at g/quench_damping
  double quench_damping = 1.0;     ///< viscous damping rate of the quench [1/t0]
};

struct DrivingParams {
  double velocity = paper::linear_velocity;  ///< linear cell: velocity difference between the plates [d/t0]
  double omega = paper::cylinder_omega;      ///< cylindrical cell: angular velocity [rad/t0]
};

struct RunParams {
  double duration = 9150.0;            ///< driven time after settling [t0]
  std::int64_t thermo_every = 10000;   ///< steps between diagnostics lines
  std::int64_t checkpoint_every = 0;   ///< steps between checkpoints (0 = none)
};

struct SamplingParams {
  double t_start = paper::linear_t_start;  ///< averaging window start (driven time) [t0]
  double t_end = paper::linear_t_end;      ///< averaging window end [t0]
  std::int64_t every = 1000;      ///< steps between samples
  double bin = paper::bin;               ///< cross-section grid spacing [d]
  KernelType kernel = KernelType::heaviside;
  double kernel_width = 0.9;      ///< Lucy/Gaussian width [d] (unused by heaviside)
  std::int64_t blocks = 20;       ///< time blocks the window is split into (error bars); a
                                  ///< window with fewer samples gets one block per sample
};

struct AnalysisTolerances {
  double zero_ratio = 0.05;     ///< |sigma12/sigma33|, |sigma13/sigma33| below this
  double unit_ratio = 0.05;     ///< |sigma22/sigma33 - 1| below this
  double alpha_sigmas = 2.0;    ///< alpha and alpha_W agree within this many combined errors
  double colinearity = 0.1;     ///< stress and strain rate co-linear within this angle [rad]
  double width_equal = 0.05;    ///< report --compare: W(z) of two runs equal within this fraction
};

struct AnalysisParams {
  double I_cut = paper::I_cut;           ///< fluidized zone: I > I_cut (paper)
  double window_start = 0.0;             ///< driven time [t0] from which the time blocks are
                                         ///< averaged: blocks whose middle is earlier are
                                         ///< dropped (0: all of sampling's window). Trims a
                                         ///< window that began before steady flow without
                                         ///< simulating again.
  double smoothing = 0.45;               ///< Gaussian smoothing of the flow before the gradient
                                         ///< that sets gamma_dot and I [d] (theta comes from
                                         ///< the fitted sheets, which need none)
  std::int64_t min_samples = 10;         ///< cells with fewer grain samples are masked
  double wall_margin = 2.0;              ///< cells closer than this to a wall or the floor are masked [d]
  double surface_margin = 2.0;           ///< cells closer than this to the surface are masked [d]
  double interior_margin = 3.0;          ///< the zone's interior (noise figures): this far from
                                         ///< walls, floor and surface [d]
  std::string pressure = "trace";        ///< "trace": P = tr(sigma)/3; "sigma33"
  std::string height_origin = "floor_top";  ///< z0 of W(z) and the sheets: "floor_top" or
                                            ///< "floor_centres" (of the glued floor grains)
  std::string sheet_width = "power_law";  ///< the sheets' W(z): "power_law" (alpha_W's) or "free"
                                         ///< (a polynomial of log W in log z, degree by its errors)
  std::int64_t sheet_centre_max_degree = 5;  ///< the sheets' centre x0(z): a polynomial of at most
                                             ///< this degree, the degree selected by its errors
  double gradient_snr = 2.0;             ///< a zone cell leaves the fits when |grad v| is below
                                         ///< this many of its block errors (basis undetermined)
  std::vector<double> I_cut_scan = {1.0e-5, 2.0e-5, 4.0e-5, 8.0e-5, 1.6e-4};
  AnalysisTolerances tolerances;
};

struct RenderParams {
  std::int64_t width = 1600;   ///< figure width [px]
  std::int64_t height = 1200;  ///< figure height [px]
  std::int64_t font_size = 28; ///< base font size [px]
};

struct Preset {
  std::string name = "unnamed";
  std::string description;
  std::vector<std::string> notes;  ///< shown first in the report (e.g. "a preview; preset X reproduces the paper")
  std::uint64_t seed = 1;
  GeometryParams geometry;
  MaterialParams material;
  IntegrationParams integration;
  PreparationParams preparation;
  DrivingParams driving;
  RunParams run;
  SamplingParams sampling;
  AnalysisParams analysis;
  RenderParams render;

  /// The complete effective preset, every key written.
  [[nodiscard]] nlohmann::json to_json() const;
  /// Mass of a grain of diameter d_i with this material's density.
  [[nodiscard]] double grain_mass(double d_i) const;
};

/// Parses and validates a preset JSON value: unknown keys, wrong types, out-of-range
/// values and inconsistent combinations that need no physics engine are rejected with
/// a ConfigError naming the key path, the value and the rule. Engine-level rules
/// (time step against the collision time, fill capacity) live in sim::check_preset.
[[nodiscard]] Preset parse_preset(const nlohmann::json& j);

/// Applies `key.path=value` overrides (from --set) to raw preset JSON. The value is
/// read as JSON when it parses (numbers, true/false, quoted strings, arrays), else
/// as a plain string. Missing intermediate objects are created; the result is then
/// validated by parse_preset like any file, so a misspelt key is still rejected.
void apply_override(nlohmann::json& j, const std::string& assignment);

/// Applies every override of one command line, in order, once none of them gives a key another
/// gives too (`--set seed=1 --set seed=2`), or a key inside an object another replaces whole
/// (`--set analysis.I_cut=1e-4 --set 'analysis={...}'`): the later would silently win, so the
/// pair is refused (ConfigError naming both), as a key given twice in a preset is.
void apply_overrides(nlohmann::json& j, const std::vector<std::string>& assignments);

/// The same rule for keys given by several options of one command (a sweep's --set and
/// --vary): each entry is a key path and the option that gave it, as shown ("--vary seed=1,2").
/// ConfigError naming both of a pair that gives one key, or a key and the object holding it.
void refuse_overlapping_keys(const std::vector<std::pair<std::string, std::string>>& given);

/// The value of an override or a --vary item: JSON when it parses, else the text itself as a
/// bare word (cylindrical), which must be UTF-8; text that starts as an object or array must
/// parse. ConfigError "WHAT ..." otherwise.
[[nodiscard]] nlohmann::json parse_override_value(const std::string& text, const std::string& what);

/// Parses JSON text (a preset file, an override's value, a run folder's preset.json);
/// `what` names it in the ConfigError for malformed, too deeply nested or oversized text.
[[nodiscard]] nlohmann::json parse_json_text(const std::string& text, const std::string& what);

/// A preset's text: a regular file (not a FIFO, a device or a folder, whatever links lead
/// there) of at most 1 MiB, read no further; ConfigError "WHAT 'PATH' ..." otherwise.
[[nodiscard]] std::string read_preset_text(const std::filesystem::path& path, const std::string& what);

/// Reads a preset file (or a bundled preset name) and applies overrides.
[[nodiscard]] nlohmann::json load_preset_json(const std::string& name_or_path,
                                              const std::vector<std::string>& overrides);

/// The part of an effective preset (to_json) that decides the simulation and its sampling,
/// and so fields.h5: seed, geometry, material, integration, preparation, driving, run,
/// sampling. The one list of them (stage stamps, resume identity, stage consistency).
[[nodiscard]] nlohmann::json simulation_part(const nlohmann::json& effective);
/// Whether a dotted key path ("run.duration", "seed") lies in simulation_part.
[[nodiscard]] bool is_simulation_key(std::string_view key_path);

/// The dotted key paths at which two JSON trees differ ("driving.velocity", ...).
[[nodiscard]] std::vector<std::string> differing_keys(const nlohmann::json& a, const nlohmann::json& b);

/// Folder where bundled presets live: SFS_PRESETS_DIR when set, else presets/ in the
/// executable's data folder (core/data_dir.hpp).
[[nodiscard]] std::string presets_dir();
/// Names of the bundled presets, sorted; a ConfigError naming the folder when it is missing.
[[nodiscard]] std::vector<std::string> bundled_presets();

}  // namespace sfs
