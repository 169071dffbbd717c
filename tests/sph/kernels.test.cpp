#include <doctest/doctest.h>

#include <cmath>

#include <sphfem/sph/kernel.hpp>
#include <sphfem/sph/kernels/cubic_spline.hpp>
#include <sphfem/sph/kernels/quintic_spline.hpp>
#include <sphfem/sph/kernels/wendland_c2.hpp>

using namespace sphfem;
using namespace sphfem::sph;

static_assert(Kernel<CubicSpline<Space2d>>);
static_assert(Kernel<WendlandC2<Space3d>>);
static_assert(Kernel<QuinticSpline<Space2f>>);
static_assert(!Kernel<int>);
static_assert(sizeof(CubicSpline<Space2d>) == 1);  // an empty policy

namespace {

/// ∫W over its support by the midpoint rule on a fine Cartesian grid (long double sums).
template <class K>
double integral(const K& k, double h) {
  constexpr int D = K::Space::dim;
  const double R = K::support * h;
  const int n = D == 2 ? 1200 : 160;  // cells per axis over [-R, R]
  const double d = 2 * R / n;
  long double sum = 0;
  if constexpr (D == 2) {
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) {
        const double x = -R + (i + 0.5) * d, y = -R + (j + 0.5) * d;
        sum += k.value(std::sqrt(x * x + y * y), h);
      }
    return static_cast<double>(sum) * d * d;
  } else {
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j)
        for (int l = 0; l < n; ++l) {
          const double x = -R + (i + 0.5) * d, y = -R + (j + 0.5) * d, z = -R + (l + 0.5) * d;
          sum += k.value(std::sqrt(x * x + y * y + z * z), h);
        }
    return static_cast<double>(sum) * d * d * d;
  }
}

/// Radial quadrature (composite Simpson in r, many intervals per piece): ∫ W dV.
template <class K>
double radial_integral(const K& k, double h) {
  constexpr int D = K::Space::dim;
  const double R = K::support * h;
  const int n = 60000;  // even; breakpoints at multiples of h fall on nodes
  const double dr = R / n;
  double s = 0;
  for (int i = 0; i <= n; ++i) {
    const double r = i * dr;
    const double shell = D == 2 ? 2 * M_PI * r : 4 * M_PI * r * r;
    const double w = (i == 0 || i == n) ? 1 : (i % 2 ? 4 : 2);
    s += w * shell * k.value(r, h);
  }
  return s * dr / 3;
}

}  // namespace

#define ALL_KERNELS                                                                                    \
  CubicSpline<Space2d>, CubicSpline<Space3d>, WendlandC2<Space2d>, WendlandC2<Space3d>,                  \
      QuinticSpline<Space2d>, QuinticSpline<Space3d>

TEST_CASE_TEMPLATE("Every kernel integrates to one", K, ALL_KERNELS) {
  const K k{};
  const double h = 0.013;
  // Radial Simpson quadrature: the 1e-6 requirement.
  CHECK(radial_integral(k, h) == doctest::Approx(1.0).epsilon(1e-6));
  // An independent Cartesian midpoint grid (limited by the kinks of the piecewise
  // kernel at the cell scale, so a looser 1e-3 check).
  CHECK(integral(k, h) == doctest::Approx(1.0).epsilon(1e-3));
}

TEST_CASE_TEMPLATE("Every kernel's derivative matches a central finite difference", K, ALL_KERNELS) {
  const K k{};
  const double h = 0.7;
  double worst = 0;
  for (double q = 0.013; q < K::support; q += 0.0371) {
    const double r = q * h, e = 1e-6 * h;
    const double fd = (k.value(r + e, h) - k.value(r - e, h)) / (2 * e);
    worst = std::max(worst, std::abs(fd - k.derivative(r, h)) / (k.value(0, h) / h));
  }
  CHECK(worst < 1e-7);
  // The gradient: finite difference of W(|x|) along each axis.
  using V = typename K::Space::Vector;
  const V x = V::LinSpaced(0.3 * h, 0.9 * h);
  const V g = gradient(k, x, h);
  for (int c = 0; c < K::Space::dim; ++c) {
    V xp = x, xm = x;
    xp[c] += 1e-6 * h;
    xm[c] -= 1e-6 * h;
    const double fd = (k.value(xp.norm(), h) - k.value(xm.norm(), h)) / (2e-6 * h);
    CHECK(fd == doctest::Approx(g[c]).epsilon(1e-6));
  }
}

TEST_CASE_TEMPLATE("Every kernel has compact support and is positive inside it", K, ALL_KERNELS) {
  const K k{};
  const double h = 0.02;
  CHECK(k.value(K::support * h, h) == 0.0);
  CHECK(k.value(K::support * h * 1.0001, h) == 0.0);
  CHECK(k.derivative(K::support * h, h) == 0.0);
  CHECK(k.value(10 * h, h) == 0.0);
  CHECK(support_radius(k, h) == doctest::Approx(K::support * h));
  for (double q = 0; q < K::support - 1e-9; q += 0.01) {
    CHECK(k.value(q * h, h) > 0.0);
    CHECK(k.derivative(q * h, h) <= 0.0);
  }
}

TEST_CASE_TEMPLATE("Every kernel's gradient is antisymmetric", K, ALL_KERNELS) {
  const K k{};
  using V = typename K::Space::Vector;
  const double h = 0.05;
  const V xi = V::LinSpaced(0.10, 0.13), xj = V::LinSpaced(0.12, 0.09);
  const V gij = gradient(k, V(xi - xj), h), gji = gradient(k, V(xj - xi), h);
  CHECK((gij + gji).norm() == 0.0);
  CHECK(gij.norm() > 0.0);
  CHECK(gradient(k, V::Zero(), h).norm() == 0.0);
}

TEST_CASE("The cubic spline has METHOD.md's normalisation") {
  const double h = 0.3;
  CHECK(CubicSpline<Space2d>{}.value(0, h) == doctest::Approx(10 / (7 * M_PI * h * h)));
  CHECK(CubicSpline<Space3d>{}.value(0, h) == doctest::Approx(1 / (M_PI * h * h * h)));
  CHECK(CubicSpline<Space2d>{}.value(1.5 * h, h) == doctest::Approx(10 / (7 * M_PI * h * h) / 4 * 0.125));
}
