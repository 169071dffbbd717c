#pragma once
/// \file
/// The damping family. A model with `active = false` (`NoDamping`) makes the
/// solver compile without any damping storage or arithmetic; an active model
/// gives the Rayleigh coefficients of `C = alpha0 M + alpha1 K` through
/// `coefficients(omega)`, where `omega(k)` returns the k-th (1-based) natural
/// angular frequency of the constrained structure (computed only when asked).
/// Models: `NoDamping`, `Rayleigh`, `RayleighModal` in `damping/`.

#include <concepts>
#include <utility>
#include <vector>

namespace sphfem::fem {

/// Rayleigh coefficients: `alpha0` (1/s, mass) and `alpha1` (s, stiffness).
struct RayleighCoefficients {
  double alpha0 = 0;  ///< mass-proportional, 1/s
  double alpha1 = 0;  ///< stiffness-proportional, s

  /// Writes or reads (`Ar::loading`) both coefficients (sphfem/io/checkpoint.hpp).
  template <class Ar>
  void serialize(Ar& ar) {
    ar(alpha0, alpha1);
  }
};

/// Per-material-group coefficients of a damping model: empty (the default: one
/// `coefficients(omega)` for the whole structure), or one pair per group of the
/// structure's materials. Overloaded by the models that carry them (`Rayleigh`).
template <class D>
[[nodiscard]] const std::vector<RayleighCoefficients>& group_coefficients(const D& /*model*/) {
  static const std::vector<RayleighCoefficients> none;
  return none;
}

/// A damping policy: `active`, `validate()`; active ones also `coefficients(omega)`.
template <class D>
concept DampingModel = requires(const D& d) {
  { D::active } -> std::convertible_to<bool>;
  d.validate();
} && (!D::active || requires(const D& d, double (*omega)(int)) {
  { d.coefficients(omega) } -> std::same_as<RayleighCoefficients>;
});

}  // namespace sphfem::fem
