#include <doctest/doctest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include <sphfem/io/csv.hpp>

namespace fs = std::filesystem;

TEST_CASE("CsvSeries writes a complete file and leaves no temporary") {
  const fs::path dir = fs::temp_directory_path() / "sphfem_csv_test";
  fs::remove_all(dir);
  sphfem::io::CsvSeries s({"t_s", "p_Pa"});
  s.add_row({0.0, 1.5});
  s.add_row({0.1, 2.5});
  CHECK_THROWS_AS(s.add_row({1.0}), std::invalid_argument);
  s.write(dir / "p.csv");
  std::ifstream is(dir / "p.csv");
  std::stringstream ss;
  ss << is.rdbuf();
  CHECK(ss.str() == "t_s,p_Pa\n0,1.5\n0.1,2.5\n");
  int n = 0;
  for (auto& e : fs::directory_iterator(dir)) { (void)e; ++n; }
  CHECK(n == 1);
  fs::remove_all(dir);
}

TEST_CASE("a failed write leaves the old file intact") {
  const fs::path dir = fs::temp_directory_path() / "sphfem_csv_fail";
  fs::remove_all(dir);
  fs::create_directories(dir);
  { std::ofstream(dir / "a.csv") << "old\n"; }
  CHECK_THROWS_AS(sphfem::io::write_atomically(dir / "a.csv", [](std::ostream&) {
                    throw std::runtime_error("disk full");
                  }), std::runtime_error);
  std::ifstream is(dir / "a.csv");
  std::string line;
  std::getline(is, line);
  CHECK(line == "old");
  fs::remove_all(dir);
}
