#pragma once
/// \file
/// No damping: an empty policy; the solver holds no damping matrix and runs no
/// damping arithmetic (checked by `sizeof` in the tests and by a benchmark).

#include <sphfem/fem/damping.hpp>

namespace sphfem::fem {

/// No structural damping (0 bytes).
struct NoDamping {
  static constexpr bool active = false;
  /// Nothing to check.
  void validate() const {}
};

}  // namespace sphfem::fem
