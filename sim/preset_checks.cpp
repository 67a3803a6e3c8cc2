#include "sim/preset_checks.hpp"

#include <algorithm>
#include <sstream>

#include "core/errors.hpp"
#include "core/strict_json.hpp"
#include "sim/cell_geometry.hpp"
#include "sim/hertz_mindlin.hpp"

namespace sfs::sim {

namespace {
std::string num(double v) { return format_number(v, 6); }
}  // namespace

void check_preset(const Preset& p) {
  const auto& m = p.material;
  HertzMindlin law({m.kn, m.kn * m.kt_over_kn, m.gamma_n, m.gamma_t, m.friction, m.diameter});
  // The smallest grain collides fastest: evaluate t_c for it.
  const double dmin = m.diameter * (1.0 - m.polydispersity);
  const double tc = law.collision_time(p.grain_mass(dmin), 0.5 * dmin, p.integration.overlap_scale);
  if (p.integration.dt > tc / 20.0)
    throw ConfigError(config_message(
        "integration.dt", num(p.integration.dt),
        "must be <= t_c/20 = " + num(tc / 20.0) + " (Hertz collision time t_c = " + num(tc) +
            " t0 for material.kn = " + num(m.kn) + " at integration.overlap_scale = " +
            num(p.integration.overlap_scale) + ")"));

  // Largest contact distance R_i + R_j (a wall grain may be the larger one) plus the skin.
  const double cutoff =
      std::max(max_grain_diameter(p), p.geometry.wall_grain_diameter) + p.integration.skin;
  if (p.geometry.type == GeometryType::linear && p.geometry.linear.length_y < 3.0 * cutoff)
    throw ConfigError(config_message("geometry.linear.length_y", num(p.geometry.linear.length_y),
                                     "the periodic length must be at least 3 neighbour cutoffs (" +
                                         num(3.0 * cutoff) + ")"));

  const auto capacity = static_cast<std::int64_t>(pour_sites(p).size());
  if (p.geometry.grains > capacity)
    throw ConfigError(config_message(
        "geometry.grains", std::to_string(p.geometry.grains),
        "the pouring region holds at most " + std::to_string(capacity) +
            " grains (lattice spacing 1.05 d_max up to geometry.box_height = " +
            num(p.geometry.box_height) + "): raise geometry.box_height or lower geometry.grains"));
}

Preset validated_preset(const nlohmann::json& j) {
  Preset p = parse_preset(j);
  check_preset(p);
  return p;
}

}  // namespace sfs::sim
