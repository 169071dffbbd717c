#pragma once
/// \file
/// Axis-aligned boxes: tanks, water blocks, domains.

#include <sphfem/core/error.hpp>
#include <sphfem/core/space.hpp>

namespace sphfem {

/// An axis-aligned box `[lo, hi]` in metres.
template <SpaceLike S>
struct Box {
  using Vector = typename S::Vector;
  Vector lo = Vector::Zero();  ///< lower corner, m
  Vector hi = Vector::Zero();  ///< upper corner, m

  /// Edge lengths, m.
  [[nodiscard]] Vector size() const { return hi - lo; }
  /// True when `x` lies in the closed box.
  [[nodiscard]] bool contains(const Vector& x) const {
    return (x.array() >= lo.array()).all() && (x.array() <= hi.array()).all();
  }
  /// Throws `std::invalid_argument` unless every edge is > 0.
  void validate(std::string_view where, std::string_view name) const {
    for (int k = 0; k < S::dim; ++k)
      require(hi[k] > lo[k], where, name, "have hi > lo on every axis", detail::cat("axis ", k, ": lo = ", lo[k], ", hi = ", hi[k]));
  }
};

}  // namespace sphfem
