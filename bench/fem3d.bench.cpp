// 3-D structural benchmarks (docs/3d.md): one element's tangent (Hex8, Hex8Eas),
// the assembly of a 50 x 20 x 10 block of Hex8Eas (10^4 elements, 35 343 dofs),
// one nonlinear Wilson-θ step of that block with Rayleigh damping (Newton,
// sparse LDLᵀ), clamped at x = 0 under a load at the free end; and the 8 lowest
// natural frequencies of a clamped strip of 20 x 4 x 2 and 20 x 8 x 4 Hex8Eas
// (900 and 2 700 free dofs), dense against subspace iteration.
#include <benchmark/benchmark.h>

#include <sphfem/fem.hpp>

using S = sphfem::Space3d;
using V = S::Vector;
using sphfem::Index;
namespace fem = sphfem::fem;
using VectorX = Eigen::VectorXd;
using Eas = fem::Hex8Eas<S>;

namespace {

// The paper's rubber (E = 5 MPa, nu = 0.45, rho = 1300) as a 0.5 x 0.2 x 0.1 m block.
const fem::StVenantKirchhoff<S> rubber{.E = 5e6, .nu = 0.45, .rho = 1300};
const fem::Block<S> block{.size = V(0.5, 0.2, 0.1), .nx = 50, .ny = 20, .nz = 10};

template <class E = Eas>
fem::Structure<S, E> structure() {
  fem::Constraints<S> c;
  c.clamp(block.face_nodes(fem::Face::x_lo));
  return {fem::make_block(block), rubber, c};
}

VectorX end_load(Index dofs) {
  VectorX f = VectorX::Zero(dofs);
  const auto face = block.face_nodes(fem::Face::x_hi);
  for (const Index n : face) f[3 * n + 2] = -200.0 / double(face.size());
  return f;
}

template <class E>
void element_stiffness_3d(benchmark::State& state) {
  Eigen::Matrix<double, 3, 8> X, u;
  X << 0, 0.01, 0.01, 0, 0, 0.01, 0.01, 0, 0, 0, 0.01, 0.01, 0, 0, 0.01, 0.01, 0, 0, 0, 0, 0.01, 0.01, 0.01, 0.01;
  u = 1e-4 * Eigen::Matrix<double, 3, 8>::Random();
  const auto C = rubber.voigt();
  const auto cache = E::prepare(X, C, 1.0);
  typename E::Result r;
  for (auto _ : state) {
    E::template evaluate<true>(cache, C, u, true, r);
    benchmark::DoNotOptimize(r.K.data());
  }
  state.SetItemsProcessed(state.iterations());  // elements
}
BENCHMARK_TEMPLATE(element_stiffness_3d, fem::Hex8<S>);
BENCHMARK_TEMPLATE(element_stiffness_3d, Eas);

void assembly_3d(benchmark::State& state) {
  const auto s = structure();
  Eigen::SparseMatrix<double> K = s.pattern();
  VectorX u = 1e-4 * VectorX::Random(s.num_dofs()), f;
  double w = 0;
  for (auto _ : state) {
    if (state.range(0)) s.assemble<true>(u, f, w, &K);
    else s.assemble<false>(u, f, w, nullptr);
    benchmark::DoNotOptimize(f.data());
  }
  state.SetItemsProcessed(state.iterations() * s.mesh().num_elements());
  state.counters["dofs"] = double(s.num_dofs());
}
BENCHMARK(assembly_3d)->Arg(1)->Arg(0)->ArgName("tangent")->Unit(benchmark::kMillisecond);

void wilson_step_3d(benchmark::State& state) {
  fem::Solver<S, Eas, fem::WilsonTheta, fem::Rayleigh> solver(structure(), {}, fem::Rayleigh{.alpha0 = 1.0, .alpha1 = 1e-4});
  const VectorX f = end_load(solver.num_dofs());
  const double dt = 1e-3;
  solver.step(dt, f);  // the pattern analysed once, as in a run
  for (auto _ : state) {
    solver.step(dt, f);
    benchmark::DoNotOptimize(solver.displacement().data());
  }
  state.counters["elements"] = double(block.nx * block.ny * block.nz);
}
BENCHMARK(wilson_step_3d)->Unit(benchmark::kMillisecond)->Iterations(5);

// Arguments: elements across the width (the thickness has half as many), solver (0 dense, 1 subspace).
void modal_3d(benchmark::State& state) {
  const Index ny = state.range(0);
  const fem::Block<S> strip{.origin = V(0, -0.05, -0.025), .size = V(1, 0.1, 0.05), .nx = 20, .ny = ny, .nz = ny / 2};
  fem::Constraints<S> c;
  c.clamp(strip.face_nodes(fem::Face::x_lo));
  const fem::Structure<S, Eas> s(fem::make_block(strip), rubber, c, {.nonlinear = false});
  const auto method = state.range(1) ? fem::Eigensolver::subspace : fem::Eigensolver::dense;
  for (auto _ : state) benchmark::DoNotOptimize(s.natural_frequencies(8, nullptr, method).data());
  state.counters["dofs"] = double(s.num_free());
}
BENCHMARK(modal_3d)
    ->Args({4, 0})
    ->Args({4, 1})
    ->Args({8, 0})
    ->Args({8, 1})
    ->ArgNames({"across", "subspace"})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(3);

}  // namespace

BENCHMARK_MAIN();
