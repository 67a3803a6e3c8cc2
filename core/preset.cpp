#include "core/preset.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <set>

#include "core/atomic_file.hpp"
#include "core/data_dir.hpp"
#include "core/errors.hpp"
#include "core/json_text.hpp"
#include "core/preset_notes.hpp"
#include "core/strict_json.hpp"

namespace sfs {

namespace fs = std::filesystem;
using nlohmann::json;

std::string to_string(GeometryType g) { return g == GeometryType::linear ? "linear" : "cylindrical"; }

std::string to_string(KernelType k) {
  switch (k) {
    case KernelType::heaviside: return "heaviside";
    case KernelType::lucy: return "lucy";
    case KernelType::gaussian: return "gaussian";
  }
  return "heaviside";
}

bool sector_divides_full_turn(double degrees) {
  if (!(degrees > 0.0 && degrees <= 360.0 + 1e-9)) return false;
  const double copies = 360.0 / degrees;
  return std::fabs(copies - std::round(copies)) < 1e-9 * copies;
}

double CylindricalGeometry::sector_angle() const {
  return 2.0 * std::numbers::pi / std::round(360.0 / sector);
}

double Preset::grain_mass(double d_i) const {
  return material.density * std::numbers::pi * d_i * d_i * d_i / 6.0;
}

json Preset::to_json() const {
  const auto& g = geometry;
  return json{
      {"name", name},
      {"description", description},
      {"notes", notes},
      {"seed", seed},
      {"geometry",
       {{"type", to_string(g.type)},
        {"grains", g.grains},
        {"box_height", g.box_height},
        {"wall_grain_diameter", g.wall_grain_diameter},
        {"base_lattice", g.base_lattice},
        {"wall_jitter", g.wall_jitter},
        {"side_walls", g.side_walls},
        {"linear", {{"length_y", g.linear.length_y}, {"width_x", g.linear.width_x}}},
        {"cylindrical",
         {{"split_radius", g.cylindrical.split_radius},
          {"outer_radius", g.cylindrical.outer_radius},
          {"rotating", g.cylindrical.rotating},
          {"sector", g.cylindrical.sector},
          {"inner_radius", g.cylindrical.inner_radius},
          {"tiled_from", g.cylindrical.tiled_from}}}}},
      {"material",
       {{"diameter", material.diameter},
        {"polydispersity", material.polydispersity},
        {"density", material.density},
        {"kn", material.kn},
        {"kt_over_kn", material.kt_over_kn},
        {"gamma_n", material.gamma_n},
        {"gamma_t", material.gamma_t},
        {"friction", material.friction}}},
      {"integration",
       {{"dt", integration.dt},
        {"skin", integration.skin},
        {"sort_every", integration.sort_every},
        {"overlap_scale", integration.overlap_scale},
        {"max_overlap", integration.max_overlap}}},
      {"preparation",
       {{"settle_ke", preparation.settle_ke},
        {"max_settle_time", preparation.max_settle_time},
        {"quench_after", preparation.quench_after},
        {"quench_damping", preparation.quench_damping}}},
      {"driving", {{"velocity", driving.velocity}, {"omega", driving.omega}}},
      {"run",
       {{"duration", run.duration},
        {"thermo_every", run.thermo_every},
        {"checkpoint_every", run.checkpoint_every}}},
      {"sampling",
       {{"t_start", sampling.t_start},
        {"t_end", sampling.t_end},
        {"every", sampling.every},
        {"bin", sampling.bin},
        {"kernel", to_string(sampling.kernel)},
        {"kernel_width", sampling.kernel_width},
        {"blocks", sampling.blocks}}},
      {"analysis",
       {{"I_cut", analysis.I_cut},
        {"window_start", analysis.window_start},
        {"smoothing", analysis.smoothing},
        {"min_samples", analysis.min_samples},
        {"wall_margin", analysis.wall_margin},
        {"surface_margin", analysis.surface_margin},
        {"interior_margin", analysis.interior_margin},
        {"pressure", analysis.pressure},
        {"height_origin", analysis.height_origin},
        {"sheet_width", analysis.sheet_width},
        {"sheet_centre_max_degree", analysis.sheet_centre_max_degree},
        {"gradient_snr", analysis.gradient_snr},
        {"I_cut_scan", analysis.I_cut_scan},
        {"tolerances",
         {{"zero_ratio", analysis.tolerances.zero_ratio},
          {"unit_ratio", analysis.tolerances.unit_ratio},
          {"alpha_sigmas", analysis.tolerances.alpha_sigmas},
          {"colinearity", analysis.tolerances.colinearity},
          {"width_equal", analysis.tolerances.width_equal}}}}},
      {"render",
       {{"width", render.width}, {"height", render.height}, {"font_size", render.font_size}}},
  };
}

namespace {

void parse_geometry(StrictReader r, GeometryParams& g) {
  const auto type = r.choice("type", "linear", {"linear", "cylindrical"});
  g.type = type == "linear" ? GeometryType::linear : GeometryType::cylindrical;
  g.grains = r.integer("grains", g.grains, Range::closed(1, 5.0e7));
  g.box_height = r.number("box_height", g.box_height, Range::positive());
  g.wall_grain_diameter =
      r.number("wall_grain_diameter", g.wall_grain_diameter, Range::closed(0.2, 5.0));
  g.base_lattice = r.choice("base_lattice", g.base_lattice, {"triangular", "square"});
  g.wall_jitter = r.number("wall_jitter", g.wall_jitter, Range::closed(0.0, 0.4));
  g.side_walls = r.choice("side_walls", g.side_walls, {"glued", "flat"});
  {
    auto l = r.object("linear");
    g.linear.length_y = l.number("length_y", g.linear.length_y, Range::positive());
    g.linear.width_x = l.number("width_x", g.linear.width_x, Range::positive());
    l.finish();
  }
  {
    auto c = r.object("cylindrical");
    g.cylindrical.split_radius = c.number("split_radius", g.cylindrical.split_radius, Range::positive());
    g.cylindrical.outer_radius = c.number("outer_radius", g.cylindrical.outer_radius, Range::positive());
    g.cylindrical.rotating = c.choice("rotating", g.cylindrical.rotating, {"disc", "outer"});
    if (!(g.cylindrical.outer_radius > g.cylindrical.split_radius))
      throw ConfigError(config_message(c.key_path("outer_radius"),
                                       format_number(g.cylindrical.outer_radius),
                                       "must be larger than geometry.cylindrical.split_radius (" +
                                           format_number(g.cylindrical.split_radius) + ")"));
    g.cylindrical.sector = c.number("sector", g.cylindrical.sector, Range::half_open(0.0, 360.0 + 1e-9));
    if (!sector_divides_full_turn(g.cylindrical.sector))
      throw ConfigError(config_message(c.key_path("sector"), format_number(g.cylindrical.sector),
                                       "must divide 360 degrees (360, 180, 120, 90, 72, 60, 45, 40, 36, 30, ...)"));
    g.cylindrical.inner_radius = c.number("inner_radius", g.cylindrical.inner_radius, Range::non_negative());
    if (!(g.cylindrical.inner_radius < g.cylindrical.split_radius))
      throw ConfigError(config_message(c.key_path("inner_radius"), format_number(g.cylindrical.inner_radius),
                                       "must be smaller than geometry.cylindrical.split_radius (" +
                                           format_number(g.cylindrical.split_radius) + ")"));
    g.cylindrical.tiled_from = c.number("tiled_from", g.cylindrical.tiled_from, Range::half_open(0.0, 360.0));
    if (g.cylindrical.tiled_from > 0.0) {
      const auto& cyl = g.cylindrical;
      if (!sector_divides_full_turn(cyl.tiled_from))
        throw ConfigError(config_message(c.key_path("tiled_from"), format_number(cyl.tiled_from), "must divide 360 degrees (or be 0)"));
      if (cyl.sector != 360.0)
        throw ConfigError(config_message(c.key_path("tiled_from"), format_number(cyl.tiled_from),
                                         "builds the full cell from a sector's copies: geometry.cylindrical.sector must be 360"));
      const auto copies = static_cast<std::int64_t>(std::llround(360.0 / cyl.tiled_from));
      if (g.grains % copies != 0)
        throw ConfigError(config_message("geometry.grains", std::to_string(g.grains),
                                         "must be a multiple of the " + std::to_string(copies) +
                                             " copies of the sector geometry.cylindrical.tiled_from = " + format_number(cyl.tiled_from)));
    }
    c.finish();
  }
  r.finish();
}

void parse_material(StrictReader r, MaterialParams& m) {
  m.diameter = r.number("diameter", m.diameter, Range::closed(1.0, 1.0));
  m.polydispersity = r.number("polydispersity", m.polydispersity, Range::half_open(0.0, 0.5));
  m.density = r.number("density", m.density, Range::positive());
  m.kn = r.number("kn", m.kn, Range::positive());
  m.kt_over_kn = r.number("kt_over_kn", m.kt_over_kn, Range::closed(0.0, 1.0));
  m.gamma_n = r.number("gamma_n", m.gamma_n, Range::non_negative());
  m.gamma_t = r.number("gamma_t", m.gamma_t, Range::non_negative());
  m.friction = r.number("friction", m.friction, Range::non_negative());
  r.finish();
}

void parse_integration(StrictReader r, IntegrationParams& p) {
  p.dt = r.number("dt", p.dt, Range::positive());
  p.skin = r.number("skin", p.skin, Range::open(0.0, 2.0));
  p.sort_every = r.integer("sort_every", p.sort_every, Range::non_negative());
  p.overlap_scale = r.number("overlap_scale", p.overlap_scale, Range::open(0.0, 0.1));
  p.max_overlap = r.number("max_overlap", p.max_overlap, Range::open(0.0, 0.5));
  r.finish();
}

void parse_preparation(StrictReader r, PreparationParams& p) {
  p.settle_ke = r.number("settle_ke", p.settle_ke, Range::positive());
  p.max_settle_time = r.number("max_settle_time", p.max_settle_time, Range::positive());
  p.quench_after = r.number("quench_after", p.quench_after, Range::non_negative());
  p.quench_damping = r.number("quench_damping", p.quench_damping, Range::non_negative());
  r.finish();
}

void parse_driving(StrictReader r, DrivingParams& p) {
  p.velocity = r.number("velocity", p.velocity, Range::any());
  p.omega = r.number("omega", p.omega, Range::any());
  r.finish();
}

void parse_run(StrictReader r, RunParams& p) {
  p.duration = r.number("duration", p.duration, Range::positive());
  p.thermo_every = r.integer("thermo_every", p.thermo_every, Range::at_least(1));
  p.checkpoint_every = r.integer("checkpoint_every", p.checkpoint_every, Range::non_negative());
  r.finish();
}

void parse_sampling(StrictReader r, SamplingParams& p) {
  p.t_start = r.number("t_start", p.t_start, Range::non_negative());
  p.t_end = r.number("t_end", p.t_end, Range::positive());
  p.every = r.integer("every", p.every, Range::at_least(1));
  p.bin = r.number("bin", p.bin, Range::closed(0.05, 20.0));
  const auto k = r.choice("kernel", "heaviside", {"heaviside", "lucy", "gaussian"});
  p.kernel = k == "heaviside" ? KernelType::heaviside
             : k == "lucy"    ? KernelType::lucy
                              : KernelType::gaussian;
  p.kernel_width = r.number("kernel_width", p.kernel_width, Range::closed(0.05, 20.0));
  p.blocks = r.integer("blocks", p.blocks, Range::closed(1, 1000));
  r.finish();
}

void parse_analysis(StrictReader r, AnalysisParams& p) {
  p.I_cut = r.number("I_cut", p.I_cut, Range::positive());
  p.window_start = r.number("window_start", p.window_start, Range::non_negative());
  p.smoothing = r.number("smoothing", p.smoothing, Range::non_negative());
  p.min_samples = r.integer("min_samples", p.min_samples, Range::non_negative());
  p.wall_margin = r.number("wall_margin", p.wall_margin, Range::non_negative());
  p.surface_margin = r.number("surface_margin", p.surface_margin, Range::non_negative());
  p.interior_margin = r.number("interior_margin", p.interior_margin, Range::non_negative());
  p.pressure = r.choice("pressure", p.pressure, {"trace", "sigma33"});
  p.height_origin = r.choice("height_origin", p.height_origin, {"floor_top", "floor_centres"});
  p.sheet_width = r.choice("sheet_width", p.sheet_width, {"power_law", "free"});
  p.sheet_centre_max_degree = r.integer("sheet_centre_max_degree", p.sheet_centre_max_degree, Range::closed(0, 8));
  p.gradient_snr = r.number("gradient_snr", p.gradient_snr, Range::non_negative());
  p.I_cut_scan = r.number_list("I_cut_scan", p.I_cut_scan, Range::positive());
  {
    auto t = r.object("tolerances");
    p.tolerances.zero_ratio = t.number("zero_ratio", p.tolerances.zero_ratio, Range::positive());
    p.tolerances.unit_ratio = t.number("unit_ratio", p.tolerances.unit_ratio, Range::positive());
    p.tolerances.alpha_sigmas = t.number("alpha_sigmas", p.tolerances.alpha_sigmas, Range::positive());
    p.tolerances.colinearity = t.number("colinearity", p.tolerances.colinearity, Range::open(0.0, 0.8));
    p.tolerances.width_equal = t.number("width_equal", p.tolerances.width_equal, Range::open(0.0, 1.0));
    t.finish();
  }
  r.finish();
}

void parse_render(StrictReader r, RenderParams& p) {
  p.width = r.integer("width", p.width, Range::closed(200, 8000));
  p.height = r.integer("height", p.height, Range::closed(200, 8000));
  p.font_size = r.integer("font_size", p.font_size, Range::closed(6, 200));
  r.finish();
}

}  // namespace

Preset parse_preset(const json& j) {
  Preset p;
  StrictReader r(j, "");
  p.name = r.string("name", p.name);
  p.description = r.string("description", p.description);
  p.notes = r.string_list("notes", p.notes);
  // Text goes into every output file's attributes and pages: keep it to a readable size.
  constexpr std::size_t max_text = 10000;
  if (p.description.size() > max_text)
    throw ConfigError(config_message("description", "(" + std::to_string(p.description.size()) + " characters)",
                                     "must be at most " + std::to_string(max_text) + " characters"));
  std::size_t notes = 0;
  for (const auto& n : p.notes) notes += n.size();
  if (notes > max_text || p.notes.size() > 50)
    throw ConfigError(config_message("notes", "(" + std::to_string(p.notes.size()) + " notes, " + std::to_string(notes) + " characters)",
                                     "must be at most 50 notes of " + std::to_string(max_text) + " characters in all"));
  if (p.name.size() > 200)
    throw ConfigError(config_message("name", "(" + std::to_string(p.name.size()) + " characters)", "must be at most 200 characters"));
  p.seed = static_cast<std::uint64_t>(r.integer("seed", 1, Range::closed(0, 9.0e15)));
  parse_geometry(r.object("geometry"), p.geometry);
  parse_material(r.object("material"), p.material);
  parse_integration(r.object("integration"), p.integration);
  parse_preparation(r.object("preparation"), p.preparation);
  parse_driving(r.object("driving"), p.driving);
  parse_run(r.object("run"), p.run);
  parse_sampling(r.object("sampling"), p.sampling);
  parse_analysis(r.object("analysis"), p.analysis);
  parse_render(r.object("render"), p.render);
  r.finish();

  // Combinations that need no engine.
  const auto& s = p.sampling;
  if (!(s.t_end > s.t_start))
    throw ConfigError(config_message("sampling.t_end", format_number(s.t_end),
                                     "must be larger than sampling.t_start (" +
                                         format_number(s.t_start) + ")"));
  if (s.t_end > p.run.duration * (1.0 + 1e-12))
    throw ConfigError(config_message("sampling.t_end", format_number(s.t_end),
                                     "averaging window must lie inside the run: must be <= "
                                     "run.duration (" + format_number(p.run.duration) + ")"));
  const double sample_interval = static_cast<double>(s.every) * p.integration.dt;
  if (sample_interval > s.t_end - s.t_start)
    throw ConfigError(config_message("sampling.every", std::to_string(s.every),
                                     "sampling interval every*dt = " + format_number(sample_interval) +
                                         " exceeds the averaging window t_end - t_start = " +
                                         format_number(s.t_end - s.t_start)));
  if (p.geometry.type == GeometryType::linear) {
    const double lmin = std::min(p.geometry.linear.length_y, p.geometry.linear.width_x);
    if (s.bin > 0.5 * lmin)
      throw ConfigError(config_message("sampling.bin", format_number(s.bin),
                                       "must be at most half the smallest cell dimension (" +
                                           format_number(0.5 * lmin) + ")"));
  }
  if (p.geometry.box_height <= 2.0 * p.geometry.wall_grain_diameter)
    throw ConfigError(config_message("geometry.box_height", format_number(p.geometry.box_height),
                                     "must exceed twice geometry.wall_grain_diameter"));
  check_note_placeholders(p.notes, p.to_json());
  return p;
}

json parse_json_text(const std::string& text, const std::string& what) {
  // Nesting deeper than any preset needs is refused by the strict parser, naming the key.
  return parse_strict_json(text, what);
}

std::string read_preset_text(const fs::path& path, const std::string& what) {
  constexpr std::size_t max_preset_bytes = 1 << 20;
  try {
    return read_text(path, max_preset_bytes);
  } catch (const RuntimeError& e) {
    throw ConfigError(what + " " + e.what());
  }
}

json parse_override_value(const std::string& text, const std::string& what) {
  try {
    return parse_json_text(text, what);
  } catch (const ConfigError&) {
    // An object or array that does not parse (a key given twice, a number out of range) is an
    // error, not a word.
    const auto first = text.find_first_not_of(" \t");
    if (first != std::string::npos && (text[first] == '{' || text[first] == '[')) throw;
    // A bare word such as cylindrical: text, which every output file records, so UTF-8.
    if (!is_utf8(text)) throw ConfigError(what + " is given bytes that are not UTF-8 text");
    return text;
  }
}

void apply_override(json& j, const std::string& assignment) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0)
    throw ConfigError("override '" + assignment + "' must have the form key.path=value");
  const auto path = assignment.substr(0, eq);
  const auto text = assignment.substr(eq + 1);
  if (!is_utf8(path)) throw ConfigError("override '" + assignment + "': its key is not UTF-8 text");
  const json value = parse_override_value(text, "override '" + assignment + "': preset key '" + path + "'");
  json* node = &j;
  std::size_t start = 0;
  while (true) {
    const auto dot = path.find('.', start);
    const auto key = path.substr(start, dot == std::string::npos ? std::string::npos : dot - start);
    if (key.empty())
      throw ConfigError("override '" + assignment + "' has an empty key in its path");
    if (!node->is_object())
      throw ConfigError("override '" + assignment + "': '" + path.substr(0, start - 1) +
                        "' is not an object");
    if (dot == std::string::npos) {
      (*node)[key] = value;
      return;
    }
    node = &(*node)[key];
    if (node->is_null()) *node = json::object();
    start = dot + 1;
  }
}

void refuse_overlapping_keys(const std::vector<std::pair<std::string, std::string>>& given) {
  const auto inside = [](const std::string& inner, const std::string& outer) {
    return inner.size() > outer.size() && inner.compare(0, outer.size(), outer) == 0 && inner[outer.size()] == '.';
  };
  for (std::size_t a = 0; a < given.size(); ++a)
    for (std::size_t b = a + 1; b < given.size(); ++b) {
      const auto& [ka, sa] = given[a];
      const auto& [kb, sb] = given[b];
      if (ka == kb)
        throw ConfigError(sa + " and " + sb + " both give preset key '" + ka + "' (the last would win without a word): give it once");
      if (inside(ka, kb) || inside(kb, ka))
        throw ConfigError(sa + " and " + sb + ": preset key '" + (inside(ka, kb) ? kb : ka) +
                          "' is given whole and a key inside it too (one would be lost without a word): give one of them");
    }
}

void apply_overrides(json& j, const std::vector<std::string>& assignments) {
  std::vector<std::pair<std::string, std::string>> given;
  for (const auto& a : assignments) given.emplace_back(a.substr(0, a.find('=')), "--set " + a);
  refuse_overlapping_keys(given);
  for (const auto& o : assignments) apply_override(j, o);
}

namespace {
constexpr const char* simulation_keys[] = {"seed", "geometry", "material", "integration", "preparation", "driving", "run", "sampling"};
}  // namespace

json simulation_part(const json& effective) {
  json out = json::object();
  for (const char* k : simulation_keys) out[k] = effective.contains(k) ? effective.at(k) : json(nullptr);
  return out;
}

bool is_simulation_key(std::string_view key_path) {
  const auto top = key_path.substr(0, key_path.find('.'));
  for (const char* k : simulation_keys)
    if (top == k) return true;
  return false;
}

namespace {
void differing(const json& a, const json& b, const std::string& prefix, std::vector<std::string>& out) {
  if (a.is_object() && b.is_object()) {
    std::set<std::string> keys;
    for (const auto& [k, v] : a.items()) keys.insert(k);
    for (const auto& [k, v] : b.items()) keys.insert(k);
    for (const auto& k : keys)
      differing(a.value(k, json(nullptr)), b.value(k, json(nullptr)), prefix.empty() ? k : prefix + "." + k, out);
    return;
  }
  if (a != b) out.push_back(prefix.empty() ? "(top level)" : prefix);
}
}  // namespace

std::vector<std::string> differing_keys(const json& a, const json& b) {
  std::vector<std::string> out;
  differing(a, b, "", out);
  return out;
}

std::string presets_dir() {
  if (const char* env = std::getenv("SFS_PRESETS_DIR"); env && *env) return env;
  return (data_dir() / "presets").string();
}

std::vector<std::string> bundled_presets() {
  const fs::path dir = presets_dir();
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) {
    const bool from_env = std::getenv("SFS_PRESETS_DIR") && *std::getenv("SFS_PRESETS_DIR");
    throw ConfigError("the bundled presets' folder " + dir.string() + " is missing" +
                      (from_env ? std::string(" (SFS_PRESETS_DIR names it)")
                                : std::string(": sfsreport looks for its data beside its executable; rebuild, reinstall, or set SFS_PRESETS_DIR")));
  }
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir, ec))
    if (e.path().extension() == ".json" && fs::exists(e.path(), ec)) names.push_back(e.path().stem().string());  // no dangling link
  std::sort(names.begin(), names.end());
  return names;
}

namespace {

/// Refuses a preset path that is a link to nothing, naming the link and its target (a bare
/// "neither a file nor a bundled preset" hid where the file went).
void refuse_dangling_link(const fs::path& path, const std::string& what) {
  std::error_code ec;
  if (!fs::is_symlink(fs::symlink_status(path, ec))) return;
  (void)fs::status(path, ec);
  if (ec == std::errc::too_many_symbolic_link_levels)
    throw ConfigError(what + " is a link in a loop of links (it never reaches a file)");
  if (fs::exists(path, ec)) return;
  const fs::path target = fs::read_symlink(path, ec);
  throw ConfigError(what + " is a link to " + (ec ? std::string("an unreadable target") : "'" + target.string() + "'") +
                    ", which does not exist");
}

}  // namespace

json load_preset_json(const std::string& name_or_path, const std::vector<std::string>& overrides) {
  fs::path path = name_or_path;
  refuse_dangling_link(path, "preset '" + name_or_path + "'");
  // A file wins over a bundled name; a folder never is a preset (a run folder called
  // "quick" in the working directory must not shadow the bundled preset).
  if (!fs::is_regular_file(path)) {
    if (fs::is_directory(path) && name_or_path.find('/') != std::string::npos)
      throw ConfigError("preset '" + name_or_path + "' is a folder, not a preset file");
    const fs::path bundled = fs::path(presets_dir()) / (name_or_path + ".json");
    if (name_or_path.find('/') == std::string::npos)
      refuse_dangling_link(bundled, "the bundled preset '" + name_or_path + "' (" + bundled.string() + ")");
    if (name_or_path.find('/') == std::string::npos && fs::exists(bundled)) {
      path = bundled;
    } else {
      std::string known;
      try {
        for (const auto& n : bundled_presets()) known += (known.empty() ? "" : ", ") + n;
      } catch (const ConfigError& e) {
        throw ConfigError("preset '" + name_or_path + "' is not a file, and " + e.what());
      }
      throw ConfigError("preset '" + name_or_path + "' is neither a file nor a bundled preset (" +
                        (known.empty() ? "there are none in " + presets_dir() : known) + ")");
    }
  }
  // A -p file and a bundled one (SFS_PRESETS_DIR) are read alike: a regular file, 1 MiB at most.
  json j = parse_json_text(read_preset_text(path, "preset file"), "preset file '" + path.string() + "'");
  if (!j.is_object())
    throw ConfigError("preset file '" + path.string() + "' is not a preset: it holds a JSON " + std::string(j.type_name()) +
                      ", not an object of keys");
  apply_overrides(j, overrides);
  return j;
}

}  // namespace sfs
