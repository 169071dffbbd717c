#pragma once
/// \file
/// The two pair passes of the fluid (implementation detail of `sph::Fluid`, METHOD.md
/// §1): the density pass builds the neighbour lists and sums dρ/dt, the force pass
/// sums the accelerations and the XSPH correction over the same lists; each fluid
/// pair is visited once and scattered deterministically (`ChunkedScatter`). The
/// passes are generic over the bound pair-term policies: the viscosity gives Π_ij,
/// XSPH its weight, the density diffusion its flux (`sph/pair_terms.hpp`).

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstddef>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include <sphfem/core/parallel.hpp>
#include <sphfem/core/space.hpp>
#include <sphfem/sph/cell_list.hpp>
#include <sphfem/sph/detail/chunked_scatter.hpp>
#include <sphfem/sph/detail/packed.hpp>
#include <sphfem/sph/eos.hpp>
#include <sphfem/sph/pair_terms.hpp>
#include <sphfem/sph/particles.hpp>

namespace sphfem::sph::detail {

/// Neighbour lists, scatter buffers and the two passes for the policies `K`, `V`, `X`,
/// `Dd` of a fluid in the space `S`.
template <SpaceLike S, class K, class V, class X, class Dd>
class PairLoops {
 public:
  using Scalar = typename S::Scalar;
  using Vector = typename S::Vector;
  using IVector = typename S::IVector;
  static constexpr int dim = S::dim;
  using Arr = std::array<Scalar, dim>;

  /// Binds the pair-term policies to h (> 0, m) and c₀ (> 0, m/s).
  void configure(const V& viscosity, const X& xsph, const Dd& diffusion, Scalar h, Scalar c0) {
    viscosity_ = viscosity.bind(h, c0);
    xsph_term_ = xsph.bind(h, c0);
    diffusion_ = diffusion.bind(h, c0);
  }

  /// XSPH velocity correction δv of fluid particle i from the last force pass, m/s.
  [[nodiscard]] Vector xsph(Index i) const {
    return Eigen::Map<const Vector>(xsph_.data() + static_cast<std::size_t>(i) * dim);
  }

  /// Chunks for the packed particles in the cell order of `cells`.
  void plan(const CellList<S>& cells, Index n) { scatter_.plan(cells, n); }

  /// Pass 1 at the new positions: neighbour lists (a branch-free distance pass keeps
  /// the forward fluid candidates and every ghost candidate inside the support,
  /// r² < `r2max`) and the density rate `dρ/dt` (continuity, plus δ-SPH diffusion),
  /// each fluid pair once. With `density_dt > 0`, then `ρ += density_dt · dρ/dt` and
  /// the packed ρ, P/ρ², c of `fluid` and `ghost` from the bound EOS `eos_b`.
  template <class Eb>
  void density(const CellList<S>& cells, const CellList<S>& ghost_cells, Packed<S>& fluid, Packed<S>& ghost,
               Particles<S>& particles, const K& kernel_shared, Scalar h_shared, Scalar r2max_shared, Scalar density_dt,
               const Eb& eos_b) {
    const Index n = particles.size();
    auto drho = particles.drho();
    const auto diffusion_shared = diffusion_;
    const Index chunks = scatter_.chunks();
    const auto F_shared = fluid.view();
    const auto G_shared = ghost.view();
    lists_.resize(static_cast<std::size_t>(chunks));
    pair_f_.resize(static_cast<std::size_t>(chunks));
    if constexpr (X::enabled) pair_r_.resize(static_cast<std::size_t>(chunks));
    nb_begin_.resize(static_cast<std::size_t>(n));
    nb_count_.resize(static_cast<std::size_t>(2 * n));
    scatter_.reserve(1);
    SPHFEM_PRAGMA(omp parallel for schedule(dynamic, 1))
    for (Index c = 0; c < chunks; ++c) {
      const Index b = c * scatter_.chunk_size(), e = std::min(n, b + scatter_.chunk_size());
      // Each chunk clears its own buffer, in parallel.
      Scalar* __restrict buf = scatter_.open(c, 1);
      // Thread-local copies (stores through `buf` cannot alias them) and the kernel
      // bound to h: no division for the kernel in the pair loop.
      const auto kernel = kernel_shared.bind(h_shared);
      const Scalar r2max = r2max_shared;
      [[maybe_unused]] const auto diffusion = diffusion_shared;
      // The views too: the shared ones live in the spawning frame, and their pointers
      // would be reloaded through it after every store to `buf`.
      const auto F = F_shared;
      const auto G = G_shared;
      // The chunk's lists, back to back: fluid neighbours, then ghost neighbours.
      std::vector<std::int32_t>& ids = lists_[static_cast<std::size_t>(c)];
      // Per listed pair, what the force pass reuses: ∇W/r, and r where XSPH needs W(r).
      std::vector<Scalar>& fs = pair_f_[static_cast<std::size_t>(c)];
      std::size_t used = 0;
      for (Index s = b; s < e; ++s) {
        const Arr xi = F.xa(s), vi = F.va(s);
        const Scalar rho_i = F.rho[s], m_i = F.m[s];
        const IVector cell = cells.cell_coords(F.x(s));
        const IVector glo = cell - IVector::Ones(), ghi = cell + IVector::Ones();
        // The candidate ranges once (forward fluid cells, all ghost cells), then room for
        // every candidate, so the distance pass below can store without a branch.
        Ranges fr, gr;
        for_each_forward_range(cells, s, cell, [&](Index lo, Index hi) { fr.add(lo, hi); });
        ghost_cells.for_each_range(glo, ghi, [&](Index lo, Index hi) { gr.add(lo, hi); });
        const Index candidates = fr.total + gr.total;
        if (used + static_cast<std::size_t>(candidates) > ids.size())
          ids.resize(std::max(2 * ids.size(), used + static_cast<std::size_t>(candidates)));
        if (fs.size() < ids.size()) fs.resize(ids.size());
        Scalar* __restrict fl = fs.data() + used;
        [[maybe_unused]] Scalar* __restrict rl = nullptr;
        if constexpr (X::enabled) {
          std::vector<Scalar>& rs = pair_r_[static_cast<std::size_t>(c)];
          if (rs.size() < ids.size()) rs.resize(ids.size());
          rl = rs.data() + used;
        }
        std::int32_t* __restrict bl = ids.data() + used;
        Index nf = 0;
        for (int k = 0; k < fr.count; ++k)
          for (Index t = fr.lo[static_cast<std::size_t>(k)], hi = fr.hi[static_cast<std::size_t>(k)]; t < hi; ++t) {
            const Scalar r2 = F.dist2(xi, t);
            bl[nf] = static_cast<std::int32_t>(t);
            nf += (r2 < r2max) & (r2 > Scalar(0));
          }
        Index ng = 0;
        std::int32_t* __restrict bg = bl + nf;
        for (int k = 0; k < gr.count; ++k)
          for (Index t = gr.lo[static_cast<std::size_t>(k)], hi = gr.hi[static_cast<std::size_t>(k)]; t < hi; ++t) {
            const Scalar r2 = G.dist2(xi, t);
            bg[ng] = static_cast<std::int32_t>(t);
            ng += (r2 < r2max) & (r2 > Scalar(0));
          }
        nb_begin_[static_cast<std::size_t>(s)] = static_cast<Index>(used);
        nb_count_[static_cast<std::size_t>(2 * s)] = nf;
        nb_count_[static_cast<std::size_t>(2 * s + 1)] = ng;
        used += static_cast<std::size_t>(nf + ng);
        Scalar dr = 0;
        for (Index q = 0; q < nf; ++q) {
          const Index t = bl[q];
          Arr x_ij, v_ij;
          F.diff(xi, vi, t, x_ij, v_ij);
          const Scalar r2 = dot(x_ij, x_ij), r = std::sqrt(r2);
          const Scalar f = kernel.derivative(r) / r;  // ∇_i W_ij = f x_ij
          fl[q] = f;
          if constexpr (X::enabled) rl[q] = r;
          const Scalar w = f * dot(v_ij, x_ij);
          Scalar to_i = F.m[t] * w, to_j = m_i * w;
          if constexpr (Dd::enabled) {
            const Scalar d = diffusion.flux(rho_i, F.rho[t], f, r2);
            to_i += d * F.m[t] / F.rho[t];
            to_j -= d * m_i / rho_i;
          }
          dr += to_i;
          buf[t] += to_j;
        }
        for (Index q = 0; q < ng; ++q) {
          const Index t = bg[q];
          Arr x_ij, v_ij;
          G.diff(xi, vi, t, x_ij, v_ij);
          const Scalar r2 = dot(x_ij, x_ij), r = std::sqrt(r2);
          const Scalar f = kernel.derivative(r) / r;
          fl[nf + q] = f;
          if constexpr (X::enabled) rl[nf + q] = r;
          dr += G.m[t] * f * dot(v_ij, x_ij);
          if constexpr (Dd::enabled) dr += diffusion.flux(rho_i, G.rho[t], f, r2) * G.m[t] / G.rho[t];
        }
        buf[s] += dr;
      }
    }
    if (!(density_dt > Scalar(0))) {
      SPHFEM_OMP_FOR
      for (Index s = 0; s < n; ++s) {
        Scalar d;
        scatter_.template gather<1>(s, &d);
        drho[fluid.source[static_cast<std::size_t>(s)]] = d;
      }
      return;
    }
    // The density update and the packed fluid entries in the same loop as the sums;
    // the ghosts read their sources' new ρ after the barrier.
    auto rho = particles.rho();
    visit_eos(eos_b, [&](const auto& eos) {
      SPHFEM_PRAGMA(omp parallel)
      {
        SPHFEM_PRAGMA(omp for schedule(static))
        for (Index s = 0; s < n; ++s) {
          Scalar d;
          scatter_.template gather<1>(s, &d);
          const std::size_t u = static_cast<std::size_t>(s);
          const Index i = fluid.source[u];
          drho[i] = d;
          rho[i] += density_dt * d;
          fluid.set_density(u, rho[i], eos);
        }
        ghost.refresh_nowait(rho, eos);
      }
    });
  }

  /// Pass 2 over the stored lists, each fluid pair once: acceleration (pressure,
  /// viscosity, gravity `gvec`) into `particles.a()`, and the XSPH correction.
  void forces(const Packed<S>& fluid, const Packed<S>& ghost, Particles<S>& particles, const K& kernel_shared,
              Scalar h_shared, const Vector& gvec) {
    constexpr int width = X::enabled ? 2 * dim : dim;
    const Index n = particles.size();
    auto a = particles.a();
    if constexpr (X::enabled) xsph_.resize(static_cast<std::size_t>(n * dim));
    const auto viscosity_shared = viscosity_;
    const auto xsph_shared = xsph_term_;
    const Index chunks = scatter_.chunks();
    const auto F_shared = fluid.view();
    const auto G_shared = ghost.view();
    scatter_.reserve(width);
    SPHFEM_PRAGMA(omp parallel for schedule(dynamic, 1))
    for (Index c = 0; c < chunks; ++c) {
      const Index b = c * scatter_.chunk_size(), e = std::min(n, b + scatter_.chunk_size());
      Scalar* __restrict buf = scatter_.open(c, width);
      // The pair terms: `pf` multiplies x_ij in the acceleration (pressure plus the
      // viscosity's Π_ij), `xw` multiplies v_ij in XSPH (the XSPH policy's weight); both
      // symmetric in i and j apart from the neighbour's mass. `f` = ∇W/r and `r` come
      // from the density pass (the positions have not moved since), so no square root
      // and no kernel derivative here. The closure is local to the thread's loop and
      // holds copies (no store through `buf` can alias them): the kernel bound to h and
      // the bound policies.
      const auto pair = [kernel = kernel_shared.bind(h_shared), viscosity = viscosity_shared, xsph_term = xsph_shared](
                            const Arr& x_ij, const Arr& v_ij, Scalar f, [[maybe_unused]] Scalar r, Scalar rho_i,
                            Scalar pr2_i, Scalar c_i, Scalar rho_j, Scalar pr2_j, Scalar c_j, Scalar& pf, Scalar& xw) {
        Scalar pij = pr2_i + pr2_j;
        if constexpr (V::enabled) {
          const ViscousTerm<Scalar> vt = viscosity.term(PairState<Scalar, dim>{x_ij, v_ij, rho_i, rho_j, c_i, c_j});
          pij += vt.pi;
          if constexpr (X::enabled) xw = xsph_term.weight_from(kernel.value(r), vt.inv_rho_sum);
        } else if constexpr (X::enabled) {
          xw = xsph_term.weight(kernel.value(r), rho_i, rho_j);
        }
        pf = pij * f;
      };
      const auto F = F_shared;
      const auto G = G_shared;
      for (Index s = b; s < e; ++s) {
        const Arr xi = F.xa(s), vi = F.va(s);
        const Scalar rho_i = F.rho[s], pr2_i = F.pr2[s], c_i = F.c[s], m_i = F.m[s];
        const Index nf = nb_count_[static_cast<std::size_t>(2 * s)], ng = nb_count_[static_cast<std::size_t>(2 * s + 1)];
        const std::int32_t* __restrict bf = lists_[static_cast<std::size_t>(c)].data() + nb_begin_[static_cast<std::size_t>(s)];
        const std::int32_t* __restrict bg = bf + nf;
        const Scalar* __restrict ff = pair_f_[static_cast<std::size_t>(c)].data() + nb_begin_[static_cast<std::size_t>(s)];
        [[maybe_unused]] const Scalar* __restrict rr = nullptr;
        if constexpr (X::enabled) rr = pair_r_[static_cast<std::size_t>(c)].data() + nb_begin_[static_cast<std::size_t>(s)];
        Arr acc{}, xs{};
        for (Index q = 0; q < nf; ++q) {
          const Index t = bf[q];
          Arr x_ij, v_ij;
          F.diff(xi, vi, t, x_ij, v_ij);
          Scalar pf, xw = 0;
          pair(x_ij, v_ij, ff[q], X::enabled ? rr[q] : Scalar(0), rho_i, pr2_i, c_i, F.rho[t], F.pr2[t], F.c[t], pf, xw);
          const Scalar m_j = F.m[t];
          Scalar* bt = buf + t * width;
          // Own sums first, then the neighbour's: the stores to `bt` stay adjacent, so
          // the compiler can pack them into one vector update.
          const Scalar to_i = m_j * pf, to_j = m_i * pf;
          unroll<dim>([&](auto k) { acc[k] -= to_i * x_ij[k]; });
          unroll<dim>([&](auto k) { bt[k] += to_j * x_ij[k]; });
          if constexpr (X::enabled) {
            unroll<dim>([&](auto k) { xs[k] -= (m_j * xw) * v_ij[k]; });
            unroll<dim>([&](auto k) { bt[dim + k] += (m_i * xw) * v_ij[k]; });
          }
        }
        for (Index q = 0; q < ng; ++q) {
          const Index t = bg[q];
          Arr x_ij, v_ij;
          G.diff(xi, vi, t, x_ij, v_ij);
          Scalar pf, xw = 0;
          pair(x_ij, v_ij, ff[nf + q], X::enabled ? rr[nf + q] : Scalar(0), rho_i, pr2_i, c_i, G.rho[t], G.pr2[t], G.c[t], pf,
               xw);
          unroll<dim>([&](auto k) { acc[k] -= (G.m[t] * pf) * x_ij[k]; });
          if constexpr (X::enabled) unroll<dim>([&](auto k) { xs[k] -= (G.m[t] * xw) * v_ij[k]; });
        }
        Scalar* bs = buf + s * width;
        unroll<dim>([&](auto k) { bs[k] += acc[k]; });
        if constexpr (X::enabled) unroll<dim>([&](auto k) { bs[dim + k] += xs[k]; });
      }
    }
    SPHFEM_OMP_FOR
    for (Index s = 0; s < n; ++s) {
      std::array<Scalar, width> sum;
      scatter_.template gather<width>(s, sum.data());
      const Index i = fluid.source[static_cast<std::size_t>(s)];
      for (int k = 0; k < dim; ++k) a(k, i) = sum[static_cast<std::size_t>(k)] + gvec[k];
      if constexpr (X::enabled)
        for (int k = 0; k < dim; ++k)
          xsph_[static_cast<std::size_t>(i * dim + k)] = xsph_term_.scale * sum[static_cast<std::size_t>(dim + k)];
    }
  }

  /// Writes or reads (`Ar::loading`) the XSPH correction of the last evaluation: the
  /// one result of the pair loops that the next step reads before it evaluates again
  /// (the lists, pair terms and scatter plan are rebuilt by every evaluation).
  template <class Ar>
  void serialize(Ar& ar) {
    ar(xsph_);
  }

 private:
  /// The candidate ranges of one particle's search: at most one per row of a 3^D
  /// stencil (empty ones dropped), with their total length.
  struct Ranges {
    static constexpr int capacity = dim == 2 ? 3 : 9;
    std::array<Index, capacity> lo, hi;
    int count = 0;
    Index total = 0;
    void add(Index b, Index e) {
      if (e <= b) return;
      lo[static_cast<std::size_t>(count)] = b, hi[static_cast<std::size_t>(count)] = e, ++count, total += e - b;
    }
  };

  /// Calls `f(begin, end)` for the ranges of packed fluid particles that particle `s`
  /// (in cell `c`) pairs with: the later ones of its own cell and of the next cell
  /// along axis 0, and the "forward" half of the other neighbour cells, so that every
  /// pair of neighbouring cells is visited from one side only.
  template <class F>
  static void for_each_forward_range(const CellList<S>& cells, Index s, const IVector& c, F&& f) {
    IVector lo = c, hi = c;
    hi[0] += 1;
    cells.for_each_range(lo, hi, [&](Index b, Index e) { f(std::max(b, s + 1), e); });
    lo[0] = c[0] - 1;
    lo[1] = hi[1] = c[1] + 1;
    cells.for_each_range(lo, hi, f);
    if constexpr (dim == 3) {
      lo[1] = c[1] - 1;
      lo[2] = hi[2] = c[2] + 1;
      cells.for_each_range(lo, hi, f);
    }
  }

  ChunkedScatter<S> scatter_;
  std::vector<std::vector<std::int32_t>> lists_;
  std::vector<std::vector<Scalar>> pair_f_, pair_r_;  // per listed pair: ∇W/r, and r (with XSPH)
  std::vector<Index> nb_begin_, nb_count_;
  std::vector<Scalar> xsph_;
  // The pair-term policies bound to h and c₀ (empty for the "No" ones).
  [[no_unique_address]] decltype(std::declval<const V&>().bind(Scalar{}, Scalar{})) viscosity_{};
  [[no_unique_address]] decltype(std::declval<const X&>().bind(Scalar{}, Scalar{})) xsph_term_{};
  [[no_unique_address]] decltype(std::declval<const Dd&>().bind(Scalar{}, Scalar{})) diffusion_{};
};

}  // namespace sphfem::sph::detail
