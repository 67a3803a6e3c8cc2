// The error model checked against the scatter of realisations (slow: ~7 minutes on 2
// cores): 24 realisations of a small preset, and the median of the statistical errors each
// reports from its own time blocks against their standard deviation, for kappa, alpha_W and
// W at every height. Within a factor of 1.5 either way, or the test fails with the measured
// ratios. 24, not 8: a standard deviation of 8 values is uncertain by about 27 %, too much
// for a factor of 1.5. The first 8 of these seeds gave alpha_W's SD as 0.045, the next 16 as
// 0.095 (docs/validation.md, "Errors checked against realisations").
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "core/atomic_file.hpp"
#include "test_util.hpp"

TEST(ErrorModel, BlockErrorsMatchTheScatterOfRealisations) {
  sfs::test::TempDir dir;
  const auto out = dir / "ens";
  const auto r = sfs::test::run_sfsreport("--quiet build -p " + std::string(SFS_SOURCE_DIR) + "/tests/data/ensemble-check.json -o " +
                                          out.string() + " --realisations 24");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto e = nlohmann::json::parse(sfs::read_text(out / "ensemble.json"));
  const auto& m = e.at("error_model");
  for (const char* q : {"kappa", "alpha_W"}) {
    const auto& s = e.at("ensemble").at(q);
    std::printf("%s: mean %s, sd %s, median block error %s, ratio %s\n", q, s.at("mean").dump().c_str(), s.at("sd").dump().c_str(),
                s.at("median_block_error").dump().c_str(), s.at("block_error_over_sd").dump().c_str());
    EXPECT_TRUE(m.at(q).at("within").get<bool>()) << q << ": median block error / sd = " << m.at(q).at("block_error_over_sd");
  }
  int heights = 0;
  for (const auto& w : e.at("width_profile")) {
    if (!w.contains("block_error_over_sd") || !w.at("block_error_over_sd").is_number()) continue;
    ++heights;
    std::printf("W at z = %s: sd %s, median block error %s\n", w.at("z").dump().c_str(), w.at("sd").dump().c_str(),
                w.at("median_block_error").dump().c_str());
    EXPECT_TRUE(w.at("within").get<bool>()) << "W at z = " << w.at("z") << ": median block error / sd = " << w.at("block_error_over_sd");
  }
  EXPECT_GE(heights, 5) << e.at("width_profile").dump();
}
