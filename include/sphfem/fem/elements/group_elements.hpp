#pragma once
/// \file
/// An element policy that lets each material group of a structure choose its own
/// formulation from a list (`GroupElements<Q4<S>, Q4Eas<S>>`: one plate of plain
/// quads beside one of enhanced-strain quads). The formulations must share the
/// space, the node count and the result type; each element's cache records which
/// one it is, and every call goes to that formulation's own code, so an element
/// gives the same bits as in a structure of its formulation alone. The dispatch is
/// one branch per element evaluation; a structure of one formulation does not pay
/// it (it uses that formulation directly).

#include <array>
#include <cstddef>
#include <tuple>
#include <type_traits>
#include <utility>
#include <variant>

#include <Eigen/Core>

#include <sphfem/core/error.hpp>
#include <sphfem/fem/element.hpp>

namespace sphfem::fem {

/// A per-group choice among the element policies `Es...` (a model of `Element`):
/// formulation `k` is the k-th of the list. A structure gets each group's choice
/// from `StructureOptions::group_element`.
template <Element... Es>
  requires(sizeof...(Es) >= 2)
struct GroupElements {
  using First = std::tuple_element_t<0, std::tuple<Es...>>;
  using Space = typename First::Space;
  using Scalar = typename First::Scalar;
  static constexpr int nodes = First::nodes;
  static constexpr int dofs = First::dofs;
  using NodeBlock = typename First::NodeBlock;
  using Result = typename First::Result;
  using Elasticity = typename First::Elasticity;
  static_assert((std::is_same_v<typename Es::Space, Space> && ...), "GroupElements: one space for all formulations");
  static_assert(((Es::nodes == nodes) && ...), "GroupElements: one node count for all formulations");
  static_assert((std::is_same_v<typename Es::Result, Result> && ...), "GroupElements: one result type for all formulations");
  static_assert((std::is_same_v<typename Es::Elasticity, Elasticity> && ...), "GroupElements: one elasticity type");
  /// Number of formulations.
  static constexpr int kinds = static_cast<int>(sizeof...(Es));

  /// The formulation's own cache, tagged by its index in `Es...`.
  struct Cache {
    std::variant<typename Es::Cache...> of;  ///< index(): the formulation
  };

  /// The reference geometry of an element of formulation 0 (`Element`'s call).
  static Cache prepare(const NodeBlock& X, const Elasticity& C, Scalar t) { return prepare(X, C, t, 0); }
  /// The reference geometry of an element of formulation `kind`, corners `X`,
  /// elasticity `C` (Voigt, Pa), thickness `t` (m). Throws `std::invalid_argument`
  /// unless `kind` is in [0, kinds).
  static Cache prepare(const NodeBlock& X, const Elasticity& C, Scalar t, int kind) {
    require(kind >= 0 && kind < kinds, "fem::GroupElements", "kind", sphfem::detail::cat("be in [0, ", kinds, ")"), kind);
    Cache c;
    dispatch(static_cast<std::size_t>(kind), [&]<std::size_t I>() {
      c.of.template emplace<I>(At<I>::prepare(X, C, t));
    });
    return c;
  }

  /// The formulation of an element.
  static int kind(const Cache& c) { return static_cast<int>(c.of.index()); }

  /// The element's own formulation's `evaluate` (see `Element`).
  template <bool Tangent>
  static void evaluate(const Cache& c, const Elasticity& C, const NodeBlock& u, bool nonlinear, Result& r) {
    dispatch(c.of.index(), [&]<std::size_t I>() {
      At<I>::template evaluate<Tangent>(std::get<I>(c.of), C, u, nonlinear, r);
    });
  }
  /// Second Piola–Kirchhoff stress (Voigt, Pa) at Gauss point `q`, by the element's formulation.
  static Eigen::Matrix<Scalar, Elasticity::RowsAtCompileTime, 1> stress(const Cache& c, const Elasticity& C,
                                                                         const NodeBlock& u, bool nonlinear, int q) {
    Eigen::Matrix<Scalar, Elasticity::RowsAtCompileTime, 1> s;
    dispatch(c.of.index(), [&]<std::size_t I>() { s = At<I>::stress(std::get<I>(c.of), C, u, nonlinear, q); });
    return s;
  }
  /// Consistent scalar mass matrix (kg; `rho` as the formulation takes it).
  static Eigen::Matrix<Scalar, nodes, nodes> mass(const Cache& c, Scalar rho) {
    Eigen::Matrix<Scalar, nodes, nodes> m;
    dispatch(c.of.index(), [&]<std::size_t I>() { m = At<I>::mass(std::get<I>(c.of), rho); });
    return m;
  }
  /// Reference area, m².
  static Scalar area(const Cache& c) {
    Scalar a = 0;
    dispatch(c.of.index(), [&]<std::size_t I>() { a = At<I>::area(std::get<I>(c.of)); });
    return a;
  }

 private:
  template <std::size_t I>
  using At = std::tuple_element_t<I, std::tuple<Es...>>;
  // Calls f.template operator()<I>() for the formulation index k.
  template <class F>
  static void dispatch(std::size_t k, F&& f) {
    [&]<std::size_t... I>(std::index_sequence<I...>) {
      (void)((k == I ? (f.template operator()<I>(), true) : false) || ...);
    }(std::index_sequence_for<Es...>{});
  }
};

/// `GroupElements` holds one formulation per entry of its list; formulation `k`
/// needs a plane-strain material when `Es[k]` does.
template <Element... Es>
  requires(sizeof...(Es) >= 2)
struct ElementTraits<GroupElements<Es...>> {
  static constexpr int kinds = static_cast<int>(sizeof...(Es));  ///< formulations held
  /// Whether formulation `kind` needs `Plane::strain`.
  static constexpr bool plane_strain_only(int kind) {
    constexpr std::array<bool, sizeof...(Es)> need{ElementTraits<Es>::plane_strain_only(0)...};
    return kind >= 0 && kind < kinds && need[static_cast<std::size_t>(kind)];
  }
};

}  // namespace sphfem::fem
