// Zero overhead, shown (issue 5 item 2). Each policy benchmark runs next to a
// hand-written baseline in the same binary, on the same particles:
//
//  * fluid step, paper policies (cubic spline, Tait γ = 7, Monaghan α = 1 β = 0.2,
//    XSPH ε = 0.05, leap-frog) vs `HandFluid`: the same algorithm with plain
//    arrays, 2-D, double, no templates, no Eigen (mirror ghosts, counting-sort
//    cell list in the same order, packed neighbour arrays, density pass with
//    stored neighbour lists, ρ update, force pass, kick-drift-kick), and the same
//    vectorisation across neighbours as the library's pair loops, written directly
//    with GCC vector types: distances of candidates W at a time, pair terms of W
//    listed neighbours at a time (gathers, vector square root), sums in list order;
//  * fluid step with no viscosity, no XSPH, no diffusion named vs the same
//    hand-written loop with those terms deleted, and the paper set plus δ-SPH,
//    to show what naming a feature costs;
//  * linear Wilson-θ structural step `fem::Solver<S, Q4Eas, WilsonTheta, NoDamping>`
//    vs the step written without a damping policy (`HandWilson`), plus Rayleigh
//    for the cost of naming damping.
//
// Before the benchmarks run, main() checks that each baseline computes the same
// state as the library (max relative difference printed, 0 = bit-identical;
// exit 1 above 1e-9). Run with --benchmark_repetitions=9
// --benchmark_report_aggregates_only=true --benchmark_enable_random_interleaving=true
// (repetitions of policy and baseline alternate, so load from other processes
// hits both alike) and compare medians and minima; items per second =
// particle-steps (fluid) or steps (structure). One-thread runs report CPU time.
//
// `--paired R` (before the Google Benchmark flags) first runs a paired comparison:
// policy and baseline live side by side and take turns, R rounds of a burst each
// (40 fluid steps, 400 structural steps), and each round gives one ratio of the two
// bursts' CPU times (process CPU time, so two threads count both). The median of
// those ratios is what docs/performance.md quotes: a burst pair is a few tens of
// milliseconds apart, so the host's slow drift (±20 % here over minutes) cancels in
// each ratio, which interleaved repetitions seconds apart do not achieve.
// `--paired-filter=S` right after it keeps the pairs whose name contains S.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <numbers>
#include <string>
#include <string_view>
#include <vector>

#include <sphfem/fem.hpp>
#include <sphfem/scenes/paper.hpp>
#include <sphfem/sph.hpp>

#if defined(__SSE2__)
#include <immintrin.h>
#endif

#include "paired.hpp"

using namespace sphfem;

namespace {

using S = Space2d;
using V = S::Vector;
constexpr double kDx = 0.01, kDt = 2e-5, kG = 9.81;
constexpr int kWarmSteps = 300;  // release the column so velocities (and viscosity) are non-trivial

sph::Tait paper_eos() { return sph::Tait{.rho0 = 1000, .c0 = sph::default_sound_speed(kG, 2.0), .gamma = 7}; }
sph::FluidParams<S> paper_params() {
  return {.h = 1.33 * kDx, .dx = kDx, .gravity = V(0, -kG), .tank = {.box = Box<S>{V(0, 0), V(4, 3)}}};
}
sph::Particles<S> paper_particles() { return sph::water_block(Box<S>{V(0, 0), V(1, 2)}, kDx, paper_eos(), kG); }

using FullFluid = sph::Fluid<S, sph::CubicSpline<S>, sph::Tait, sph::Monaghan, sph::XSPH, sph::NoDiffusion>;
using BareFluid = sph::Fluid<S, sph::CubicSpline<S>, sph::Tait, sph::NoViscosity, sph::NoXsph, sph::NoDiffusion>;

FullFluid full_fluid(sph::Particles<S> p = paper_particles()) {
  return FullFluid(std::move(p), paper_params(), paper_eos(), sph::Monaghan{.alpha = 1, .beta = 0.2},
                   sph::XSPH{.eps = 0.05});
}
BareFluid bare_fluid(sph::Particles<S> p = paper_particles()) {
  return BareFluid(std::move(p), paper_params(), paper_eos());
}
sph::Particles<S> flowing_particles() {
  static const sph::Particles<S> p = [] {
    auto f = full_fluid();
    for (int i = 0; i < kWarmSteps; ++i) f.step(kDt);
    return f.particles();
  }();
  return p;
}

// ---------------------------------------------------------------------------
// The hand-written lanes: kHandW doubles in one GCC vector (the width the library
// picks for the target: 4 with AVX, 2 with SSE2), and the few operations the
// passes use.
// ---------------------------------------------------------------------------
#if defined(__AVX__)
constexpr int kHandW = 4;
#else
constexpr int kHandW = 2;
#endif
typedef double HandLanes __attribute__((vector_size(kHandW * sizeof(double))));

HandLanes hand_sqrt(HandLanes x) {
#if defined(__AVX__)
  return reinterpret_cast<HandLanes>(_mm256_sqrt_pd(reinterpret_cast<__m256d>(x)));
#elif defined(__SSE2__)
  return reinterpret_cast<HandLanes>(_mm_sqrt_pd(reinterpret_cast<__m128d>(x)));
#else
  for (int l = 0; l < kHandW; ++l) x[l] = std::sqrt(x[l]);
  return x;
#endif
}
HandLanes hand_load(const double* p) {
  HandLanes v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
HandLanes hand_gather(const std::vector<double>& p, const std::int32_t* id) {
  HandLanes v;
  for (int l = 0; l < kHandW; ++l) v[l] = p[static_cast<std::size_t>(id[l])];
  return v;
}
// The indices of the group of listed neighbours from `list` on (`left` remain): the
// unused lanes of a short group repeat its first neighbour; returns the group's size.
int hand_group(const std::int32_t* list, Index left, std::int32_t* id) {
  const int count = static_cast<int>(std::min<Index>(kHandW, left));
  for (int l = 0; l < kHandW; ++l) id[l] = list[l < count ? l : 0];
  return count;
}

// ---------------------------------------------------------------------------
// The hand-written fluid: 2-D, double, plain arrays, no templates, no policies,
// no Eigen. The same algorithm and floating-point operations as sph::Fluid:
// kick, drift, tank reflection, reorder by cell, mirror ghosts, cell list over
// fluid + ghosts, packed component arrays, pass 1 (neighbour lists and dρ/dt),
// ρ += Δt dρ/dt, pass 2 (pressure, viscosity, XSPH over the stored lists), kick.
// ---------------------------------------------------------------------------
class HandFluid {
 public:
  HandFluid(const sph::Particles<S>& p, bool full) : full_(full) {
    n_ = p.size();
    const auto x = p.x(), v = p.v();
    for (Index i = 0; i < n_; ++i) {
      x_.push_back(x(0, i)), y_.push_back(x(1, i));
      vx_.push_back(v(0, i)), vy_.push_back(v(1, i));
      rho_.push_back(p.rho()[i]), m_.push_back(p.m()[i]), id_.push_back(i);
    }
    const std::size_t un = static_cast<std::size_t>(n_);
    ax_.assign(un, 0), ay_.assign(un, 0), ex_.assign(un, 0), ey_.assign(un, 0);
    drho_.assign(un, 0), p_.assign(un, 0), xsx_.assign(un, 0), xsy_.assign(un, 0);
    h_ = 1.33 * kDx;
    radius_ = 2 * h_;
    radius2_ = radius_ * radius_;
    c0_ = 10 * std::sqrt(2 * kG * 2.0);
    b_ = 1000.0 * c0_ * c0_ / 7.0;
    glo_x_ = -radius_, glo_y_ = -radius_;
    inv_cell_ = 1 / radius_;
    ncx_ = static_cast<Index>(std::ceil((4 + 2 * radius_) * inv_cell_));
    ncy_ = static_cast<Index>(std::ceil((3 + 2 * radius_) * inv_cell_));
    alpha_half_ = 0.5, beta_ = 0.2, eta2_ = 0.001 * h_ * h_, eps2_ = 0.1;
    sigma_ = 10 / (7 * std::numbers::pi * h_ * h_);
    for (Index i = 0; i < n_; ++i) p_[static_cast<std::size_t>(i)] = pressure(rho_[static_cast<std::size_t>(i)]);
    reorder();
    evaluate(0);
    finish();
  }

  void step(double dt) {
    const double half = dt / 2;
    const std::size_t n = static_cast<std::size_t>(n_);
    SPHFEM_OMP_FOR
    for (std::size_t i = 0; i < n; ++i) {
      vx_[i] += half * (ax_[i] + ex_[i]);
      vy_[i] += half * (ay_[i] + ey_[i]);
      x_[i] += dt * (vx_[i] + xsx_[i]);
      y_[i] += dt * (vy_[i] + xsy_[i]);
    }
    reflect();
    reorder();
    evaluate(dt);
    SPHFEM_OMP_FOR
    for (std::size_t i = 0; i < n; ++i) {
      vx_[i] += half * (ax_[i] + ex_[i]);
      vy_[i] += half * (ay_[i] + ey_[i]);
    }
    finish();
  }

  Index size() const { return n_; }
  // State of the particle with original index `id` (for the equality check).
  void state_by_id(std::vector<double>& out) const {
    out.assign(static_cast<std::size_t>(5 * n_), 0);
    for (std::size_t i = 0; i < static_cast<std::size_t>(n_); ++i) {
      const std::size_t k = static_cast<std::size_t>(id_[i]) * 5;
      out[k] = x_[i], out[k + 1] = y_[i], out[k + 2] = vx_[i], out[k + 3] = vy_[i], out[k + 4] = rho_[i];
    }
  }

 private:
  double pressure(double rho) const {
    const double s = rho / 1000.0;
    const double s2 = s * s, s4 = s2 * s2;  // s^7 in the order of detail::int_pow
    return b_ * (s * s2 * s4 - 1);
  }
  double sound_speed(double rho) const {
    const double s = rho / 1000.0;
    const double s2 = s * s;
    return c0_ * std::sqrt(s2 * (s2 * s2));
  }
  Index cell_index(double x, double y) const {
    const double fx = (x - glo_x_) * inv_cell_, fy = (y - glo_y_) * inv_cell_;  // truncated where > 0
    const Index cx = !(fx > 0) ? 0 : (fx >= static_cast<double>(ncx_ - 1) ? ncx_ - 1 : static_cast<Index>(fx));
    const Index cy = !(fy > 0) ? 0 : (fy >= static_cast<double>(ncy_ - 1) ? ncy_ - 1 : static_cast<Index>(fy));
    return cx + cy * ncx_;
  }
  // Stable counting sort of `count` points into cells.
  void bin(Index count, const double* px, const double* py, std::vector<Index>& start, std::vector<Index>& order,
           std::vector<Index>& cell_of_) {
    cell_of_.resize(static_cast<std::size_t>(count));
    order.resize(static_cast<std::size_t>(count));
    start.assign(static_cast<std::size_t>(ncx_ * ncy_ + 1), 0);
    for (Index k = 0; k < count; ++k) {
      const Index c = cell_index(px[k], py[k]);
      cell_of_[static_cast<std::size_t>(k)] = c;
      ++start[static_cast<std::size_t>(c) + 1];
    }
    for (std::size_t c = 1; c < start.size(); ++c) start[c] += start[c - 1];
    fill_.assign(start.begin(), start.end() - 1);
    for (Index k = 0; k < count; ++k)
      order[static_cast<std::size_t>(fill_[static_cast<std::size_t>(cell_of_[static_cast<std::size_t>(k)])]++)] = k;
  }
  void permute(std::vector<double>& f) {
    tmp_.resize(f.size());
    for (std::size_t k = 0; k < order_.size(); ++k) tmp_[k] = f[static_cast<std::size_t>(order_[k])];
    f.swap(tmp_);
  }
  void reorder() {
    bin(n_, x_.data(), y_.data(), cell_start_, order_, cell_of_);
    for (auto* f : {&x_, &vx_, &ax_, &ex_, &y_, &vy_, &ay_, &ey_, &rho_, &drho_, &p_, &m_}) permute(*f);
    tmp_id_.resize(id_.size());
    for (std::size_t k = 0; k < order_.size(); ++k) tmp_id_[k] = id_[static_cast<std::size_t>(order_[k])];
    id_.swap(tmp_id_);
  }
  void reflect() {
    for (std::size_t i = 0; i < static_cast<std::size_t>(n_); ++i) {
      if (x_[i] < 0) x_[i] = -x_[i], vx_[i] = vx_[i] < 0 ? -vx_[i] : vx_[i];
      if (x_[i] > 4) x_[i] = 8 - x_[i], vx_[i] = vx_[i] > 0 ? -vx_[i] : vx_[i];
      if (y_[i] < 0) y_[i] = -y_[i], vy_[i] = vy_[i] < 0 ? -vy_[i] : vy_[i];
    }
  }
  // Mirror ghosts across the left, right and bottom walls (and the bottom corners).
  void ghosts() {
    gsrc_.clear(), gx_.clear(), gy_.clear(), gflip_x_.clear(), gflip_y_.clear();
    for (Index i = 0; i < n_; ++i) {
      const double x = x_[static_cast<std::size_t>(i)], y = y_[static_cast<std::size_t>(i)];
      const bool l = x < radius_, r = 4 - x < radius_, b = y < radius_;
      const int nxo = 1 + l + r, nyo = 1 + b;
      if (nxo * nyo == 1) continue;
      for (int combo = 1; combo < nxo * nyo; ++combo) {
        const int cx = combo % nxo, cy = combo / nxo;
        double gx = x, gy = y;
        bool fx = false;
        if (cx != 0) {
          const bool lower = l && (cx == 1);
          gx = lower ? -x : 8 - x;
          fx = true;
        }
        if (cy != 0) gy = -y;
        gsrc_.push_back(i), gx_.push_back(gx), gy_.push_back(gy), gflip_x_.push_back(fx), gflip_y_.push_back(cy != 0);
      }
    }
  }
  void evaluate(double density_dt) {
    ghosts();
    const Index n = n_, g = static_cast<Index>(gsrc_.size());
    bin(n, x_.data(), y_.data(), cell_start_, order_, cell_of_);
    bin(g, gx_.data(), gy_.data(), gcell_start_, gorder_, gcell_of_);
    const std::size_t un = static_cast<std::size_t>(n), ug = static_cast<std::size_t>(g);
    // kHandW entries of padding after the positions: the distance scan reads whole groups.
    fx_.resize(un + kHandW), fy_.resize(un + kHandW), fvx_.resize(un), fvy_.resize(un);
    frho_.resize(un), fpr2_.resize(un), fc_.resize(un), fm_.resize(un), fsrc_.resize(un);
    qx_.resize(ug + kHandW), qy_.resize(ug + kHandW), qvx_.resize(ug), qvy_.resize(ug);
    qrho_.resize(ug), qpr2_.resize(ug), qc_.resize(ug), qm_.resize(ug), qsrc_.resize(ug);
    // P/ρ² and c from the EOS as each entry is packed; one parallel region.
    SPHFEM_PRAGMA(omp parallel)
    {
      SPHFEM_PRAGMA(omp for schedule(static) nowait)
      for (Index s = 0; s < n; ++s) {
        const std::size_t us = static_cast<std::size_t>(s), i = static_cast<std::size_t>(order_[us]);
        const double r = rho_[i];
        fx_[us] = x_[i], fy_[us] = y_[i], fvx_[us] = vx_[i], fvy_[us] = vy_[i];
        frho_[us] = r, fpr2_[us] = pressure(r) / (r * r), fc_[us] = sound_speed(r), fm_[us] = m_[i];
        fsrc_[us] = static_cast<Index>(i);
      }
      SPHFEM_PRAGMA(omp for schedule(static))
      for (Index s = 0; s < g; ++s) {
        const std::size_t us = static_cast<std::size_t>(s), k = static_cast<std::size_t>(gorder_[us]);
        const std::size_t i = static_cast<std::size_t>(gsrc_[k]);
        const double r = rho_[i];
        qx_[us] = gx_[k], qy_[us] = gy_[k];
        qvx_[us] = gflip_x_[k] ? -vx_[i] : vx_[i];
        qvy_[us] = gflip_y_[k] ? -vy_[i] : vy_[i];
        qrho_[us] = r, qpr2_[us] = pressure(r) / (r * r), qc_[us] = sound_speed(r), qm_[us] = m_[i];
        qsrc_[us] = static_cast<Index>(i);
      }
    }
    plan_chunks();
    full_ ? density_pass<true>(density_dt) : density_pass<false>(density_dt);
    full_ ? force_pass<true>() : force_pass<false>();
  }
  // Fixed chunks of packed particles; chunk c scatters into its buffer over [c·B, reach_c).
  void plan_chunks() {
    const Index n = n_;
    chunk_ = std::clamp<Index>(n / 32, 256, 4096);
    const Index chunks = (n + chunk_ - 1) / chunk_;
    reach_.assign(static_cast<std::size_t>(chunks), 0);
    SPHFEM_OMP_FOR
    for (Index c = 0; c < chunks; ++c) {
      const Index b = c * chunk_, e = std::min(n, b + chunk_);
      Index r = e, last = -1;
      for (Index s = b; s < e; ++s) {
        const Index cell = cell_of_[static_cast<std::size_t>(order_[static_cast<std::size_t>(s)])];
        if (cell == last) continue;
        last = cell;
        const Index cx = std::min(cell % ncx_ + 1, ncx_ - 1), cy = std::min(cell / ncx_ + 1, ncy_ - 1);
        r = std::max(r, cell_start_[static_cast<std::size_t>(cy * ncx_ + cx + 1)]);
      }
      reach_[static_cast<std::size_t>(c)] = r;
    }
    for (std::size_t c = 1; c < reach_.size(); ++c) reach_[c] = std::max(reach_[c], reach_[c - 1]);
    offset_.assign(reach_.size() + 1, 0);
    for (std::size_t c = 0; c < reach_.size(); ++c)
      offset_[c + 1] = offset_[c] + (reach_[c] - static_cast<Index>(c) * chunk_);
  }
  template <int width>
  void gather(Index s, double* out) const {
    const Index own = s / chunk_;
    Index c = own;
    while (c > 0 && reach_[static_cast<std::size_t>(c - 1)] > s) --c;
    for (int k = 0; k < width; ++k) out[k] = 0;
    for (; c <= own; ++c) {
      const double* b = buf_.data() + static_cast<std::size_t>(offset_[static_cast<std::size_t>(c)] * width + (s - c * chunk_) * width);
      for (int k = 0; k < width; ++k) out[k] += b[k];
    }
  }
  // The cubic spline with 1/h and σ passed in (locals of the calling loop, hoisted),
  // on kHandW distances; both pieces are evaluated and selected lane by lane.
  static HandLanes dwdr(HandLanes r, double ih, double sig) {
    const HandLanes q = r * ih, t = 2.0 - q, zero{};
    const HandLanes d = q < 1.0 ? -3.0 * q + 2.25 * q * q : -0.75 * t * t;
    return q < 2.0 ? sig * ih * d : zero;
  }
  static HandLanes w(HandLanes r, double ih, double sig) {
    const HandLanes q = r * ih, t = 2.0 - q, zero{};
    const HandLanes v = q < 1.0 ? 1.0 - 1.5 * q * q + 0.75 * q * q * q : 0.25 * t * t * t;
    return q < 2.0 ? sig * v : zero;
  }
  // Pass 1: neighbour lists (forward fluid cells, all ghost cells) and dρ/dt, each fluid pair once.
  // With density_dt > 0, then ρ += density_dt · dρ/dt and the packed ρ, P/ρ², c.
  template <bool full>
  void density_pass(double density_dt) {
    const Index n = n_;
    const Index chunks = static_cast<Index>(reach_.size());
    lists_.resize(static_cast<std::size_t>(chunks));
    pair_f_.resize(static_cast<std::size_t>(chunks));
    pair_r_.resize(static_cast<std::size_t>(chunks));
    nb_begin_.resize(static_cast<std::size_t>(n));
    nb_count_.resize(static_cast<std::size_t>(2 * n));
    buf_.assign(static_cast<std::size_t>(offset_.back()), 0.0);
    SPHFEM_PRAGMA(omp parallel for schedule(dynamic, 1))
    for (Index c = 0; c < chunks; ++c) {
      const Index b = c * chunk_, e = std::min(n, b + chunk_);
      double* __restrict buf = buf_.data() + offset_[static_cast<std::size_t>(c)] - b;
      const double ih = 1 / h_, sig = sigma_, r2max = radius2_;
      std::vector<std::int32_t>& ids = lists_[static_cast<std::size_t>(c)];
      std::vector<double>& fs = pair_f_[static_cast<std::size_t>(c)];
      std::vector<double>& rs = pair_r_[static_cast<std::size_t>(c)];
      std::size_t used = 0;
      for (Index s = b; s < e; ++s) {
        const std::size_t us = static_cast<std::size_t>(s);
        const double xi = fx_[us], yi = fy_[us], vxi = fvx_[us], vyi = fvy_[us], m_i = fm_[us];
        const Index cell = cell_index(xi, yi);
        const Index cx = cell % ncx_, cy = cell / ncx_;
        const Index x0 = std::max<Index>(cx - 1, 0), x1 = std::min<Index>(cx + 1, ncx_ - 1);
        const Index y0 = std::max<Index>(cy - 1, 0), y1 = std::min<Index>(cy + 1, ncy_ - 1);
        const Index a0 = std::max(cell_start_[static_cast<std::size_t>(cy * ncx_ + cx)], s + 1);
        const Index a1 = cell_start_[static_cast<std::size_t>(cy * ncx_ + x1 + 1)];
        const bool up = cy + 1 < ncy_;
        const Index b0 = up ? cell_start_[static_cast<std::size_t>((cy + 1) * ncx_ + x0)] : 0;
        const Index b1 = up ? cell_start_[static_cast<std::size_t>((cy + 1) * ncx_ + x1 + 1)] : 0;
        Index candidates = std::max<Index>(a1 - a0, 0) + (b1 - b0);
        for (Index yy = y0; yy <= y1; ++yy)
          candidates += gcell_start_[static_cast<std::size_t>(yy * ncx_ + x1 + 1)] - gcell_start_[static_cast<std::size_t>(yy * ncx_ + x0)];
        // kHandW entries of slack: a group's lanes are stored whole.
        const std::size_t need = used + static_cast<std::size_t>(candidates + kHandW);
        if (need > ids.size()) ids.resize(std::max(2 * ids.size(), need));
        if (fs.size() < ids.size()) fs.resize(ids.size());
        if (full && rs.size() < ids.size()) rs.resize(ids.size());
        std::int32_t* __restrict bf = ids.data() + used;
        double* __restrict fl = fs.data() + used;
        double* __restrict rl = full ? rs.data() + used : nullptr;
        Index nf = 0, ng = 0;
        // Distances of kHandW consecutive candidates at once (reading past `hi` into
        // the padding), kept in order without a branch.
        const auto scan = [&](const std::vector<double>& px, const std::vector<double>& py, Index lo, Index hi,
                              std::int32_t* __restrict out, Index& count) {
          for (Index t0 = lo; t0 < hi; t0 += kHandW) {
            const HandLanes dx = xi - hand_load(px.data() + t0), dy = yi - hand_load(py.data() + t0);
            const HandLanes r2 = dx * dx + dy * dy;
            const auto keep = (r2 < r2max) & (r2 > 0.0);
            const int m = static_cast<int>(std::min<Index>(kHandW, hi - t0));
            for (int l = 0; l < m; ++l) {
              out[count] = static_cast<std::int32_t>(t0 + l);
              count += keep[l] != 0;
            }
          }
        };
        scan(fx_, fy_, a0, a1, bf, nf);
        scan(fx_, fy_, b0, b1, bf, nf);
        std::int32_t* __restrict bg = bf + nf;
        for (Index yy = y0; yy <= y1; ++yy)
          scan(qx_, qy_, gcell_start_[static_cast<std::size_t>(yy * ncx_ + x0)],
               gcell_start_[static_cast<std::size_t>(yy * ncx_ + x1 + 1)], bg, ng);
        nb_begin_[us] = static_cast<Index>(used), nb_count_[2 * us] = nf, nb_count_[2 * us + 1] = ng;
        used += static_cast<std::size_t>(nf + ng);
        double dr = 0;
        std::int32_t id[kHandW];
        double ti[kHandW], tj[kHandW];
        for (Index q0 = 0; q0 < nf; q0 += kHandW) {
          const int cnt = hand_group(bf + q0, nf - q0, id);
          const HandLanes dx = xi - hand_gather(fx_, id), dy = yi - hand_gather(fy_, id);
          const HandLanes dvx = vxi - hand_gather(fvx_, id), dvy = vyi - hand_gather(fvy_, id);
          const HandLanes r = hand_sqrt(dx * dx + dy * dy);
          const HandLanes f = dwdr(r, ih, sig) / r;
          std::memcpy(fl + q0, &f, sizeof f);
          if constexpr (full) std::memcpy(rl + q0, &r, sizeof r);
          const HandLanes w = f * (dvx * dx + dvy * dy);
          const HandLanes to_i = hand_gather(fm_, id) * w, to_j = m_i * w;
          std::memcpy(ti, &to_i, sizeof ti), std::memcpy(tj, &to_j, sizeof tj);
          for (int l = 0; l < cnt; ++l) {
            dr += ti[l];
            buf[id[l]] += tj[l];
          }
        }
        for (Index q0 = 0; q0 < ng; q0 += kHandW) {
          const int cnt = hand_group(bg + q0, ng - q0, id);
          const HandLanes dx = xi - hand_gather(qx_, id), dy = yi - hand_gather(qy_, id);
          const HandLanes dvx = vxi - hand_gather(qvx_, id), dvy = vyi - hand_gather(qvy_, id);
          const HandLanes r = hand_sqrt(dx * dx + dy * dy);
          const HandLanes f = dwdr(r, ih, sig) / r;
          std::memcpy(fl + nf + q0, &f, sizeof f);
          if constexpr (full) std::memcpy(rl + nf + q0, &r, sizeof r);
          const HandLanes to_i = hand_gather(qm_, id) * f * (dvx * dx + dvy * dy);
          std::memcpy(ti, &to_i, sizeof ti);
          for (int l = 0; l < cnt; ++l) dr += ti[l];
        }
        buf[s] += dr;
      }
    }
    if (!(density_dt > 0)) {
      SPHFEM_OMP_FOR
      for (Index s = 0; s < n; ++s) {
        double d;
        gather<1>(s, &d);
        drho_[static_cast<std::size_t>(fsrc_[static_cast<std::size_t>(s)])] = d;
      }
      return;
    }
    const Index g = static_cast<Index>(qsrc_.size());
    SPHFEM_PRAGMA(omp parallel)
    {
      SPHFEM_PRAGMA(omp for schedule(static))
      for (Index s = 0; s < n; ++s) {
        double d;
        gather<1>(s, &d);
        const std::size_t us = static_cast<std::size_t>(s), i = static_cast<std::size_t>(fsrc_[us]);
        drho_[i] = d;
        const double r = rho_[i] += density_dt * d;
        frho_[us] = r, fpr2_[us] = pressure(r) / (r * r), fc_[us] = sound_speed(r);
      }
      SPHFEM_PRAGMA(omp for schedule(static) nowait)
      for (Index s = 0; s < g; ++s) {
        const std::size_t us = static_cast<std::size_t>(s), i = static_cast<std::size_t>(qsrc_[us]);
        const double r = rho_[i];
        qrho_[us] = r, qpr2_[us] = pressure(r) / (r * r), qc_[us] = sound_speed(r);
      }
    }
  }
  // Pass 2 over the stored lists, each fluid pair once: pressure, and with `full`
  // Monaghan viscosity and XSPH.
  template <bool full>
  void force_pass() {
    constexpr int width = full ? 4 : 2;
    const Index n = n_;
    const Index chunks = static_cast<Index>(reach_.size());
    buf_.assign(static_cast<std::size_t>(offset_.back() * width), 0.0);
    SPHFEM_PRAGMA(omp parallel for schedule(dynamic, 1))
    for (Index c = 0; c < chunks; ++c) {
      const Index b = c * chunk_, e = std::min(n, b + chunk_);
      double* __restrict buf = buf_.data() + (offset_[static_cast<std::size_t>(c)] - b) * width;
      // Copies in the closure, local to the thread's loop: stores through `buf` cannot alias them.
      // f = ∇W/r and r come from the density pass.
      const auto pair = [ih = 1 / h_, sig = sigma_, h = h_, eta2 = eta2_, ah = alpha_half_, be = beta_](
                            HandLanes dx, HandLanes dy, HandLanes dvx, HandLanes dvy, HandLanes f, HandLanes r,
                            double rho_i, double pr2_i, double c_i, HandLanes rho_j, HandLanes pr2_j, HandLanes c_j,
                            HandLanes& pf, HandLanes& xw) {
        HandLanes pij = pr2_i + pr2_j;
        if constexpr (full) {
          const HandLanes rho_sum = rho_i + rho_j;
          const HandLanes e2 = (dx * dx + dy * dy) + eta2;
          const HandLanes inv = 1.0 / (rho_sum * e2);
          const HandLanes vx = dvx * dx + dvy * dy, zero{};
          const HandLanes mu = h * (zero < vx ? zero : vx) * (inv * rho_sum);  // std::min(vx, 0)
          pij += (-ah * (c_i + c_j) * mu + be * mu * mu) * 2.0 * (inv * e2);
          xw = w(r, ih, sig) * (inv * e2);
        }
        pf = pij * f;
      };
      for (Index s = b; s < e; ++s) {
        const std::size_t us = static_cast<std::size_t>(s);
        const double xi = fx_[us], yi = fy_[us], vxi = fvx_[us], vyi = fvy_[us];
        const double rho_i = frho_[us], pr2_i = fpr2_[us], c_i = fc_[us], m_i = fm_[us];
        const Index nf = nb_count_[2 * us], ng = nb_count_[2 * us + 1];
        const std::int32_t* __restrict bf = lists_[static_cast<std::size_t>(c)].data() + nb_begin_[us];
        const std::int32_t* __restrict bg = bf + nf;
        const double* __restrict ff = pair_f_[static_cast<std::size_t>(c)].data() + nb_begin_[us];
        const double* __restrict rr = full ? pair_r_[static_cast<std::size_t>(c)].data() + nb_begin_[us] : nullptr;
        double accx = 0, accy = 0, xsx = 0, xsy = 0;
        std::int32_t id[kHandW];
        // The lanes' products: own sums (a*), the neighbours' shares (b*).
        double ax[kHandW], ay[kHandW], bx[kHandW], by[kHandW], sx[kHandW], sy[kHandW], tx[kHandW], ty[kHandW];
        for (Index q0 = 0; q0 < nf; q0 += kHandW) {
          const int cnt = hand_group(bf + q0, nf - q0, id);
          const HandLanes dx = xi - hand_gather(fx_, id), dy = yi - hand_gather(fy_, id);
          const HandLanes dvx = vxi - hand_gather(fvx_, id), dvy = vyi - hand_gather(fvy_, id);
          HandLanes pf, xw{};
          pair(dx, dy, dvx, dvy, hand_load(ff + q0), full ? hand_load(rr + q0) : HandLanes{}, rho_i, pr2_i, c_i,
               hand_gather(frho_, id), hand_gather(fpr2_, id), hand_gather(fc_, id), pf, xw);
          const HandLanes m_j = hand_gather(fm_, id);
          const HandLanes vax = (m_j * pf) * dx, vay = (m_j * pf) * dy, vbx = (m_i * pf) * dx, vby = (m_i * pf) * dy;
          std::memcpy(ax, &vax, sizeof ax), std::memcpy(ay, &vay, sizeof ay);
          std::memcpy(bx, &vbx, sizeof bx), std::memcpy(by, &vby, sizeof by);
          if constexpr (full) {
            const HandLanes vsx = (m_j * xw) * dvx, vsy = (m_j * xw) * dvy, vtx = (m_i * xw) * dvx, vty = (m_i * xw) * dvy;
            std::memcpy(sx, &vsx, sizeof sx), std::memcpy(sy, &vsy, sizeof sy);
            std::memcpy(tx, &vtx, sizeof tx), std::memcpy(ty, &vty, sizeof ty);
          }
          for (int l = 0; l < cnt; ++l) {
            double* bt = buf + static_cast<Index>(id[l]) * width;
            accx -= ax[l], accy -= ay[l];
            bt[0] += bx[l], bt[1] += by[l];
            if constexpr (full) {
              xsx -= sx[l], xsy -= sy[l];
              bt[2] += tx[l], bt[3] += ty[l];
            }
          }
        }
        for (Index q0 = 0; q0 < ng; q0 += kHandW) {
          const int cnt = hand_group(bg + q0, ng - q0, id);
          const HandLanes dx = xi - hand_gather(qx_, id), dy = yi - hand_gather(qy_, id);
          const HandLanes dvx = vxi - hand_gather(qvx_, id), dvy = vyi - hand_gather(qvy_, id);
          HandLanes pf, xw{};
          pair(dx, dy, dvx, dvy, hand_load(ff + nf + q0), full ? hand_load(rr + nf + q0) : HandLanes{}, rho_i, pr2_i,
               c_i, hand_gather(qrho_, id), hand_gather(qpr2_, id), hand_gather(qc_, id), pf, xw);
          const HandLanes m_j = hand_gather(qm_, id);
          const HandLanes vax = (m_j * pf) * dx, vay = (m_j * pf) * dy;
          std::memcpy(ax, &vax, sizeof ax), std::memcpy(ay, &vay, sizeof ay);
          if constexpr (full) {
            const HandLanes vsx = (m_j * xw) * dvx, vsy = (m_j * xw) * dvy;
            std::memcpy(sx, &vsx, sizeof sx), std::memcpy(sy, &vsy, sizeof sy);
          }
          for (int l = 0; l < cnt; ++l) {
            accx -= ax[l], accy -= ay[l];
            if constexpr (full) xsx -= sx[l], xsy -= sy[l];
          }
        }
        double* bs = buf + s * width;
        bs[0] += accx, bs[1] += accy;
        if constexpr (full) bs[2] += xsx, bs[3] += xsy;
      }
    }
    SPHFEM_OMP_FOR
    for (Index s = 0; s < n; ++s) {
      double sum[width];
      gather<width>(s, sum);
      const std::size_t i = static_cast<std::size_t>(fsrc_[static_cast<std::size_t>(s)]);
      ax_[i] = sum[0] + 0.0, ay_[i] = sum[1] + -kG;
      if constexpr (full) xsx_[i] = eps2_ * sum[2], xsy_[i] = eps2_ * sum[3];
    }
  }
  void finish() {
    const std::size_t n = static_cast<std::size_t>(n_);
    double mv = 0, ma = 0;
    int bad = 0;
    const double inf = std::numeric_limits<double>::infinity();
    SPHFEM_PRAGMA(omp parallel for schedule(static) reduction(max : mv, ma) reduction(| : bad))
    for (std::size_t i = 0; i < n; ++i) {
      const double r = rho_[i];
      p_[i] = pressure(r);
      const double v2 = vx_[i] * vx_[i] + vy_[i] * vy_[i];
      const double a2 = (ax_[i] + ex_[i]) * (ax_[i] + ex_[i]) + (ay_[i] + ey_[i]) * (ay_[i] + ey_[i]);
      const bool ok = r > 0 && r < inf && v2 < inf && a2 < inf && x_[i] * x_[i] + y_[i] * y_[i] < inf;
      bad |= ok ? 0 : 1;
      mv = std::max(mv, v2);
      ma = std::max(ma, a2);
    }
    max_v2_ = mv, max_a2_ = ma;
    if (bad) throw std::runtime_error("HandFluid: blow-up");
  }

  bool full_;
  Index n_ = 0, chunk_ = 256;
  std::vector<double> x_, y_, vx_, vy_, ax_, ay_, ex_, ey_, rho_, drho_, p_, m_, xsx_, xsy_, tmp_;
  std::vector<Index> id_, tmp_id_;
  std::vector<Index> cell_start_, gcell_start_, cell_of_, gcell_of_, order_, gorder_, fill_, gsrc_, fsrc_, qsrc_, nb_count_;
  std::vector<Index> reach_, offset_;
  std::vector<std::vector<std::int32_t>> lists_;
  std::vector<std::vector<double>> pair_f_, pair_r_;  // per listed pair: ∇W/r, and r (full set)
  std::vector<Index> nb_begin_;
  std::vector<double> buf_;
  std::vector<double> gx_, gy_;
  std::vector<char> gflip_x_, gflip_y_;
  std::vector<double> fx_, fy_, fvx_, fvy_, frho_, fpr2_, fc_, fm_;
  std::vector<double> qx_, qy_, qvx_, qvy_, qrho_, qpr2_, qc_, qm_;
  double h_, radius_, radius2_, c0_, b_, glo_x_, glo_y_, inv_cell_;
  Index ncx_ = 0, ncy_ = 0;
  double alpha_half_, beta_, eta2_, eps2_, sigma_;
  double max_v2_ = 0, max_a2_ = 0;
};

template <class F>
void fluid_state_by_id(const F& f, std::vector<double>& out) {
  const auto& p = f.particles();
  out.assign(static_cast<std::size_t>(5 * p.size()), 0);
  for (Index i = 0; i < p.size(); ++i) {
    const std::size_t k = static_cast<std::size_t>(p.id()[i]) * 5;
    out[k] = p.x()(0, i), out[k + 1] = p.x()(1, i), out[k + 2] = p.v()(0, i), out[k + 3] = p.v()(1, i),
    out[k + 4] = p.rho()[i];
  }
}

// Largest difference per quantity, relative to that quantity's largest magnitude.
double max_rel_diff(const std::vector<double>& a, const std::vector<double>& b) {
  double worst = 0;
  for (int q = 0; q < 5; ++q) {
    double scale = 0, diff = 0;
    for (std::size_t i = static_cast<std::size_t>(q); i < a.size(); i += 5)
      scale = std::max(scale, std::abs(a[i])), diff = std::max(diff, std::abs(a[i] - b[i]));
    worst = std::max(worst, scale > 0 ? diff / scale : diff);
  }
  return worst;
}

// ---- fluid benchmarks ---------------------------------------------------------
template <class F>
void run_fluid(benchmark::State& state, F& fluid, Index n) {
  for (auto _ : state) fluid.step(kDt);
  state.SetItemsProcessed(state.iterations() * n);
  state.counters["threads"] = num_threads();
}

void BM_fluid_policy_full(benchmark::State& state) {
  set_num_threads(static_cast<int>(state.range(0)));
  auto f = full_fluid(flowing_particles());
  run_fluid(state, f, f.particles().size());
}
void BM_fluid_hand_full(benchmark::State& state) {
  set_num_threads(static_cast<int>(state.range(0)));
  HandFluid f(flowing_particles(), true);
  run_fluid(state, f, f.size());
}
void BM_fluid_policy_bare(benchmark::State& state) {
  set_num_threads(static_cast<int>(state.range(0)));
  auto f = bare_fluid(flowing_particles());
  run_fluid(state, f, f.particles().size());
}
void BM_fluid_hand_bare(benchmark::State& state) {
  set_num_threads(static_cast<int>(state.range(0)));
  HandFluid f(flowing_particles(), false);
  run_fluid(state, f, f.size());
}
void BM_fluid_policy_full_delta(benchmark::State& state) {
  set_num_threads(static_cast<int>(state.range(0)));
  sph::Fluid<S, sph::CubicSpline<S>, sph::Tait, sph::Monaghan, sph::XSPH, sph::DeltaSph> f(
      flowing_particles(), paper_params(), paper_eos(), sph::Monaghan{.alpha = 1, .beta = 0.2}, sph::XSPH{.eps = 0.05},
      sph::DeltaSph{.delta = 0.1});
  run_fluid(state, f, f.particles().size());
}

// ---- structure: linear Wilson-θ step ------------------------------------------
using Eas = fem::Q4Eas<S>;
using VectorX = Eigen::VectorXd;
using SparseMatrix = Eigen::SparseMatrix<double>;

// The paper's 10 mm plate, refined (8 x 60 Q4Eas, linear), clamped at the bottom,
// under a uniform side pressure. Wilson-θ = 1.42, dt = 2e-5 s (the fluid's step).
fem::Structure<S, Eas> plate() {
  sphfem::scenes::Plate spec = sphfem::scenes::paper_plate();
  spec.shape.x0 = 0;
  spec.nx = 8;
  spec.ny = 60;
  const fem::Rectangle<S> r = sphfem::scenes::plate_rectangle<S>(spec);
  fem::Constraints<S> c;
  c.clamp(r.edge_nodes(fem::Edge::bottom));
  return {fem::make_rectangle(r), sphfem::scenes::plate_material<S>(spec), c, {.nonlinear = false}};
}
VectorX side_load(const fem::Structure<S, Eas>& s) {
  VectorX f = VectorX::Zero(s.num_dofs());
  for (Index n = 0; n < s.mesh().num_nodes(); ++n)
    if (s.mesh().node(n).x() < 1e-9) f[2 * n] = 1.0;
  return f;
}

// The same step without a damping policy: the linear branch of fem::Solver's
// begin_step / solve_step / commit written out with C = 0.
class HandWilson {
 public:
  explicit HandWilson(fem::Structure<S, Eas> s) : s_(std::move(s)) {
    const Index nf = s_.num_free();
    u_ = v_ = a_ = us_ = u1_ = v1_ = a1_ = VectorX::Zero(nf);
    f_n_ = f_end_ = VectorX::Zero(s_.num_dofs());
    u_full_ = u1_full_ = s_.prescribed();
    Khat_ = s_.pattern();
    ldlt_.analyzePattern(Khat_);
  }
  void step(double dt, const VectorX& f_end) {
    // begin_step
    us_ = u_, u1_ = u_, v1_ = v_, a1_ = a_, u1_full_ = u_full_;
    const double theta = 1.42, tau = theta * dt;
    const double a_u = 6 / (tau * tau), a_v = -6 / tau, a_a = -2;
    fi_ = s_.initial_stiffness() * u_;
    if (dt != factor_dt_) {
      const double* k = s_.initial_stiffness().valuePtr();
      const double* m = s_.mass().valuePtr();
      double* h = Khat_.valuePtr();
      for (Index i = 0; i < Khat_.nonZeros(); ++i) h[i] = k[i] + a_u * m[i];
      ldlt_.factorize(Khat_);
      factor_dt_ = dt;
    }
    // solve_step: one correction is exact for a linear structure
    f_end_ = f_end;
    const VectorX fs = s_.restrict(f_n_ + theta * (f_end_ - f_n_));
    const auto& M = s_.mass();
    VectorX as;
    for (int it = 0;; ++it) {
      if (it > 0) fi_ = s_.initial_stiffness() * us_;
      const VectorX du = us_ - u_;
      as = a_u * du + a_v * v_ + a_a * a_;
      const VectorX Ma = M * as;
      r_ = fs - Ma - fi_;
      if (it == 1) break;
      const VectorX d = ldlt_.solve(r_);
      us_ += d;
    }
    const VectorX da = (as - a_) / theta;
    u1_ = u_ + dt * v_ + (dt * dt / 2) * a_ + (dt * dt / 6) * da;
    v1_ = v_ + dt * a_ + (dt / 2) * da;
    a1_ = a_ + da;
    if (!u1_.allFinite() || !v1_.allFinite() || !a1_.allFinite()) throw std::runtime_error("HandWilson: not finite");
    u1_full_ = s_.expand(u1_, s_.prescribed());
    // commit
    const VectorX du_full = u1_full_ - u_full_;
    external_work_ += 0.5 * du_full.dot(f_n_ + f_end_);
    u_ = u1_, v_ = v1_, a_ = a1_, u_full_ = u1_full_, f_n_ = f_end_;
  }
  const VectorX& displacement() const { return u_full_; }
  double external_work() const { return external_work_; }

 private:
  fem::Structure<S, Eas> s_;
  SparseMatrix Khat_;
  Eigen::SimplicialLDLT<SparseMatrix> ldlt_;
  VectorX u_, v_, a_, us_, u1_, v1_, a1_, fi_, r_, f_n_, f_end_, u_full_, u1_full_;
  double factor_dt_ = -1, external_work_ = 0;
};

constexpr double kFemDt = 2e-5;

void BM_fem_policy_no_damping(benchmark::State& state) {
  fem::Solver<S, Eas, fem::WilsonTheta, fem::NoDamping> solver(plate(), fem::WilsonTheta{.theta = 1.42});
  const VectorX f = side_load(solver.structure());
  for (auto _ : state) {
    solver.step(kFemDt, f);
    benchmark::DoNotOptimize(solver.displacement().data());
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["dofs"] = static_cast<double>(solver.num_dofs());
}
void BM_fem_hand_no_damping(benchmark::State& state) {
  HandWilson solver(plate());
  const VectorX f = side_load(plate());
  for (auto _ : state) {
    solver.step(kFemDt, f);
    benchmark::DoNotOptimize(solver.displacement().data());
  }
  state.SetItemsProcessed(state.iterations());
}
void BM_fem_policy_rayleigh(benchmark::State& state) {
  fem::Solver<S, Eas, fem::WilsonTheta, fem::Rayleigh> solver(plate(), fem::WilsonTheta{.theta = 1.42},
                                                              fem::Rayleigh{.alpha0 = 1.0, .alpha1 = 1e-4});
  const VectorX f = side_load(solver.structure());
  for (auto _ : state) {
    solver.step(kFemDt, f);
    benchmark::DoNotOptimize(solver.displacement().data());
  }
  state.SetItemsProcessed(state.iterations());
}

// ---- equality checks -----------------------------------------------------------
bool check_equal() {
  bool ok = true;
  set_num_threads(2);
  {
    auto lib = full_fluid();
    HandFluid hand(paper_particles(), true);
    for (int i = 0; i < 50; ++i) lib.step(kDt), hand.step(kDt);
    std::vector<double> a, b;
    fluid_state_by_id(lib, a);
    hand.state_by_id(b);
    const double d = max_rel_diff(a, b);
    std::printf("check: full fluid, 50 steps: library vs hand-written max relative difference %.3g\n", d);
    ok = ok && d < 1e-9;
  }
  {
    auto lib = bare_fluid();
    HandFluid hand(paper_particles(), false);
    for (int i = 0; i < 50; ++i) lib.step(kDt), hand.step(kDt);
    std::vector<double> a, b;
    fluid_state_by_id(lib, a);
    hand.state_by_id(b);
    const double d = max_rel_diff(a, b);
    std::printf("check: bare fluid, 50 steps: library vs hand-written max relative difference %.3g\n", d);
    ok = ok && d < 1e-9;
  }
  {
    fem::Solver<S, Eas, fem::WilsonTheta, fem::NoDamping> lib(plate(), fem::WilsonTheta{.theta = 1.42});
    HandWilson hand(plate());
    const VectorX f = side_load(lib.structure());
    for (int i = 0; i < 50; ++i) lib.step(kFemDt, f), hand.step(kFemDt, f);
    const double d = (lib.displacement() - hand.displacement()).cwiseAbs().maxCoeff() /
                     lib.displacement().cwiseAbs().maxCoeff();
    std::printf("check: Wilson-theta, 50 steps: library vs hand-written max relative difference %.3g\n", d);
    ok = ok && d < 1e-9;
  }
  return ok;
}

// ---- paired comparison (bench/paired.hpp) -----------------------------------------
// Only the pairs whose name contains this (`--paired-filter=S`; empty: all).
std::string g_paired_filter;
// Process CPU time, so two threads count both.
template <class A, class B>
void paired(const char* name, int rounds, int burst, A&& step_a, B&& step_b) {
  if (std::string_view(name).find(g_paired_filter) == std::string_view::npos) return;
  const auto r = sphfem_bench::paired_ratio(rounds, burst, step_a, step_b, sphfem_bench::process_cpu_ms);
  std::printf("paired %-34s policy %8.4f ms  baseline %8.4f ms  ratio median %.4f  (quartiles %.4f %.4f, %d rounds)  "
              "ratio of totals %.4f\n",
              name, r.a_ms, r.b_ms, r.ratio, r.q1, r.q3, rounds, r.total_ratio);
}
void run_paired(int rounds) {
  for (const int threads : {1, 2}) {
    set_num_threads(threads);
    char name[64];
    {
      auto lib = full_fluid(flowing_particles());
      HandFluid hand(flowing_particles(), true);
      std::snprintf(name, sizeof name, "fluid_step paper/%d thread(s)", threads);
      paired(name, rounds, 40, [&] { lib.step(kDt); }, [&] { hand.step(kDt); });
    }
    {
      auto lib = bare_fluid(flowing_particles());
      HandFluid hand(flowing_particles(), false);
      std::snprintf(name, sizeof name, "fluid_step bare/%d thread(s)", threads);
      paired(name, rounds, 40, [&] { lib.step(kDt); }, [&] { hand.step(kDt); });
    }
  }
  set_num_threads(1);
  fem::Solver<S, Eas, fem::WilsonTheta, fem::NoDamping> lib(plate(), fem::WilsonTheta{.theta = 1.42});
  HandWilson hand(plate());
  const VectorX f = side_load(lib.structure());
  paired("wilson_step no damping/1 thread", rounds, 400, [&] { lib.step(kFemDt, f); }, [&] { hand.step(kFemDt, f); });
}

}  // namespace

// One thread: CPU time of the benchmark thread is the whole work, and it does not
// count the time the shared machine hands to other processes. Two threads: wall time.
// Besides mean/median/stddev/cv, each reports the minimum over the repetitions:
// on a shared machine the least disturbed repetition is the best estimate of the
// cost itself.
double min_of(const std::vector<double>& v) { return *std::min_element(v.begin(), v.end()); }
#define SPHFEM_ZO_FLUID(fn, name)                                                                            \
  BENCHMARK(fn)->Name(name)->Arg(1)->Unit(benchmark::kMillisecond)->ComputeStatistics("min", min_of);        \
  BENCHMARK(fn)->Name(name)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime()->MeasureProcessCPUTime()->ComputeStatistics("min", min_of)
SPHFEM_ZO_FLUID(BM_fluid_policy_full, "fluid_step/policy/paper");
SPHFEM_ZO_FLUID(BM_fluid_hand_full, "fluid_step/hand/paper");
SPHFEM_ZO_FLUID(BM_fluid_policy_bare, "fluid_step/policy/bare");
SPHFEM_ZO_FLUID(BM_fluid_hand_bare, "fluid_step/hand/bare");
SPHFEM_ZO_FLUID(BM_fluid_policy_full_delta, "fluid_step/policy/paper+delta_sph");
BENCHMARK(BM_fem_policy_no_damping)->Name("wilson_step/policy/no_damping")->Unit(benchmark::kMicrosecond)->ComputeStatistics("min", min_of);
BENCHMARK(BM_fem_hand_no_damping)->Name("wilson_step/hand/no_damping")->Unit(benchmark::kMicrosecond)->ComputeStatistics("min", min_of);
BENCHMARK(BM_fem_policy_rayleigh)->Name("wilson_step/policy/rayleigh")->Unit(benchmark::kMicrosecond)->ComputeStatistics("min", min_of);

int main(int argc, char** argv) {
  const int paired_rounds = sphfem_bench::take_paired_flags(argc, argv, g_paired_filter, "zero_overhead");
  if (paired_rounds < 0) return 2;
  benchmark::Initialize(&argc, argv);
  if (!check_equal()) {
    std::fprintf(stderr, "zero_overhead: a hand-written baseline does not compute what the library computes\n");
    return 1;
  }
  if (paired_rounds > 0) run_paired(paired_rounds);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
