// Configuration `neo_hookean` of sphfem-run (configurations.hpp): one instantiation per
// translation unit, so the configurations compile in parallel.
#include <sphfem/fem/elements/q4_eas.hpp>
#include <sphfem/fem/integrators/wilson_theta.hpp>
#include <sphfem/sph/kernels/cubic_spline.hpp>

#include "runner.hpp"

namespace sphfem_run {
RunResult run_neo_hookean(const sphfem::scenes::Scene& s, const RunOptions& o) {
  return run_scene<Policies<sph::CubicSpline<S>, sph::NoDiffusion, fem::Q4Eas<S, fem::NeoHookeanLaw>, fem::WilsonTheta,
                            fem::Rayleigh>>(s, o, "neo_hookean");
}
}  // namespace sphfem_run
