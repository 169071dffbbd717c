// 3-D contact search: 1 000, 10 000 and 100 000 candidate particles in a band of
// ±dx around the wetted faces of a 20 × 20 × 2 hexahedral plate (1 × 1 × 0.02 m,
// 960 boundary faces), its top bent by 10 mm so that the faces are warped. The grid
// search (contact::FaceSearch, rebuilt each step as the plate moves) against the
// every-face search it must beat.
#include <benchmark/benchmark.h>

#include <cmath>
#include <random>
#include <vector>

#include <sphfem/contact.hpp>
#include <sphfem/fem/mesh.hpp>

namespace {
using S = sphfem::Space3d;
using sphfem::Index;
using Vec = S::Vector;
using Positions = Eigen::Matrix<double, 3, Eigen::Dynamic>;
namespace ct = sphfem::contact;
namespace fem = sphfem::fem;

constexpr double kDx = 0.01, kThick = 0.02, kSide = 1.0;

struct Plate {
  Positions nodes;
  std::vector<ct::QuadFace> faces;
};
Plate plate() {
  const fem::Block<S> blk{.size = Vec(kSide, kSide, kThick), .nx = 20, .ny = 20, .nz = 2};
  const fem::Mesh<S> m = fem::make_block(blk);
  Plate p;
  p.nodes = m.nodes();
  for (Index q = 0; q < p.nodes.cols(); ++q)
    p.nodes(2, q) -= 0.01 * std::sin(M_PI * p.nodes(0, q)) * std::sin(M_PI * p.nodes(1, q));
  for (const auto& f : m.boundary_faces()) p.faces.push_back({f.nodes});
  return p;
}

// n particles within ±dx of the plate's top face and, one in ten, of its bottom.
Positions candidates(Index n) {
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(0, 1);
  Positions x(3, n);
  for (Index i = 0; i < n; ++i) {
    const double px = u(rng) * kSide, py = u(rng) * kSide, off = (2 * u(rng) - 1) * kDx;
    const double bend = 0.01 * std::sin(M_PI * px) * std::sin(M_PI * py);
    x.col(i) = Vec(px, py, (u(rng) < 0.1 ? -off : kThick + off) - bend);
  }
  return x;
}

const ct::SearchParams<double> kParams{.contact_radius = kDx / 2, .margin = kDx / 4, .max_depth = kThick / 2};

void BM_face_search_grid(benchmark::State& state) {
  const Plate p = plate();
  const Positions x = candidates(state.range(0));
  ct::FaceSearch<S> search(kParams);
  std::vector<ct::Contact<S>> kept;
  for (auto _ : state) {
    search.build(p.nodes, p.faces);
    search.find_into(x, kept);
    benchmark::DoNotOptimize(kept.data());
  }
  state.counters["contacts"] = double(kept.size());
  state.counters["faces"] = double(p.faces.size());
  state.SetItemsProcessed(state.iterations() * state.range(0));
}

void BM_face_search_brute_force(benchmark::State& state) {
  const Plate p = plate();
  const Positions x = candidates(state.range(0));
  for (auto _ : state) {
    auto c = ct::find_face_contacts_brute_force<S>(p.nodes, p.faces, kParams, x);
    benchmark::DoNotOptimize(c.data());
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
}
}  // namespace

BENCHMARK(BM_face_search_grid)->Arg(1000)->Arg(10000)->Arg(100000)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_face_search_brute_force)->Arg(1000)->Arg(10000)->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();
