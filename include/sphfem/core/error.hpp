#pragma once
/// \file
/// Error conventions: bad input throws `std::invalid_argument` with
/// `sphfem::<where>: <param> must <rule> (got <value>)` before any work starts;
/// failures during a run throw `std::runtime_error` naming step, time and index.

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>

namespace sphfem {

namespace detail {
/// Concatenates the arguments with `operator<<` (g++ 12 has no `<format>`).
template <class... Args>
[[nodiscard]] std::string cat(Args&&... args) {
  std::ostringstream os;
  os.precision(6);
  (os << ... << std::forward<Args>(args));
  return os.str();
}
}  // namespace detail

/// Throws `std::invalid_argument("sphfem::<where>: <param> must <rule> (got <got>)")`.
/// Example: `invalid("sph::Tait", "rho0", "be > 0", -1)`.
template <class T>
[[noreturn]] void invalid(std::string_view where, std::string_view param, std::string_view rule,
                          const T& got) {
  throw std::invalid_argument(detail::cat("sphfem::", where, ": ", param, " must ", rule,
                                          " (got ", got, ")"));
}

/// Checks an input rule; throws `std::invalid_argument` via `invalid` when `ok` is false.
template <class T>
void require(bool ok, std::string_view where, std::string_view param, std::string_view rule,
             const T& got) {
  if (!ok) invalid(where, param, rule, got);
}

/// Checks `value > 0` and finite (NaN fails too).
template <class T>
void require_positive(T value, std::string_view where, std::string_view param) {
  require(std::isfinite(static_cast<double>(value)) && value > T(0), where, param,
          "be finite and > 0", value);
}

/// Checks `value >= 0` and finite.
template <class T>
void require_non_negative(T value, std::string_view where, std::string_view param) {
  require(std::isfinite(static_cast<double>(value)) && value >= T(0), where, param,
          "be finite and >= 0", value);
}

/// Throws the run-time failure `std::runtime_error("sphfem::<where>: step <step>, t = <t> s: <what>")`.
[[noreturn]] inline void run_failure(std::string_view where, long long step, double t,
                                     const std::string& what) {
  throw std::runtime_error(detail::cat("sphfem::", where, ": step ", step, ", t = ", t, " s: ", what));
}

}  // namespace sphfem

/// Debug-only internal invariant check; compiles to nothing with NDEBUG.
#ifdef NDEBUG
#define SPHFEM_ASSERT(cond) ((void)0)
#else
#include <cassert>
#define SPHFEM_ASSERT(cond) assert(cond)
#endif
