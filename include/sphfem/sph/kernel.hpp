#pragma once
/// \file
/// The smoothing-kernel family: the concept every kernel models, and the free
/// functions built on it. Models live in `sph/kernels/`.

#include <concepts>

#include <sphfem/core/space.hpp>

namespace sphfem::sph {

/// A smoothing kernel `W(r, h)` in the space `K::Space`: value and radial derivative
/// (both in SI units: 1/m^D and 1/m^(D+1)), support radius in units of `h`, and
/// `bind(h)`: the same functions of r at one h, with the h-only constants computed
/// once (what the pair loops call).
template <class K>
concept Kernel = SpaceLike<typename K::Space> &&
    requires(const K& k, typename K::Space::Scalar r, typename K::Space::Scalar h) {
      { k.value(r, h) } -> std::same_as<typename K::Space::Scalar>;       // W(r, h)
      { k.derivative(r, h) } -> std::same_as<typename K::Space::Scalar>;  // dW/dr
      { k.bind(h).value(r) } -> std::same_as<typename K::Space::Scalar>;
      { k.bind(h).derivative(r) } -> std::same_as<typename K::Space::Scalar>;
      { K::support } -> std::convertible_to<typename K::Space::Scalar>;   // support radius / h
    };

/// Gradient `∇_i W(|x_ij|, h)` with respect to `x_i` for the separation `x_ij = x_i - x_j`
/// (1/m^(D+1)); zero at `x_ij = 0`. Antisymmetric: `gradient(-x_ij) = -gradient(x_ij)`.
template <Kernel K>
[[nodiscard]] typename K::Space::Vector gradient(const K& kernel, const typename K::Space::Vector& x_ij,
                                                 typename K::Space::Scalar h) {
  using Scalar = typename K::Space::Scalar;
  const Scalar r = x_ij.norm();
  if (r <= Scalar(0)) return K::Space::Vector::Zero();
  return (kernel.derivative(r, h) / r) * x_ij;
}

/// Support radius `K::support * h`, m.
template <Kernel K>
[[nodiscard]] constexpr typename K::Space::Scalar support_radius(const K&, typename K::Space::Scalar h) {
  return static_cast<typename K::Space::Scalar>(K::support) * h;
}

}  // namespace sphfem::sph
