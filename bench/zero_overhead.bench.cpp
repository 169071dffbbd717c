// Zero overhead, shown (issue 5 item 2). Each policy benchmark runs next to a
// hand-written baseline in the same binary, on the same particles:
//
//  * fluid step, paper policies (cubic spline, Tait γ = 7, Monaghan α = 1 β = 0.2,
//    XSPH ε = 0.05, leap-frog) vs `HandFluid`: the same algorithm with plain
//    arrays, 2-D, double, no templates, no Eigen (mirror ghosts, counting-sort
//    cell list in the same order, packed neighbour arrays, density pass with
//    stored neighbour lists, ρ update, force pass, kick-drift-kick);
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
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <numbers>
#include <vector>

#include <sphfem/fem.hpp>
#include <sphfem/sph.hpp>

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
    cell_start_.assign(static_cast<std::size_t>(ncx_ * ncy_ + 1), 0);
    alpha_half_ = 0.5, beta_ = 0.2, eta2_ = 0.001 * h_ * h_, eps2_ = 0.1;
    sigma_ = 10 / (7 * std::numbers::pi * h_ * h_);
    const double k = radius_ / kDx;
    cap_ = static_cast<Index>(4 * (3.14159265358979 * k * k)) + 16;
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
    const double fx = std::floor((x - glo_x_) * inv_cell_), fy = std::floor((y - glo_y_) * inv_cell_);
    const Index cx = !(fx > 0) ? 0 : (fx >= static_cast<double>(ncx_ - 1) ? ncx_ - 1 : static_cast<Index>(fx));
    const Index cy = !(fy > 0) ? 0 : (fy >= static_cast<double>(ncy_ - 1) ? ncy_ - 1 : static_cast<Index>(fy));
    return cx + cy * ncx_;
  }
  // Stable counting sort of `count` points into cells; fills order_.
  void bin(Index count, const double* px, const double* py) {
    cell_of_.resize(static_cast<std::size_t>(count));
    order_.resize(static_cast<std::size_t>(count));
    std::fill(cell_start_.begin(), cell_start_.end(), 0);
    for (Index k = 0; k < count; ++k) {
      const Index c = cell_index(px[k], py[k]);
      cell_of_[static_cast<std::size_t>(k)] = c;
      ++cell_start_[static_cast<std::size_t>(c) + 1];
    }
    for (std::size_t c = 1; c < cell_start_.size(); ++c) cell_start_[c] += cell_start_[c - 1];
    fill_.assign(cell_start_.begin(), cell_start_.end() - 1);
    for (Index k = 0; k < count; ++k)
      order_[static_cast<std::size_t>(fill_[static_cast<std::size_t>(cell_of_[static_cast<std::size_t>(k)])]++)] = k;
  }
  void permute(std::vector<double>& f) {
    tmp_.resize(f.size());
    for (std::size_t k = 0; k < order_.size(); ++k) tmp_[k] = f[static_cast<std::size_t>(order_[k])];
    f.swap(tmp_);
  }
  void reorder() {
    bin(n_, x_.data(), y_.data());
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
  void per_particle() {
    const Index n = n_;
    SPHFEM_OMP_FOR
    for (Index i = 0; i < n; ++i) {
      const double r = rho_[static_cast<std::size_t>(i)];
      pr2_[static_cast<std::size_t>(i)] = pressure(r) / (r * r);
      cs_[static_cast<std::size_t>(i)] = sound_speed(r);
    }
  }
  void evaluate(double density_dt) {
    ghosts();
    const Index n = n_, g = static_cast<Index>(gsrc_.size()), total = n + g;
    allx_.resize(static_cast<std::size_t>(total)), ally_.resize(static_cast<std::size_t>(total));
    std::copy(x_.begin(), x_.end(), allx_.begin()), std::copy(gx_.begin(), gx_.end(), allx_.begin() + n);
    std::copy(y_.begin(), y_.end(), ally_.begin()), std::copy(gy_.begin(), gy_.end(), ally_.begin() + n);
    bin(total, allx_.data(), ally_.data());
    pr2_.resize(static_cast<std::size_t>(n)), cs_.resize(static_cast<std::size_t>(n));
    per_particle();
    const std::size_t ut = static_cast<std::size_t>(total);
    nx_.resize(ut), ny_.resize(ut), nvx_.resize(ut), nvy_.resize(ut);
    nrho_.resize(ut), npr2_.resize(ut), nc_.resize(ut), nm_.resize(ut), nsrc_.resize(ut);
    packed_of_.resize(static_cast<std::size_t>(n));
    SPHFEM_OMP_FOR
    for (Index s = 0; s < total; ++s) {
      const std::size_t us = static_cast<std::size_t>(s);
      const Index k = order_[us];
      std::size_t src = static_cast<std::size_t>(k);
      double xs, ys, vxs, vys;
      if (k < n) {
        xs = x_[src], ys = y_[src], vxs = vx_[src], vys = vy_[src];
        packed_of_[src] = s;
      } else {
        const std::size_t gk = static_cast<std::size_t>(k - n);
        src = static_cast<std::size_t>(gsrc_[gk]);
        xs = gx_[gk], ys = gy_[gk];
        vxs = gflip_x_[gk] ? -vx_[src] : vx_[src];
        vys = gflip_y_[gk] ? -vy_[src] : vy_[src];
      }
      nx_[us] = xs, ny_[us] = ys, nvx_[us] = vxs, nvy_[us] = vys;
      nsrc_[us] = static_cast<Index>(src);
      nrho_[us] = rho_[src], npr2_[us] = pr2_[src], nc_[us] = cs_[src], nm_[us] = m_[src];
    }
    density_pass();
    if (density_dt > 0) {
      SPHFEM_OMP_FOR
      for (Index i = 0; i < n; ++i) rho_[static_cast<std::size_t>(i)] += density_dt * drho_[static_cast<std::size_t>(i)];
      per_particle();
      SPHFEM_OMP_FOR
      for (Index s = 0; s < total; ++s) {
        const std::size_t us = static_cast<std::size_t>(s), src = static_cast<std::size_t>(nsrc_[us]);
        nrho_[us] = rho_[src], npr2_[us] = pr2_[src], nc_[us] = cs_[src];
      }
    }
    full_ ? force_pass_full() : force_pass_bare();
  }
  double dwdr(double r) const {
    const double ih = 1 / h_, q = r * ih, t = 2 - q;
    const double d = q < 1 ? -3 * q + 2.25 * q * q : -0.75 * t * t;
    return q < 2 ? sigma_ * ih * d : 0.0;
  }
  double w(double r) const {
    const double ih = 1 / h_, q = r * ih, t = 2 - q;
    const double v = q < 1 ? 1 - 1.5 * q * q + 0.75 * q * q * q : 0.25 * t * t * t;
    return q < 2 ? sigma_ * v : 0.0;
  }
  // Pass 1: neighbour lists (branch-free compaction of the 3 x 3-cell candidates) and dρ/dt.
  void density_pass() {
    const Index n = n_;
    for (;;) {
      nb_.resize(static_cast<std::size_t>(n * cap_)), nb_r2_.resize(static_cast<std::size_t>(n * cap_));
      nb_count_.resize(static_cast<std::size_t>(n));
      Index overflow = 0;
      SPHFEM_PRAGMA(omp parallel for schedule(static) reduction(max : overflow))
      for (Index i = 0; i < n; ++i) {
        const std::size_t si = static_cast<std::size_t>(packed_of_[static_cast<std::size_t>(i)]);
        const double xi = nx_[si], yi = ny_[si], vxi = nvx_[si], vyi = nvy_[si];
        std::int32_t* __restrict bi = nb_.data() + static_cast<std::size_t>(i * cap_);
        double* __restrict br = nb_r2_.data() + static_cast<std::size_t>(i * cap_);
        Index count = 0;
        const Index c = cell_index(xi, yi);
        const Index cx = c % ncx_, cy = c / ncx_;
        const Index x0 = std::max<Index>(cx - 1, 0), x1 = std::min<Index>(cx + 1, ncx_ - 1);
        const Index y0 = std::max<Index>(cy - 1, 0), y1 = std::min<Index>(cy + 1, ncy_ - 1);
        for (Index yy = y0; yy <= y1; ++yy) {
          const Index b = cell_start_[static_cast<std::size_t>(yy * ncx_ + x0)];
          const Index e = cell_start_[static_cast<std::size_t>(yy * ncx_ + x1 + 1)];
          for (Index s = b; s < e; ++s) {
            const double dx = xi - nx_[static_cast<std::size_t>(s)], dy = yi - ny_[static_cast<std::size_t>(s)];
            const double r2 = dx * dx + dy * dy;
            const bool inside = (r2 < radius2_) & (r2 > 0.0);
            if (count < cap_) bi[count] = static_cast<std::int32_t>(s), br[count] = r2;
            count += inside;
          }
        }
        nb_count_[static_cast<std::size_t>(i)] = count;
        if (count > cap_) {
          overflow = std::max(overflow, count);
          continue;
        }
        double dr = 0;
        for (Index t = 0; t < count; ++t) {
          const std::size_t s = static_cast<std::size_t>(bi[t]);
          const double r2 = br[t];
          const double dx = xi - nx_[s], dy = yi - ny_[s], dvx = vxi - nvx_[s], dvy = vyi - nvy_[s];
          const double r = std::sqrt(r2);
          const double f = dwdr(r) / r;
          dr += nm_[s] * f * (dvx * dx + dvy * dy);
        }
        drho_[static_cast<std::size_t>(i)] = dr;
      }
      if (overflow == 0) break;
      cap_ = 2 * overflow;
    }
  }
  // Pass 2 over the stored lists: pressure, Monaghan viscosity, XSPH.
  void force_pass_full() {
    const Index n = n_;
    SPHFEM_OMP_FOR
    for (Index i = 0; i < n; ++i) {
      const std::size_t si = static_cast<std::size_t>(packed_of_[static_cast<std::size_t>(i)]);
      const double xi = nx_[si], yi = ny_[si], vxi = nvx_[si], vyi = nvy_[si];
      const double rho_i = nrho_[si], pr2_i = npr2_[si], c_i = nc_[si];
      const std::int32_t* __restrict bi = nb_.data() + static_cast<std::size_t>(i * cap_);
      const double* __restrict br = nb_r2_.data() + static_cast<std::size_t>(i * cap_);
      const Index count = nb_count_[static_cast<std::size_t>(i)];
      double accx = 0, accy = 0, xsx = 0, xsy = 0;
      for (Index t = 0; t < count; ++t) {
        const std::size_t s = static_cast<std::size_t>(bi[t]);
        const double r2 = br[t];
        const double dx = xi - nx_[s], dy = yi - ny_[s], dvx = vxi - nvx_[s], dvy = vyi - nvy_[s];
        const double r = std::sqrt(r2);
        const double m_j = nm_[s], rho_sum = rho_i + nrho_[s];
        const double e2 = r2 + eta2_;
        const double inv = 1 / (r * rho_sum * e2);
        const double f = dwdr(r) * (inv * rho_sum * e2);
        double pij = pr2_i + npr2_[s];
        const double mu = h_ * std::min(dvx * dx + dvy * dy, 0.0) * (inv * r * rho_sum);
        pij += (-alpha_half_ * (c_i + nc_[s]) * mu + beta_ * mu * mu) * 2.0 * (inv * r * e2);
        const double fp = m_j * pij * f;
        accx -= fp * dx, accy -= fp * dy;
        const double fx = m_j * w(r) * (inv * r * e2);
        xsx -= fx * dvx, xsy -= fx * dvy;
      }
      ax_[static_cast<std::size_t>(i)] = accx + 0.0;
      ay_[static_cast<std::size_t>(i)] = accy - kG;
      xsx_[static_cast<std::size_t>(i)] = eps2_ * xsx;
      xsy_[static_cast<std::size_t>(i)] = eps2_ * xsy;
    }
  }
  void force_pass_bare() {
    const Index n = n_;
    SPHFEM_OMP_FOR
    for (Index i = 0; i < n; ++i) {
      const std::size_t si = static_cast<std::size_t>(packed_of_[static_cast<std::size_t>(i)]);
      const double xi = nx_[si], yi = ny_[si];
      const double rho_i = nrho_[si], pr2_i = npr2_[si];
      const std::int32_t* __restrict bi = nb_.data() + static_cast<std::size_t>(i * cap_);
      const double* __restrict br = nb_r2_.data() + static_cast<std::size_t>(i * cap_);
      const Index count = nb_count_[static_cast<std::size_t>(i)];
      double accx = 0, accy = 0;
      for (Index t = 0; t < count; ++t) {
        const std::size_t s = static_cast<std::size_t>(bi[t]);
        const double r2 = br[t];
        const double dx = xi - nx_[s], dy = yi - ny_[s];
        const double r = std::sqrt(r2);
        const double m_j = nm_[s], rho_sum = rho_i + nrho_[s];
        const double e2 = r2 + eta2_;
        const double inv = 1 / (r * rho_sum * e2);
        const double f = dwdr(r) * (inv * rho_sum * e2);
        const double fp = m_j * (pr2_i + npr2_[s]) * f;
        accx -= fp * dx, accy -= fp * dy;
      }
      ax_[static_cast<std::size_t>(i)] = accx + 0.0;
      ay_[static_cast<std::size_t>(i)] = accy - kG;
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
  Index n_ = 0, cap_ = 0;
  std::vector<double> x_, y_, vx_, vy_, ax_, ay_, ex_, ey_, rho_, drho_, p_, m_, xsx_, xsy_, tmp_;
  std::vector<Index> id_, tmp_id_;
  std::vector<Index> cell_start_, cell_of_, order_, fill_, packed_of_, gsrc_, nsrc_, nb_count_;
  std::vector<std::int32_t> nb_;
  std::vector<double> nb_r2_;
  std::vector<double> gx_, gy_, allx_, ally_, pr2_, cs_;
  std::vector<char> gflip_x_, gflip_y_;
  std::vector<double> nx_, ny_, nvx_, nvy_, nrho_, npr2_, nc_, nm_;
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
  fem::Rectangle<S> r{.width = 0.01, .height = 0.1, .nx = 8, .ny = 60};
  fem::Constraints<S> c;
  c.clamp(r.edge_nodes(fem::Edge::bottom));
  return {fem::make_rectangle(r), {.E = 5e6, .nu = 0.45, .rho = 1300}, c, {.nonlinear = false}};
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
  benchmark::Initialize(&argc, argv);
  if (!check_equal()) {
    std::fprintf(stderr, "zero_overhead: a hand-written baseline does not compute what the library computes\n");
    return 1;
  }
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
