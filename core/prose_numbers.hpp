#pragma once
// Numbers in prose (notes, warnings, checks' reasons, error messages, figure titles), the one
// place they are formatted (docs/design.md §11.5):
//   - a measured value with an error: the error to two significant digits and the value to
//     the same decimal place ("0.392 ± 0.017"), or the value alone at that place;
//   - a measured value without an error: three significant digits ("0.396", "18.8");
//   - a setting or a value derived exactly from settings (a key's value, a tolerance, a
//     block boundary): as it would be written, up to 12 significant digits without padding
//     ("693.75", "1e-05"), so that a message quotes back what was typed.
#include <optional>
#include <string>

namespace sfs::prose {

/// x to `digits` significant digits, trailing zeros kept (they are significant): fixed
/// notation from 1e-3 to 1e6 ("0.0150", "18.8", "1530"), scientific beyond ("4e-05",
/// "1.2e+07"); "n/a" when not finite.
[[nodiscard]] std::string format_number(double x, int digits = 3);

/// "v ± e" with e to two significant digits and v to the same decimal place; v alone (3
/// significant digits) when e is not a positive finite number.
[[nodiscard]] std::string format_with_error(double v, double e);

/// v at the decimal place format_with_error gives it for the error e, without the error:
/// a value whose uncertainty is e but not quoted, e.g. a time known to a block's length.
[[nodiscard]] std::string format_to_error(double v, double e);

/// v rounded down to the decimal place of format_to_error(v, e), so that it prints exactly
/// there; v itself where that place is not fixed notation.
[[nodiscard]] double round_down_to_error(double v, double e);

/// "v ± stat ± sys (sys)" (statistical, then systematic), both errors to the decimal place
/// of the larger one's two significant digits; missing errors are left out.
[[nodiscard]] std::string format_stat_sys(std::optional<double> v, std::optional<double> stat, std::optional<double> sys);

/// A setting as written: up to `digits` significant digits, no padding, the shorter of
/// fixed and scientific notation ("0.15", "693.75", "1e-05"); "n/a" when not finite.
[[nodiscard]] std::string format_setting(double v, int digits = 12);

}  // namespace sfs::prose
