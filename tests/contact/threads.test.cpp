// The coupled system gives the same bits on 1 and 2 threads: the fluid's pair sums
// are summed in a fixed chunk order, the segment search joins each thread's hits in
// order, and the blocked compliance solve does per column what the serial one does.
// A dam break on the paper's 10 mm plate, 800 coupled steps through the impact.
#include <doctest/doctest.h>

#include <algorithm>
#include <cstdio>
#include <vector>

#include <sphfem/contact/stability.hpp>
#include <sphfem/core/parallel.hpp>

#include "scenes.hpp"

using namespace scenes;

namespace {

struct State {
  std::vector<double> x, v, rho;  // by particle id
  VectorX u, vs;                  // plate displacement and velocity
  double transferred = 0;
  Index max_contacts = 0;
  double excess = 0, created = 0;  // the energy monitor's largest growth and the plate's own creation, of its scale
};

State run(int threads) {
  sphfem::set_num_threads(threads);
  const double g = 9.81, dx = 0.146 / 15;
  const sph::Tait eos{.rho0 = 1000, .c0 = sph::default_sound_speed(g, 0.292), .gamma = 7};
  sph::FluidParams<S> fp{.h = 1.33 * dx, .dx = dx, .gravity = V(0, -g),
                         .tank = {.box = sphfem::Box<S>{V(0, 0), V(4 * 0.146, 0.5)}}};
  // The column starts next to the plate, moving at 2 m/s, so the impact comes early.
  auto water = sph::water_block(sphfem::Box<S>{V(0.12, 0), V(0.266, 0.292)}, dx, eos, g);
  for (Index i = 0; i < water.size(); ++i) water.v().col(i) = V(2.0, 0);
  Fluid fluid(std::move(water), fp, eos);
  Plate plate = make_plate(coarse_plate());
  Coupled sys(fluid, plate);
  sys.set_structure_load(plate.structure().body_force(V(0, -g)));
  const double dt = 0.2 * fp.h / (eos.c0 + 2.0);
  State s;
  ct::CoupledMonitor<Coupled> monitor(sys, {.energy_tolerance = 1e30});  // records, never stops
  for (int k = 0; k < 800; ++k) s.max_contacts = std::max(s.max_contacts, monitor.step(sys, dt).contacts);
  s.excess = monitor.max_excess();
  s.created = monitor.max_structure_excess();
  const auto& pa = fluid.particles();
  const Index n = pa.size();
  s.x.assign(static_cast<std::size_t>(2 * n), 0);
  s.v.assign(static_cast<std::size_t>(2 * n), 0);
  s.rho.assign(static_cast<std::size_t>(n), 0);
  for (Index i = 0; i < n; ++i) {
    const auto id = static_cast<std::size_t>(pa.id()[i]);
    for (int c = 0; c < 2; ++c) {
      s.x[2 * id + c] = pa.x()(c, i);
      s.v[2 * id + c] = pa.v()(c, i);
    }
    s.rho[id] = pa.rho()[i];
  }
  s.u = plate.displacement();
  s.vs = plate.velocity();
  s.transferred = sys.transferred_energy();
  return s;
}

}  // namespace

TEST_CASE("A coupled dam break on a plate gives the same bits on 1 and 2 threads") {
  const int before = sphfem::num_threads();
  const State one = run(1);
  const State two = run(2);
  sphfem::set_num_threads(before);
  MESSAGE("up to ", one.max_contacts, " contacts per step; transferred ", one.transferred, " J/m (1 thread), ",
          two.transferred, " J/m (2 threads); energy growth ", one.excess, ", plate's own creation ", one.created,
          " of the releasable energy");
  REQUIRE(one.max_contacts > 3);  // the impact happened within the 800 steps (9 contacts at most here)
  CHECK(one.x == two.x);
  CHECK(one.v == two.v);
  CHECK(one.rho == two.rho);
  CHECK(one.u == two.u);
  CHECK(one.vs == two.vs);
  CHECK(one.transferred == two.transferred);
  CHECK(one.excess == two.excess);
  // The energy monitor's figures (fractions of the releasable energy): the pair
  // creates none (measured -2.1e-8); the plate's own creation, -(residual +
  // algorithmic), is 2.1e-4 (Wilson-theta with Rayleigh damping: the split of the
  // step's dissipation between the two is not exact, docs/validation.md).
  CHECK(one.excess < 1e-7);
  CHECK(one.created < 1e-3);
}
