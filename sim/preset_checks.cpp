#include "sim/preset_checks.hpp"

#include <algorithm>
#include <sstream>

#include "core/errors.hpp"
#include "core/strict_json.hpp"
#include "sim/cell_geometry.hpp"
#include "sim/hertz_mindlin.hpp"
#include "sim/sector.hpp"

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

  // A sector narrows toward the axis: grains there would meet their own images. The inner
  // wall keeps them out (docs/design.md §17); its grains, jittered radially, must lie where
  // a grain's two images are more than two cutoffs apart.
  if (p.geometry.type == GeometryType::cylindrical && p.geometry.cylindrical.sector < 360.0) {
    const auto& c = p.geometry.cylindrical;
    const double smallest = Sector::smallest_interaction_radius(c.sector, cutoff) +
                            p.geometry.wall_jitter * p.geometry.wall_grain_diameter;
    if (!(c.inner_radius >= smallest))
      throw ConfigError(config_message(
          "geometry.cylindrical.inner_radius", num(c.inner_radius),
          "a sector of " + num(c.sector) + " degrees needs an inner wall at least " + num(smallest) +
              " d from the axis, so that no grain meets its own image (neighbour cutoff " + num(cutoff) +
              " d, wall jitter " + num(p.geometry.wall_jitter * p.geometry.wall_grain_diameter) + " d)"));
  }

  // Sizes that would not fit in memory (or overflow a step count) are refused here, before
  // anything is allocated: the pouring lattice, the box the engine's cells cover, the
  // sampler's grid, the number of steps.
  const double s = 1.05 * max_grain_diameter(p);
  const double floor_area = p.geometry.type == GeometryType::linear
                                ? p.geometry.linear.length_y * p.geometry.linear.width_x
                                : 4.0 * p.geometry.cylindrical.outer_radius * p.geometry.cylindrical.outer_radius;
  const double sites = floor_area * p.geometry.box_height / (s * s * s);
  constexpr double max_sites = 2.0e8;  // 2e8 sites: ~5 GB for the lattice alone
  if (sites > max_sites)
    throw ConfigError(config_message("geometry.box_height", num(p.geometry.box_height),
                                     "the pouring region would hold ~" + num(sites) + " lattice sites, more than " +
                                         num(max_sites) + " fit in memory: lower geometry.box_height or the cell's size"));
  const double bins = (p.geometry.type == GeometryType::linear ? p.geometry.linear.width_x : p.geometry.cylindrical.outer_radius) *
                          (p.geometry.box_height + 2.0) / (p.sampling.bin * p.sampling.bin);
  constexpr double max_bins = 1.0e7;
  if (bins * static_cast<double>(p.sampling.blocks) > max_bins * 20.0 || bins > max_bins)
    throw ConfigError(config_message("sampling.bin", num(p.sampling.bin),
                                     "the cross-section grid would have ~" + num(bins) + " bins (x " +
                                         std::to_string(p.sampling.blocks) + " time blocks): coarser bins, fewer blocks or a smaller cell"));
  const double steps = (p.run.duration + p.preparation.max_settle_time) / p.integration.dt;
  constexpr double max_steps = 1.0e15;  // far from int64's 9.2e18, and from any run that ends
  if (steps > max_steps)
    throw ConfigError(config_message("run.duration", num(p.run.duration),
                                     "with integration.dt = " + num(p.integration.dt) + " this is ~" + num(steps) +
                                         " steps, more than " + num(max_steps)));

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
