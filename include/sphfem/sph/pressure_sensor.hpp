#pragma once
/// \file
/// Wall pressure transducers: a sensing face of finite size on a tank wall, read the
/// way an instrument reads (docs/validation.md, "Wall pressure").
///
/// - **Wall consistency.** The walls are mirror particles (walls.hpp): a ghost copies
///   its source's P, m, ρ. The sensor sums over the fluid particles and over their
///   mirror images across every active wall near the face point, so it sees the field
///   the fluid's own pair loops see. At a point on a wall a ghost sits exactly as far
///   as its source, so the Shepard value `Σ P W V / Σ W V` is that of the fluid alone,
///   but the support `Σ W V` counts both sides: about 1 wherever the kernel support is
///   full of water or ghosts, about ½ at a flat free surface, 0 in air.
/// - **Dry rule.** A face point whose support is below `min_support` is dry and reads
///   0 (gauge pressure of air), not the noisy Shepard ratio of a few particles.
/// - **Face average.** The face is sampled at `face_points` points per tangent axis
///   (midpoint rule over the face; in 3-D the points of that grid inside the disc); the
///   reading is the mean over the face, dry points counting 0, as a transducer
///   integrates the load on its membrane.
/// - **Tension.** The Tait equation of state gives P < 0 where the particles spread
///   (ρ < ρ₀); water at a wall does not hold that tension, it cavitates or lets air in.
///   `Tension::report` keeps negative values, `Tension::clip` reads them as 0 at each
///   face point, before the face and time averages.
/// - **Time average.** `SensorArray::accumulate` integrates each reading over the
///   fluid step; `take_average` returns the mean since the previous call (a boxcar over
///   the sample interval, as a transducer with a finite response integrates).

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include <sphfem/core/error.hpp>
#include <sphfem/core/space.hpp>
#include <sphfem/sph/kernel.hpp>
#include <sphfem/sph/particles.hpp>
#include <sphfem/sph/walls.hpp>

namespace sphfem::sph {

/// How a sensor treats negative (tensile) pressure.
enum class Tension {
  report,  ///< negative values are read as they are
  clip,    ///< negative values read as 0 (each face point, before averaging)
};

/// How a wall pressure sensor reads.
struct SensorParams {
  double diameter = 0.0;     ///< sensing face diameter, m, >= 0 (0: a point probe); the face lies on one wall
  int face_points = 5;       ///< face sample points per tangent axis, [1, 64] (ignored for a point)
  double min_support = 0.0;  ///< support `Σ W V` below which a face point is dry (reads 0), [0, 1) (0: never dry)
  Tension tension = Tension::report;  ///< negative pressure: report or clip
};

/// One reading of a sensor.
template <class Scalar>
struct SensorReading {
  Scalar pressure = 0;  ///< face-averaged pressure, Pa (0 when dry)
  Scalar support = 0;   ///< face-averaged support `Σ W V` (fluid + mirror images), dimensionless, ~1 when wet
  bool wet = false;     ///< at least one face point wet

  /// Writes or reads (`Ar::loading`) the three values (sphfem/io/checkpoint.hpp).
  template <class Ar>
  void serialize(Ar& ar) {
    ar(pressure, support, wet);
  }
};

/// A pressure transducer with centre `centre` in tank `tank`. When its diameter is
/// positive the centre must lie on a solid wall (within 1e-9 of the tank's size), and
/// the face (a segment in 2-D, a disc in 3-D, across that wall) must lie inside the
/// tank's extent along the wall. Throws `std::invalid_argument` naming the parameter.
template <SpaceLike S, Kernel K>
class PressureSensor {
 public:
  using Scalar = typename S::Scalar;
  using Vector = typename S::Vector;
  static constexpr int dim = S::dim;

  /// `h` > 0 (m) is the fluid's smoothing length.
  PressureSensor(const Tank<S>& tank, const Vector& centre, const SensorParams& params, Scalar h, K kernel = {})
      : tank_(tank), centre_(centre), params_(params), kernel_(kernel), h_(h),
        radius_(support_radius(kernel, h)) {
    constexpr const char* where = "sph::PressureSensor";
    tank.validate();
    require_positive(h, where, "h");
    require(std::isfinite(params.diameter) && params.diameter >= 0, where, "diameter", "be finite and >= 0 (m)",
            params.diameter);
    require(params.face_points >= 1 && params.face_points <= 64, where, "face_points", "be in [1, 64]",
            params.face_points);
    require(std::isfinite(params.min_support) && params.min_support >= 0 && params.min_support < 1, where,
            "min_support", "be in [0, 1)", params.min_support);
    const Vector lo = tank.box.lo, hi = tank.box.hi;
    const Scalar tol = Scalar(1e-9) * (hi - lo).maxCoeff();
    for (int k = 0; k < dim; ++k)
      require(std::isfinite(centre[k]) && centre[k] >= lo[k] - tol && centre[k] <= hi[k] + tol, where, "centre",
              "lie inside the tank", centre[k]);
    if (params.diameter == 0) {
      face_.push_back(centre);
    } else {
      for (int k = 0; k < dim && normal_ < 0; ++k) {
        if (tank.wall(k, 0) && std::abs(centre[k] - lo[k]) <= tol) normal_ = k;
        if (tank.wall(k, 1) && std::abs(centre[k] - hi[k]) <= tol) normal_ = k;
      }
      require(normal_ >= 0, where, "centre", "lie on a solid wall of the tank when the diameter is > 0",
              params.diameter);
      const Scalar d = static_cast<Scalar>(params.diameter);
      const int n = params.face_points;
      // Midpoint rule: n cells of width d/n per tangent axis, the points at their centres.
      std::array<int, dim> idx{};
      for (;;) {
        Vector q = centre;
        Scalar r2 = 0;
        for (int k = 0, t = 0; k < dim; ++k) {
          if (k == normal_) continue;
          const Scalar off = (static_cast<Scalar>(idx[static_cast<std::size_t>(t)]) + Scalar(0.5)) * d / n - d / 2;
          q[k] += off;
          r2 += off * off;
          ++t;
        }
        if (dim == 2 || r2 <= d * d / 4) face_.push_back(q);
        int t = 0;
        while (t < dim - 1 && ++idx[static_cast<std::size_t>(t)] == n) idx[static_cast<std::size_t>(t++)] = 0;
        if (t == dim - 1) break;
      }
      for (int k = 0; k < dim; ++k)
        if (k != normal_)
          require(centre[k] - d / 2 >= lo[k] - tol && centre[k] + d / 2 <= hi[k] + tol, where, "diameter",
                  "keep the face inside the tank along the wall", params.diameter);
    }
  }

  /// The face sample points, m.
  [[nodiscard]] const std::vector<Vector>& face() const { return face_; }
  /// Centre of the face, m.
  [[nodiscard]] const Vector& centre() const { return centre_; }
  /// The axis normal to the sensor's wall, or -1 for a point probe.
  [[nodiscard]] int normal_axis() const { return normal_; }
  /// How far from the centre a particle can reach the face through its support, m.
  [[nodiscard]] Scalar reach() const { return radius_ + static_cast<Scalar>(params_.diameter) / 2; }

  /// Reads the sensor on `particles`, over the candidates `candidates` (indices into
  /// the particles; every particle within `reach()` of the centre must be among them,
  /// others are skipped by distance).
  [[nodiscard]] SensorReading<Scalar> read(const Particles<S>& particles, const std::vector<Index>& candidates) const {
    SensorReading<Scalar> out;
    for (const Vector& q : face_) {
      const auto [p, w] = point_value(particles, candidates, q);
      out.support += w;
      if (w > Scalar(0) && w >= static_cast<Scalar>(params_.min_support)) {
        out.wet = true;
        out.pressure += params_.tension == Tension::clip ? std::max(p, Scalar(0)) : p;
      }
    }
    const Scalar n = static_cast<Scalar>(face_.size());
    out.pressure /= n;
    out.support /= n;
    return out;
  }

  /// Reads the sensor on `particles`, scanning all of them.
  [[nodiscard]] SensorReading<Scalar> read(const Particles<S>& particles) const {
    std::vector<Index> all(static_cast<std::size_t>(particles.size()));
    for (Index i = 0; i < particles.size(); ++i) all[static_cast<std::size_t>(i)] = i;
    return read(particles, all);
  }

 private:
  struct PointValue {
    Scalar pressure;
    Scalar support;
  };
  // Shepard value and support at q over the particles and their mirror images: the
  // distance from q to the ghost of j across a set of walls is the distance from the
  // image of q across those walls to j, so q is reflected instead of the particles.
  PointValue point_value(const Particles<S>& particles, const std::vector<Index>& candidates, const Vector& q) const {
    const Vector lo = tank_.box.lo, hi = tank_.box.hi;
    std::array<Vector, 1 << (2 * dim)> images;  // at most 3^dim are used
    int count = 1;
    images[0] = q;
    for (int k = 0; k < dim; ++k) {
      const int before = count;
      for (int side = 0; side < 2; ++side) {
        if (!tank_.wall(k, side)) continue;
        const Scalar wall = side == 0 ? lo[k] : hi[k];
        if (std::abs(q[k] - wall) >= radius_) continue;
        for (int m = 0; m < before; ++m) {
          Vector im = images[static_cast<std::size_t>(m)];
          im[k] = 2 * wall - im[k];
          images[static_cast<std::size_t>(count++)] = im;
        }
      }
    }
    const auto x = particles.x();
    const auto p = particles.p();
    const auto m = particles.m();
    const auto rho = particles.rho();
    const Scalar r2max = radius_ * radius_;
    Scalar num = 0, den = 0;
    for (Index j : candidates) {
      for (int a = 0; a < count; ++a) {
        const Scalar r2 = (images[static_cast<std::size_t>(a)] - x.col(j)).squaredNorm();
        if (r2 >= r2max) continue;
        const Scalar wv = kernel_.value(std::sqrt(r2), h_) * m[j] / rho[j];
        num += p[j] * wv;
        den += wv;
      }
    }
    return {den > Scalar(0) ? num / den : Scalar(0), den};
  }

  Tank<S> tank_;
  Vector centre_;
  SensorParams params_;
  K kernel_;
  Scalar h_;
  Scalar radius_;
  int normal_ = -1;
  std::vector<Vector> face_;
};

/// A set of sensors read together: one pass over the particles per reading finds the
/// few near any sensor, then each sensor sums over those. `accumulate` integrates the
/// readings over time for the time-averaged output.
template <SpaceLike S, Kernel K>
class SensorArray {
 public:
  using Scalar = typename S::Scalar;
  using Vector = typename S::Vector;
  using Sensor = PressureSensor<S, K>;
  using Reading = SensorReading<Scalar>;
  static constexpr int dim = S::dim;

  /// Sensors at `centres`, all with `params` (see PressureSensor; throws as it does).
  SensorArray(const Tank<S>& tank, const std::vector<Vector>& centres, const SensorParams& params, Scalar h,
              K kernel = {}) {
    for (const Vector& c : centres) sensors_.emplace_back(tank, c, params, h, kernel);
    integral_.assign(sensors_.size(), Reading{});
  }

  /// Number of sensors.
  [[nodiscard]] std::size_t size() const { return sensors_.size(); }
  /// Sensor k.
  [[nodiscard]] const Sensor& sensor(std::size_t k) const { return sensors_[k]; }

  /// Instantaneous readings of every sensor.
  [[nodiscard]] std::vector<Reading> read(const Particles<S>& particles) {
    gather(particles);
    std::vector<Reading> out(sensors_.size());
    for (std::size_t k = 0; k < sensors_.size(); ++k) out[k] = sensors_[k].read(particles, near_[k]);
    return out;
  }

  /// Adds the current readings times `dt` (> 0, s) to the running integrals.
  void accumulate(const Particles<S>& particles, Scalar dt) {
    const std::vector<Reading> now = read(particles);
    for (std::size_t k = 0; k < now.size(); ++k) {
      integral_[k].pressure += now[k].pressure * dt;
      integral_[k].support += now[k].support * dt;
      integral_[k].wet = integral_[k].wet || now[k].wet;
    }
    span_ += dt;
  }
  /// Time accumulated since the last `take_average`, s.
  [[nodiscard]] Scalar accumulated_time() const { return span_; }
  /// The mean readings since the last call (wet: wet at any step), and restarts the
  /// integrals. With nothing accumulated, the instantaneous readings of `particles`.
  [[nodiscard]] std::vector<Reading> take_average(const Particles<S>& particles) {
    if (!(span_ > Scalar(0))) return read(particles);
    std::vector<Reading> out = integral_;
    for (Reading& r : out) r.pressure /= span_, r.support /= span_;
    integral_.assign(sensors_.size(), Reading{});
    span_ = 0;
    return out;
  }

  /// Writes or reads (`Ar::loading`) the running integrals and their time span, so a
  /// restarted run's next time average covers the same interval (the sensors
  /// themselves are rebuilt from the scene; the near lists from every reading).
  template <class Ar>
  void serialize(Ar& ar) {
    ar(integral_, span_);
    if constexpr (Ar::loading)
      if (integral_.size() != sensors_.size()) ar.fail("its pressure sensors are not this scene's");
  }

 private:
  void gather(const Particles<S>& particles) {
    near_.resize(sensors_.size());
    for (auto& v : near_) v.clear();
    if (sensors_.empty()) return;
    Vector lo = Vector::Constant(std::numeric_limits<Scalar>::infinity()), hi = -lo;
    for (const Sensor& s : sensors_) {
      lo = lo.cwiseMin(s.centre() - Vector::Constant(s.reach()));
      hi = hi.cwiseMax(s.centre() + Vector::Constant(s.reach()));
    }
    const auto x = particles.x();
    for (Index j = 0; j < particles.size(); ++j) {
      bool in = true;
      for (int k = 0; k < dim; ++k) in = in && x(k, j) >= lo[k] && x(k, j) <= hi[k];
      if (!in) continue;
      for (std::size_t s = 0; s < sensors_.size(); ++s) {
        const Sensor& sn = sensors_[s];
        bool near = true;
        for (int k = 0; k < dim; ++k) near = near && std::abs(x(k, j) - sn.centre()[k]) <= sn.reach();
        if (near) near_[s].push_back(j);
      }
    }
  }

  std::vector<Sensor> sensors_;
  std::vector<std::vector<Index>> near_;
  std::vector<Reading> integral_;
  Scalar span_ = 0;
};

}  // namespace sphfem::sph
