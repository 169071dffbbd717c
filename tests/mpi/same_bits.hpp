#pragma once
// A check the MPI test programs share: two gathered particle sets (in id order) that
// must be one state bit for bit, as a run resumed from checkpoints and the run it
// continues.
#include <sphfem/core/space.hpp>
#include <sphfem/sph/particles.hpp>

/// Whether `a` and `b` hold the same particles in the same order with the same bits
/// of x, v, ρ and a (sizes must match).
template <class S>
bool same_bits(const sphfem::sph::Particles<S>& a, const sphfem::sph::Particles<S>& b) {
  if (a.size() != b.size()) return false;
  for (sphfem::Index i = 0; i < a.size(); ++i)
    if (!(a.id()[i] == b.id()[i] && a.x().col(i) == b.x().col(i) && a.v().col(i) == b.v().col(i) &&
          a.rho()[i] == b.rho()[i] && a.a().col(i) == b.a().col(i)))
      return false;
  return true;
}
