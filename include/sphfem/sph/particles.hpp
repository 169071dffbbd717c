#pragma once
/// \file
/// Struct-of-arrays particle storage viewed through Eigen maps.

#include <span>
#include <type_traits>
#include <vector>

#include <Eigen/Core>

#include <sphfem/core/error.hpp>
#include <sphfem/core/parallel.hpp>
#include <sphfem/core/space.hpp>

namespace sphfem::sph {

/// Fluid particles, one contiguous array per field. Vector fields are column-major
/// `D × N` blocks, so `x().col(i)` is particle i's position. SI units throughout.
/// `id` is the particle's original index; it follows the particle through reorders.
template <SpaceLike S>
class Particles {
 public:
  using Space = S;
  using Scalar = typename S::Scalar;
  using Vector = typename S::Vector;
  static constexpr int dim = S::dim;
  /// Mutable view of a vector field (D × N).
  using VectorField = Eigen::Map<Eigen::Matrix<Scalar, dim, Eigen::Dynamic>>;
  /// Read-only view of a vector field (D × N).
  using ConstVectorField = Eigen::Map<const Eigen::Matrix<Scalar, dim, Eigen::Dynamic>>;
  /// Mutable view of a scalar field (N).
  using ScalarField = Eigen::Map<Eigen::Matrix<Scalar, Eigen::Dynamic, 1>>;
  /// Read-only view of a scalar field (N).
  using ConstScalarField = Eigen::Map<const Eigen::Matrix<Scalar, Eigen::Dynamic, 1>>;
  /// Mutable view of the ids.
  using IdField = Eigen::Map<Eigen::Matrix<Index, Eigen::Dynamic, 1>>;
  /// Read-only view of the ids.
  using ConstIdField = Eigen::Map<const Eigen::Matrix<Index, Eigen::Dynamic, 1>>;

  /// `n` particles, every field zero, `id = 0, 1, ..., n-1`.
  explicit Particles(Index n = 0) { resize(n); }

  /// Number of particles.
  [[nodiscard]] Index size() const { return n_; }

  /// Resizes every field; new particles get zero fields and ids continuing the count.
  void resize(Index n) {
    require(n >= 0, "sph::Particles", "n", "be >= 0", n);
    const Index old = n_;
    n_ = n;
    for_each_field([&](auto& f, auto width) { f.resize(static_cast<std::size_t>(n * width)); });
    for (Index i = old; i < n; ++i) id_[static_cast<std::size_t>(i)] = i;
  }

  /// Appends one particle at rest (zero acceleration, rates and pressure).
  void push_back(const Vector& x, const Vector& v, Scalar rho, Scalar m) {
    const Index i = n_;
    resize(n_ + 1);
    this->x().col(i) = x;
    this->v().col(i) = v;
    this->rho()[i] = rho;
    this->m()[i] = m;
  }

  /// Position, m.
  VectorField x() { return vec(x_); }
  ConstVectorField x() const { return cvec(x_); }
  /// Velocity, m/s.
  VectorField v() { return vec(v_); }
  ConstVectorField v() const { return cvec(v_); }
  /// Acceleration from SPH forces and gravity (not including `a_ext`), m/s².
  VectorField a() { return vec(a_); }
  ConstVectorField a() const { return cvec(a_); }
  /// External acceleration set by users or the coupling, m/s²; never reset by the fluid.
  VectorField a_ext() { return vec(a_ext_); }
  ConstVectorField a_ext() const { return cvec(a_ext_); }
  /// Density, kg/m³.
  ScalarField rho() { return sca(rho_); }
  ConstScalarField rho() const { return csca(rho_); }
  /// Density rate dρ/dt, kg/(m³ s).
  ScalarField drho() { return sca(drho_); }
  ConstScalarField drho() const { return csca(drho_); }
  /// Pressure, Pa.
  ScalarField p() { return sca(p_); }
  ConstScalarField p() const { return csca(p_); }
  /// Mass, kg.
  ScalarField m() { return sca(m_); }
  ConstScalarField m() const { return csca(m_); }
  /// Original index, stable across reorders.
  IdField id() { return IdField(id_.data(), n_); }
  ConstIdField id() const { return ConstIdField(id_.data(), n_); }

  /// Permutes every field: particle k after the call is particle `order[k]` before it.
  /// `order` must be a permutation of 0..size()-1.
  void reorder(std::span<const Index> order) {
    SPHFEM_ASSERT(static_cast<Index>(order.size()) == n_);
    for_each_field([&](auto& f, auto width) {
      using T = typename std::remove_reference_t<decltype(f)>::value_type;
      constexpr std::size_t w = decltype(width)::value;  // compile time: the copy unrolls
      auto& tmp = scratch<T, static_cast<int>(w)>();
      tmp.resize(f.size());
      const std::size_t n = order.size();
      SPHFEM_OMP_FOR
      for (std::size_t k = 0; k < n; ++k) {
        const std::size_t src = static_cast<std::size_t>(order[k]) * w;
        for (std::size_t c = 0; c < w; ++c) tmp[k * w + c] = f[src + c];
      }
      f.swap(tmp);
    });
  }

  /// Writes or reads (`Ar::loading`) the count and every field, in storage order
  /// (sphfem/io/checkpoint.hpp). Reading replaces the particles; the scratch arrays
  /// carry nothing between calls and are not archived.
  template <class Ar>
  void serialize(Ar& ar) {
    ar(n_);
    for_each_field([&](auto& f, auto) { ar(f); });
    if constexpr (Ar::loading) {
      bool ok = n_ >= 0;
      for_each_field([&](auto& f, auto width) { ok = ok && f.size() == static_cast<std::size_t>(n_ * width); });
      if (!ok) ar.fail("its particle fields do not all hold the particle count");
    }
  }

 private:
  /// The one list of fields (with their width): resize and reorder go through it.
  template <class F>
  void for_each_field(F&& f) {
    using D = std::integral_constant<int, dim>;
    using One = std::integral_constant<int, 1>;
    f(x_, D{});
    f(v_, D{});
    f(a_, D{});
    f(a_ext_, D{});
    f(rho_, One{});
    f(drho_, One{});
    f(p_, One{});
    f(m_, One{});
    f(id_, One{});
  }
  // One scratch per field width: a field swaps places with a scratch of its own size,
  // so no step resizes (and zero-fills) a scratch between the vector and scalar fields.
  template <class T, int width>
  std::vector<T>& scratch() {
    if constexpr (std::is_same_v<T, Index>) return scratch_id_;
    else if constexpr (width == 1) return scratch_scalar_;
    else return scratch_;
  }
  VectorField vec(std::vector<Scalar>& f) { return VectorField(f.data(), dim, n_); }
  ConstVectorField cvec(const std::vector<Scalar>& f) const { return ConstVectorField(f.data(), dim, n_); }
  ScalarField sca(std::vector<Scalar>& f) { return ScalarField(f.data(), n_); }
  ConstScalarField csca(const std::vector<Scalar>& f) const { return ConstScalarField(f.data(), n_); }

  Index n_ = 0;
  std::vector<Scalar> x_, v_, a_, a_ext_, rho_, drho_, p_, m_;
  std::vector<Index> id_;
  std::vector<Scalar> scratch_, scratch_scalar_;
  std::vector<Index> scratch_id_;
};

}  // namespace sphfem::sph
