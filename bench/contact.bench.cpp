// Contact search and contact solve for 100, 1 000 and 10 000 candidate particles
// near a 4 × 30-element plate (68 boundary segments, 310 dofs). The solve uses a
// dense symmetric positive definite mock compliance of the plate's size (one
// compliance call is a 310 × 310 matrix-vector product, about what a banded
// back-substitution of the real plate costs). The brute-force search is the
// hand-written baseline the grid must beat.
#include <benchmark/benchmark.h>

#include <random>
#include <vector>

#include <sphfem/contact.hpp>

namespace {
using S = sphfem::Space2d;
using sphfem::Index;
using Vec = S::Vector;
using Positions = Eigen::Matrix<double, 2, Eigen::Dynamic>;
namespace ct = sphfem::contact;

constexpr double kDx = 0.003, kThick = 0.01, kHeight = 0.09;

struct Plate {
  Positions nodes;  // all 5 × 31 nodes, row-major (i across, j up)
  std::vector<ct::Segment> segments;
};
Plate plate() {
  const int nx = 4, ny = 30;
  Plate p;
  p.nodes.resize(2, (nx + 1) * (ny + 1));
  auto id = [&](int i, int j) { return Index(j * (nx + 1) + i); };
  for (int j = 0; j <= ny; ++j)
    for (int i = 0; i <= nx; ++i) p.nodes.col(id(i, j)) = Vec(0.3 + kThick * i / nx, kHeight * j / ny);
  std::vector<Index> ring;
  for (int i = 0; i < nx; ++i) ring.push_back(id(i, 0));
  for (int j = 0; j < ny; ++j) ring.push_back(id(nx, j));
  for (int i = nx; i > 0; --i) ring.push_back(id(i, ny));
  for (int j = ny; j > 0; --j) ring.push_back(id(0, j));
  for (std::size_t k = 0; k < ring.size(); ++k) p.segments.push_back({ring[k], ring[(k + 1) % ring.size()]});
  return p;
}

// n particles in a band of ±dx around the plate's wetted faces (both sides and the top).
Positions candidates(Index n) {
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(0, 1);
  Positions x(2, n);
  for (Index i = 0; i < n; ++i) {
    const double s = u(rng) * (2 * kHeight + kThick), off = (2 * u(rng) - 1) * kDx;
    if (s < kHeight) x.col(i) = Vec(0.3 - off, s);
    else if (s < kHeight + kThick) x.col(i) = Vec(0.3 + s - kHeight, kHeight + off);
    else x.col(i) = Vec(0.3 + kThick + off, s - kHeight - kThick);
  }
  return x;
}

const ct::SearchParams<double> kParams{.contact_radius = kDx / 2, .margin = 0, .max_depth = kThick / 2};

void BM_search_grid(benchmark::State& state) {
  const Plate p = plate();
  const Positions x = candidates(state.range(0));
  ct::SegmentSearch<S> search(kParams);
  std::size_t found = 0;
  std::vector<ct::Contact<S>> kept;
  for (auto _ : state) {
    search.build(p.nodes, p.segments);  // rebuilt each step as the plate moves
    if (state.range(1)) {  // into a vector kept between steps, as ContactMechanics does
      search.find_into(x, kept);
      found = kept.size();
      benchmark::DoNotOptimize(kept.data());
    } else {
      auto c = search.find(x);
      found = c.size();
      benchmark::DoNotOptimize(c.data());
    }
  }
  state.counters["contacts"] = double(found);
  state.SetItemsProcessed(state.iterations() * state.range(0));
}

void BM_search_brute_force(benchmark::State& state) {
  const Plate p = plate();
  const Positions x = candidates(state.range(0));
  for (auto _ : state) {
    auto c = ct::find_contacts_brute_force<S>(p.nodes, p.segments, kParams, x);
    benchmark::DoNotOptimize(c.data());
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
}

struct DenseCompliance {
  const Eigen::MatrixXd* C;
  Eigen::VectorXd operator()(const Eigen::VectorXd& f) const { return *C * f; }
};

void BM_solve(benchmark::State& state) {
  const Plate p = plate();
  const Positions x = candidates(state.range(0));
  ct::SegmentSearch<S> search(kParams);
  search.build(p.nodes, p.segments);
  const auto contacts = search.find(x);
  const Index n_dofs = 2 * p.nodes.cols();
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1, 1);
  const Eigen::MatrixXd A = Eigen::MatrixXd::NullaryExpr(n_dofs, n_dofs, [&] { return u(rng); });
  const Eigen::MatrixXd C = 1e-6 * (A * A.transpose() / double(n_dofs) + Eigen::MatrixXd::Identity(n_dofs, n_dofs));
  const Eigen::VectorXd mass = Eigen::VectorXd::Constant(x.cols(), 1000 * kDx * kDx);
  ct::SolveParams<double> sp{.dt = 2e-5};
  Index active = 0, calls = 0;
  int iterations = 0;
  // range(1) = 1: the cache, scratch and solution kept between steps, as ContactMechanics keeps them.
  ct::ComplianceColumns<double, DenseCompliance> kept_cols(DenseCompliance{&C}, n_dofs);
  ct::SolveScratch<double> scratch;
  ct::ContactSolution<S> kept;
  for (auto _ : state) {
    if (state.range(1)) {
      const Index before = kept_cols.calls();
      kept_cols.clear();
      ct::solve_contacts_into<S>(contacts, mass, kept_cols, sp, scratch, kept);
      active = kept.n_active;
      iterations = kept.iterations;
      calls = kept_cols.calls() - before;
      benchmark::DoNotOptimize(kept.lambda.data());
    } else {
      ct::ComplianceColumns<double, DenseCompliance> cols(DenseCompliance{&C}, n_dofs);  // fresh each step
      auto sol = ct::solve_contacts<S>(contacts, mass, cols, sp);
      active = sol.n_active;
      iterations = sol.iterations;
      calls = cols.calls();
      benchmark::DoNotOptimize(sol.lambda.data());
    }
  }
  state.SetItemsProcessed(state.iterations() * static_cast<long>(contacts.size()));  // candidate contacts
  state.counters["candidates"] = double(contacts.size());
  state.counters["active"] = double(active);
  state.counters["iterations"] = iterations;
  state.counters["compliance_calls"] = double(calls);
}
}  // namespace

// Second argument: 0 fresh storage per step, 1 storage kept between steps.
BENCHMARK(BM_search_grid)->ArgsProduct({{100, 1000, 10000}, {0, 1}})->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_search_brute_force)->Arg(100)->Arg(1000)->Arg(10000)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_solve)->ArgsProduct({{100, 1000, 10000}, {0, 1}})->Unit(benchmark::kMicrosecond);
BENCHMARK_MAIN();
