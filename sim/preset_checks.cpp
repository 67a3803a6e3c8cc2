#include "sim/preset_checks.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <vector>

#include "core/errors.hpp"
#include "core/strict_json.hpp"
#include "sim/cell_geometry.hpp"
#include "sim/hertz_mindlin.hpp"
#include "sim/sector.hpp"
#include "sim/simulation.hpp"

namespace sfs::sim {

namespace {

std::string num(double v) { return format_number(v, 6); }

/// analysis.window_start keeps the time blocks whose middle is at or after it (analysis's
/// window_from), and the analysis needs two: checked here from the sampling plan, with the
/// block spans the sampler will record (the driven times of each block's first and last
/// samples, step x dt), so that a build does not simulate for hours and then fail at analyze.
void check_window_start(const Preset& p) {
  const double start = p.analysis.window_start;
  if (!(start > p.sampling.t_start)) return;  // the whole window: nothing is dropped
  const SamplingSteps steps = sampling_steps(p);
  const std::int64_t n = steps.count();
  if (n <= 0) return;  // no sample at all: refused by the sampling rules
  const std::int64_t blocks = std::clamp<std::int64_t>(p.sampling.blocks, 1, n);
  const std::int64_t first = (std::max<std::int64_t>(steps.first, 1) + steps.every - 1) / steps.every * steps.every;
  const double dt = p.integration.dt;
  std::vector<double> middles;
  for (std::int64_t b = 0; b < blocks; ++b) {  // sample i lies in block floor(i K / n)
    const std::int64_t i0 = (b * n + blocks - 1) / blocks, i1 = ((b + 1) * n + blocks - 1) / blocks - 1;
    middles.push_back(0.5 * (static_cast<double>(first + i0 * steps.every) * dt + static_cast<double>(first + i1 * steps.every) * dt));
  }
  const auto kept = std::count_if(middles.begin(), middles.end(), [&](double m) { return m >= start; });
  if (kept >= 2) return;
  if (blocks < 2)
    throw ConfigError(config_message("analysis.window_start", num(start),
                                     "the sampling window has " + std::to_string(blocks) + " time block, and trimming it needs "
                                     "two to remain: set sampling.blocks, or leave analysis.window_start at 0"));
  throw ConfigError(config_message(
      "analysis.window_start", num(start),
      "keeps " + std::to_string(kept) + " of the " + std::to_string(blocks) + " time blocks of the sampling window (blocks " +
          "whose middle lies at or after it are kept; at least two are needed for errors): must be at most " +
          format_number(middles[middles.size() - 2], 17) + ", the middle of the last block but one"));
}

/// One key of a product that a size check bounds: its value, the size it has in a run of
/// this tool's scale, and its power in the product (negative in a denominator).
struct Factor {
  std::string key;
  double value;
  double typical;
  double power;
};

/// The key that makes the product too large: the one furthest above its typical size, on a
/// log scale and weighted by its power. A size check names it, not the key it happens to
/// compute the product from: `width_x = 1e300` is the width's fault, not the box height's.
const Factor& culprit(const std::vector<Factor>& factors) {
  const auto excess = [](const Factor& f) { return f.power * std::log(std::max(f.value, 1e-300) / f.typical); };
  return *std::max_element(factors.begin(), factors.end(), [&](const Factor& a, const Factor& b) { return excess(a) < excess(b); });
}

/// "KEY = VALUE × ..." of every factor: the message shows what the product is made of.
std::string product_of(const std::vector<Factor>& factors) {
  std::string text;
  for (const auto& f : factors)
    text += (text.empty() ? "" : ", ") + f.key + " = " + num(f.value);
  return text;
}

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

  // The driven walls must move by a small part of a grain per step: the time step resolves a
  // collision (t_c/20 above), and a plate that moves further in one step than an overlap
  // grows in it pushes grains through each other. 1 % of the smallest grain is far above any
  // preset's drive (the paper's fastest, V = 0.5 at dt = 3.1e-4, is 1.6e-4 d per step).
  const double max_step = 0.01 * dmin;
  const bool linear = p.geometry.type == GeometryType::linear;
  const double wall_speed = linear ? 0.5 * std::fabs(p.driving.velocity)
                                        : std::fabs(p.driving.omega) * p.geometry.cylindrical.outer_radius;
  if (!(wall_speed * p.integration.dt <= max_step)) {
    const double largest = max_step / p.integration.dt / (linear ? 0.5 : p.geometry.cylindrical.outer_radius);
    throw ConfigError(config_message(
        linear ? "driving.velocity" : "driving.omega", num(linear ? p.driving.velocity : p.driving.omega),
        "moves the driven wall by " + num(wall_speed * p.integration.dt) + " d per step at integration.dt = " + num(p.integration.dt) +
            ", more than 1 % of the smallest grain (" + num(max_step) + " d): its magnitude must be at most " + num(largest)));
  }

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
  if (p.geometry.is_sector()) {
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
  // Each refusal names the key that makes the size too large (culprit), with the others.
  const double s = 1.05 * max_grain_diameter(p);
  const double floor_area = linear ? p.geometry.linear.length_y * p.geometry.linear.width_x
                                   : 4.0 * p.geometry.cylindrical.outer_radius * p.geometry.cylindrical.outer_radius;
  const Factor width = linear ? Factor{"geometry.linear.width_x", p.geometry.linear.width_x, 10.0, 1.0}
                              : Factor{"geometry.cylindrical.outer_radius", p.geometry.cylindrical.outer_radius, 10.0, 2.0};
  const Factor height{"geometry.box_height", p.geometry.box_height, 10.0, 1.0};
  const double sites = floor_area * p.geometry.box_height / (s * s * s);
  // 2e7 sites: ~0.5 GB for the lattice alone, 70 times the largest bundled preset's (a cell
  // that size would not settle in a day here), and counted by validation in under a second.
  constexpr double max_sites = 2.0e7;
  if (sites > max_sites) {
    std::vector<Factor> f = {width, height, {"material.diameter", p.material.diameter, 1.0, -3.0}};
    if (linear) f.insert(f.begin() + 1, Factor{"geometry.linear.length_y", p.geometry.linear.length_y, 10.0, 1.0});
    const Factor& key = culprit(f);
    throw ConfigError(config_message(key.key, num(key.value),
                                     "the pouring region would hold ~" + num(sites) + " lattice sites (" + product_of(f) +
                                         "), more than " + num(max_sites) + " fit in memory"));
  }
  const double bins = (linear ? p.geometry.linear.width_x : p.geometry.cylindrical.outer_radius) * (p.geometry.box_height + 2.0) /
                      (p.sampling.bin * p.sampling.bin);
  constexpr double max_bins = 1.0e7;
  if (bins * static_cast<double>(p.sampling.blocks) > max_bins * 20.0 || bins > max_bins) {
    const std::vector<Factor> f = {{width.key, width.value, 10.0, 1.0}, height, {"sampling.bin", p.sampling.bin, 1.0, -2.0},
                                   {"sampling.blocks", static_cast<double>(p.sampling.blocks), 20.0, 1.0}};
    const Factor& key = culprit(f);
    throw ConfigError(config_message(key.key, num(key.value),
                                     "the cross-section grid would have ~" + num(bins) + " bins in " + std::to_string(p.sampling.blocks) +
                                         " time blocks (" + product_of(f) + "), more than " + num(max_bins) + " bins or " +
                                         num(max_bins * 20.0) + " bins x blocks fit in memory"));
  }
  const double steps = (p.run.duration + p.preparation.max_settle_time) / p.integration.dt;
  constexpr double max_steps = 1.0e15;  // far from int64's 9.2e18, and from any run that ends
  if (steps > max_steps) {
    const std::vector<Factor> f = {{"run.duration", p.run.duration, 1000.0, 1.0},
                                   {"preparation.max_settle_time", p.preparation.max_settle_time, 1000.0, 1.0},
                                   {"integration.dt", p.integration.dt, 1e-4, -1.0}};
    const Factor& key = culprit(f);
    throw ConfigError(config_message(key.key, num(key.value),
                                     "the run would take ~" + num(steps) + " steps (" + product_of(f) + "), more than " + num(max_steps)));
  }

  const std::int64_t capacity = pour_site_count(p);
  if (p.geometry.grains > capacity)
    throw ConfigError(config_message(
        "geometry.grains", std::to_string(p.geometry.grains),
        "the pouring region holds at most " + std::to_string(capacity) +
            " grains (lattice spacing 1.05 d_max up to geometry.box_height = " +
            num(p.geometry.box_height) + "): raise geometry.box_height or lower geometry.grains"));

  check_window_start(p);
}

Preset validated_preset(const nlohmann::json& j) {
  Preset p = parse_preset(j);
  check_preset(p);
  return p;
}

}  // namespace sfs::sim
