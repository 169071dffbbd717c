#pragma once
/// \file
/// OpenMP seam. The library builds without OpenMP (serial); with it, loops over
/// particles are shared among threads. Pair loops never use atomics: a pair's
/// contributions go to buffers owned by fixed chunks of particles and are summed in
/// chunk order (sph::Fluid), so results do not depend on the number of threads.

#ifdef _OPENMP
#include <omp.h>
#define SPHFEM_PRAGMA(x) _Pragma(#x)
#else
#define SPHFEM_PRAGMA(x)
#endif

/// Parallel for over the following loop, static schedule (deterministic partition).
#define SPHFEM_OMP_FOR SPHFEM_PRAGMA(omp parallel for schedule(static))

namespace sphfem {

/// Sets the number of threads for later parallel loops (n >= 1; ignored without OpenMP).
inline void set_num_threads(int n) {
#ifdef _OPENMP
  if (n >= 1) omp_set_num_threads(n);
#else
  (void)n;
#endif
}

/// Number of threads a parallel loop would use now (1 without OpenMP).
[[nodiscard]] inline int num_threads() {
#ifdef _OPENMP
  return omp_get_max_threads();
#else
  return 1;
#endif
}

/// Index of the calling thread in the current team (0 outside a parallel region).
[[nodiscard]] inline int thread_index() {
#ifdef _OPENMP
  return omp_get_thread_num();
#else
  return 0;
#endif
}

/// Size of the current team (1 outside a parallel region).
[[nodiscard]] inline int team_size() {
#ifdef _OPENMP
  return omp_get_num_threads();
#else
  return 1;
#endif
}

}  // namespace sphfem
