#pragma once
/// \file
/// ParaView output: VTK XML unstructured grids (`.vtu`) for particles and meshes,
/// and a `.pvd` collection that strings the frames into a time series.
///
/// Format (one choice, fixed): `<VTKFile type="UnstructuredGrid" version="1.0"
/// header_type="UInt64">` with every array in one `<AppendedData encoding="raw">`
/// block; each array there is an 8-byte little/big-endian (native, as declared in
/// `byte_order`) byte count followed by the raw values. Floating-point arrays are
/// `Float64`, connectivity and offsets `Int64`, cell types `UInt8`. Raw appended
/// data is the fastest to write and read and VTK/ParaView read it directly; the
/// file is not valid XML text after the `_` marker, which is fine for VTK.
///
/// 2-D input is padded to 3-D with z = 0: the points, and every 2-component field
/// of a 2-D data set (a vector in 2-D), so that ParaView can glyph velocities.
/// Every file is written through `write_atomically`: complete or absent.

#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <ostream>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include <sphfem/core/error.hpp>
#include <sphfem/core/space.hpp>
#include <sphfem/io/atomic_file.hpp>

namespace sphfem::io {

/// VTK cell type of a 4-node bilinear quadrilateral (VTK_QUAD).
inline constexpr int vtk_quad = 9;
/// VTK cell type of an 8-node trilinear hexahedron (VTK_HEXAHEDRON), in the node
/// order of `fem::Mesh<Space3d>`.
inline constexpr int vtk_hexahedron = 12;
/// VTK cell type of an 8-node serendipity quadrilateral (VTK_QUADRATIC_QUAD).
inline constexpr int vtk_quadratic_quad = 23;
/// VTK cell type of a 9-node Lagrange quadrilateral (VTK_BIQUADRATIC_QUAD).
inline constexpr int vtk_biquadratic_quad = 28;
/// VTK cell type of a 3-node triangle (VTK_TRIANGLE).
inline constexpr int vtk_triangle = 5;
/// VTK cell type of a 2-node line (VTK_LINE).
inline constexpr int vtk_line = 3;
/// VTK cell type of one vertex (VTK_VERTEX).
inline constexpr int vtk_vertex = 1;
/// VTK cell type of a cell made of many vertices (VTK_POLY_VERTEX); particle files use one.
inline constexpr int vtk_poly_vertex = 2;

/// One named data array attached to points or cells: `values` holds
/// `components × n` numbers column-major (all components of item 0, then item 1, ...).
struct Field {
  std::string name;           ///< array name shown in ParaView; non-empty, no `"<>&`
  int components = 1;         ///< values per item, >= 1 (1 scalar, 2-3 vector, ...)
  std::vector<double> values; ///< `components × n` values, column-major
};

/// Builds a `Field` from an Eigen expression `m` of size `components × n` (any
/// scalar type, converted to double; a row vector for a scalar field). Throws
/// `std::invalid_argument` when `m` has no rows.
template <class Derived>
[[nodiscard]] Field make_field(std::string name, const Eigen::DenseBase<Derived>& m) {
  require(m.rows() >= 1, "io::make_field", "rows of " + name, "be >= 1", m.rows());
  Field f{std::move(name), static_cast<int>(m.rows()), {}};
  f.values.resize(static_cast<std::size_t>(m.rows() * m.cols()));
  std::size_t k = 0;
  for (Index j = 0; j < m.cols(); ++j)
    for (Index i = 0; i < m.rows(); ++i) f.values[k++] = static_cast<double>(m.derived().coeff(i, j));
  return f;
}

namespace detail {

/// Nodes each supported cell type must have (0: unsupported).
[[nodiscard]] constexpr int vtk_nodes_per_cell(int type) {
  switch (type) {
    case vtk_vertex: return 1;
    case vtk_line: return 2;
    case vtk_triangle: return 3;
    case vtk_quad: return 4;
    case vtk_hexahedron: return 8;
    case 21: return 3;  // VTK_QUADRATIC_EDGE
    case 22: return 6;  // VTK_QUADRATIC_TRIANGLE
    case vtk_quadratic_quad: return 8;
    case vtk_biquadratic_quad: return 9;
    default: return 0;
  }
}

/// A name is safe to put in an XML attribute without escaping.
[[nodiscard]] inline bool vtk_name_ok(const std::string& s) {
  if (s.empty()) return false;
  for (char c : s)
    if (c == '"' || c == '<' || c == '>' || c == '&' || static_cast<unsigned char>(c) < 0x20) return false;
  return true;
}

/// Escapes the XML attribute specials of a file path.
[[nodiscard]] inline std::string xml_escape(const std::string& s) {
  std::string r;
  r.reserve(s.size());
  for (char c : s) {
    switch (c) {
      case '&': r += "&amp;"; break;
      case '<': r += "&lt;"; break;
      case '>': r += "&gt;"; break;
      case '"': r += "&quot;"; break;
      case '\'': r += "&apos;"; break;
      default: r += c;
    }
  }
  return r;
}

/// Checks names, component counts and sizes of the fields on `n` items.
inline void check_fields(const std::vector<Field>& fields, Index n, const char* where, const char* what) {
  for (std::size_t k = 0; k < fields.size(); ++k) {
    const Field& f = fields[k];
    const std::string p = sphfem::detail::cat(what, "[", k, "]");
    require(vtk_name_ok(f.name), where, p + ".name", "be non-empty without '\"<>&' or control characters",
            f.name);
    require(f.components >= 1, where, p + " (" + f.name + ").components", "be >= 1", f.components);
    const std::size_t want = static_cast<std::size_t>(n) * static_cast<std::size_t>(f.components);
    require(f.values.size() == want, where, p + " (" + f.name + ").values.size()",
            sphfem::detail::cat("equal n * components = ", n, " * ", f.components, " = ", want), f.values.size());
    for (std::size_t j = 0; j < k; ++j)
      require(fields[j].name != f.name, where, p + ".name", "be unique", f.name);
  }
}

/// One array queued for the appended block: its XML description and its bytes.
struct VtkArray {
  std::string xml_attrs;  ///< `type=... Name=... NumberOfComponents=...`
  std::vector<char> bytes;
};

template <class T>
[[nodiscard]] std::vector<char> to_bytes(const std::vector<T>& v) {
  std::vector<char> b(v.size() * sizeof(T));
  if (!b.empty()) std::memcpy(b.data(), v.data(), b.size());
  return b;
}

/// Field as a Float64 array; a 2-component field of a 2-D data set gains z = 0.
[[nodiscard]] inline VtkArray field_array(const Field& f, Index n, bool pad_2d_vectors) {
  const int c = (pad_2d_vectors && f.components == 2) ? 3 : f.components;
  std::vector<double> v;
  if (c == f.components) {
    v = f.values;
  } else {
    v.resize(static_cast<std::size_t>(n) * 3);
    for (Index i = 0; i < n; ++i) {
      v[3 * i] = f.values[2 * i];
      v[3 * i + 1] = f.values[2 * i + 1];
      v[3 * i + 2] = 0.0;
    }
  }
  return {sphfem::detail::cat("type=\"Float64\" Name=\"", f.name, "\" NumberOfComponents=\"", c, "\""), to_bytes(v)};
}

/// Writes a complete `.vtu` file with the given points (3 × N, padded), cells and data.
inline void write_vtu(const std::filesystem::path& file, const std::vector<double>& points3, Index n_points,
                      const std::vector<std::int64_t>& connectivity, const std::vector<std::int64_t>& offsets,
                      const std::vector<std::uint8_t>& types, std::vector<VtkArray> point_arrays,
                      std::vector<VtkArray> cell_arrays) {
  static_assert(std::endian::native == std::endian::little || std::endian::native == std::endian::big);
  const char* order = std::endian::native == std::endian::little ? "LittleEndian" : "BigEndian";
  VtkArray pts{"type=\"Float64\" Name=\"Points\" NumberOfComponents=\"3\"", to_bytes(points3)};
  VtkArray conn{"type=\"Int64\" Name=\"connectivity\"", to_bytes(connectivity)};
  VtkArray offs{"type=\"Int64\" Name=\"offsets\"", to_bytes(offsets)};
  VtkArray typs{"type=\"UInt8\" Name=\"types\"", to_bytes(types)};

  write_atomically(
      file,
      [&](std::ostream& os) {
        std::uint64_t offset = 0;
        std::vector<const VtkArray*> order_written;
        auto decl = [&](const VtkArray& a, const char* indent) {
          os << indent << "<DataArray " << a.xml_attrs << " format=\"appended\" offset=\"" << offset
             << "\"/>\n";
          offset += sizeof(std::uint64_t) + a.bytes.size();
          order_written.push_back(&a);
        };
        os << "<?xml version=\"1.0\"?>\n"
           << "<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"" << order
           << "\" header_type=\"UInt64\">\n"
           << "  <UnstructuredGrid>\n"
           << "    <Piece NumberOfPoints=\"" << n_points << "\" NumberOfCells=\"" << types.size() << "\">\n";
        os << "      <PointData>\n";
        for (const VtkArray& a : point_arrays) decl(a, "        ");
        os << "      </PointData>\n      <CellData>\n";
        for (const VtkArray& a : cell_arrays) decl(a, "        ");
        os << "      </CellData>\n      <Points>\n";
        decl(pts, "        ");
        os << "      </Points>\n      <Cells>\n";
        decl(conn, "        ");
        decl(offs, "        ");
        decl(typs, "        ");
        os << "      </Cells>\n    </Piece>\n  </UnstructuredGrid>\n"
           << "  <AppendedData encoding=\"raw\">\n   _";
        for (const VtkArray* a : order_written) {
          const std::uint64_t nb = a->bytes.size();
          os.write(reinterpret_cast<const char*>(&nb), sizeof nb);
          if (nb) os.write(a->bytes.data(), static_cast<std::streamsize>(nb));
        }
        os << "\n  </AppendedData>\n</VTKFile>\n";
      },
      std::ios::out | std::ios::binary);
}

/// Points `x` (D × N, D = 2 or 3) as a 3 × N column-major buffer with z = 0 in 2-D.
[[nodiscard]] inline std::vector<double> padded_points(const Eigen::Ref<const Eigen::MatrixXd>& x) {
  const Index n = x.cols();
  std::vector<double> p(static_cast<std::size_t>(3 * n), 0.0);
  for (Index i = 0; i < n; ++i)
    for (Index d = 0; d < x.rows(); ++d) p[static_cast<std::size_t>(3 * i + d)] = x(d, i);
  return p;
}

}  // namespace detail

/// Writes particles (or any point cloud) as one `.vtu`: points `x` (D × N, m;
/// D = 2 or 3; 2-D padded with z = 0), all points joined in a single
/// VTK_POLY_VERTEX cell (so ParaView shows them in every representation; no cell
/// data), and the `point_fields` (each `components × N`). An empty cloud (N = 0)
/// gives a valid file with no points and no cells.
/// Throws `std::invalid_argument` (before anything is written) when D is not 2 or 3
/// or a field's size, name or components is wrong; `std::runtime_error` when the
/// file cannot be written.
inline void write_vtu_points(const std::filesystem::path& file, const Eigen::Ref<const Eigen::MatrixXd>& x,
                             const std::vector<Field>& point_fields) {
  constexpr const char* where = "io::write_vtu_points";
  require(x.rows() == 2 || x.rows() == 3, where, "x.rows() (dimension)", "be 2 or 3", x.rows());
  const Index n = x.cols();
  detail::check_fields(point_fields, n, where, "point_fields");
  std::vector<std::int64_t> conn, offs;
  std::vector<std::uint8_t> types;
  if (n > 0) {
    conn.resize(static_cast<std::size_t>(n));
    for (Index i = 0; i < n; ++i) conn[static_cast<std::size_t>(i)] = i;
    offs.push_back(n);
    types.push_back(static_cast<std::uint8_t>(vtk_poly_vertex));
  }
  std::vector<detail::VtkArray> pa;
  for (const Field& f : point_fields) pa.push_back(detail::field_array(f, n, x.rows() == 2));
  detail::write_vtu(file, detail::padded_points(x), n, conn, offs, types, std::move(pa), {});
}

/// Writes a finite-element mesh as one `.vtu`: nodes `x` (D × nodes, m; D = 2 or 3,
/// 2-D padded with z = 0), `connectivity` (node indices, `nodes_per_cell` per cell,
/// in VTK's node order for `vtk_cell_type`), point fields (`components × nodes`) and
/// cell fields (`components × cells`). Supported cell types: 1, 3, 5, 9 (`vtk_quad`),
/// 12 (`vtk_hexahedron`), 21, 22, 23 (`vtk_quadratic_quad`), 28 (`vtk_biquadratic_quad`); `nodes_per_cell`
/// must match the type. Throws `std::invalid_argument` before writing anything when
/// a size, an index or the type is wrong; `std::runtime_error` when the file cannot
/// be written.
inline void write_vtu_mesh(const std::filesystem::path& file, const Eigen::Ref<const Eigen::MatrixXd>& x,
                           const std::vector<Index>& connectivity, int nodes_per_cell, int vtk_cell_type,
                           const std::vector<Field>& point_fields, const std::vector<Field>& cell_fields) {
  constexpr const char* where = "io::write_vtu_mesh";
  require(x.rows() == 2 || x.rows() == 3, where, "x.rows() (dimension)", "be 2 or 3", x.rows());
  const int want_nodes = detail::vtk_nodes_per_cell(vtk_cell_type);
  require(want_nodes > 0, where, "vtk_cell_type", "be one of 1, 3, 5, 9, 12, 21, 22, 23, 28", vtk_cell_type);
  require(nodes_per_cell == want_nodes, where, "nodes_per_cell",
          sphfem::detail::cat("be ", want_nodes, " for VTK cell type ", vtk_cell_type), nodes_per_cell);
  require(connectivity.size() % static_cast<std::size_t>(nodes_per_cell) == 0, where, "connectivity.size()",
          sphfem::detail::cat("be a multiple of nodes_per_cell = ", nodes_per_cell), connectivity.size());
  const Index n = x.cols();
  const Index cells = static_cast<Index>(connectivity.size()) / nodes_per_cell;
  for (std::size_t k = 0; k < connectivity.size(); ++k)
    require(connectivity[k] >= 0 && connectivity[k] < n, where, sphfem::detail::cat("connectivity[", k, "]"),
            sphfem::detail::cat("be a node index in [0, ", n, ")"), connectivity[k]);
  detail::check_fields(point_fields, n, where, "point_fields");
  detail::check_fields(cell_fields, cells, where, "cell_fields");

  std::vector<std::int64_t> conn(connectivity.begin(), connectivity.end());
  std::vector<std::int64_t> offs(static_cast<std::size_t>(cells));
  for (Index c = 0; c < cells; ++c) offs[static_cast<std::size_t>(c)] = (c + 1) * nodes_per_cell;
  std::vector<std::uint8_t> types(static_cast<std::size_t>(cells), static_cast<std::uint8_t>(vtk_cell_type));
  const bool pad = x.rows() == 2;
  std::vector<detail::VtkArray> pa, ca;
  for (const Field& f : point_fields) pa.push_back(detail::field_array(f, n, pad));
  for (const Field& f : cell_fields) ca.push_back(detail::field_array(f, cells, pad));
  detail::write_vtu(file, detail::padded_points(x), n, conn, offs, types, std::move(pa), std::move(ca));
}

/// A ParaView time series (`.pvd` collection of `.vtu` frames). Each `add` rewrites
/// the whole `.pvd` atomically, so the series on disk is always readable, also
/// while a run is still going or after it crashed.
class PvdSeries {
 public:
  /// One frame of the series.
  struct Entry {
    double time_s;       ///< simulated time of the frame, s
    std::string file;    ///< path of the `.vtu`, relative to the `.pvd`'s folder where possible

    /// Writes or reads (`Ar::loading`) time and file (sphfem/io/checkpoint.hpp).
    template <class Ar>
    void serialize(Ar& ar) {
      ar(time_s, file);
    }
  };

  /// A series stored in `pvd_file` (written on the first `add`; an existing file is
  /// replaced then).
  explicit PvdSeries(std::filesystem::path pvd_file) : pvd_(std::move(pvd_file)) {
    require(!pvd_.empty(), "io::PvdSeries", "pvd_file", "be a non-empty path", "\"\"");
  }

  /// Appends the frame `vtu_file` at `time_s` (s, finite, >= the last frame's time;
  /// a frame at the same time as the last one replaces it) and rewrites the `.pvd`.
  /// Throws `std::invalid_argument` for a bad time, `std::runtime_error` when the
  /// file cannot be written (the series in memory then keeps the new frame).
  void add(double time_s, const std::filesystem::path& vtu_file) {
    require(std::isfinite(time_s), "io::PvdSeries::add", "time_s", "be finite", time_s);
    if (!entries_.empty())
      require(time_s >= entries_.back().time_s, "io::PvdSeries::add", "time_s",
              sphfem::detail::cat("be >= the last frame's time ", entries_.back().time_s), time_s);
    Entry e{time_s, relative_to_pvd(vtu_file)};
    if (!entries_.empty() && entries_.back().time_s == time_s)
      entries_.back() = std::move(e);
    else
      entries_.push_back(std::move(e));
    write();
  }

  /// The frames so far.
  [[nodiscard]] const std::vector<Entry>& entries() const { return entries_; }
  /// The `.pvd` path.
  [[nodiscard]] const std::filesystem::path& file() const { return pvd_; }

  /// Writes or reads (`Ar::loading`) the frames so far (not the `.pvd` path: a
  /// restarted run writes its series where it is told to). The file is rewritten at
  /// the next `add`.
  template <class Ar>
  void serialize(Ar& ar) {
    ar(entries_);
  }

 private:
  [[nodiscard]] std::string relative_to_pvd(const std::filesystem::path& vtu) const {
    namespace fs = std::filesystem;
    const fs::path dir = fs::absolute(pvd_).parent_path().lexically_normal();
    const fs::path abs = fs::absolute(vtu).lexically_normal();
    const fs::path rel = abs.lexically_relative(dir);
    return (rel.empty() ? abs : rel).generic_string();
  }

  void write() const {
    write_atomically(pvd_, [&](std::ostream& os) {
      os.precision(17);
      os << "<?xml version=\"1.0\"?>\n"
         << "<VTKFile type=\"Collection\" version=\"0.1\">\n  <Collection>\n";
      for (const Entry& e : entries_)
        os << "    <DataSet timestep=\"" << e.time_s << "\" group=\"\" part=\"0\" file=\""
           << detail::xml_escape(e.file) << "\"/>\n";
      os << "  </Collection>\n</VTKFile>\n";
    });
  }

  std::filesystem::path pvd_;
  std::vector<Entry> entries_;
};

}  // namespace sphfem::io
