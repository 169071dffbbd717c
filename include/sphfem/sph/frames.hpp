#pragma once
/// \file
/// ParaView output of a fluid: one `.vtu` of particles per frame and a `.pvd` series
/// (through sphfem::io, so every file is complete or absent).

#include <cmath>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include <sphfem/core/error.hpp>
#include <sphfem/io/vtk.hpp>

namespace sphfem::sph {

/// Writes the particles of `fluid` (any `sph::Fluid`) to `file` (.vtu) with the point
/// fields `rho` (kg/m³), `p` (Pa), `v` (m/s) and `id`. Throws `std::runtime_error`
/// when the file cannot be written.
template <class F>
void write_particles_vtu(const std::filesystem::path& file, const F& fluid) {
  const auto& pa = fluid.particles();
  const Eigen::MatrixXd x = pa.x().template cast<double>();
  std::vector<io::Field> fields;
  fields.push_back(io::make_field("rho", pa.rho().transpose()));
  fields.push_back(io::make_field("p", pa.p().transpose()));
  fields.push_back(io::make_field("v", pa.v()));
  fields.push_back(io::make_field("id", pa.id().transpose()));
  io::write_vtu_points(file, x, fields);
}

/// Writes frames `DIR/STEM_NNNNN.vtu` at a fixed rate of simulated time and keeps
/// `DIR/STEM.pvd` up to date (ParaView opens the `.pvd`).
class FrameWriter {
 public:
  /// `frames_per_second` is per simulated second (>= 0, finite; 0 writes nothing).
  /// Throws `std::invalid_argument` for a bad rate or an empty stem.
  FrameWriter(std::filesystem::path dir, std::string stem, double frames_per_second)
      : dir_(std::move(dir)), stem_(std::move(stem)), fps_(frames_per_second), series_(dir_ / (stem_ + ".pvd")) {
    require(std::isfinite(fps_) && fps_ >= 0, "sph::FrameWriter", "frames_per_second", "be finite and >= 0", fps_);
    require(!stem_.empty(), "sph::FrameWriter", "stem", "be non-empty", "\"\"");
  }

  /// Writes a frame when `fluid.time()` reached the next frame time (the first at
  /// t = 0); returns whether it wrote one.
  template <class F>
  bool maybe_write(const F& fluid) {
    if (fps_ == 0 || fluid.time() + 1e-12 < static_cast<double>(frames_) / fps_) return false;
    write(fluid);
    return true;
  }

  /// Writes a frame of the current state now (unless the rate is 0).
  template <class F>
  void write(const F& fluid) {
    if (fps_ == 0) return;
    std::string num = std::to_string(frames_);
    num.insert(0, num.size() < 5 ? 5 - num.size() : 0, '0');
    const std::filesystem::path file = dir_ / (stem_ + "_" + num + ".vtu");
    write_particles_vtu(file, fluid);
    series_.add(fluid.time(), file);
    ++frames_;
  }

  /// Frames written so far.
  [[nodiscard]] long long frames() const { return frames_; }
  /// The `.pvd` file.
  [[nodiscard]] const std::filesystem::path& pvd() const { return series_.file(); }

 private:
  std::filesystem::path dir_;
  std::string stem_;
  double fps_;
  io::PvdSeries series_;
  long long frames_ = 0;
};

}  // namespace sphfem::sph
