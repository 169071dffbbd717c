#include <doctest/doctest.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/SparseCore>

#include <sphfem/io/checkpoint.hpp>
#include <sphfem/sph.hpp>

using namespace sphfem;
using S = Space2d;
using V = S::Vector;

namespace {

struct Part {
  double x = 0;
  std::vector<int> k;
  template <class Ar>
  void serialize(Ar& ar) {
    ar(x, k);
  }
};

std::string file_bytes(const std::filesystem::path& p) {
  std::ifstream is(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(is), std::istreambuf_iterator<char>()};
}
void put_bytes(const std::filesystem::path& p, const std::string& b) {
  std::ofstream(p, std::ios::binary | std::ios::trunc).write(b.data(), static_cast<std::streamsize>(b.size()));
}
std::string error_of(const std::filesystem::path& p, std::uint64_t hash) {
  try {
    (void)io::read_checkpoint(p, hash);
  } catch (const io::CheckpointError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST_CASE("A checkpoint archive reads back every value it wrote, bit for bit") {
  double d = 0.1;
  long long n = -7;
  bool b = true;
  std::string s = "tip.csv";
  std::vector<double> v{1.5, -0.0, 1e-300};
  std::vector<Part> parts{{1.0, {1, 2}}, {2.0, {}}};
  std::optional<Part> some = Part{3.0, {4}}, none;
  Eigen::Matrix<double, 2, Eigen::Dynamic> m = Eigen::Matrix<double, 2, Eigen::Dynamic>::Random(2, 5);
  Eigen::VectorXd empty;
  Eigen::SparseMatrix<double> sp(4, 4);
  sp.insert(0, 0) = 1, sp.insert(3, 1) = 2, sp.insert(2, 3) = 3;
  sp.makeCompressed();
  io::CheckpointWriter w;
  w(d, n, b, s, v, parts, some, none, m, empty, sp);

  double d2 = 0;
  long long n2 = 0;
  bool b2 = false;
  std::string s2;
  std::vector<double> v2;
  std::vector<Part> parts2;
  std::optional<Part> some2, none2 = Part{};
  Eigen::Matrix<double, 2, Eigen::Dynamic> m2;
  Eigen::VectorXd empty2 = Eigen::VectorXd::Ones(3);
  Eigen::SparseMatrix<double> sp2;
  io::CheckpointReader r(w.bytes(), "mem");
  r(d2, n2, b2, s2, v2, parts2, some2, none2, m2, empty2, sp2);
  r.finish();
  CHECK(d2 == d);
  CHECK(n2 == n);
  CHECK(b2);
  CHECK(s2 == s);
  CHECK(v2 == v);
  REQUIRE(parts2.size() == 2);
  CHECK(parts2[0].k == std::vector<int>{1, 2});
  CHECK(parts2[1].x == 2.0);
  REQUIRE(some2);
  CHECK(some2->k == std::vector<int>{4});
  CHECK(!none2);
  CHECK(m2 == m);
  CHECK(empty2.size() == 0);
  CHECK(Eigen::MatrixXd(sp2) == Eigen::MatrixXd(sp));
}

TEST_CASE("A checkpoint archive refuses a payload that ends early or is left unread") {
  std::vector<double> v(100, 1.0);
  io::CheckpointWriter w;
  w(v);
  std::vector<double> back;
  const std::string cut = w.bytes().substr(0, w.bytes().size() - 8);
  io::CheckpointReader r(cut, "cut.bin");
  CHECK_THROWS_WITH_AS(r(back), doctest::Contains("checkpoint cut.bin: it holds a size of 100"), io::CheckpointError);
  double x = 0;
  io::CheckpointReader r2(w.bytes(), "long.bin");
  r2(x);
  CHECK_THROWS_WITH_AS(r2.finish(), doctest::Contains("bytes are left unread"), io::CheckpointError);
}

TEST_CASE("A checkpoint file is refused when corrupted, of another scene or of another format version") {
  const auto dir = std::filesystem::temp_directory_path() / "sphfem_checkpoint_test";
  std::filesystem::remove_all(dir);
  const auto f = dir / "checkpoint.bin";
  io::write_checkpoint(f, 42, std::string(1000, 'x'));
  CHECK(io::read_checkpoint(f, 42) == std::string(1000, 'x'));
  CHECK(error_of(f, 43).find("written for another scene") != std::string::npos);
  const std::string good = file_bytes(f);

  std::string bad = good;
  bad[500] ^= 1;
  put_bytes(f, bad);
  CHECK(error_of(f, 42) == "checkpoint " + f.string() + ": its checksum does not match its contents (the file is corrupted)");
  bad = good;
  bad[8] = static_cast<char>(io::checkpoint_format_version + 7);
  put_bytes(f, bad);
  CHECK(error_of(f, 42).find(sphfem::detail::cat("format version ", io::checkpoint_format_version + 7,
                                                 ", but this program reads version ", io::checkpoint_format_version)) !=
        std::string::npos);
  put_bytes(f, good.substr(0, 600));
  CHECK(error_of(f, 42).find("truncated or corrupted") != std::string::npos);
  put_bytes(f, "not a checkpoint at all, but long enough for a header");
  CHECK(error_of(f, 42).find("not a sphfem checkpoint") != std::string::npos);
  CHECK(error_of(dir / "none.bin", 42).find("cannot be opened") != std::string::npos);
  std::filesystem::remove_all(dir);
}

TEST_CASE("A Verlet fluid read back from a checkpoint continues bit for bit") {
  using sph::CubicSpline, sph::Tait, sph::Monaghan, sph::XSPH, sph::NoDiffusion, sph::Verlet;
  using F = sph::Fluid<S, CubicSpline<S>, Tait, Monaghan, XSPH, NoDiffusion, Verlet<S>>;
  const double dx = 0.02, g = 9.81;
  const Tait eos{.rho0 = 1000, .c0 = sph::default_sound_speed(g, 0.4)};
  const sph::FluidParams<S> params{.h = 1.33 * dx, .dx = dx, .gravity = V(0, -g),
                                   .tank = {.box = Box<S>{V(0, 0), V(0.8, 0.6)}}, .reorder_every = 3};
  Verlet<S> verlet;  // private state: not an aggregate
  verlet.euler_every = 7;
  auto make = [&] {
    return F(sph::water_block(Box<S>{V(0, 0), V(0.2, 0.4)}, dx, eos, g), params, eos, Monaghan{}, XSPH{}, NoDiffusion{},
             CubicSpline<S>{}, verlet);
  };
  F a = make();
  for (int k = 0; k < 25; ++k) a.step_adaptive();
  io::CheckpointWriter w;
  w(a);
  for (int k = 0; k < 25; ++k) a.step_adaptive();

  F b = make();
  io::CheckpointReader r(w.bytes(), "mem");
  r(b);
  r.finish();
  for (int k = 0; k < 25; ++k) b.step_adaptive();
  CHECK(b.time() == a.time());
  CHECK(b.step_count() == a.step_count());
  CHECK(b.particles().x() == a.particles().x());
  CHECK(b.particles().v() == a.particles().v());
  CHECK(b.particles().rho() == a.particles().rho());
  CHECK(b.particles().id() == a.particles().id());
}
