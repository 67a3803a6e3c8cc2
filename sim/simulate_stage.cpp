#include "sim/simulate_stage.hpp"

#include <cmath>
#include <filesystem>
#include <memory>
#include <sstream>

#include "core/atomic_file.hpp"
#include "core/errors.hpp"
#include "core/fields.hpp"
#include "core/log.hpp"
#include "core/provenance.hpp"
#include "sim/sampler.hpp"
#include "sim/simulation.hpp"

namespace sfs::sim {

namespace fs = std::filesystem;
using nlohmann::json;

void simulate_to_fields(const Preset& p, const RunFolder& run, const SimulateOptions& o, const std::filesystem::path& out) {
  std::unique_ptr<cg::CoarseGrainer> grainer;
  double top = 0.0;
  std::vector<cg::GrainPoint> grains;
  std::vector<cg::ContactSegment> contacts;
  const auto started = utc_now();

  SimulationOptions so;
  so.checkpoint_dir = run.unfinished_checkpoints();
  so.finished_checkpoint_dir = run.checkpoints();
  so.resume = o.resume;
  so.stop_at_step = o.stop_at_step;
  so.sample = [&](const System& s) {
    if (!grainer) {
      // The grid reaches one bin above the pile's top at the first sample.
      top = pile_top(s) + p.sampling.bin;
      grainer = std::make_unique<cg::CoarseGrainer>(cg::CoarseGrainer::for_preset(p, top, block_plan(p)));
    }
    collect_sample(s, grains, contacts);
    grainer->add_sample(grains, contacts, s.time());
  };
  so.save_extra = [&]() -> std::string {
    if (!grainer) return "";
    std::ostringstream t;
    t.precision(17);
    t << top << "\n" << grainer->save_state();
    return t.str();
  };
  so.restore_extra = [&](const std::string& text) {
    if (text.empty()) return;
    std::istringstream in(text);
    in >> top;
    std::string rest((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    grainer = std::make_unique<cg::CoarseGrainer>(cg::CoarseGrainer::for_preset(p, top, block_plan(p)));
    grainer->restore_state(rest);
  };

  const auto summary = run_simulation(p, so);
  if (!summary.completed) return;  // interrupted on purpose: checkpoints only
  if (!grainer || grainer->samples() == 0)
    throw RuntimeError("no sample fell in the averaging window [" + std::to_string(p.sampling.t_start) +
                       ", " + std::to_string(p.sampling.t_end) + "] t0");

  Fields f = grainer->fields();
  for (const auto& g : grains) {  // the last sample's grains
    auto& sn = f.snapshot;
    sn.x.push_back(g.x), sn.y.push_back(g.y), sn.z.push_back(g.z), sn.radius.push_back(g.r);
    sn.vx.push_back(g.vx), sn.vy.push_back(g.vy), sn.vz.push_back(g.vz);
  }
  f.t_start = p.sampling.t_start;
  f.t_end = p.sampling.t_end;
  f.kernel_width = p.sampling.kernel_width;
  f.preset = p.to_json();
  auto prov = provenance();
  prov["seed"] = p.seed;
  prov["preset"] = p.name;
  prov["engine"] = engine_name;
  prov["started"] = started;
  prov["finished"] = utc_now();
  prov["run"] = summary.run_record();
  f.provenance = prov;
  write_text_atomic(out / "simulation.json",
                    json{{"preset", p.to_json()}, {"provenance", prov}, {"summary", summary.to_json()}}.dump(2) +
                        "\n");
  write_fields(out / "fields.h5", f);
  // The checkpoints become the finished run's with its fields.h5, in the same set: linked, so
  // that until the set is committed a resume still finds them where the run wrote them.
  fs::create_directories(out / "checkpoints");
  for (const auto& e : fs::directory_iterator(run.unfinished_checkpoints())) {
    if (!e.is_regular_file() || is_temporary_name(e.path())) continue;
    std::error_code ec;
    fs::create_hard_link(e.path(), out / "checkpoints" / e.path().filename(), ec);
    if (ec) fs::copy_file(e.path(), out / "checkpoints" / e.path().filename());
  }
  log::info("fields: " + std::to_string(grainer->samples()) + " samples on a " +
            std::to_string(f.grid.nx()) + " x " + std::to_string(f.grid.nz()) + " grid -> " +
            run.fields().string());
}

}  // namespace sfs::sim
