// Structural benchmarks on the paper's 10 mm plate (4 x 30 Q4Eas, 0.01 x 0.1 m,
// E = 5 MPa, rho = 1300, clamped at the bottom, dt = 2e-5 s as in the paper):
// element stiffness, assembly, factorisation, one full nonlinear Wilson-θ step
// with Rayleigh damping and with NoDamping, next to a hand-written damping-free
// Wilson-θ step (same algorithm, no policies) to show the policy overhead is zero.
#include <benchmark/benchmark.h>

#include <Eigen/SparseCholesky>

#include <sphfem/fem.hpp>
#include <sphfem/scenes/paper.hpp>

using S = sphfem::Space2d;
using sphfem::Index;
namespace fem = sphfem::fem;
using VectorX = Eigen::VectorXd;
using Eas = fem::Q4Eas<S>;

namespace {

constexpr double dt = sphfem::scenes::paper_dt;

// The paper's plate with its base at the origin, clamped at the bottom.
template <class E = Eas>
fem::Structure<S, E> plate() {
  sphfem::scenes::Plate spec = sphfem::scenes::paper_plate();
  spec.shape.x0 = 0;
  const fem::Rectangle<S> r = sphfem::scenes::plate_rectangle<S>(spec);
  fem::Constraints<S> c;
  c.clamp(r.edge_nodes(fem::Edge::bottom));
  return {fem::make_rectangle(r), sphfem::scenes::plate_material<S>(spec), c};
}

VectorX tip_load(const fem::Structure<S, Eas>& s) {
  VectorX f = VectorX::Zero(s.num_dofs());
  f[2 * s.mesh().nearest_node({0.01, 0.1})] = 50;
  return f;
}

template <class E>
void element_stiffness(benchmark::State& state) {
  Eigen::Matrix<double, 2, 4> X, u;
  X << 0, 0.0025, 0.0025, 0, 0, 0, 0.0033, 0.0033;
  u << 0, 1e-4, 2e-4, 1e-4, 0, 1e-5, 3e-5, 2e-5;
  const Eigen::Matrix3d C = sphfem::scenes::plate_material<S>(sphfem::scenes::paper_plate()).voigt();
  const auto cache = E::prepare(X, C, 1.0);
  typename E::Result r;
  for (auto _ : state) {
    E::template evaluate<true>(cache, C, u, true, r);
    benchmark::DoNotOptimize(r.K.data());
  }
  state.SetItemsProcessed(state.iterations());  // elements
}
BENCHMARK_TEMPLATE(element_stiffness, fem::Q4<S>);
BENCHMARK_TEMPLATE(element_stiffness, Eas);

void assembly(benchmark::State& state) {
  const auto s = plate();
  Eigen::SparseMatrix<double> K = s.pattern();
  VectorX u = 1e-4 * VectorX::Random(s.num_dofs()), f;
  double w;
  for (auto _ : state) {
    if (state.range(0)) s.assemble<true>(u, f, w, &K);
    else s.assemble<false>(u, f, w, nullptr);
    benchmark::DoNotOptimize(f.data());
  }
  state.SetItemsProcessed(state.iterations() * s.mesh().num_elements());  // elements
}
BENCHMARK(assembly)->Arg(1)->Arg(0)->ArgName("tangent");

void factorisation(benchmark::State& state) {
  const auto s = plate();
  Eigen::SparseMatrix<double> K = s.initial_stiffness() + (6 / (1.42 * 1.42 * dt * dt)) * s.mass();
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt;
  ldlt.analyzePattern(K);
  for (auto _ : state) {
    ldlt.factorize(K);
    benchmark::DoNotOptimize(ldlt.vectorD().data());
  }
  state.SetItemsProcessed(state.iterations() * K.rows());  // dofs
  state.counters["factor_nonzeros"] = static_cast<double>(ldlt.matrixL().nestedExpression().nonZeros());
}
BENCHMARK(factorisation);

// The mesh numbering (4 elements across, 30 along) is already banded; the
// natural ordering skips AMD's permutation of the matrix at each factorisation.
void factorisation_natural(benchmark::State& state) {
  const auto s = plate();
  Eigen::SparseMatrix<double> K = s.initial_stiffness() + (6 / (1.42 * 1.42 * dt * dt)) * s.mass();
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>, Eigen::Lower, Eigen::NaturalOrdering<int>> ldlt;
  ldlt.analyzePattern(K);
  for (auto _ : state) {
    ldlt.factorize(K);
    benchmark::DoNotOptimize(ldlt.vectorD().data());
  }
  state.SetItemsProcessed(state.iterations() * K.rows());  // dofs
  state.counters["factor_nonzeros"] = static_cast<double>(ldlt.matrixL().nestedExpression().nonZeros());
}
BENCHMARK(factorisation_natural);

template <class D>
void wilson_step(benchmark::State& state) {
  fem::SolverOptions opt;
  opt.newton.full = state.range(0) != 0;
  D damping{};
  if constexpr (std::is_same_v<D, fem::Rayleigh>) damping = {.alpha0 = 15, .alpha1 = 5e-4};
  fem::Solver<S, Eas, fem::WilsonTheta, D> s(plate(), {}, damping, opt);
  const VectorX f = tip_load(s.structure());
  int iterations = 0;
  for (auto _ : state) {
    s.step(dt, f);
    iterations += s.last_iterations();
  }
  state.SetItemsProcessed(state.iterations());  // steps
  state.counters["newton_iterations"] = benchmark::Counter(iterations, benchmark::Counter::kAvgIterations);
}
BENCHMARK_TEMPLATE(wilson_step, fem::Rayleigh)->Arg(0)->Arg(1)->ArgName("full_newton")->Unit(benchmark::kMicrosecond);
BENCHMARK_TEMPLATE(wilson_step, fem::NoDamping)->Arg(0)->Arg(1)->ArgName("full_newton")->Unit(benchmark::kMicrosecond);

// The same nonlinear Wilson-θ step written out by hand without any policy
// (modified Newton, tangent from the start of the step, no damping).
void hand_written_step(benchmark::State& state) {
  const auto s = plate();
  const double theta = 1.42, tau = theta * dt;
  const double a_u = 6 / (tau * tau);
  const Index nf = s.num_free();
  VectorX u = VectorX::Zero(nf), v = u, a = u, fn = VectorX::Zero(nf);
  const VectorX f1 = s.restrict(tip_load(s));
  Eigen::SparseMatrix<double> K = s.pattern(), Kh = s.pattern();
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt;
  ldlt.analyzePattern(Kh);
  VectorX fi;
  double w;
  int iterations = 0;
  for (auto _ : state) {
    VectorX ufull = s.expand(u, s.prescribed());
    s.assemble<true>(ufull, fi, w, &K);
    for (Index i = 0; i < Kh.nonZeros(); ++i) Kh.valuePtr()[i] = K.valuePtr()[i] + a_u * s.mass().valuePtr()[i];
    ldlt.factorize(Kh);
    VectorX fr = s.restrict(fi);
    const VectorX fs = fn + theta * (f1 - fn);
    VectorX us = u;
    double last = 0;
    for (int it = 0; it < 40; ++it) {
      if (it > 0) {
        ufull = s.expand(us, s.prescribed());
        s.assemble<false>(ufull, fi, w, nullptr);
        fr = s.restrict(fi);
      }
      const VectorX du = us - u;
      const VectorX as = a_u * du - (6 / tau) * v - 2 * a;
      const VectorX Ma = s.mass() * as;
      const VectorX r = fs - Ma - fr;
      const double scale = std::max({fs.cwiseAbs().maxCoeff(), fr.cwiseAbs().maxCoeff(), Ma.cwiseAbs().maxCoeff()});
      if (r.cwiseAbs().maxCoeff() <= 1e-8 * scale && last <= std::max(1e-8 * du.cwiseAbs().maxCoeff(), 1e-15 * s.size())) {
        const VectorX da = (as - a) / theta;
        u = u + dt * v + (dt * dt / 2) * a + (dt * dt / 6) * da;
        v = v + dt * a + (dt / 2) * da;
        a = a + da;
        break;
      }
      const VectorX d = ldlt.solve(r);
      last = d.cwiseAbs().maxCoeff();
      us += d;
      ++iterations;
    }
    fn = f1;
    benchmark::DoNotOptimize(u.data());
  }
  state.SetItemsProcessed(state.iterations());  // steps
  state.counters["newton_iterations"] = benchmark::Counter(iterations, benchmark::Counter::kAvgIterations);
}
BENCHMARK(hand_written_step)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
