#include <doctest/doctest.h>

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <sphfem/io/vtk.hpp>

#include "files.hpp"

namespace fs = std::filesystem;
using sphfem::Index;
using sphfem::io::Field;

namespace {

using sphfem_test::slurp;

fs::path fresh_dir(const char* name) {
  const fs::path d = fs::temp_directory_path() / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

int count_files(const fs::path& d) {
  int n = 0;
  for (auto& e : fs::directory_iterator(d)) { (void)e; ++n; }
  return n;
}

// Reads the appended block's arrays back (in file order), trusting only the byte
// counts, so the test checks the layout the header declares.
std::vector<std::vector<char>> appended_arrays(const std::string& s) {
  const auto mark = s.find("<AppendedData encoding=\"raw\">");
  REQUIRE(mark != std::string::npos);
  std::size_t p = s.find('_', mark) + 1;
  std::vector<std::vector<char>> out;
  const auto end = s.rfind("</AppendedData>");
  while (p + 8 <= end) {
    std::uint64_t nb = 0;
    std::memcpy(&nb, s.data() + p, 8);
    p += 8;
    if (p + nb > end) break;
    out.emplace_back(s.begin() + static_cast<std::ptrdiff_t>(p), s.begin() + static_cast<std::ptrdiff_t>(p + nb));
    p += nb;
  }
  return out;
}

template <class T>
T value_at(const std::vector<char>& b, std::size_t i) {
  T v;
  std::memcpy(&v, b.data() + i * sizeof(T), sizeof(T));
  return v;
}

}  // namespace

TEST_CASE("make_field stores an Eigen block column-major and converts the scalar type") {
  Eigen::Matrix<float, 2, 3> v;
  v << 1, 2, 3, 4, 5, 6;
  const Field f = sphfem::io::make_field("velocity", v);
  CHECK(f.name == "velocity");
  CHECK(f.components == 2);
  REQUIRE(f.values.size() == 6);
  CHECK(f.values[0] == 1.0);
  CHECK(f.values[1] == 4.0);
  CHECK(f.values[2] == 2.0);
  CHECK(f.values[5] == 6.0);
  Eigen::Matrix<int, 1, Eigen::Dynamic> id(1, 4);
  id << 7, 8, 9, 10;
  const Field g = sphfem::io::make_field("id", id);
  CHECK(g.components == 1);
  CHECK(g.values == std::vector<double>{7, 8, 9, 10});
}

TEST_CASE("write_vtu_points writes a complete file whose arrays hold the input values") {
  const fs::path d = fresh_dir("sphfem_vtk_points");
  Eigen::MatrixXd x(2, 3);
  x << 0.0, 1.0, 2.0,   //
      10.0, 11.0, 12.0;
  Eigen::RowVectorXd p(3);
  p << 100.0, 200.0, 300.0;
  sphfem::io::write_vtu_points(d / "f.vtu", x,
                               {sphfem::io::make_field("pressure", p), sphfem::io::make_field("velocity", x)});
  CHECK(count_files(d) == 1);  // no temporary left
  const std::string s = slurp(d / "f.vtu");
  CHECK(s.find("NumberOfPoints=\"3\" NumberOfCells=\"1\"") != std::string::npos);
  CHECK(s.find("Name=\"pressure\" NumberOfComponents=\"1\"") != std::string::npos);
  // A 2-D vector field is padded to 3 components like the points.
  CHECK(s.find("Name=\"velocity\" NumberOfComponents=\"3\"") != std::string::npos);
  CHECK(s.rfind("</VTKFile>\n") == s.size() - 11);
  const auto a = appended_arrays(s);
  // pressure, velocity, points, connectivity, offsets, types
  REQUIRE(a.size() == 6);
  CHECK(a[0].size() == 3 * 8);
  CHECK(value_at<double>(a[0], 2) == 300.0);
  CHECK(a[1].size() == 9 * 8);
  CHECK(value_at<double>(a[1], 3) == 1.0);   // velocity of point 1, x
  CHECK(value_at<double>(a[1], 5) == 0.0);   // padded z
  CHECK(value_at<double>(a[2], 7) == 12.0);  // point 2, y
  CHECK(value_at<std::int64_t>(a[3], 2) == 2);
  CHECK(value_at<std::int64_t>(a[4], 0) == 3);
  CHECK(a[5].size() == 1);
  CHECK(static_cast<int>(a[5][0]) == sphfem::io::vtk_poly_vertex);
  fs::remove_all(d);
}

TEST_CASE("write_vtu_points accepts an empty cloud and 3-D points") {
  const fs::path d = fresh_dir("sphfem_vtk_empty");
  sphfem::io::write_vtu_points(d / "e.vtu", Eigen::MatrixXd(3, 0), {Field{"rho", 1, {}}});
  const std::string s = slurp(d / "e.vtu");
  CHECK(s.find("NumberOfPoints=\"0\" NumberOfCells=\"0\"") != std::string::npos);
  Eigen::MatrixXd x = Eigen::MatrixXd::Random(3, 5);
  sphfem::io::write_vtu_points(d / "p3.vtu", x, {sphfem::io::make_field("v2", x.topRows(2))});
  const auto a = appended_arrays(slurp(d / "p3.vtu"));
  REQUIRE(a.size() == 5);
  CHECK(a[0].size() == 10 * 8);  // a 2-component field of a 3-D set stays 2 components
  CHECK(value_at<double>(a[1], 14) == x(2, 4));
  fs::remove_all(d);
}

TEST_CASE("write_vtu_points rejects bad input before touching the file") {
  const fs::path d = fresh_dir("sphfem_vtk_bad");
  { std::ofstream(d / "old.vtu") << "old"; }
  Eigen::MatrixXd x = Eigen::MatrixXd::Zero(2, 4);
  auto msg = [&](auto&& f) {
    try {
      f();
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no throw");
  };
  const std::string m1 = msg([&] { sphfem::io::write_vtu_points(d / "old.vtu", x, {Field{"rho", 1, {1, 2, 3}}}); });
  CHECK(m1 == "sphfem::io::write_vtu_points: point_fields[0] (rho).values.size() must equal n * components = "
              "4 * 1 = 4 (got 3)");
  const std::string m2 = msg([&] { sphfem::io::write_vtu_points(d / "old.vtu", Eigen::MatrixXd(4, 2), {}); });
  CHECK(m2 == "sphfem::io::write_vtu_points: x.rows() (dimension) must be 2 or 3 (got 4)");
  CHECK(msg([&] { sphfem::io::write_vtu_points(d / "old.vtu", x, {Field{"a<b", 1, {1, 2, 3, 4}}}); })
            .find("point_fields[0].name must") != std::string::npos);
  CHECK(msg([&] { sphfem::io::write_vtu_points(d / "old.vtu", x, {Field{"v", 0, {}}}); })
            .find("components must be >= 1 (got 0)") != std::string::npos);
  CHECK(msg([&] {
          sphfem::io::write_vtu_points(d / "old.vtu", x, {Field{"a", 1, {1, 2, 3, 4}}, Field{"a", 1, {1, 2, 3, 4}}});
        }).find("must be unique") != std::string::npos);
  CHECK(slurp(d / "old.vtu") == "old");
  CHECK(count_files(d) == 1);
  fs::remove_all(d);
}

TEST_CASE("write_vtu_mesh writes quads with point and cell fields and checks the connectivity") {
  const fs::path d = fresh_dir("sphfem_vtk_mesh");
  // Two quads side by side: nodes 0..5 on a 3 × 2 grid.
  Eigen::MatrixXd x(2, 6);
  x << 0, 1, 2, 0, 1, 2,  //
      0, 0, 0, 1, 1, 1;
  const std::vector<Index> conn{0, 1, 4, 3, 1, 2, 5, 4};
  Eigen::RowVectorXd vm(2);
  vm << 5.0, 6.0;
  sphfem::io::write_vtu_mesh(d / "m.vtu", x, conn, 4, sphfem::io::vtk_quad,
                             {sphfem::io::make_field("displacement", x)},
                             {sphfem::io::make_field("von_mises", vm)});
  const std::string s = slurp(d / "m.vtu");
  CHECK(s.find("NumberOfPoints=\"6\" NumberOfCells=\"2\"") != std::string::npos);
  const auto a = appended_arrays(s);
  REQUIRE(a.size() == 6);  // displacement, von_mises, points, connectivity, offsets, types
  CHECK(value_at<double>(a[1], 1) == 6.0);
  CHECK(value_at<std::int64_t>(a[3], 6) == 5);
  CHECK(value_at<std::int64_t>(a[4], 1) == 8);
  CHECK(static_cast<int>(a[5][1]) == 9);

  auto throws_with = [&](auto&& f, const std::string& part) {
    try {
      f();
    } catch (const std::invalid_argument& e) {
      const std::string w = e.what();
      INFO(w);
      CHECK(w.find(part) != std::string::npos);
      return;
    }
    FAIL("no std::invalid_argument");
  };
  throws_with([&] { sphfem::io::write_vtu_mesh(d / "bad.vtu", x, conn, 8, sphfem::io::vtk_quad, {}, {}); },
              "nodes_per_cell must be 4 for VTK cell type 9 (got 8)");
  throws_with([&] { sphfem::io::write_vtu_mesh(d / "bad.vtu", x, conn, 4, 13, {}, {}); },
              "vtk_cell_type must be one of 1, 3, 5, 9, 12, 21, 22, 23, 28 (got 13)");
  throws_with([&] { sphfem::io::write_vtu_mesh(d / "bad.vtu", x, conn, 4, sphfem::io::vtk_hexahedron, {}, {}); },
              "nodes_per_cell must be 8 for VTK cell type 12 (got 4)");
  throws_with([&] { sphfem::io::write_vtu_mesh(d / "bad.vtu", x, {0, 1, 4}, 4, 9, {}, {}); },
              "connectivity.size() must be a multiple of nodes_per_cell = 4 (got 3)");
  throws_with([&] { sphfem::io::write_vtu_mesh(d / "bad.vtu", x, {0, 1, 6, 3}, 4, 9, {}, {}); },
              "connectivity[2] must be a node index in [0, 6) (got 6)");
  throws_with([&] { sphfem::io::write_vtu_mesh(d / "bad.vtu", x, conn, 4, 9, {}, {Field{"s", 1, {1, 2, 3}}}); },
              "cell_fields[0] (s).values.size() must equal n * components = 2 * 1 = 2 (got 3)");
  CHECK(!fs::exists(d / "bad.vtu"));
  fs::remove_all(d);
}

TEST_CASE("PvdSeries rewrites a complete collection with paths relative to its folder") {
  const fs::path d = fresh_dir("sphfem_vtk_pvd");
  sphfem::io::PvdSeries pvd(d / "fluid.pvd");
  pvd.add(0.0, d / "fluid" / "frame_0000.vtu");
  const std::string s1 = slurp(d / "fluid.pvd");
  CHECK(s1.find("file=\"fluid/frame_0000.vtu\"") != std::string::npos);
  pvd.add(0.02, d / "fluid" / "frame_0001.vtu");
  pvd.add(0.02, d / "fluid" / "frame_0001b.vtu");  // same time replaces the last frame
  const std::string s2 = slurp(d / "fluid.pvd");
  CHECK(s2.find("timestep=\"0.02\"") != std::string::npos);
  CHECK(s2.find("frame_0001b.vtu") != std::string::npos);
  CHECK(s2.find("frame_0001.vtu") == std::string::npos);
  CHECK(s2.rfind("</VTKFile>\n") == s2.size() - 11);
  CHECK(pvd.entries().size() == 2);
  CHECK_THROWS_AS(pvd.add(0.01, d / "x.vtu"), std::invalid_argument);
  CHECK_THROWS_AS(pvd.add(std::nan(""), d / "x.vtu"), std::invalid_argument);
  CHECK(count_files(d) == 1);  // only the .pvd: no temporaries
  fs::remove_all(d);
}
