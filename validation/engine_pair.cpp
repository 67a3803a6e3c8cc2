// The same-packing comparison of two engines over realisations (the fidelity issue, item 1):
// for each seed a pair of run folders made from one settled packing, one sheared by this
// engine and one by LAMMPS (scripts/engine_vs_lammps.sh makes them), and per height the
// relative difference of the time-averaged W(z) and of the granular temperature, as the mean
// over the seeds with its standard error.
//
//   engine_pair OURS_1 THEIRS_1 [OURS_2 THEIRS_2 ...]
//
// W(z) is each report's own (report.json's width_profile: the erf fits of the analysis, at
// heights above the height origin). The granular temperature of a height is the kinetic
// stress's trace (about the local mean velocity, as fields.h5 holds it) over three times the
// mass density, summed over the height's bins inside the packing (packing fraction > 0.3):
// T(z) = sum tr(sigma_k) / (3 rho_s sum phi), the mean square velocity fluctuation per
// component, at heights at least half a bin above the height origin. Both runs are binned alike (one preset), so the same bins enter both.
// Prints a Markdown table and, with --json FILE, the same numbers as JSON.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "analysis/estimate.hpp"
#include "core/atomic_file.hpp"
#include "core/errors.hpp"
#include "core/fields.hpp"
#include "core/provenance.hpp"
#include "core/run_folder.hpp"
#include "sim/preset_checks.hpp"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using namespace sfs;

/// A run's profiles by height (rounded to 0.01 d, the key both runs share).
struct Profiles {
  std::map<long, double> width, temperature;
};

long height_key(double z) { return std::lround(z * 100.0); }

Profiles profiles_of(const fs::path& dir) {
  Profiles out;
  const json report = json::parse(read_text(dir / "report.json"));
  for (const auto& h : report.at("width_profile"))
    if (h.at("W").is_number()) out.width[height_key(h.at("z").get<double>())] = h.at("W").get<double>();
  const RunFolder run(dir);
  const Preset p = sim::validated_preset(run.read_preset());
  const Fields f = read_fields(run.fields());
  const double z0 = analysis::height_origin(p);
  const auto& phi = f.at("packing_fraction");
  const auto& sk = f.at("stress_kinetic");
  for (std::size_t iz = 0; iz < f.grid.nz(); ++iz) {
    // Rows reaching into the floor's glued grains are left out: those move with their plates,
    // and a bin holding both plates' grains would count the plates' difference as temperature.
    if (f.grid.z[iz] - z0 < 0.5 * f.grid.spacing) continue;
    double trace = 0, solid = 0;
    for (std::size_t ix = 0; ix < f.grid.nx(); ++ix) {
      if (!(phi(iz, ix) > 0.3)) continue;
      trace += sk(iz, ix, 0) + sk(iz, ix, 1) + sk(iz, ix, 2);
      solid += phi(iz, ix);
    }
    if (solid > 0) out.temperature[height_key(f.grid.z[iz] - z0)] = trace / (3.0 * p.material.density * solid);
  }
  return out;
}

/// Mean and standard error of the seeds' relative differences, height by height.
json mean_differences(const std::vector<std::pair<Profiles, Profiles>>& pairs, std::map<long, double> Profiles::*which) {
  std::map<long, std::vector<double>> by_height;
  for (const auto& [ours, theirs] : pairs)
    for (const auto& [z, a] : ours.*which) {
      const auto it = (theirs.*which).find(z);
      if (it != (theirs.*which).end() && a > 0) by_height[z].push_back(it->second / a - 1.0);
    }
  json rows = json::array();
  for (const auto& [z, d] : by_height) {
    double m = 0;
    for (double x : d) m += x;
    m /= static_cast<double>(d.size());
    double s2 = 0;
    for (double x : d) s2 += (x - m) * (x - m);
    const double sem = d.size() > 1 ? std::sqrt(s2 / static_cast<double>(d.size() - 1) / static_cast<double>(d.size())) : NAN;
    rows.push_back({{"z", static_cast<double>(z) / 100.0}, {"seeds", d.size()}, {"mean", m}, {"sem", std::isfinite(sem) ? json(sem) : json(nullptr)},
                    {"each", d}});
  }
  return rows;
}

/// "+1.2 %" (or "—" for a missing value).
std::string percent(const json& v, const char* format = "%+.1f %%") {
  if (!v.is_number()) return "—";
  char buf[32];
  std::snprintf(buf, sizeof buf, format, 100.0 * v.get<double>());
  return buf;
}

void print_table(const char* title, const json& rows) {
  std::printf("\n## %s: theirs / ours − 1, mean over the seeds ± its standard error\n\n| z [d] | seeds | mean | ± | each seed |\n"
              "|---|---|---|---|---|\n",
              title);
  for (const auto& r : rows) {
    std::string each;
    for (const auto& x : r.at("each")) each += (each.empty() ? "" : ", ") + percent(x);
    std::printf("| %.2f | %d | %s | %s | %s |\n", r.at("z").get<double>(), r.at("seeds").get<int>(), percent(r.at("mean")).c_str(),
                percent(r.at("sem"), "%.1f %%").c_str(), each.c_str());
  }
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> args(argv + 1, argv + argc);
  std::string json_out;
  for (std::size_t i = 0; i < args.size(); ++i)
    if (args[i] == "--json" && i + 1 < args.size()) {
      json_out = args[i + 1];
      args.erase(args.begin() + static_cast<long>(i), args.begin() + static_cast<long>(i) + 2);
      break;
    }
  if (args.empty() || args.size() % 2 != 0) {
    std::fprintf(stderr, "usage: engine_pair [--json FILE] OURS_1 THEIRS_1 [OURS_2 THEIRS_2 ...]\n");
    return 2;
  }
  try {
    std::vector<std::pair<Profiles, Profiles>> pairs;
    json runs = json::array();
    for (std::size_t i = 0; i < args.size(); i += 2) {
      pairs.emplace_back(profiles_of(args[i]), profiles_of(args[i + 1]));
      runs.push_back({{"ours", args[i]}, {"theirs", args[i + 1]}});
    }
    json made = provenance();
    made["command"] = "engine_pair";
    const json out = {{"provenance", made}, {"pairs", runs}, {"width", mean_differences(pairs, &Profiles::width)},
                      {"temperature", mean_differences(pairs, &Profiles::temperature)}};
    std::printf("# The same packings sheared by two engines: %zu pairs\n", pairs.size());
    print_table("W(z)", out.at("width"));
    print_table("Granular temperature T(z)", out.at("temperature"));
    if (!json_out.empty()) write_text_atomic(json_out, out.dump(2) + "\n");
  } catch (const std::exception& e) {
    std::fprintf(stderr, "engine_pair: %s\n", e.what());
    return 1;
  }
  return 0;
}
