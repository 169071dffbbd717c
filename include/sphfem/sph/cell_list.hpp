#pragma once
/// \file
/// Uniform-grid cell list built by a counting sort.

#include <algorithm>
#include <cmath>
#include <span>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include <sphfem/core/box.hpp>
#include <sphfem/core/error.hpp>
#include <sphfem/core/parallel.hpp>
#include <sphfem/core/space.hpp>

namespace sphfem::sph {

/// Bins points into cubic cells of edge `cell_size` covering `domain`. Points outside
/// the domain are clamped into the border cells, which keeps every pair closer than
/// `cell_size` in the same or adjacent cells (clamping never increases cell distance).
/// Build is a stable counting sort, so the order is deterministic.
template <SpaceLike S>
class CellList {
 public:
  using Scalar = typename S::Scalar;
  using Vector = typename S::Vector;
  using IVector = typename S::IVector;
  static constexpr int dim = S::dim;

  /// Grid over `domain` (validated) with cells of edge `cell_size` (> 0, m).
  /// Throws `std::invalid_argument` on a bad domain or cell size, or a grid over 2^31 cells.
  CellList(const Box<S>& domain, Scalar cell_size) : lo_(domain.lo), cell_(cell_size) {
    domain.validate("sph::CellList", "domain");
    require_positive(cell_size, "sph::CellList", "cell_size");
    inv_cell_ = Scalar(1) / cell_size;
    double total = 1;
    for (int k = 0; k < dim; ++k) {
      n_[k] = std::max<Index>(1, static_cast<Index>(std::ceil((domain.hi[k] - domain.lo[k]) * inv_cell_)));
      total *= static_cast<double>(n_[k]);
    }
    require(total < 2147483648.0, "sph::CellList", "number of cells", "be < 2^31", total);
    stride_[0] = 1;
    for (int k = 1; k < dim; ++k) stride_[k] = stride_[k - 1] * n_[k - 1];
    cell_start_.assign(static_cast<std::size_t>(total) + 1, 0);
  }

  /// Cell coordinates of `x`, clamped into the grid.
  [[nodiscard]] IVector cell_coords(const Vector& x) const {
    IVector c;
    for (int k = 0; k < dim; ++k) {
      const Scalar f = (x[k] - lo_[k]) * inv_cell_;
      // Compare in floating point first so huge or NaN coordinates cannot overflow. Below
      // 0 (and NaN) the cell is 0, so only f > 0 is converted, where truncation is floor:
      // std::floor is a library call on baseline x86-64 (no SSE4.1), 2 per point per axis.
      c[k] = !(f > Scalar(0)) ? 0 : (f >= static_cast<Scalar>(n_[k] - 1) ? n_[k] - 1 : static_cast<Index>(f));
    }
    return c;
  }
  /// Linear index of cell coordinates `c` (axis 0 fastest).
  [[nodiscard]] Index linear(const IVector& c) const { return c.dot(stride_); }
  /// Cell coordinates of the linear cell index `l` (0 <= l < cell_count()).
  [[nodiscard]] IVector coords_of(Index l) const {
    IVector c;
    for (int k = 0; k < dim; ++k) c[k] = l % n_[k], l /= n_[k];
    return c;
  }
  /// Linear cell index of `x` (clamped).
  [[nodiscard]] Index cell_index(const Vector& x) const { return linear(cell_coords(x)); }

  /// Bins `n` points given by `pos(k)` (k = 0..n-1): afterwards `order()` lists the
  /// point indices cell by cell, and cell c holds `order()[cell_start()[c] .. cell_start()[c+1])`.
  /// A stable counting sort over slices of points, one per thread: each slice counts
  /// its points into a histogram over the cells its points span (a narrow band when
  /// the points are nearly in cell order, as after a reorder), the cell totals and
  /// their prefix sum are split by cell ranges, and each slice scatters its points
  /// behind those of the slices before it. A stable sort has one result, so the
  /// order is the same on any number of threads.
  template <class Pos>
  void build(Index n, Pos&& pos) {
    cell_of_.resize(static_cast<std::size_t>(n));
    order_.resize(static_cast<std::size_t>(n));
    const Index cells = cell_count();
    // Below a few thousand points per slice a thread costs more than it saves.
    const int slices = static_cast<int>(std::clamp<Index>(n / 4096, 1, num_threads()));
    slices_.resize(static_cast<std::size_t>(slices));
    SPHFEM_PRAGMA(omp parallel num_threads(slices))
    {
      const int first = thread_index(), step = team_size();
      const auto points = [&](int t) {
        return std::pair<Index, Index>{n * t / slices, n * (t + 1) / slices};
      };
      const auto cell_range = [&](int u) {
        return std::pair<Index, Index>{cells * u / slices, cells * (u + 1) / slices};
      };
      for (int t = first; t < slices; t += step) {
        Slice& sl = slices_[static_cast<std::size_t>(t)];
        const auto [k0, k1] = points(t);
        Index lo = cells, hi = -1;
        for (Index k = k0; k < k1; ++k) {
          const Index c = cell_index(pos(k));
          cell_of_[static_cast<std::size_t>(k)] = c;
          lo = std::min(lo, c), hi = std::max(hi, c);
        }
        sl.lo = lo, sl.hi = hi;
        sl.count.assign(static_cast<std::size_t>(std::max<Index>(hi - lo + 1, 0)), 0);
        for (Index k = k0; k < k1; ++k) ++sl.count[static_cast<std::size_t>(cell_of_[static_cast<std::size_t>(k)] - lo)];
      }
      SPHFEM_PRAGMA(omp barrier)
      // Cell totals (each slice's counts added over the part of its band inside the
      // range), then the prefix sum within each cell range, its total kept for the bases.
      for (int u = first; u < slices; u += step) {
        const auto [c0, c1] = cell_range(u);
        Index* __restrict total = cell_start_.data() + 1;
        std::fill(total + c0, total + c1, Index(0));
        for (const Slice& sl : slices_) {
          const Index b = std::max(c0, sl.lo), e = std::min(c1, sl.hi + 1);
          for (Index c = b; c < e; ++c) total[c] += sl.count[static_cast<std::size_t>(c - sl.lo)];
        }
        Index sum = 0;
        for (Index c = c0; c < c1; ++c) sum += total[c], total[c] = sum;
        slices_[static_cast<std::size_t>(u)].range_total = sum;
      }
      SPHFEM_PRAGMA(omp barrier)
      for (int u = first; u < slices; u += step) {
        const auto [c0, c1] = cell_range(u);
        Index base = 0;
        for (int w = 0; w < u; ++w) base += slices_[static_cast<std::size_t>(w)].range_total;
        if (u == 0) cell_start_[0] = 0;
        if (base != 0)
          for (Index c = c0; c < c1; ++c) cell_start_[static_cast<std::size_t>(c) + 1] += base;
      }
      SPHFEM_PRAGMA(omp barrier)
      // Each slice's first position in every cell it spans: the cell's start plus the
      // points the slices before it put there.
      for (int t = first; t < slices; t += step) {
        Slice& sl = slices_[static_cast<std::size_t>(t)];
        sl.fill.resize(sl.count.size());
        if (sl.hi >= sl.lo) {
          std::copy(cell_start_.begin() + sl.lo, cell_start_.begin() + sl.hi + 1, sl.fill.begin());
          for (int w = 0; w < t; ++w) {
            const Slice& o = slices_[static_cast<std::size_t>(w)];
            for (Index c = std::max(sl.lo, o.lo), e = std::min(sl.hi, o.hi); c <= e; ++c)
              sl.fill[static_cast<std::size_t>(c - sl.lo)] += o.count[static_cast<std::size_t>(c - o.lo)];
          }
        }
        const auto [k0, k1] = points(t);
        for (Index k = k0; k < k1; ++k)
          order_[static_cast<std::size_t>(sl.fill[static_cast<std::size_t>(cell_of_[static_cast<std::size_t>(k)] - sl.lo)]++)] = k;
      }
    }
  }
  /// After the points were permuted into `order()` (point k is now the old point
  /// `order()[k]`): the same bins, with `order()` the identity. Saves a rebuild.
  void mark_sorted() {
    const Index n = static_cast<Index>(order_.size());
    fill_.resize(static_cast<std::size_t>(n));
    SPHFEM_OMP_FOR
    for (Index k = 0; k < n; ++k) {
      const std::size_t u = static_cast<std::size_t>(k);
      fill_[u] = cell_of_[static_cast<std::size_t>(order_[u])];
      order_[u] = k;
    }
    cell_of_.swap(fill_);
  }
  /// Bins the columns of a `D × n` matrix of positions.
  template <class Derived>
  void build(const Eigen::MatrixBase<Derived>& x) {
    build(x.cols(), [&](Index k) -> Vector { return x.col(k); });
  }

  /// Point indices sorted by cell.
  [[nodiscard]] std::span<const Index> order() const { return order_; }
  /// Start of each cell in `order()`, one more entry than cells.
  [[nodiscard]] std::span<const Index> cell_start() const { return cell_start_; }
  /// Cell of each point, as binned by the last `build`.
  [[nodiscard]] std::span<const Index> cell_of() const { return cell_of_; }
  /// Cells along each axis.
  [[nodiscard]] const IVector& cells() const { return n_; }
  /// Total number of cells.
  [[nodiscard]] Index cell_count() const { return static_cast<Index>(cell_start_.size()) - 1; }
  /// Cell edge, m.
  [[nodiscard]] Scalar cell_size() const { return cell_; }
  /// Lower corner of the grid, m.
  [[nodiscard]] const Vector& origin() const { return lo_; }

  /// Calls `f(begin, end)` with the ranges of sorted positions (into `order()`) of the
  /// cells with coordinates in `[clo, chi]` (clamped into the grid). Axis-0 neighbours
  /// are contiguous, so there is one range per row.
  template <class F>
  void for_each_range(IVector clo, IVector chi, F&& f) const {
    for (int k = 0; k < dim; ++k) {
      clo[k] = std::max<Index>(clo[k], 0);
      chi[k] = std::min<Index>(chi[k], n_[k] - 1);
      if (clo[k] > chi[k]) return;
    }
    if constexpr (dim == 2) {
      for (Index y = clo[1]; y <= chi[1]; ++y) {
        const Index row = y * stride_[1];
        f(cell_start_[static_cast<std::size_t>(row + clo[0])], cell_start_[static_cast<std::size_t>(row + chi[0] + 1)]);
      }
    } else {
      for (Index z = clo[2]; z <= chi[2]; ++z)
        for (Index y = clo[1]; y <= chi[1]; ++y) {
          const Index row = z * stride_[2] + y * stride_[1];
          f(cell_start_[static_cast<std::size_t>(row + clo[0])], cell_start_[static_cast<std::size_t>(row + chi[0] + 1)]);
        }
    }
  }
  /// Calls `f(j)` for every binned point j in the 3^D cells around `x`: a superset of
  /// the points within `cell_size()` of `x`.
  template <class F>
  void for_each_candidate(const Vector& x, F&& f) const {
    const IVector c = cell_coords(x);
    for_each_range(c - IVector::Ones(), c + IVector::Ones(), [&](Index b, Index e) {
      for (Index s = b; s < e; ++s) f(order_[static_cast<std::size_t>(s)]);
    });
  }

 private:
  Vector lo_;
  Scalar cell_;
  Scalar inv_cell_ = 0;
  IVector n_ = IVector::Ones();
  IVector stride_ = IVector::Zero();
  /// One slice of points in `build`: the cells it spans, its count per cell, its
  /// next free position per cell, and (as cell range u) the points in range u.
  struct Slice {
    Index lo = 0, hi = -1;
    std::vector<Index> count, fill;
    Index range_total = 0;
  };
  std::vector<Index> cell_start_, cell_of_, order_, fill_;
  std::vector<Slice> slices_;
};

}  // namespace sphfem::sph
