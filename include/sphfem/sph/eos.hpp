#pragma once
/// \file
/// The equation-of-state family (weakly compressible closure P(ρ)). Models live in
/// `sph/eos/`.

#include <concepts>
#include <utility>

namespace sphfem::sph {

/// An equation of state: pressure from density, its inverse (for hydrostatic
/// initialisation), the local sound speed, and the reference values `rho0`
/// (kg/m³) and `c0` (m/s). `validate()` throws `std::invalid_argument` on bad parameters.
template <class E>
concept EquationOfState = requires(const E& e, double rho, double p) {
  { e.pressure(rho) } -> std::convertible_to<double>;     // Pa
  { e.density(p) } -> std::convertible_to<double>;        // kg/m³, inverse of pressure
  { e.sound_speed(rho) } -> std::convertible_to<double>;  // m/s
  { e.rho0 } -> std::convertible_to<double>;
  { e.c0 } -> std::convertible_to<double>;
  e.validate();
};

namespace detail {
/// `b^n` for a small non-negative integer `n`, by repeated multiplication.
template <class T>
[[nodiscard]] constexpr T int_pow(T b, int n) {
  T r = T(1);
  while (n > 0) {
    if (n & 1) r *= b;
    b *= b;
    n >>= 1;
  }
  return r;
}
}  // namespace detail

/// The EOS with its constants computed once, for the per-particle calls of the
/// fluid (`pressure`, `sound_speed`): `e.bind()` where the model has one (`Tait`),
/// else the model itself. The same values, bit for bit.
template <class E>
[[nodiscard]] auto bind_eos(const E& e) {
  if constexpr (requires { e.bind(); }) return e.bind();
  else return e;
}

/// Calls `f(form)` with the cheapest form of a bound EOS `e` (`e.visit(f)` where
/// it has one, as `Tait::Bound`; else `f(e)`), for a loop over particles written
/// once as a generic lambda.
template <class E, class F>
decltype(auto) visit_eos(const E& e, F&& f) {
  if constexpr (requires { e.visit(f); }) return e.visit(std::forward<F>(f));
  else return std::forward<F>(f)(e);
}

}  // namespace sphfem::sph
