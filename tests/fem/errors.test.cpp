// Bad input is rejected before any work with std::invalid_argument and the
// standard message "sphfem::<where>: <param> must <rule> (got <value>)".
#include <doctest/doctest.h>

#include <stdexcept>
#include <string>

#include <sphfem/fem.hpp>

using S = sphfem::Space2d;
using sphfem::Index;
namespace fem = sphfem::fem;
using VectorX = Eigen::VectorXd;

namespace {
std::string message_of(auto&& f) {
  try {
    f();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "no std::invalid_argument";
}
fem::Mesh<S> square() {
  Eigen::Matrix<double, 2, Eigen::Dynamic> x(2, 4);
  x << 0, 1, 1, 0, 0, 0, 1, 1;
  return fem::Mesh<S>(x, {{0, 1, 2, 3}});
}
fem::Constraints<S> base() {
  fem::Constraints<S> c;
  c.clamp(0).clamp(1);
  return c;
}
}  // namespace

TEST_CASE("bad material parameters are rejected with the standard message") {
  auto make = [](fem::StVenantKirchhoff<S> m) { return [m] { fem::Structure<S, fem::Q4<S>> s(square(), m, base()); }; };
  CHECK(message_of(make({.E = 0, .nu = 0.3, .rho = 1})) ==
        "sphfem::fem::StVenantKirchhoff: E must be finite and > 0 (got 0)");
  CHECK(message_of(make({.E = -1, .nu = 0.3, .rho = 1})).find("E must be finite and > 0") != std::string::npos);
  CHECK(message_of(make({.E = 1, .nu = 0.5, .rho = 1})) ==
        "sphfem::fem::StVenantKirchhoff: nu must be in (-1, 0.5) (got 0.5)");
  CHECK(message_of(make({.E = 1, .nu = -1, .rho = 1})).find("nu must be in (-1, 0.5)") != std::string::npos);
  CHECK(message_of(make({.E = 1, .nu = 0.3, .rho = 0})) ==
        "sphfem::fem::StVenantKirchhoff: rho must be finite and > 0 (got 0)");
  CHECK(message_of(make({.E = 1, .nu = 0.3, .rho = 1, .thickness = -1})).find("thickness must") != std::string::npos);
  CHECK(message_of(make({.E = 1, .nu = 0.3, .rho = 1})) == "no std::invalid_argument");
}

TEST_CASE("bad integrator and damping parameters are rejected") {
  const fem::StVenantKirchhoff<S> m{.E = 1e3, .nu = 0.3, .rho = 1};
  using St = fem::Structure<S, fem::Q4<S>>;
  CHECK(message_of([&] { fem::Solver<S, fem::Q4<S>> s(St(square(), m, base()), fem::WilsonTheta{.theta = 0.9}); }) ==
        "sphfem::fem::WilsonTheta: theta must be >= 1 (got 0.9)");
  CHECK(message_of([&] {
          fem::Solver<S, fem::Q4<S>, fem::WilsonTheta, fem::RayleighModal> s(St(square(), m, base()), {}, {.zeta = -0.1});
        }) == "sphfem::fem::RayleighModal: zeta must be finite and >= 0 (got -0.1)");
  CHECK(message_of([&] {
          fem::Solver<S, fem::Q4<S>, fem::WilsonTheta, fem::Rayleigh> s(St(square(), m, base()), {}, {.alpha0 = -1});
        }).find("alpha0 must be finite and >= 0") != std::string::npos);
  CHECK(message_of([&] { fem::Solver<S, fem::Q4<S>> s(St(square(), m, base()), {}, {}, {.newton = {.max_iterations = 0}}); })
            .find("max_iterations must be >= 1") != std::string::npos);
  CHECK(message_of([&] {
          fem::Solver<S, fem::Q4<S>> s(St(square(), m, base()));
          (void)s.compliance(VectorX::Zero(8));
        }).find("begin_step must be called first") != std::string::npos);
  CHECK(message_of([&] {
          fem::Solver<S, fem::Q4<S>> s(St(square(), m, base()));
          s.commit();
        }).find("solve_step must be called first") != std::string::npos);
  CHECK(message_of([&] {
          fem::Solver<S, fem::Q4<S>> s(St(square(), m, base()));
          s.begin_step(0);
        }) == "sphfem::fem::Solver::begin_step: dt must be finite and > 0 (got 0)");
  CHECK(message_of([&] {
          fem::Solver<S, fem::Q4<S>> s(St(square(), m, base()));
          s.begin_step(1e-3);
          s.solve_step(VectorX::Zero(3));
        }).find("f_end must have num_dofs() = 8 entries (got 3)") != std::string::npos);
  // The output block of the blocked compliance solves must be num_dofs() × loads.
  CHECK(message_of([&] {
          fem::Solver<S, fem::Q4<S>> s(St(square(), m, base()));
          s.begin_step(1e-3);
          Eigen::MatrixXd out(8, 1);
          s.compliance_columns_into({4, 5}, out);
        }) == "sphfem::fem::Solver::compliance_columns_into: out size must be num_dofs() × loads = 8 × 2 (got 8 × 1)");
  CHECK(message_of([&] {
          fem::Solver<S, fem::Q4<S>> s(St(square(), m, base()));
          s.begin_step(1e-3);
          Eigen::MatrixXd out(7, 1);
          s.compliance_block_into(Eigen::MatrixXd::Zero(8, 1), out);
        }) == "sphfem::fem::Solver::compliance_block_into: out size must be num_dofs() × loads = 8 × 1 (got 7 × 1)");
}

TEST_CASE("bad meshes and missing constraints are rejected") {
  const fem::StVenantKirchhoff<S> m{.E = 1e3, .nu = 0.3, .rho = 1};
  Eigen::Matrix<double, 2, Eigen::Dynamic> x(2, 4);
  x << 0, 1, 2, 3, 0, 0, 0, 0;  // all on a line: zero area
  CHECK(message_of([&] { fem::Mesh<S> mesh(x, {{0, 1, 2, 3}}); }).find("element 0 corner area must be > 0") !=
        std::string::npos);
  x << 0, 0, 1, 1, 0, 1, 1, 0;  // clockwise
  CHECK(message_of([&] { fem::Mesh<S> mesh(x, {{0, 1, 2, 3}}); }).find("counter-clockwise") != std::string::npos);
  CHECK(message_of([&] { fem::Mesh<S> mesh(x, {{0, 1, 2, 4}}); }).find("node must be in [0, 4) (got 4)") !=
        std::string::npos);
  CHECK(message_of([&] { (void)fem::make_rectangle<S>({.width = 1, .height = 0}); }) ==
        "sphfem::fem::Rectangle: height must be finite and > 0 (got 0)");
  CHECK(message_of([&] { fem::Structure<S, fem::Q4<S>> s(square(), m, {}); })
            .find("constraints must be non-empty") != std::string::npos);
  fem::Constraints<S> one;
  one.clamp(0);  // a rotation about node 0 is still free
  CHECK(message_of([&] { fem::Structure<S, fem::Q4<S>> s(square(), m, one); })
            .find("constraints must remove every rigid-body motion") != std::string::npos);
  fem::Constraints<S> far;
  far.clamp(7);
  CHECK(message_of([&] { fem::Structure<S, fem::Q4<S>> s(square(), m, far); }).find("constrained dof must be in [0, 8)") !=
        std::string::npos);
}
