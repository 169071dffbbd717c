#include <doctest/doctest.h>

#include <stdexcept>
#include <string>

#include <sphfem/core.hpp>

TEST_CASE("invalid names the place, the parameter, the rule and the value") {
  try {
    sphfem::require_positive(-1.0, "sph::Tait", "rho0");
    FAIL("no exception");
  } catch (const std::invalid_argument& e) {
    CHECK(std::string(e.what()) == "sphfem::sph::Tait: rho0 must be finite and > 0 (got -1)");
  }
  CHECK_THROWS_AS(sphfem::require_positive(std::nan(""), "x", "y"), std::invalid_argument);
  CHECK_NOTHROW(sphfem::require_non_negative(0.0, "x", "y"));
}

TEST_CASE("run_failure names step and time") {
  try {
    sphfem::run_failure("sph::Fluid", 12, 0.5, "particle 3 has NaN density");
    FAIL("no exception");
  } catch (const std::runtime_error& e) {
    CHECK(std::string(e.what()) == "sphfem::sph::Fluid: step 12, t = 0.5 s: particle 3 has NaN density");
  }
}

TEST_CASE_TEMPLATE("Space carries fixed-size Eigen types", S, sphfem::Space2d, sphfem::Space3f) {
  static_assert(sphfem::SpaceLike<S>);
  static_assert(S::Vector::RowsAtCompileTime == S::dim);
  typename S::Vector v = S::Vector::Ones();
  CHECK(v.sum() == doctest::Approx(S::dim));
}

TEST_CASE("Box validates and contains") {
  sphfem::Box<sphfem::Space2d> b{.lo = {0, 0}, .hi = {4, 3}};
  CHECK(b.contains(Eigen::Vector2d(4, 0)));
  CHECK_FALSE(b.contains(Eigen::Vector2d(4.01, 0)));
  sphfem::Box<sphfem::Space2d> bad{.lo = {0, 0}, .hi = {-1, 3}};
  CHECK_THROWS_AS(bad.validate("test", "tank"), std::invalid_argument);
}
