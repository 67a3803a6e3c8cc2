// Numbers in prose (core/prose_numbers.hpp): measured values to their errors or to three
// significant digits, settings as written; and the analysis's warnings, which quote them.
#include <gtest/gtest.h>

#include <cmath>
#include <regex>
#include <string>

#include "core/prose_numbers.hpp"

using namespace sfs::prose;

TEST(ProseNumbers, MeasuredValuesWithoutAnErrorHaveThreeSignificantDigits) {
  EXPECT_EQ(format_number(18.800000000000001), "18.8");
  EXPECT_EQ(format_number(0.395836), "0.396");
  EXPECT_EQ(format_number(-0.0512345), "-0.0512");
  EXPECT_EQ(format_number(0.4), "0.400");  // trailing zeros are significant
  EXPECT_EQ(format_number(693.75), "694");
  EXPECT_EQ(format_number(123456.7), "123457");  // fixed notation up to 1e6: no digit is dropped
  EXPECT_EQ(format_number(4e-5), "4e-05");
  EXPECT_EQ(format_number(2.5e7), "2.5e+07");
  EXPECT_EQ(format_number(0.0), "0");
  EXPECT_EQ(format_number(std::nan("")), "n/a");
  EXPECT_EQ(format_number(0.395836, 2), "0.40");
}

TEST(ProseNumbers, AValueWithAnErrorTakesTheErrorsTwoSignificantDigits) {
  EXPECT_EQ(format_with_error(0.39213, 0.01734), "0.392 ± 0.017");
  EXPECT_EQ(format_with_error(2.1934, 0.4321), "2.19 ± 0.43");
  EXPECT_EQ(format_with_error(4.1, 0.09), "4.100 ± 0.090");
  EXPECT_EQ(format_with_error(693.75, 31.5), "694 ± 32");
  EXPECT_EQ(format_with_error(1.5e-5, 2e-6), "1.5e-05 ± 2e-06");
  EXPECT_EQ(format_with_error(0.395836, 0.0), "0.396");  // no error: three digits
  EXPECT_EQ(format_with_error(0.395836, std::nan("")), "0.396");
  EXPECT_EQ(format_to_error(693.75, 31.5), "694");
  EXPECT_EQ(format_to_error(18.8, 0.94), "18.80");
  EXPECT_EQ(format_stat_sys(0.345, 0.020, 0.025), "0.345 ± 0.020 ± 0.025 (sys)");
  EXPECT_EQ(format_stat_sys(2.19, 0.43, 0.98), "2.19 ± 0.43 ± 0.98 (sys)");
  EXPECT_EQ(format_stat_sys(2.19, 0.43, std::nullopt), "2.19 ± 0.43");
  EXPECT_EQ(format_stat_sys(std::nullopt, 0.1, 0.1), "n/a");
}

TEST(ProseNumbers, RoundingDownToAnErrorKeepsTheValueOnItsPlace) {
  EXPECT_DOUBLE_EQ(round_down_to_error(693.75, 31.5), 693.0);
  EXPECT_DOUBLE_EQ(round_down_to_error(18.799999999999997, 0.94), 18.8);  // on the place already
  EXPECT_DOUBLE_EQ(round_down_to_error(18.8049, 0.94), 18.8);
  EXPECT_EQ(format_to_error(round_down_to_error(210.33333333333334, 10.5), 10.5), "210");
}

TEST(ProseNumbers, SettingsReadAsTheyWereWritten) {
  EXPECT_EQ(format_setting(693.75), "693.75");
  EXPECT_EQ(format_setting(210.25000000000003), "210.25");
  EXPECT_EQ(format_setting(0.00103), "0.00103");
  EXPECT_EQ(format_setting(1e-5), "1e-05");
  EXPECT_EQ(format_setting(0.15), "0.15");
  EXPECT_EQ(format_setting(100000.0), "100000");
  EXPECT_EQ(format_setting(2.9999999999999996, 3), "3");
}
