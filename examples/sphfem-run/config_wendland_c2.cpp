// Configuration `wendland_c2` of sphfem-run (configurations.hpp): one instantiation per
// translation unit, so the configurations compile in parallel.
#include <sphfem/fem/elements/q4_eas.hpp>
#include <sphfem/fem/integrators/wilson_theta.hpp>
#include <sphfem/sph/kernels/wendland_c2.hpp>

#include "runner.hpp"

namespace sphfem_run {
RunResult run_wendland_c2(const sphfem::scenes::Scene& s, const RunOptions& o) {
  return run_scene<Policies<sph::WendlandC2<S>, sph::NoDiffusion, fem::Q4Eas<S>, fem::WilsonTheta, fem::Rayleigh>>(s, o, "wendland_c2");
}
}  // namespace sphfem_run
