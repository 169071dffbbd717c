#pragma once
/// \file
/// The two pair passes of the fluid (implementation detail of `sph::Fluid`, METHOD.md
/// §1): the density pass builds the neighbour lists and sums dρ/dt, the force pass
/// sums the accelerations and the XSPH correction over the same lists; each fluid
/// pair is visited once and scattered deterministically (`ChunkedScatter`). The
/// passes are generic over the bound pair-term policies: the viscosity gives Π_ij
/// (or a term along v_ij), XSPH its weight, the density diffusion its flux
/// (`sph/pair_terms.hpp`).
///
/// Each particle's neighbours are taken in groups of W (`core/lanes.hpp`): the pair
/// terms of a group are evaluated in vector lanes (gathers by index, square root,
/// kernel, viscosity), and a scalar loop then adds them to the particle's sums and
/// scatters the neighbours' shares in list order, so every sum has the terms and the
/// order of the scalar loops (W = 1) and their bits.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstddef>
#include <span>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include <sphfem/core/lanes.hpp>
#include <sphfem/core/parallel.hpp>
#include <sphfem/core/space.hpp>
#include <sphfem/sph/cell_list.hpp>
#include <sphfem/sph/detail/chunked_scatter.hpp>
#include <sphfem/sph/detail/packed.hpp>
#include <sphfem/sph/eos.hpp>
#include <sphfem/sph/pair_terms.hpp>
#include <sphfem/sph/particles.hpp>
#include <sphfem/sph/viscosity.hpp>

namespace sphfem::sph::detail {

/// The group width of the pair loops for the policies `K`, `V`, `X`, `Dd` in the space
/// `S`: the target's lanes (`native_lanes`) where every enabled bound policy takes
/// lanes of `S::Scalar` (the library's do), else 1 (scalar loops).
template <SpaceLike S, class K, class V, class X, class Dd>
consteval int pair_lanes() {
  using Scalar = typename S::Scalar;
  constexpr int W = native_lanes<Scalar>;
  if constexpr (W == 1) {
    return 1;
  } else {
    using T = Lanes<Scalar, W>;
    const bool kernel = requires(const decltype(std::declval<const K&>().bind(Scalar{}))& k, T r) {
      { k.derivative(r) } -> std::same_as<T>;
      { k.value(r) } -> std::same_as<T>;
    };
    const bool viscosity = !V::enabled || requires(const decltype(std::declval<const V&>().bind(Scalar{}, Scalar{}))& v,
                                                   const PairState<T, S::dim>& p) {
      requires std::same_as<decltype(v.term(p)), ViscousTerm<T>> || std::same_as<decltype(v.term(p)), VelocityTerm<T>>;
    };
    const bool xsph = !X::enabled || requires(const decltype(std::declval<const X&>().bind(Scalar{}, Scalar{}))& x, T w) {
      { x.weight(w, w, w) } -> std::same_as<T>;
      { x.weight_from(w, w) } -> std::same_as<T>;
    };
    const bool diffusion = !Dd::enabled || requires(const decltype(std::declval<const Dd&>().bind(Scalar{}, Scalar{}))& d,
                                                    T x) {
      { d.flux(x, x, x, x) } -> std::same_as<T>;
    };
    return kernel && viscosity && xsph && diffusion ? W : 1;
  }
}

/// Neighbour lists, scatter buffers and the two passes for the policies `K`, `V`, `X`,
/// `Dd` of a fluid in the space `S`, neighbours in groups of `W` (1: scalar loops).
template <SpaceLike S, class K, class V, class X, class Dd, int W = pair_lanes<S, K, V, X, Dd>()>
class PairLoops {
 public:
  using Scalar = typename S::Scalar;
  using Vector = typename S::Vector;
  using IVector = typename S::IVector;
  static constexpr int dim = S::dim;
  using Arr = std::array<Scalar, dim>;
  /// W lanes of scalars, and a D-vector of them.
  using T = Lanes<Scalar, W>;
  using ArrT = std::array<T, dim>;
  /// Neighbours per group.
  static constexpr int lanes = W;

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

  /// Replaces the XSPH corrections (dim × n, particle order, m/s; ignored without
  /// XSPH): those of a particle set handed in whole (`Fluid::replace_particles`).
  void set_xsph(std::span<const Scalar> corrections) {
    if constexpr (X::enabled) xsph_.assign(corrections.begin(), corrections.end());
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
        // W entries of slack: a group's lanes are stored whole.
        const std::size_t need = used + static_cast<std::size_t>(fr.total + gr.total + W);
        if (need > ids.size()) ids.resize(std::max(2 * ids.size(), need));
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
          nf = keep_within(F, xi, r2max, fr.lo[static_cast<std::size_t>(k)], fr.hi[static_cast<std::size_t>(k)], bl, nf);
        Index ng = 0;
        std::int32_t* __restrict bg = bl + nf;
        for (int k = 0; k < gr.count; ++k)
          ng = keep_within(G, xi, r2max, gr.lo[static_cast<std::size_t>(k)], gr.hi[static_cast<std::size_t>(k)], bg, ng);
        nb_begin_[static_cast<std::size_t>(s)] = static_cast<Index>(used);
        nb_count_[static_cast<std::size_t>(2 * s)] = nf;
        nb_count_[static_cast<std::size_t>(2 * s + 1)] = ng;
        used += static_cast<std::size_t>(nf + ng);
        Scalar dr = 0;
        for (Index q0 = 0; q0 < nf; q0 += W) {
          const Group g(bl + q0, nf - q0);
          ArrT x_ij, v_ij;
          diff(F, xi, vi, g.id.data(), x_ij, v_ij);
          const T r2 = dot(x_ij, x_ij), r = lane_sqrt(r2);
          const T f = kernel.derivative(r) / r;  // ∇_i W_ij = f x_ij
          store(f, fl + q0);
          if constexpr (X::enabled) store(r, rl + q0);
          const T w = f * dot(v_ij, x_ij);
          const T m_j = gather<T>(F.m, g.id.data());
          T to_i = m_j * w, to_j = m_i * w;
          if constexpr (Dd::enabled) {
            const T rho_j = gather<T>(F.rho, g.id.data());
            const T d = diffusion.flux(splat<T>(rho_i), rho_j, f, r2);
            to_i += d * m_j / rho_j;
            to_j -= d * m_i / rho_i;
          }
          std::array<Scalar, W> ti, tj;
          store(to_i, ti.data());
          store(to_j, tj.data());
          for (int l = 0; l < g.count; ++l) {
            dr += ti[static_cast<std::size_t>(l)];
            buf[g.id[static_cast<std::size_t>(l)]] += tj[static_cast<std::size_t>(l)];
          }
        }
        for (Index q0 = 0; q0 < ng; q0 += W) {
          const Group g(bg + q0, ng - q0);
          ArrT x_ij, v_ij;
          diff(G, xi, vi, g.id.data(), x_ij, v_ij);
          const T r2 = dot(x_ij, x_ij), r = lane_sqrt(r2);
          const T f = kernel.derivative(r) / r;
          store(f, fl + nf + q0);
          if constexpr (X::enabled) store(r, rl + nf + q0);
          const T m_j = gather<T>(G.m, g.id.data());
          std::array<Scalar, W> ti;
          store(m_j * f * dot(v_ij, x_ij), ti.data());
          [[maybe_unused]] std::array<Scalar, W> di;
          if constexpr (Dd::enabled) {
            const T rho_j = gather<T>(G.rho, g.id.data());
            store(diffusion.flux(splat<T>(rho_i), rho_j, f, r2) * m_j / rho_j, di.data());
          }
          for (int l = 0; l < g.count; ++l) {
            dr += ti[static_cast<std::size_t>(l)];
            if constexpr (Dd::enabled) dr += di[static_cast<std::size_t>(l)];
          }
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
    constexpr bool velocity = velocity_form<V>;
    const Index n = particles.size();
    auto a = particles.a();
    if constexpr (X::enabled) xsph_.resize(static_cast<std::size_t>(n * dim));
    const auto viscosity_shared = viscosity_;
    const auto xsph_shared = xsph_term_;
    const Index chunks = scatter_.chunks();
    const auto F_shared = fluid.view();
    // A no-slip wall's ghosts and wall particles carry their own velocity here.
    const auto G_shared = ghost.shear_view();
    scatter_.reserve(width);
    SPHFEM_PRAGMA(omp parallel for schedule(dynamic, 1))
    for (Index c = 0; c < chunks; ++c) {
      const Index b = c * scatter_.chunk_size(), e = std::min(n, b + scatter_.chunk_size());
      Scalar* __restrict buf = scatter_.open(c, width);
      // The pair terms: `pf` multiplies x_ij in the acceleration (pressure plus the
      // viscosity's Π_ij), `vf` multiplies -v_ij in it (a viscosity in velocity form),
      // `xw` multiplies v_ij in XSPH (the XSPH policy's weight); all symmetric in i and
      // j apart from the neighbour's mass. `f` = ∇W/r and `r` come
      // from the density pass (the positions have not moved since), so no square root
      // and no kernel derivative here. The closure is local to the thread's loop and
      // holds copies (no store through `buf` can alias them): the kernel bound to h and
      // the bound policies.
      const auto pair = [kernel = kernel_shared.bind(h_shared), viscosity = viscosity_shared, xsph_term = xsph_shared](
                            const ArrT& x_ij, const ArrT& v_ij, T f, [[maybe_unused]] T r, T rho_i, T pr2_i, T c_i,
                            T rho_j, T pr2_j, T c_j, T& pf, [[maybe_unused]] T& vf, T& xw) {
        (void)viscosity;  // unused where the policy is disabled
        (void)xsph_term;
        T pij = pr2_i + pr2_j;
        if constexpr (velocity) {
          const VelocityTerm<T> vt = viscosity.term(PairState<T, dim>{x_ij, v_ij, rho_i, rho_j, c_i, c_j});
          vf = -(vt.k * f);
          if constexpr (X::enabled) xw = xsph_term.weight_from(kernel.value(r), vt.inv_rho_sum);
        } else if constexpr (V::enabled) {
          const ViscousTerm<T> vt = viscosity.term(PairState<T, dim>{x_ij, v_ij, rho_i, rho_j, c_i, c_j});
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
        const Scalar m_i = F.m[s];
        const T rho_i = splat<T>(F.rho[s]), pr2_i = splat<T>(F.pr2[s]), c_i = splat<T>(F.c[s]);
        const Index nf = nb_count_[static_cast<std::size_t>(2 * s)], ng = nb_count_[static_cast<std::size_t>(2 * s + 1)];
        const std::int32_t* __restrict bf = lists_[static_cast<std::size_t>(c)].data() + nb_begin_[static_cast<std::size_t>(s)];
        const std::int32_t* __restrict bg = bf + nf;
        const Scalar* __restrict ff = pair_f_[static_cast<std::size_t>(c)].data() + nb_begin_[static_cast<std::size_t>(s)];
        [[maybe_unused]] const Scalar* __restrict rr = nullptr;
        if constexpr (X::enabled) rr = pair_r_[static_cast<std::size_t>(c)].data() + nb_begin_[static_cast<std::size_t>(s)];
        Arr acc{}, xs{};
        // The lanes' products, [component][lane]: own sums, then the neighbours' shares.
        std::array<std::array<Scalar, W>, dim> ai, bj;
        [[maybe_unused]] std::array<std::array<Scalar, W>, dim> xi_s, xj_s;
        for (Index q0 = 0; q0 < nf; q0 += W) {
          const Group g(bf + q0, nf - q0);
          ArrT x_ij, v_ij;
          diff(F, xi, vi, g.id.data(), x_ij, v_ij);
          T pf, vf{}, xw{};
          pair(x_ij, v_ij, load<T>(ff + q0), X::enabled ? load<T>(rr + q0) : T{}, rho_i, pr2_i, c_i,
               gather<T>(F.rho, g.id.data()), gather<T>(F.pr2, g.id.data()), gather<T>(F.c, g.id.data()), pf, vf, xw);
          const T m_j = gather<T>(F.m, g.id.data());
          if constexpr (velocity) {
            // The pair's vector pf x_ij + vf v_ij, shared by i (times m_j) and j (times m_i).
            unroll<dim>([&](auto k) {
              const T d = pf * x_ij[k] + vf * v_ij[k];
              store(T(m_j * d), ai[k].data());
              store(T(m_i * d), bj[k].data());
            });
          } else {
            const T to_i = m_j * pf, to_j = m_i * pf;
            unroll<dim>([&](auto k) { store(T(to_i * x_ij[k]), ai[k].data()); });
            unroll<dim>([&](auto k) { store(T(to_j * x_ij[k]), bj[k].data()); });
          }
          if constexpr (X::enabled) {
            unroll<dim>([&](auto k) { store(T((m_j * xw) * v_ij[k]), xi_s[k].data()); });
            unroll<dim>([&](auto k) { store(T((m_i * xw) * v_ij[k]), xj_s[k].data()); });
          }
          for (int l = 0; l < g.count; ++l) {
            const std::size_t u = static_cast<std::size_t>(l);
            Scalar* bt = buf + g.id[u] * width;
            // Own sums first, then the neighbour's: the stores to `bt` stay adjacent, so
            // the compiler can pack them into one vector update.
            unroll<dim>([&](auto k) { acc[k] -= ai[k][u]; });
            unroll<dim>([&](auto k) { bt[k] += bj[k][u]; });
            if constexpr (X::enabled) {
              unroll<dim>([&](auto k) { xs[k] -= xi_s[k][u]; });
              unroll<dim>([&](auto k) { bt[dim + k] += xj_s[k][u]; });
            }
          }
        }
        for (Index q0 = 0; q0 < ng; q0 += W) {
          const Group g(bg + q0, ng - q0);
          ArrT x_ij, v_ij;
          diff(G, xi, vi, g.id.data(), x_ij, v_ij);
          T pf, vf{}, xw{};
          pair(x_ij, v_ij, load<T>(ff + nf + q0), X::enabled ? load<T>(rr + nf + q0) : T{}, rho_i, pr2_i, c_i,
               gather<T>(G.rho, g.id.data()), gather<T>(G.pr2, g.id.data()), gather<T>(G.c, g.id.data()), pf, vf, xw);
          const T m_j = gather<T>(G.m, g.id.data());
          if constexpr (velocity) unroll<dim>([&](auto k) { store(T(m_j * (pf * x_ij[k] + vf * v_ij[k])), ai[k].data()); });
          else unroll<dim>([&](auto k) { store(T((m_j * pf) * x_ij[k]), ai[k].data()); });
          if constexpr (X::enabled) unroll<dim>([&](auto k) { store(T((m_j * xw) * v_ij[k]), xi_s[k].data()); });
          for (int l = 0; l < g.count; ++l) {
            const std::size_t u = static_cast<std::size_t>(l);
            unroll<dim>([&](auto k) { acc[k] -= ai[k][u]; });
            if constexpr (X::enabled) unroll<dim>([&](auto k) { xs[k] -= xi_s[k][u]; });
          }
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
  /// A group of at most W listed neighbours: `count` of them, and W indices (a short
  /// group repeats its first neighbour in the unused lanes, whose results are dropped).
  struct Group {
    std::array<std::int32_t, W> id;
    int count;
    Group(const std::int32_t* list, Index left) : count(static_cast<int>(std::min<Index>(W, left))) {
      for (int l = 0; l < W; ++l) id[static_cast<std::size_t>(l)] = list[l < count ? l : 0];
    }
  };

  /// `x_ij = xi - x_t`, `v_ij = vi - v_t` for the W neighbours t = `id[l]` of the view `P`.
  static void diff(const typename Packed<S>::View& P, const Arr& xi, const Arr& vi, const std::int32_t* id, ArrT& x_ij,
                   ArrT& v_ij) {
    unroll<dim>([&](auto k) { x_ij[k] = xi[k] - gather<T>(P.px[k], id); });
    unroll<dim>([&](auto k) { v_ij[k] = vi[k] - gather<T>(P.pv[k], id); });
  }

  /// Appends to `out`, from entry `count` on, the entries t in [lo, hi) of `P` with
  /// 0 < |xi - x_t|² < `r2max`, in order; returns the new count. The distances are
  /// computed W at a time from contiguous positions (read past `hi` into the padding
  /// of `Packed`), and the list is compacted without a branch (`out` has room for
  /// every candidate).
  static Index keep_within(const typename Packed<S>::View& P, const Arr& xi, Scalar r2max, Index lo, Index hi,
                           std::int32_t* __restrict out, Index count) {
    for (Index t0 = lo; t0 < hi; t0 += W) {
      // Starts from the first square, not from 0: without fast-math `0 + d²` is an add
      // the compiler must keep (it is not `d²` for d² = -0).
      const T d0 = xi[0] - load<T>(P.px[0] + t0);
      T r2 = d0 * d0;
      unroll<dim - 1>([&](auto k) {
        const T d = xi[k + 1] - load<T>(P.px[k + 1] + t0);
        r2 += d * d;
      });
      const LaneMask<T> keep = (r2 < r2max) & (r2 > Scalar(0));
      const int m = static_cast<int>(std::min<Index>(W, hi - t0));
      for (int l = 0; l < m; ++l) {
        out[count] = static_cast<std::int32_t>(t0 + l);
        count += lane_bit(keep, l);
      }
    }
    return count;
  }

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
