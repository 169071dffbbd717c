// A downstream project: one include, one target. The body is the README's
// "Using it" snippet (kept in sync by hand), run for 50 steps.
#include <sphfem/sphfem.hpp>

#include <iostream>

int main() {
  using namespace sphfem;
  using S = Space2d;
  sph::Tait eos{.rho0 = 1000, .c0 = sph::default_sound_speed(9.81, 2.0)};
  sph::FluidParams<S> params{.h = 1.33 * 0.02, .dx = 0.02, .gravity = {0, -9.81},
                             .tank = {.box = {.lo = {0, 0}, .hi = {4, 3}}}};
  sph::Fluid<S> fluid(sph::water_block<S>({.lo = {0, 0}, .hi = {1, 2}}, 0.02, eos, 9.81), params, eos);
  while (fluid.step_count() < 50) fluid.step(2e-5);
  std::cout << "sphfem consumer: " << fluid.particles().size() << " particles, t = " << fluid.time() << " s\n";
  return fluid.particles().size() == 5000 ? 0 : 1;
}
