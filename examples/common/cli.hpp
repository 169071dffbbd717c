#pragma once
// Command-line checks shared by the example programs (CLI11). CLI::Range prints its
// bounds with six fixed decimals (a step bound of 1e-7 reads 0.000000) and lets NaN
// through; these name the bounds as written and refuse anything not finite.
#include <cmath>
#include <limits>
#include <sstream>
#include <string>

#include <CLI/CLI.hpp>

namespace examples {

namespace detail {
/// A check that `value` is a finite number between `lo` and `hi`, each end closed or open.
inline CLI::Validator number_check(double lo, bool lo_open, double hi, bool hi_open) {
  std::ostringstream interval;
  interval << (lo_open ? '(' : '[') << lo << ", ";
  if (std::isinf(hi)) interval << "inf)";
  else interval << hi << (hi_open ? ')' : ']');
  const std::string in = interval.str();
  return CLI::Validator(
      [=](std::string& value) -> std::string {
        double x = 0;
        const bool ok = CLI::detail::lexical_cast(value, x) && std::isfinite(x) && (lo_open ? x > lo : x >= lo) &&
                        (hi_open ? x < hi : x <= hi);
        return ok ? std::string() : "must be a finite number in " + in + " (got " + value + ")";
      },
      "in " + in);
}
}  // namespace detail

/// The value is a finite number in the closed interval [lo, hi].
inline CLI::Validator in_range(double lo, double hi) { return detail::number_check(lo, false, hi, false); }

/// The value is a finite number > lo and <= hi (a spacing, a time, a length).
inline CLI::Validator above(double lo, double hi = std::numeric_limits<double>::infinity()) {
  return detail::number_check(lo, true, hi, false);
}

/// The value is a finite number in the open interval (lo, hi) (Poisson's ratio).
inline CLI::Validator strictly_between(double lo, double hi) { return detail::number_check(lo, true, hi, true); }

}  // namespace examples
