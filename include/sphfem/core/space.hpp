#pragma once
/// \file
/// The dimension policy: one template argument carries the spatial dimension and
/// the scalar type through the whole library.

#include <concepts>
#include <cstddef>
#include <type_traits>
#include <utility>

#include <Eigen/Core>

namespace sphfem {

/// Signed index type for particles, nodes, elements and degrees of freedom.
using Index = std::ptrdiff_t;

/// Spatial dimension `D` (2 or 3) and scalar type `S` (float or double).
/// `Vector` and `Matrix` are fixed-size Eigen types, so per-particle arithmetic
/// never allocates.
template <int D, class S = double>
struct Space {
  static_assert(D == 2 || D == 3, "sphfem::Space: D must be 2 or 3");
  static_assert(std::is_floating_point_v<S>, "sphfem::Space: Scalar must be float or double");
  /// Spatial dimension.
  static constexpr int dim = D;
  /// Floating-point type of every field.
  using Scalar = S;
  /// Position, velocity, force: a fixed-size column of `D` scalars.
  using Vector = Eigen::Matrix<S, D, 1>;
  /// Stress, deformation gradient: a fixed-size `D × D` matrix.
  using Matrix = Eigen::Matrix<S, D, D>;
  /// Integer cell coordinates.
  using IVector = Eigen::Matrix<Index, D, 1>;
};

/// Calls `f(std::integral_constant<int, k>{})` for k = 0, ..., N-1, unrolled at
/// compile time. For the component loops of the hot pair sums over small
/// `std::array`s: with constant indices the compiler keeps the arrays in registers
/// from its first passes on and can pack the components into vector instructions;
/// a run-time `for (int k ...)` is unrolled only after that, and the accumulators
/// then stay scalar (measured: 27 against 22 instructions per pair, 2-D force pass).
template <int N, class F>
constexpr void unroll(F&& f) {
  [&]<int... k>(std::integer_sequence<int, k...>) { (f(std::integral_constant<int, k>{}), ...); }(
      std::make_integer_sequence<int, N>{});
}

/// A model of the dimension policy (any `Space<D, S>`).
template <class T>
concept SpaceLike = requires {
  { T::dim } -> std::convertible_to<int>;
  typename T::Scalar;
  typename T::Vector;
  typename T::Matrix;
} && std::is_floating_point_v<typename T::Scalar>;

/// The paper's setting: 2-D, double precision.
using Space2d = Space<2, double>;
/// 3-D, double precision.
using Space3d = Space<3, double>;
/// 2-D, single precision (for the speed comparison with single-precision peers).
using Space2f = Space<2, float>;
/// 3-D, single precision.
using Space3f = Space<3, float>;

}  // namespace sphfem
