#include <doctest/doctest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <sphfem/io/checkpoint.hpp>
#include <sphfem/io/csv.hpp>

#include "files.hpp"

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

namespace {
using sphfem_test::slurp;
int entries(const fs::path& dir) {
  int n = 0;
  for (auto& e : fs::directory_iterator(dir)) { (void)e; ++n; }
  return n;
}
// Row k of a three-column test series (values that need all 10 digits).
std::vector<double> row(int k) { return {1e-3 * k, std::sin(0.37 * k), 1.0 / (k + 3)}; }
}  // namespace

TEST_CASE("CsvLog appended in pieces writes the bytes of CsvSeries::write of the same rows") {
  const fs::path dir = fs::temp_directory_path() / "sphfem_csvlog_test";
  fs::remove_all(dir);
  sphfem::io::CsvSeries whole({"t_s", "a", "b"});
  sphfem::io::CsvLog log({"t_s", "a", "b"}, dir / "log.csv");
  CHECK_THROWS_AS(log.add_row({1.0}), std::invalid_argument);
  log.flush();  // a header alone: the file exists from the first flush
  CHECK(slurp(dir / "log.csv") == "t_s,a,b\n");
  for (int k = 0; k < 50; ++k) {
    whole.add_row(row(k));
    log.add_row(row(k));
    if (k % 7 == 3) log.flush();
    CHECK(log.rows() == static_cast<std::size_t>(k + 1));
  }
  log.flush();
  CHECK(log.pending_rows() == 0);
  whole.write(dir / "whole.csv");
  CHECK(slurp(dir / "log.csv") == slurp(dir / "whole.csv"));
  CHECK(entries(dir) == 2);  // no temporary left
  fs::remove_all(dir);
}

TEST_CASE("CsvLog refuses to append to a file another program changed, and keeps it") {
  const fs::path dir = fs::temp_directory_path() / "sphfem_csvlog_changed";
  fs::remove_all(dir);
  sphfem::io::CsvLog log({"t_s"}, dir / "t.csv");
  log.add_row({0.5});
  log.flush();
  { std::ofstream(dir / "t.csv", std::ios::app) << "junk\n"; }
  log.add_row({1.5});
  const std::string changed = "cannot write " + (dir / "t.csv").string() + ": it holds 13 bytes where 8 were written";
  CHECK_THROWS_WITH(log.flush(), doctest::Contains(changed.c_str()));
  CHECK(slurp(dir / "t.csv") == "t_s\n0.5\njunk\n");
  CHECK(log.pending_rows() == 1);  // the row is kept for a later flush
  fs::remove(dir / "t.csv");
  CHECK_THROWS_WITH(log.flush(), doctest::Contains("cannot be read back"));
  CHECK(entries(dir) == 0);
  fs::remove_all(dir);
}

TEST_CASE("CsvLog through a checkpoint: the resumed log drops the rows after it and ends as the uninterrupted one") {
  const fs::path dir = fs::temp_directory_path() / "sphfem_csvlog_resume";
  fs::remove_all(dir);
  const std::vector<std::string> cols{"t_s", "a", "b"};
  sphfem::io::CsvLog ref(cols, dir / "ref.csv");
  for (int k = 0; k < 40; ++k) {
    ref.add_row(row(k));
    if (k % 5 == 0) ref.flush();
  }
  ref.flush();

  sphfem::io::CsvLog run(cols, dir / "run.csv");
  for (int k = 0; k < 23; ++k) {
    run.add_row(row(k));
    if (k % 5 == 0) run.flush();
  }
  sphfem::io::CheckpointWriter w;
  w(run);  // rows 0..20 on disk, 21..22 pending
  for (int k = 23; k < 31; ++k) run.add_row(row(k));
  run.flush();  // the run went on past the checkpoint, then was lost

  sphfem::io::CsvLog resumed(cols, dir / "run.csv");
  sphfem::io::CheckpointReader r(w.bytes(), "mem");
  r(resumed);
  r.finish();
  CHECK(resumed.rows() == 23);
  CHECK(resumed.pending_rows() == 2);
  for (int k = 23; k < 40; ++k) {
    resumed.add_row(row(k));
    if (k % 5 == 0) resumed.flush();
  }
  resumed.flush();
  CHECK(slurp(dir / "run.csv") == slurp(dir / "ref.csv"));

  // A log of other columns does not take that checkpoint.
  sphfem::io::CsvLog other({"t_s", "x"}, dir / "other.csv");
  sphfem::io::CheckpointReader r2(w.bytes(), "mem");
  CHECK_THROWS_WITH(r2(other), doctest::Contains("checkpoint mem: a CSV log of other columns"));
  CHECK_FALSE(fs::exists(dir / "other.csv"));
  fs::remove_all(dir);
}
