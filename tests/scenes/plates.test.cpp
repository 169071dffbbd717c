// The scene builders for several plates (include/sphfem/scenes/build.hpp): each plate
// its own material group, its damping fitted to its own modes, and the rigid solids
// at rest among the structure's walls.
#include <doctest/doctest.h>

#include <sphfem/fem.hpp>
#include <sphfem/scenes/build.hpp>

namespace sc = sphfem::scenes;
namespace fem = sphfem::fem;
using S = sphfem::Space2d;
using Eas = fem::Q4Eas<S>;

namespace {
// The paper's plate at x = 0.4 m and a stiffer, denser one at x = 0.6 m.
sc::Scene two_plates() {
  sc::Scene s;
  s.plates = {sc::paper_plate(), sc::paper_plate()};
  s.plates[1].shape.x0 = 0.595;
  s.plates[1].material = {.E = 2e7, .nu = 0.4, .rho = 1800};
  s.plates[1].damping = {.type = sc::DampingType::zeta, .zeta = 0.03, .mode_i = 1, .mode_j = 3};
  sc::validate(s);
  return s;
}
sc::Scene only(const sc::Scene& s, std::size_t k) {
  sc::Scene one = s;
  one.plates = {s.plates[k]};
  return one;
}
}  // namespace

TEST_CASE("Plates: each plate of a scene is a material group of its own, with its own material") {
  const sc::Scene s = two_plates();
  const fem::Structure<S, Eas> st = sc::plate_mesh<S>(s).structure<Eas>();
  REQUIRE(st.num_groups() == 2);
  CHECK(st.materials()[0].E == 5e6);
  CHECK(st.materials()[1].E == 2e7);
  CHECK(st.materials()[1].rho == 1800);
  CHECK(st.element_group(0) == 0);
  CHECK(st.element_group(st.mesh().num_elements() - 1) == 1);
  // The lowest frequencies of the pair are those of the plates alone, interleaved.
  const Eigen::VectorXd w = st.natural_frequencies(2).cast<double>();
  const double w0 = sc::plate_mesh<S>(only(s, 0)).structure<Eas>().natural_frequencies(1)[0];
  const double w1 = sc::plate_mesh<S>(only(s, 1)).structure<Eas>().natural_frequencies(1)[0];
  MESSAGE("first modes alone: ", w0 / (2 * M_PI), " Hz and ", w1 / (2 * M_PI), " Hz");
  CHECK(w[0] == doctest::Approx(std::min(w0, w1)).epsilon(1e-9));
  CHECK(w[1] == doctest::Approx(std::max(w0, w1)).epsilon(1e-9));
}

TEST_CASE("Plates: each plate's damping ratio is fitted to its own modes; one pair when all agree") {
  const sc::Scene s = two_plates();
  const fem::Structure<S, Eas> st = sc::plate_mesh<S>(s).structure<Eas>();
  const auto rc = sc::plate_rayleigh(s, st);
  REQUIRE(rc.size() == 2);
  for (std::size_t k = 0; k < 2; ++k) {
    const sc::Damping& d = s.plates[k].damping;
    const Eigen::VectorXd w = sc::plate_mesh<S>(only(s, k)).structure<Eas>().natural_frequencies(3).cast<double>();
    const fem::RayleighCoefficients want = fem::rayleigh_from_ratio(d.zeta, w[d.mode_i - 1], w[d.mode_j - 1]);
    CHECK(rc[k].alpha0 == doctest::Approx(want.alpha0).epsilon(1e-12));
    CHECK(rc[k].alpha1 == doctest::Approx(want.alpha1).epsilon(1e-12));
    // The damping ratio that pair gives at the plate's own mode i is zeta.
    const double wi = w[d.mode_i - 1];
    CHECK(rc[k].alpha0 / (2 * wi) + rc[k].alpha1 * wi / 2 == doctest::Approx(d.zeta).epsilon(1e-9));
  }
  const fem::Rayleigh two = sc::rayleigh_policy(rc);
  CHECK(two.groups.size() == 2);
  // Two equal plates get one pair, fitted to one plate's modes (not to the pair's,
  // whose first two modes are the same frequency twice).
  sc::Scene same = s;
  same.plates[1] = s.plates[0];
  same.plates[1].shape.x0 = 0.595;
  const auto rs = sc::plate_rayleigh(same, sc::plate_mesh<S>(same).structure<Eas>());
  const fem::Rayleigh one = sc::rayleigh_policy(rs);
  CHECK(one.groups.empty());
  CHECK(one.alpha0 == rc[0].alpha0);
  CHECK(one.alpha1 == rc[0].alpha1);
  // An undamped plate beside a damped one: zero for it.
  same.plates[1].damping = {};
  const auto ru = sc::plate_rayleigh(same, sc::plate_mesh<S>(same).structure<Eas>());
  CHECK(ru[1].alpha0 == 0);
  CHECK(ru[1].alpha1 == 0);
  CHECK(sc::rayleigh_policy(ru).groups.size() == 2);
}

TEST_CASE("Plates: the structure's walls are the tank's solid walls and the rigid solids at rest") {
  sc::Scene s = two_plates();
  s.solids.push_back({.vertices = {{0.1, 0.0}, {0.15, 0.0}, {0.15, 0.05}}});
  s.solids.push_back({.vertices = {{0.25, 0.0}, {0.3, 0.0}, {0.3, 0.05}, {0.25, 0.05}}, .times = {0.0, 1.0},
                      .offsets = {{0.0, 0.0}, {0.0, 0.1}}});
  s.solids.push_back({.vertices = {{0.7, 0.0}, {0.75, 0.0}, {0.75, 0.02}, {0.7, 0.02}}});
  sc::validate(s);
  const fem::RigidWalls<S> w = sc::structure_walls<S>(s);
  CHECK(w.walls[0]);   // left
  CHECK(w.walls[1]);   // right
  CHECK(w.walls[2]);   // bottom
  CHECK(!w.walls[3]);  // open top
  REQUIRE(w.solids.size() == 2);  // the moving one is left out
  CHECK(w.solids[0].vertices.size() == 3);
  CHECK(w.solids[1].vertices.front() == S::Vector(0.7, 0.0));
}

TEST_CASE("A moving tank: the frame's gravity is g - a(t), a = -A w^2 sin(w t + phase); a tank at rest keeps g") {
  sc::Scene s = two_plates();
  CHECK(sc::frame_gravity<S>(s, 0.3) == S::Vector(0.0, -9.81));
  s.tank.motion_amplitude = {0.01, 0.002};
  s.tank.motion_omega = 5.0;
  s.tank.motion_phase = 0.25;
  const double t = 0.3, f = 25.0 * std::sin(5.0 * t + 0.25);
  const S::Vector g = sc::frame_gravity<S>(s, t);
  CHECK(g[0] == doctest::Approx(0.01 * f).epsilon(1e-14));
  CHECK(g[1] == doctest::Approx(-9.81 + 0.002 * f).epsilon(1e-14));
  // The fluid starts with the frame's gravity at t = 0.
  CHECK(sc::fluid_params<S>(s).gravity == sc::frame_gravity<S>(s, 0.0));
}

TEST_CASE("Plates: each plate its own element (scenes::PlateElements), its damping fitted to its own element's modes") {
  sc::Scene s = two_plates();
  s.plates[1].element = sc::ElementType::q4;
  sc::validate(s);
  using Per = sc::PlateElements<S>;
  const fem::Structure<S, Per> st = sc::plate_mesh<S>(s).structure<Per>();
  CHECK(st.element_kind(0) == static_cast<int>(sc::ElementType::q4_eas));
  CHECK(st.element_kind(st.mesh().num_elements() - 1) == static_cast<int>(sc::ElementType::q4));
  const double w0 = sc::plate_mesh<S>(only(s, 0)).structure<Eas>().natural_frequencies(1)[0];
  const fem::Structure<S, fem::Q4<S>> q4 = sc::plate_mesh<S>(only(s, 1)).structure<fem::Q4<S>>();
  const double w1 = q4.natural_frequencies(1)[0];
  const double w1_eas = sc::plate_mesh<S>(only(s, 1)).structure<Eas>().natural_frequencies(1)[0];
  MESSAGE("first modes alone: ", w0 / (2 * M_PI), " Hz (Q4-EAS) and ", w1 / (2 * M_PI), " Hz (Q4; ", w1_eas / (2 * M_PI),
          " Hz in Q4-EAS)");
  REQUIRE(w1 > 1.02 * w1_eas);  // the plain quad locks (4 % stiffer here): the elements differ
  const Eigen::VectorXd w = st.natural_frequencies(2).cast<double>();
  CHECK(w[0] == doctest::Approx(std::min(w0, w1)).epsilon(1e-9));
  CHECK(w[1] == doctest::Approx(std::max(w0, w1)).epsilon(1e-9));
  // Plate 1's zeta is fitted to its Q4 modes.
  const auto rc = sc::plate_rayleigh(s, st);
  const sc::Damping& d = s.plates[1].damping;
  const Eigen::VectorXd wq = q4.natural_frequencies(3).cast<double>();
  const fem::RayleighCoefficients want = fem::rayleigh_from_ratio(d.zeta, wq[d.mode_i - 1], wq[d.mode_j - 1]);
  CHECK(rc[1].alpha0 == doctest::Approx(want.alpha0).epsilon(1e-12));
  CHECK(rc[1].alpha1 == doctest::Approx(want.alpha1).epsilon(1e-12));
}
