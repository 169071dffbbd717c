// Configuration `q4` of sphfem-run (configurations.hpp): one instantiation per
// translation unit, so the configurations compile in parallel.
#include <sphfem/fem/elements/q4.hpp>
#include <sphfem/fem/integrators/wilson_theta.hpp>
#include <sphfem/sph/kernels/cubic_spline.hpp>

#include "runner.hpp"

namespace sphfem_run {
RunResult run_q4(const sphfem::scenes::Scene& s, const RunOptions& o) {
  return run_scene<Policies<sph::CubicSpline<S>, sph::NoDiffusion, fem::Q4<S>, fem::WilsonTheta, fem::Rayleigh>>(s, o, "q4");
}
}  // namespace sphfem_run
