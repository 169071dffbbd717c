#pragma once
/// \file
/// A structure: mesh + material + constraints + element policy. Owns the dof
/// numbering, the sparse pattern (built once; the symbolic factorisation is
/// reused while it is unchanged), element assembly, mass, loads, static Newton
/// solves and the modal analysis of the constrained structure.

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>

#include <sphfem/core/box.hpp>
#include <sphfem/core/error.hpp>
#include <sphfem/core/parallel.hpp>
#include <sphfem/core/polygon.hpp>
#include <sphfem/core/space.hpp>
#include <sphfem/fem/constraints.hpp>
#include <sphfem/fem/element.hpp>
#include <sphfem/fem/material.hpp>
#include <sphfem/fem/mesh.hpp>
#include <sphfem/fem/newton.hpp>
#include <sphfem/fem/subspace.hpp>

namespace sphfem::fem {

/// Model options: `nonlinear` = total Lagrangian with Green–Lagrange strain (the
/// default) or small-strain linear elasticity; `lumped_mass` = row-sum lumped
/// (diagonal) instead of consistent mass; `group_element` = the formulation of
/// each material group for an element policy that holds several
/// (`GroupElements`; `ElementTraits<E>::kinds`).
struct StructureOptions {
  bool nonlinear = true;     ///< geometric nonlinearity (TL, Green–Lagrange)
  bool lumped_mass = false;  ///< diagonal (row-sum) mass
  /// Formulation of each material group, in [0, kinds); empty: 0 for every group
  /// (the only choice of a one-formulation policy).
  std::vector<int> group_element{};
};

/// Rigid obstacles at rest the structure's nodes may not enter: the tank around a
/// plate, whose floor a soft plate is pressed onto, and rigid solids inside it (2-D
/// polygons: a step under a plate, the wall a plate hangs from). Wall `2k` is the
/// plane `x_k = box.lo[k]` (the structure on its upper side), wall `2k+1` the plane
/// `x_k = box.hi[k]`. Enforced by a penalty on each node: a node at depth `g` behind
/// a wall or inside a solid (g: its distance to the solid's nearest boundary point)
/// feels `stiffness_factor · E · g` (N per m of depth, 2-D; E the stiffest
/// material's) pushing it back, stored as `½ stiffness_factor · E · g²` (counted in
/// the strain energy, so energy balances still close). With the default factor 1000
/// a plate under water pressure p sinks about `p h / (1000 E)` (h: the element edge)
/// into a wall.
template <SpaceLike S>
struct RigidWalls {
  Box<S> box;                                  ///< the inside of the walls, m
  std::array<bool, 2 * S::dim> walls{};        ///< which of the 2·D planes are solid
  double stiffness_factor = 1e3;               ///< penalty stiffness / E, > 0 (dimensionless in 2-D)
  std::vector<Polygon<S>> solids{};            ///< rigid solids at rest, m (simple polygons; 2-D only)

  /// Throws `std::invalid_argument` on a box without extent, a factor <= 0 or not
  /// finite, or a solid that is not a simple polygon (or any solid in 3-D).
  void validate() const {
    box.validate("fem::RigidWalls", "box");
    require(std::isfinite(stiffness_factor) && stiffness_factor > 0, "fem::RigidWalls", "stiffness_factor",
            "be finite and > 0", stiffness_factor);
    for (std::size_t k = 0; k < solids.size(); ++k) {
      require(S::dim == 2, "fem::RigidWalls", "solids", "be empty in 3-D (polygons are 2-D)", solids.size());
      solids[k].validate("fem::RigidWalls", sphfem::detail::cat("solids[", k, "]"));
    }
  }
};

/// The first element found inverted by an assembly (`element < 0`: none).
struct Inversion {
  Index element = -1;   ///< element index, or -1
  double det_F = 1;     ///< its smallest det F
  /// True when an element inverted.
  explicit operator bool() const { return element >= 0; }
};

/// The structural model, generic in the element policy `E` (`Q4`, `Q4Eas`).
/// Dofs are numbered `dim * node + component` ("full" vectors, size `num_dofs()`);
/// matrices live on the free dofs only ("reduced", size `num_free()`). Each element
/// belongs to a material group (`element_group`, default 0): one structure may
/// join plates of several materials, each group with its own elastic constants,
/// density and plane model (one thickness for all), and, with a policy of several
/// formulations (`GroupElements`), its own element formulation.
/// Throws `std::invalid_argument` on a bad material, an empty or out-of-range
/// constraint set, or constraints that leave a rigid-body motion (singular stiffness).
template <SpaceLike S, Element E>
class Structure {
 public:
  using Scalar = typename S::Scalar;
  using Vector = typename S::Vector;
  using VectorX = Eigen::Matrix<Scalar, Eigen::Dynamic, 1>;
  using SparseMatrix = Eigen::SparseMatrix<Scalar>;
  using NodeBlock = typename E::NodeBlock;
  static constexpr int dim = S::dim;
  static constexpr int edofs = dim * E::nodes;

  /// Builds the model of one material; see the class comment for what throws.
  Structure(Mesh<S> mesh, StVenantKirchhoff<S> material, Constraints<S> constraints,
            StructureOptions options = {})
      : Structure(std::move(mesh), std::vector<StVenantKirchhoff<S>>{material}, {}, std::move(constraints), options) {}

  /// Builds the model of several materials: element `e` is made of
  /// `materials[element_group[e]]` (an empty `element_group`: all of `materials[0]`).
  /// Throws `std::invalid_argument` as the class comment says, and on no material,
  /// an `element_group` whose size is not the element count or whose entry is not a
  /// material's index, materials of different thickness, or an
  /// `options.group_element` that is neither empty nor one formulation index per
  /// material in [0, ElementTraits<E>::kinds).
  Structure(Mesh<S> mesh, std::vector<StVenantKirchhoff<S>> materials, std::vector<Index> element_group,
            Constraints<S> constraints, StructureOptions options = {})
      : mesh_(std::move(mesh)), materials_(std::move(materials)), group_(std::move(element_group)),
        constraints_(std::move(constraints)), options_(options) {
    require(!materials_.empty(), "fem::Structure", "materials", "hold at least one material", 0);
    std::vector<int>& kind = options_.group_element;
    if (kind.empty()) kind.assign(materials_.size(), 0);
    require(kind.size() == materials_.size(), "fem::Structure", "options.group_element size",
            sphfem::detail::cat("equal the material count ", materials_.size(), " (or be empty)"), kind.size());
    for (std::size_t g = 0; g < materials_.size(); ++g) {
      materials_[g].validate();
      require(materials_[g].thickness == materials_[0].thickness, "fem::Structure",
              sphfem::detail::cat("materials[", g, "].thickness"),
              sphfem::detail::cat("equal materials[0].thickness = ", materials_[0].thickness), materials_[g].thickness);
      require(kind[g] >= 0 && kind[g] < ElementTraits<E>::kinds, "fem::Structure",
              sphfem::detail::cat("options.group_element[", g, "]"),
              sphfem::detail::cat("be in [0, ", ElementTraits<E>::kinds, ") (the element policy's formulations)"), kind[g]);
      if (ElementTraits<E>::plane_strain_only(kind[g]))
        require(materials_[g].plane == Plane::strain, "fem::Structure",
                num_groups() == 1 ? std::string("material.plane") : sphfem::detail::cat("materials[", g, "].plane"),
                "be Plane::strain for this element's stress law (it reads Lamé's λ, μ from the plane-strain C)",
                static_cast<int>(materials_[g].plane));
    }
    const Index ne = mesh_.num_elements();
    if (group_.empty()) group_.assign(static_cast<std::size_t>(ne), 0);
    require(static_cast<Index>(group_.size()) == ne, "fem::Structure", "element_group size",
            sphfem::detail::cat("equal the element count ", ne), group_.size());
    for (Index e = 0; e < ne; ++e) {
      const Index g = group_[static_cast<std::size_t>(e)];
      require(g >= 0 && g < static_cast<Index>(materials_.size()), "fem::Structure",
              sphfem::detail::cat("element_group[", e, "]"),
              sphfem::detail::cat("be in [0, ", materials_.size(), ")"), g);
    }
    require(!constraints_.empty(), "fem::Structure", "constraints",
            "be non-empty (an unconstrained body has a singular stiffness)", 0);
    const Index n = num_dofs();
    free_.assign(static_cast<std::size_t>(n), 0);
    u_prescribed_ = VectorX::Zero(n);
    for (std::size_t k = 0; k < constraints_.dofs().size(); ++k) {
      const Index d = constraints_.dofs()[k];
      require(d >= 0 && d < n, "fem::Structure", "constrained dof", sphfem::detail::cat("be in [0, ", n, ")"), d);
      free_[static_cast<std::size_t>(d)] = -1;
      u_prescribed_[d] = constraints_.values()[k];
    }
    num_free_ = 0;
    for (auto& f : free_)
      if (f == 0) f = num_free_++;
    for (const auto& m : materials_) C_.push_back(m.voigt());
    size_ = (mesh_.nodes().rowwise().maxCoeff() - mesh_.nodes().rowwise().minCoeff()).norm();
    build_elements();
    build_pattern();
    build_mass();
    check_constraints();
  }

  /// The mesh.
  [[nodiscard]] const Mesh<S>& mesh() const { return mesh_; }
  /// The material of group 0 (the only one of a one-material structure).
  [[nodiscard]] const StVenantKirchhoff<S>& material() const { return materials_.front(); }
  /// The materials, one per group.
  [[nodiscard]] const std::vector<StVenantKirchhoff<S>>& materials() const { return materials_; }
  /// Number of material groups, >= 1.
  [[nodiscard]] Index num_groups() const { return static_cast<Index>(materials_.size()); }
  /// Material group of element `e`.
  [[nodiscard]] Index element_group(Index e) const { return group_[static_cast<std::size_t>(e)]; }
  /// Material of element `e`.
  [[nodiscard]] const StVenantKirchhoff<S>& element_material(Index e) const {
    return materials_[static_cast<std::size_t>(element_group(e))];
  }
  /// Element formulation of element `e` (its group's entry of `options().group_element`).
  [[nodiscard]] int element_kind(Index e) const {
    return options_.group_element[static_cast<std::size_t>(element_group(e))];
  }
  /// Reference geometry and constants of element `e` as its policy prepared them.
  [[nodiscard]] const typename E::Cache& element_cache(Index e) const { return cache_[static_cast<std::size_t>(e)]; }
  /// The options.
  [[nodiscard]] const StructureOptions& options() const { return options_; }

  /// Keeps the nodes inside `walls` and out of its solids from now on (see
  /// `RigidWalls`). Only for a geometrically nonlinear structure (the small-strain
  /// model is `K0 u`, with no place for a contact term). Throws
  /// `std::invalid_argument` on bad walls, a linear structure, or a node that is
  /// not inside the walls now or lies inside a solid (deeper than 1e-9 of the
  /// structure's size: a clamped side may lie on a solid's boundary).
  void set_walls(const RigidWalls<S>& walls) {
    walls.validate();
    require(options_.nonlinear, "fem::Structure::set_walls", "options.nonlinear",
            "be true (walls act through the nonlinear assembly)", 0);
    for (Index n = 0; n < mesh_.num_nodes(); ++n) {
      const Vector x = mesh_.node(n) + u_prescribed_.template segment<dim>(dim * n);
      for (int k = 0; k < dim; ++k) {
        const bool out = (walls.walls[static_cast<std::size_t>(2 * k)] && x[k] < walls.box.lo[k]) ||
                         (walls.walls[static_cast<std::size_t>(2 * k + 1)] && x[k] > walls.box.hi[k]);
        require(!out, "fem::Structure::set_walls", sphfem::detail::cat("node ", n),
                "be inside the walls", x.transpose());
      }
      if constexpr (dim == 2)
        for (std::size_t k = 0; k < walls.solids.size(); ++k) {
          const auto& p = walls.solids[k];
          const bool in = p.contains(x) && p.boundary_distance(x) > Scalar(1e-9) * size_;
          require(!in, "fem::Structure::set_walls", sphfem::detail::cat("node ", n),
                  sphfem::detail::cat("lie outside solids[", k, "]"), x.transpose());
        }
    }
    walls_ = walls;
    solid_bounds_.clear();
    for (const auto& p : walls.solids) solid_bounds_.push_back(p.bounds());
    Scalar stiffest = 0;
    for (const auto& m : materials_) stiffest = std::max(stiffest, m.E);
    wall_stiffness_ = static_cast<Scalar>(walls.stiffness_factor * double(stiffest));
  }
  /// The walls set by `set_walls`, if any.
  [[nodiscard]] const std::optional<RigidWalls<S>>& walls() const { return walls_; }
  /// The constraints.
  [[nodiscard]] const Constraints<S>& constraints() const { return constraints_; }
  /// Number of dofs, `dim * num_nodes`.
  [[nodiscard]] Index num_dofs() const { return dim * mesh_.num_nodes(); }
  /// Number of unconstrained dofs.
  [[nodiscard]] Index num_free() const { return num_free_; }
  /// Reduced index of a dof, or -1 when it is constrained.
  [[nodiscard]] Index free_index(Index dof) const { return free_[static_cast<std::size_t>(dof)]; }
  /// Diagonal of the mesh's bounding box, m (the length scale of tolerances).
  [[nodiscard]] Scalar size() const { return size_; }
  /// Full displacement vector with the prescribed values and zeros elsewhere, m.
  [[nodiscard]] const VectorX& prescribed() const { return u_prescribed_; }

  /// Free part of a full vector.
  [[nodiscard]] VectorX restrict(const VectorX& full) const {
    VectorX r(num_free_);
    for (Index d = 0; d < num_dofs(); ++d)
      if (free_[static_cast<std::size_t>(d)] >= 0) r[free_[static_cast<std::size_t>(d)]] = full[d];
    return r;
  }
  /// `restrict(full)` into `out` (resized to num_free(); no allocation once it has that size).
  void restrict_into(const VectorX& full, VectorX& out) const {
    out.resize(num_free_);
    for (Index d = 0; d < num_dofs(); ++d)
      if (free_[static_cast<std::size_t>(d)] >= 0) out[free_[static_cast<std::size_t>(d)]] = full[d];
  }
  /// Full vector with `reduced` on the free dofs and `fill` on the constrained ones.
  [[nodiscard]] VectorX expand(const VectorX& reduced, const VectorX& fill) const {
    VectorX f = fill;
    for (Index d = 0; d < num_dofs(); ++d)
      if (free_[static_cast<std::size_t>(d)] >= 0) f[d] = reduced[free_[static_cast<std::size_t>(d)]];
    return f;
  }
  /// `expand(reduced, fill)` into `out` (no allocation once it has num_dofs() entries).
  void expand_into(const VectorX& reduced, const VectorX& fill, VectorX& out) const {
    out = fill;
    for (Index d = 0; d < num_dofs(); ++d)
      if (free_[static_cast<std::size_t>(d)] >= 0) out[d] = reduced[free_[static_cast<std::size_t>(d)]];
  }

  /// An empty matrix with the reduced sparse pattern (values zero).
  [[nodiscard]] const SparseMatrix& pattern() const { return pattern_; }
  /// Reduced mass matrix (consistent or lumped), kg.
  [[nodiscard]] const SparseMatrix& mass() const { return M_; }
  /// Reduced small-strain stiffness at the reference configuration, N/m.
  [[nodiscard]] const SparseMatrix& initial_stiffness() const { return K0_; }
  /// Full-dof (lumped, row-sum) nodal mass, kg; for the probes and diagnostics.
  [[nodiscard]] const VectorX& lumped_mass() const { return m_lumped_; }

  /// Assembles the full internal force `f` (N; reactions on constrained dofs) and
  /// the strain energy (J) at full displacement `u`; with `Tangent`, the reduced
  /// tangent (material + geometric) into `K` and, when `Kmat` is non-null, the
  /// material part alone into `Kmat` (both with the pattern of `pattern()`), each
  /// element's part times `kmat_weight[element_group(e)]` when that is non-null (one
  /// weight per group: a Rayleigh damping of its own per material).
  /// Returns the first inverted element.
  template <bool Tangent>
  Inversion assemble(const VectorX& u, VectorX& f, Scalar& energy, SparseMatrix* K, SparseMatrix* Kmat = nullptr,
                     const Scalar* kmat_weight = nullptr) const {
    return assemble_as<Tangent>(options_.nonlinear, u, f, energy, K, Kmat, kmat_weight);
  }

  /// `Σ_e w[element_group(e)] M_e` (reduced, the pattern of `pattern()`; the
  /// structure's mass kind): the mass part of a damping that differs by group.
  /// Throws `std::invalid_argument` unless `w` has one entry per group.
  [[nodiscard]] SparseMatrix group_weighted_mass(const std::vector<Scalar>& w) const {
    check_group_weights("fem::Structure::group_weighted_mass", w);
    SparseMatrix M;
    VectorX lumped;
    mass_into(w.data(), M, lumped);
    return M;
  }
  /// `Σ_e w[element_group(e)] K0_e` (reduced small-strain stiffness with each
  /// group's part weighted). Throws `std::invalid_argument` unless `w` has one
  /// entry per group.
  [[nodiscard]] SparseMatrix group_weighted_initial_stiffness(const std::vector<Scalar>& w) const {
    check_group_weights("fem::Structure::group_weighted_initial_stiffness", w);
    SparseMatrix K = pattern_, Kw = pattern_;
    VectorX f;
    Scalar energy;
    assemble_as<true>(false, VectorX::Zero(num_dofs()), f, energy, &K, &Kw, w.data());
    return Kw;
  }

 private:
  template <bool Tangent>
  Inversion assemble_as(bool nonlinear, const VectorX& u, VectorX& f, Scalar& energy, SparseMatrix* K,
                        SparseMatrix* Kmat, const Scalar* kmat_weight) const {
    f.setZero(num_dofs());
    energy = 0;
    if constexpr (Tangent) {
      std::fill(K->valuePtr(), K->valuePtr() + K->nonZeros(), Scalar(0));
      if (Kmat) std::fill(Kmat->valuePtr(), Kmat->valuePtr() + Kmat->nonZeros(), Scalar(0));
    }
    Inversion bad;
    // The elements in parallel (each into its own result), the sums and the scatter
    // serially in element order: the same bits on any thread count.
    const Index ne = mesh_.num_elements();
    results_.resize(static_cast<std::size_t>(ne));
    SPHFEM_PRAGMA(omp parallel for schedule(static) if (ne >= 32))
    for (Index e = 0; e < ne; ++e) {
      const auto& q = mesh_.element(e);
      NodeBlock ue;
      for (int a = 0; a < E::nodes; ++a) ue.col(a) = u.template segment<dim>(dim * q[a]);
      E::template evaluate<Tangent>(cache_[static_cast<std::size_t>(e)], C_[static_cast<std::size_t>(group_[static_cast<std::size_t>(e)])],
                                    ue, nonlinear, results_[static_cast<std::size_t>(e)]);
    }
    for (Index e = 0; e < ne; ++e) {
      const auto& q = mesh_.element(e);
      const typename E::Result& r = results_[static_cast<std::size_t>(e)];
      if (!(r.min_det_F > 0) && !bad) bad = {e, double(r.min_det_F)};
      energy += r.energy;
      for (int a = 0; a < E::nodes; ++a) f.template segment<dim>(dim * q[a]) += r.f.template segment<dim>(dim * a);
      if constexpr (Tangent) {
        const auto& slot = slot_[static_cast<std::size_t>(e)];
        Scalar* v = K->valuePtr();
        Scalar* vm = Kmat ? Kmat->valuePtr() : nullptr;
        // 1 · K is K to the bit: the unweighted material tangent needs no branch.
        const Scalar wk = kmat_weight ? kmat_weight[group_[static_cast<std::size_t>(e)]] : Scalar(1);
        for (int j = 0; j < edofs; ++j)
          for (int i = 0; i < edofs; ++i) {
            const Index s = slot[static_cast<std::size_t>(j * edofs + i)];
            if (s < 0) continue;
            v[s] += r.K(i, j) + (i % dim == j % dim ? r.G(i / dim, j / dim) : Scalar(0));
            if (vm) vm[s] += wk * r.K(i, j);
          }
      }
    }
    if (walls_) add_walls<Tangent>(u, f, energy, K);
    return bad;
  }
  void check_group_weights(const char* where, const std::vector<Scalar>& w) const {
    require(static_cast<Index>(w.size()) == num_groups(), where, "weights size",
            sphfem::detail::cat("equal num_groups() = ", num_groups()), w.size());
  }

 public:

  /// Full internal force at `u` (N); small strain uses `K0 u`.
  [[nodiscard]] VectorX internal_force(const VectorX& u) const {
    VectorX f;
    Scalar w;
    assemble<false>(u, f, w, nullptr);
    return f;
  }
  /// Strain energy at full displacement `u`, J.
  [[nodiscard]] Scalar strain_energy(const VectorX& u) const {
    VectorX f;
    Scalar w;
    assemble<false>(u, f, w, nullptr);
    return w;
  }
  /// Second Piola–Kirchhoff stress (Voigt, Pa: `S_11, S_22, S_12` in 2-D,
  /// `S_11, S_22, S_33, S_23, S_13, S_12` in 3-D) of element `e` at its Gauss point
  /// `q` (0..3 for a quad, 0..7 for a hexahedron) for full displacement `u`.
  [[nodiscard]] Eigen::Matrix<Scalar, E::Elasticity::RowsAtCompileTime, 1> stress(const VectorX& u, Index e, int q) const {
    const auto& nodes = mesh_.element(e);
    NodeBlock ue;
    for (int a = 0; a < E::nodes; ++a) ue.col(a) = u.template segment<dim>(dim * nodes[a]);
    return E::stress(cache_[static_cast<std::size_t>(e)], C_[static_cast<std::size_t>(element_group(e))], ue,
                     options_.nonlinear, q);
  }

  /// Full nodal load vector of a force `F` (N) at `node`, added to `f`.
  void add_point_load(VectorX& f, Index node, const Vector& F) const { f.template segment<dim>(dim * node) += F; }
  /// Full consistent nodal load of a body acceleration `g` (m/s², e.g. gravity): `∫ N rho g dV`.
  [[nodiscard]] VectorX body_force(const Vector& g) const {
    VectorX f = VectorX::Zero(num_dofs());
    for (Index e = 0; e < mesh_.num_elements(); ++e) {
      const auto Me = E::mass(cache_[static_cast<std::size_t>(e)], element_material(e).rho);
      const auto& q = mesh_.element(e);
      for (int a = 0; a < E::nodes; ++a) f.template segment<dim>(dim * q[a]) += Me.row(a).sum() * g;
    }
    return f;
  }
  /// Adds the consistent nodal load of a traction `t(x)` (Pa, a callable of the
  /// reference position returning a vector) along the polyline of `nodes`
  /// (reference configuration, 2-point Gauss per edge, times the thickness).
  template <class Traction>
  void add_edge_traction(VectorX& f, const std::vector<Index>& nodes, Traction&& t) const {
    const Scalar g = Scalar(1) / std::sqrt(Scalar(3));
    for (std::size_t k = 0; k + 1 < nodes.size(); ++k) {
      const Vector xa = mesh_.node(nodes[k]), xb = mesh_.node(nodes[k + 1]);
      const Scalar half = (xb - xa).norm() / 2 * material().thickness;
      for (Scalar s : {-g, g}) {
        const Scalar Na = (1 - s) / 2, Nb = (1 + s) / 2;
        const Vector tx = t(Vector(Na * xa + Nb * xb));
        f.template segment<dim>(dim * nodes[k]) += half * Na * tx;
        f.template segment<dim>(dim * nodes[k + 1]) += half * Nb * tx;
      }
    }
  }

  /// Static equilibrium `f_int(u) = f_ext` by full Newton in `increments` equal
  /// load steps, from the prescribed state. Returns the full displacement, m.
  /// Each Newton update is line-searched on the potential and the residual.
  /// Throws `std::runtime_error` when Newton fails or an element inverts.
  [[nodiscard]] VectorX solve_static(const VectorX& f_ext, int increments = 1, Newton newton = {}) const {
    require(increments >= 1, "fem::Structure::solve_static", "increments", "be >= 1", increments);
    require(f_ext.size() == num_dofs(), "fem::Structure::solve_static", "f_ext size",
            sphfem::detail::cat("equal num_dofs() = ", num_dofs()), f_ext.size());
    newton.validate();
    VectorX u = u_prescribed_;
    SparseMatrix K = pattern_;
    Eigen::SimplicialLDLT<SparseMatrix> ldlt;
    ldlt.analyzePattern(K);
    VectorX fi;
    Scalar w;
    for (int inc = 1; inc <= increments; ++inc) {
      const VectorX f = f_ext * (Scalar(inc) / Scalar(increments));
      Scalar last = std::numeric_limits<Scalar>::infinity();
      const VectorX u_start = restrict(u);
      const VectorX f_free = restrict(f);
      VectorX u_before, du, r;  // the last Newton update, halved by the line search
      Scalar pi_before = 0, r_before = 0, slope = 0;
      bool done = false;
      for (int it = 0; it <= newton.max_iterations && !done; ++it) {
        Inversion bad = assemble<true>(u, fi, w, &K);
        r = restrict(f - fi);
        // Line search on the update: a full Newton step from a strongly rotated
        // state overshoots (a thin beam's predictor stretches it), into inverted
        // elements or, for the neo-Hookean law, into a cycle. Dead loads are
        // conservative, so the potential Π = U − f·u is a merit function and the
        // Newton direction descends it where K is positive definite: the step is
        // halved while an element inverts, or (up to 10 times) while it lowers
        // neither Π (Armijo) nor the residual. Near convergence the residual
        // falls, so a full step is taken and the rate stays quadratic.
        Scalar step = 1;
        for (int cut = 0; it > 0 && cut < 30; ++cut) {
          if (!bad) {
            const Scalar pi = w - f_free.dot(restrict(u));
            if (cut >= 10 || r.norm() < r_before || pi <= pi_before - Scalar(1e-4) * step * slope) break;
          }
          du /= 2;
          step /= 2;
          last /= 2;
          u = expand(u_before + du, u);
          bad = assemble<true>(u, fi, w, &K);
          r = restrict(f - fi);
        }
        if (bad) run_failure("fem::Structure::solve_static", inc, 0,
                             sphfem::detail::cat("element ", bad.element, " inverted (det F = ", bad.det_F, ")"));
        // Reactions (internal force on constrained dofs) count in the force scale:
        // a displacement-driven problem has no external load at all.
        const Scalar scale = std::max(f_free.cwiseAbs().maxCoeff(), fi.cwiseAbs().maxCoeff());
        const Scalar inc_max = (restrict(u) - u_start).cwiseAbs().maxCoeff();
        const Scalar dtol = std::max(Scalar(newton.displacement_tol) * inc_max, Scalar(1e-15) * size_);
        if (r.cwiseAbs().maxCoeff() <= newton.force_tol * scale && last <= dtol) {
          done = true;
          break;
        }
        if (it == newton.max_iterations) break;
        ldlt.factorize(K);
        if (ldlt.info() != Eigen::Success)
          run_failure("fem::Structure::solve_static", inc, 0, "tangent stiffness is singular");
        du = ldlt.solve(r);
        last = du.cwiseAbs().maxCoeff();
        u_before = restrict(u);
        pi_before = w - f_free.dot(u_before);
        r_before = r.norm();
        slope = r.dot(du);
        u = expand(u_before + du, u);
      }
      if (!done) run_failure("fem::Structure::solve_static", inc, 0,
                             sphfem::detail::cat("Newton did not converge in ", newton.max_iterations, " iterations"));
    }
    return u;
  }

  /// The `k` lowest natural angular frequencies (rad/s) of the constrained
  /// structure at the reference configuration: `K0 phi = omega² M phi`. With
  /// `modes`, also the mode shapes (reduced, M-normalised). `method`: dense up to
  /// `dense_modal_limit` free dofs (or for more than 64 modes), else subspace
  /// iteration on the sparse matrices (subspace.hpp), unless forced. Throws
  /// `std::invalid_argument` on k outside [1, num_free()], `std::runtime_error`
  /// when the eigensolver fails.
  [[nodiscard]] VectorX natural_frequencies(Index k, Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>* modes = nullptr,
                                            Eigensolver method = Eigensolver::automatic) const {
    require(k >= 1 && k <= num_free_, "fem::Structure::natural_frequencies", "k",
            sphfem::detail::cat("be in [1, ", num_free_, "]"), k);
    if (method == Eigensolver::subspace ||
        (method == Eigensolver::automatic && num_free_ > dense_modal_limit && k <= 64)) {
      const auto fail = [](const std::string& why) { run_failure("fem::Structure::natural_frequencies", 0, 0, why); };
      return detail::subspace_eigen(K0_, M_, static_cast<long>(k), modes, fail).cwiseMax(Scalar(0)).cwiseSqrt();
    }
    const Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic> K(K0_), M(M_);
    Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>> es(K, M);
    if (es.info() != Eigen::Success) run_failure("fem::Structure::natural_frequencies", 0, 0, "eigen solver failed");
    if (modes) *modes = es.eigenvectors().leftCols(k);
    return es.eigenvalues().head(k).cwiseMax(Scalar(0)).cwiseSqrt();
  }

  /// Largest natural angular frequency (rad/s): the explicit stability limit is `2 / omega_max`.
  [[nodiscard]] Scalar max_frequency() const {
    const Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic> K(K0_), M(M_);
    Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>> es(K, M, Eigen::EigenvaluesOnly);
    return std::sqrt(es.eigenvalues().maxCoeff());
  }

 private:
  void build_elements() {
    cache_.reserve(static_cast<std::size_t>(mesh_.num_elements()));
    for (Index e = 0; e < mesh_.num_elements(); ++e) {
      NodeBlock X;
      for (int a = 0; a < E::nodes; ++a) X.col(a) = mesh_.node(mesh_.element(e)[a]);
      const auto& C = C_[static_cast<std::size_t>(element_group(e))];
      if constexpr (ElementTraits<E>::kinds > 1)
        cache_.push_back(E::prepare(X, C, element_material(e).thickness, element_kind(e)));
      else
        cache_.push_back(E::prepare(X, C, element_material(e).thickness));
      require(E::area(cache_.back()) > 0, "fem::Structure", sphfem::detail::cat("element ", e, " area"), "be > 0",
              E::area(cache_.back()));
    }
  }
  std::array<Index, edofs> element_free(Index e) const {
    std::array<Index, edofs> r{};
    const auto& q = mesh_.element(e);
    for (int a = 0; a < E::nodes; ++a)
      for (int c = 0; c < dim; ++c) r[static_cast<std::size_t>(dim * a + c)] = free_[static_cast<std::size_t>(dim * q[a] + c)];
    return r;
  }
  void build_pattern() {
    std::vector<Eigen::Triplet<Scalar>> t;
    for (Index e = 0; e < mesh_.num_elements(); ++e) {
      const auto r = element_free(e);
      for (Index i : r)
        for (Index j : r)
          if (i >= 0 && j >= 0) t.emplace_back(i, j, Scalar(0));
    }
    pattern_.resize(num_free_, num_free_);
    pattern_.setFromTriplets(t.begin(), t.end());
    pattern_.makeCompressed();
    slot_.resize(static_cast<std::size_t>(mesh_.num_elements()));
    for (Index e = 0; e < mesh_.num_elements(); ++e) {
      const auto r = element_free(e);
      for (int j = 0; j < edofs; ++j)
        for (int i = 0; i < edofs; ++i) {
          Index s = -1;
          if (r[static_cast<std::size_t>(i)] >= 0 && r[static_cast<std::size_t>(j)] >= 0) {
            const Index col = r[static_cast<std::size_t>(j)], row = r[static_cast<std::size_t>(i)];
            const auto* begin = pattern_.innerIndexPtr() + pattern_.outerIndexPtr()[col];
            const auto* end = pattern_.innerIndexPtr() + pattern_.outerIndexPtr()[col + 1];
            s = (std::lower_bound(begin, end, row) - pattern_.innerIndexPtr());
          }
          slot_[static_cast<std::size_t>(e)][static_cast<std::size_t>(j * edofs + i)] = s;
        }
    }
  }
  // The mass of density rho·w[group] (w null: 1) into M (reduced) and its row sums
  // into `lumped` (full).
  void mass_into(const Scalar* w, SparseMatrix& M, VectorX& lumped) const {
    M = pattern_;
    lumped = VectorX::Zero(num_dofs());
    std::fill(M.valuePtr(), M.valuePtr() + M.nonZeros(), Scalar(0));
    for (Index e = 0; e < mesh_.num_elements(); ++e) {
      const Scalar rho = element_material(e).rho;
      const auto Me = E::mass(cache_[static_cast<std::size_t>(e)], w ? w[element_group(e)] * rho : rho);
      const auto& q = mesh_.element(e);
      const auto& slot = slot_[static_cast<std::size_t>(e)];
      for (int a = 0; a < E::nodes; ++a)
        for (int c = 0; c < dim; ++c) lumped[dim * q[a] + c] += Me.row(a).sum();
      for (int a = 0; a < E::nodes; ++a)
        for (int b = 0; b < E::nodes; ++b)
          for (int c = 0; c < dim; ++c) {
            const int i = dim * a + c, j = dim * b + c;
            const Index s = slot[static_cast<std::size_t>(j * edofs + i)];
            if (s < 0) continue;
            if (!options_.lumped_mass) M.valuePtr()[s] += Me(a, b);
            else if (a == b) M.valuePtr()[s] += Me.row(a).sum();
          }
    }
  }
  void build_mass() {
    mass_into(nullptr, M_, m_lumped_);
    K0_ = pattern_;
    VectorX f;
    Scalar w;
    assemble_as<true>(false, VectorX::Zero(num_dofs()), f, w, &K0_, nullptr, nullptr);
  }
  void check_constraints() {
    if (num_free_ == 0) return;
    Eigen::SimplicialLDLT<SparseMatrix> ldlt(K0_);
    const Scalar dmax = ldlt.vectorD().cwiseAbs().maxCoeff();
    const Scalar dmin = ldlt.vectorD().minCoeff();
    require(ldlt.info() == Eigen::Success && dmin > Scalar(1e-10) * dmax, "fem::Structure", "constraints",
            "remove every rigid-body motion (the stiffness is singular)",
            sphfem::detail::cat(constraints_.dofs().size(), " constrained dofs, smallest pivot ratio ", dmin / dmax));
  }

  Mesh<S> mesh_;
  std::vector<StVenantKirchhoff<S>> materials_;
  std::vector<Index> group_;  // material group of each element
  Constraints<S> constraints_;
  // The wall penalty: force, energy and (with Tangent) the diagonal stiffness of
  // every node behind a wall.
  template <bool Tangent>
  void add_walls(const VectorX& u, VectorX& f, Scalar& energy, SparseMatrix* K) const {
    const RigidWalls<S>& w = *walls_;
    const Scalar kp = wall_stiffness_;
    for (Index n = 0; n < mesh_.num_nodes(); ++n)
      for (int k = 0; k < dim; ++k) {
        const Index d = dim * n + k;
        const Scalar x = mesh_.node(n)[k] + u[d];
        // Signed depth behind the lower / upper wall (> 0: behind it).
        Scalar depth = 0, sign = 0;
        if (w.walls[static_cast<std::size_t>(2 * k)] && x < Scalar(w.box.lo[k])) depth = Scalar(w.box.lo[k]) - x, sign = -1;
        else if (w.walls[static_cast<std::size_t>(2 * k + 1)] && x > Scalar(w.box.hi[k])) depth = x - Scalar(w.box.hi[k]), sign = 1;
        if (depth <= 0) continue;
        f[d] += sign * kp * depth;
        energy += kp * depth * depth / 2;
        if constexpr (Tangent) {
          const Index r = free_[static_cast<std::size_t>(d)];
          if (r >= 0) K->coeffRef(r, r) += kp;
        }
      }
    if constexpr (dim == 2)
      if (!w.solids.empty()) add_solids<Tangent>(u, f, energy, K);
  }
  // The same for the solids: Π = ½ kp |x − p|² with p the nearest boundary point of
  // the solid a node is inside, so f = kp (x − p); its tangent is kp n nᵀ along the
  // normal n of the nearest edge, or kp I where the nearest point is a vertex (the
  // inside of a reflex corner), where p does not move with x.
  template <bool Tangent>
  void add_solids(const VectorX& u, VectorX& f, Scalar& energy, SparseMatrix* K) const {
    const Scalar kp = wall_stiffness_;
    for (Index n = 0; n < mesh_.num_nodes(); ++n) {
      const Vector x = mesh_.node(n) + u.template segment<dim>(dim * n);
      for (std::size_t k = 0; k < walls_->solids.size(); ++k) {
        const auto& solid = walls_->solids[k];
        const Box<S>& b = solid_bounds_[k];
        if ((x.array() < b.lo.array()).any() || (x.array() > b.hi.array()).any() || !solid.contains(x)) continue;
        const Vector p = solid.nearest(x);
        const Vector gap = x - p;
        const Scalar depth = gap.norm();
        if (!(depth > 0)) continue;
        f.template segment<dim>(dim * n) += kp * gap;
        energy += kp * depth * depth / 2;
        if constexpr (Tangent) {
          bool at_vertex = false;
          for (const auto& v : solid.vertices) at_vertex = at_vertex || (p - v).norm() <= Scalar(1e-12) * size_;
          const Vector nrm = gap / depth;
          for (int a = 0; a < dim; ++a)
            for (int b = 0; b < dim; ++b) {
              const Index ra = free_[static_cast<std::size_t>(dim * n + a)], rb = free_[static_cast<std::size_t>(dim * n + b)];
              if (ra < 0 || rb < 0) continue;
              K->coeffRef(ra, rb) += at_vertex ? (a == b ? kp : Scalar(0)) : kp * nrm[a] * nrm[b];
            }
        }
        break;  // solids do not overlap: a node is inside one at most
      }
    }
  }

  StructureOptions options_;
  // Per-element results of the last assembly (scratch: `assemble` is const but not
  // safe to call concurrently on one structure).
  mutable std::vector<typename E::Result> results_;
  std::optional<RigidWalls<S>> walls_;
  std::vector<Box<S>> solid_bounds_;  // of walls_->solids: most nodes are far from every solid
  Scalar wall_stiffness_ = 0;
  std::vector<typename E::Elasticity> C_;  // elasticity of each group
  Scalar size_ = 1;
  std::vector<Index> free_;
  Index num_free_ = 0;
  VectorX u_prescribed_;
  std::vector<typename E::Cache> cache_;
  std::vector<std::array<Index, edofs * edofs>> slot_;
  SparseMatrix pattern_, M_, K0_;
  VectorX m_lumped_;
};

}  // namespace sphfem::fem
