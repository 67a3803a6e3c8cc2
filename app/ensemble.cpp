#include "app/ensemble.hpp"

#include "core/log.hpp"
#include "core/folder_links.hpp"
#include "core/output_set.hpp"
#include "report/report_currency.hpp"
#include "report/ensemble_report.hpp"

namespace sfs::app {

namespace fs = std::filesystem;

void run_ensemble(const fs::path& dir, const Preset& preset, const StageOptions& stage, const EnsembleOptions& o) {
  std::vector<Member> members;
  std::vector<report::EnsembleMember> report_members;
  for (int i = 1; i <= o.realisations; ++i) {
    Preset p = preset;
    p.seed = preset.seed + static_cast<std::uint64_t>(i - 1);
    const fs::path folder = "realisation-" + std::to_string(i);
    members.push_back({folder, p, "seed " + std::to_string(p.seed)});
    report_members.push_back({folder, p.seed});
  }
  log::info("ensemble: " + std::to_string(o.realisations) + " realisations of preset '" + preset.name + "'");
  // Held while the members' reports are read.
  // ensemble.json and index.html, with the presets the members were built from: one set
  // (core/output_set.hpp).
  // Before any realisation is built: the folders the ensemble's set replaces whole.
  // And a user's file in its figures/ (the ensemble's stamp lists what it made): before the members
  // are built, and again before the commit.
  const auto refuse_foreign = [&] {
    for (const char* whole : {"figures", ".member-presets"}) refuse_nested_entries(dir / whole);
    refuse_files_not_made_by(RunFolder(dir), report::summary_stage("ensemble.json"), dir / "figures");
    refuse_files_not_named(dir / ".member-presets", [](const std::string& n) { return is_member_preset_name(n, "realisation"); }, "the realisations' presets (realisation-K.json)");
  };
  refuse_foreign();
  OutputSet set(dir, "ensemble");
  const auto member_locks = build_members(dir, preset, members, stage, {o.jobs, o.threads}, set.staging());
  report::ensemble_report_stage(dir, set.staging(), report_members, o.error_model_factor);
  refuse_foreign();
  set.commit();
  report::record_summary(dir, "ensemble.json");  // what the index checks it against (report/report_currency.hpp)
  log::info("report: " + fs::absolute(dir / "index.html").lexically_normal().string());
}

}  // namespace sfs::app
