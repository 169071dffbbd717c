// Writes a small particle series, a quad mesh and a hexahedral block for the VTK
// read-back test (tests/io/read_vtu.py checks them with VTK's own reader; VTK's
// volume of each hexahedron checks the node order).
#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <sphfem/fem/mesh.hpp>
#include <sphfem/io/vtk.hpp>

int main(int argc, char** argv) {
  try {
    if (argc != 2) {
      std::fprintf(stderr, "usage: %s OUT_DIR\n", argv[0]);
      return 2;
    }
    namespace fs = std::filesystem;
    namespace io = sphfem::io;
    const fs::path out = argv[1];
    fs::remove_all(out);
    // Particles: 3 frames of 50 points on a line, pressure p_i = 10 i + frame,
    // velocity (i, -i) (2-D, written padded to 3 components).
    // expected.json records what was written, for read_vtu.py to compare against
    // what VTK reads: per file the counts, the arrays and a few sampled values.
    std::ostringstream files, frames;
    files.precision(17);
    frames.precision(17);
    io::PvdSeries pvd(out / "fluid.pvd");
    const int n = 50;
    for (int f = 0; f < 3; ++f) {
      Eigen::MatrixXd x(2, n), v(2, n);
      Eigen::RowVectorXd p(n);
      for (int i = 0; i < n; ++i) {
        x.col(i) << 0.01 * i, 0.5 + 0.1 * f;
        v.col(i) << i, -i;
        p(i) = 10.0 * i + f;
      }
      const fs::path vtu = out / "fluid" / ("frame_" + std::to_string(f) + ".vtu");
      io::write_vtu_points(vtu, x, {io::make_field("pressure", p), io::make_field("velocity", v)});
      pvd.add(0.02 * f, vtu);
      files << (f ? ",\n" : "") << "  \"fluid/frame_" << f << ".vtu\": {\"points\": " << n
            << ", \"cells\": 1, \"point_fields\": {\"pressure\": 1, \"velocity\": 3}, \"cell_fields\": {},"
            << " \"values\": [[\"pressure\", 7, 0, " << p(7) << "], [\"velocity\", 9, 0, " << v(0, 9)
            << "], [\"velocity\", 9, 1, " << v(1, 9) << "], [\"velocity\", 9, 2, 0], [\"Points\", 49, 0, "
            << x(0, 49) << "], [\"Points\", 3, 1, " << x(1, 3) << "]]}";
      frames << (f ? ", " : "") << "[" << 0.02 * f << ", \"fluid/frame_" << f << ".vtu\"]";
    }
    // Mesh: 2 × 3 bilinear quads on a 3 × 4 node grid; displacement (x, y) per node,
    // cell field "cell_id" = cell index.
    const int nx = 2, ny = 3;
    Eigen::MatrixXd xn(2, (nx + 1) * (ny + 1));
    for (int j = 0; j <= ny; ++j)
      for (int i = 0; i <= nx; ++i) xn.col(j * (nx + 1) + i) << 0.1 * i, 0.2 * j;
    std::vector<sphfem::Index> conn;
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        const int a = j * (nx + 1) + i;
        conn.insert(conn.end(), {a, a + 1, a + nx + 2, a + nx + 1});
      }
    Eigen::RowVectorXd cid(nx * ny);
    for (int c = 0; c < nx * ny; ++c) cid(c) = c;
    io::write_vtu_mesh(out / "plate.vtu", xn, conn, 4, io::vtk_quad, {io::make_field("displacement", xn)},
                       {io::make_field("cell_id", cid)});
    files << ",\n  \"plate.vtu\": {\"points\": " << xn.cols() << ", \"cells\": " << nx * ny
          << ", \"cell_type\": 9, \"point_fields\": {\"displacement\": 3}, \"cell_fields\": {\"cell_id\": 1},"
          << " \"values\": [[\"displacement\", 11, 1, " << xn(1, 11) << "], [\"cell_id\", 5, 0, 5],"
          << " [\"Points\", 4, 0, " << xn(0, 4) << "]], \"cell_nodes\": [[4, [" << conn[16] << ", " << conn[17]
          << ", " << conn[18] << ", " << conn[19] << "]]]}";
    // Hexahedra: a 3 × 2 × 2 block 0.3 × 0.2 × 0.1 m (fem::make_block, VTK node order),
    // its top layer sheared so that the cells are not boxes; displacement = node position.
    using S3 = sphfem::Space3d;
    const sphfem::fem::Block<S3> blk{.size = S3::Vector(0.3, 0.2, 0.1), .nx = 3, .ny = 2, .nz = 2};
    const sphfem::fem::Mesh<S3> block = sphfem::fem::make_block(blk);
    Eigen::MatrixXd xb = block.nodes();
    for (sphfem::Index q = 0; q < xb.cols(); ++q) xb(0, q) += 0.2 * xb(2, q);  // shear keeps each volume
    std::vector<sphfem::Index> hex;
    for (const auto& c : block.elements()) hex.insert(hex.end(), c.begin(), c.end());
    io::write_vtu_mesh(out / "block.vtu", xb, hex, 8, io::vtk_hexahedron, {io::make_field("displacement", xb)}, {});
    files << ",\n  \"block.vtu\": {\"points\": " << xb.cols() << ", \"cells\": " << block.num_elements()
          << ", \"cell_type\": 12, \"point_fields\": {\"displacement\": 3}, \"cell_fields\": {},"
          << " \"values\": [[\"displacement\", 20, 2, " << xb(2, 20) << "], [\"Points\", 35, 0, " << xb(0, 35)
          << "]], \"cell_nodes\": [[5, [" << hex[40] << ", " << hex[41] << ", " << hex[42] << ", " << hex[43] << ", "
          << hex[44] << ", " << hex[45] << ", " << hex[46] << ", " << hex[47] << "]]], \"cell_volume\": "
          << 0.1 * 0.1 * 0.05 << "}";
    std::ofstream(out / "expected.json") << "{\"files\": {\n" << files.str() << "\n},\n\"pvd\": {\"fluid.pvd\": ["
                                         << frames.str() << "]}}\n";
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 1;
  }
}
