#pragma once
/// \file
/// The size of what `ContactMechanics::reserve` allocates, as a formula that a
/// memory budget can evaluate before any structure exists.

#include <cmath>
#include <type_traits>

namespace sphfem::contact {

/// Bytes `ContactMechanics::reserve` keeps for a structure of `n_dofs` dofs, of
/// which `free_dofs` are unconstrained and `boundary_dofs` belong to boundary nodes
/// (all >= 0, whole numbers), in scalars of `scalar_bytes` bytes (8 for double): the
/// compliance columns n·b, the structure's blocked-solve scratch f·b + f·⌈b/2⌉ (when
/// the structure has `reserve_compliance_block`, as `fem::Solver` does; otherwise
/// pass `with_block = false`) and the contact solve's 2·n·b + 4·b². `T` is an
/// unsigned integer (exact) or a floating type (for estimates of sizes that might
/// not fit an integer).
template <class T>
[[nodiscard]] T reservation_bytes(T n_dofs, T free_dofs, T boundary_dofs, T scalar_bytes, bool with_block = true) {
  static_assert(std::is_floating_point_v<T> || std::is_unsigned_v<T>, "reservation_bytes: T must be unsigned or floating");
  const T n = n_dofs, f = free_dofs, b = boundary_dofs;
  T half = (b + 1) / 2;
  if constexpr (std::is_floating_point_v<T>) half = std::floor(half);
  const T block = with_block ? f * b + f * half : T(0);
  return (n * b + block + 2 * n * b + 4 * b * b) * scalar_bytes;
}

}  // namespace sphfem::contact
