// Configuration `central_difference` of sphfem-run (configurations.hpp): one instantiation per
// translation unit, so the configurations compile in parallel.
#include <sphfem/fem/elements/q4_eas.hpp>
#include <sphfem/fem/integrators/central_difference.hpp>
#include <sphfem/sph/kernels/cubic_spline.hpp>

#include "runner.hpp"

namespace sphfem_run {
RunResult run_central_difference(const sphfem::scenes::Scene& s, const RunOptions& o) {
  return run_scene<Policies<sph::CubicSpline<S>, sph::NoDiffusion, fem::Q4Eas<S>, fem::CentralDifference, fem::Rayleigh>>(s, o, "central_difference");
}
}  // namespace sphfem_run
