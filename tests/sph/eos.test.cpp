// The equations of state against their formulas (METHOD.md §1), and the bound Tait
// (constants computed once, what the fluid calls per particle) against the plain one.
#include <doctest/doctest.h>

#include <cmath>
#include <type_traits>
#include <vector>

#include <sphfem/sph.hpp>

using namespace sphfem::sph;

TEST_CASE("Tait follows B((rho/rho0)^gamma - 1) and c0 (rho/rho0)^((gamma-1)/2), and inverts") {
  for (const double gamma : {7.0, 1.0, 2.0, 7.5, 3.3, 16.0, 17.0}) {
    CAPTURE(gamma);
    const Tait eos{.rho0 = 1000, .c0 = 25, .gamma = gamma};
    const double B = 1000 * 25 * 25 / gamma;
    CHECK(eos.pressure(1000.0) == 0);
    CHECK(eos.sound_speed(1000.0) == doctest::Approx(25).epsilon(1e-15));
    for (const double rho : {500.0, 990.0, 1003.7, 1010.0, 2000.0}) {
      CAPTURE(rho);
      CHECK(eos.pressure(rho) == doctest::Approx(B * (std::pow(rho / 1000, gamma) - 1)).epsilon(1e-13));
      CHECK(eos.sound_speed(rho) == doctest::Approx(25 * std::pow(rho / 1000, (gamma - 1) / 2)).epsilon(1e-13));
      CHECK(eos.density(eos.pressure(rho)) == doctest::Approx(rho).epsilon(1e-12));
    }
  }
}

TEST_CASE("The bound Tait gives the plain Tait's values bit for bit, in double and float") {
  for (const double gamma : {7.0, 1.0, 2.0, 7.5, 3.3, 16.0, 17.0}) {
    CAPTURE(gamma);
    const Tait eos{.rho0 = 998.2, .c0 = 31.3, .gamma = gamma};
    const auto bound = bind_eos(eos);
    std::vector<double> rhos;
    for (int k = 0; k <= 200; ++k) rhos.push_back(900.0 + k);
    rhos.push_back(1e-3);
    rhos.push_back(5e3);
    for (const double rho : rhos) {
      CAPTURE(rho);
      CHECK(bound.pressure(rho) == eos.pressure(rho));
      CHECK(bound.sound_speed(rho) == eos.sound_speed(rho));
      const auto rf = static_cast<float>(rho);
      CHECK(bound.pressure(rf) == eos.pressure(rf));
      CHECK(bound.sound_speed(rf) == eos.sound_speed(rf));
    }
  }
  // A model without bind() is used as it is.
  const Linear lin{.rho0 = 1000, .c0 = 20};
  const auto same = bind_eos(lin);
  CHECK(same.pressure(1010.0) == lin.pressure(1010.0));
  CHECK(same.sound_speed(1010.0) == 20);
}

TEST_CASE("visit_eos hands loops Tait's compile-time form for gamma = 7 and the bound form otherwise, same bits") {
  for (const double gamma : {7.0, 6.0, 7.5, 1.0}) {
    CAPTURE(gamma);
    const Tait eos{.rho0 = 998.2, .c0 = 31.3, .gamma = gamma};
    const auto bound = bind_eos(eos);
    const bool fixed = visit_eos(bound, [](const auto& form) {
      return std::is_same_v<std::decay_t<decltype(form)>, Tait::Fixed<7, 6>>;
    });
    CHECK(fixed == (gamma == 7.0));
    long long differ = 0;
    for (int k = 0; k <= 400; ++k) {
      const double rho = 800.0 + k;
      const auto rf = static_cast<float>(rho);
      differ += visit_eos(bound, [&](const auto& form) {
        return (form.pressure(rho) != eos.pressure(rho)) + (form.sound_speed(rho) != eos.sound_speed(rho)) +
               (form.pressure(rf) != eos.pressure(rf)) + (form.sound_speed(rf) != eos.sound_speed(rf));
      });
    }
    CHECK(differ == 0);
  }
  // A model without visit() is passed through as it is.
  const Linear lin{.rho0 = 1000, .c0 = 20};
  CHECK(visit_eos(lin, [](const auto& form) { return form.pressure(1010.0); }) == lin.pressure(1010.0));
}
