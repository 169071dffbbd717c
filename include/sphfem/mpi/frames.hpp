#pragma once
/// \file
/// ParaView output of a fluid on MPI ranks: per frame, every rank writes its owned
/// particles as one piece `STEM_NNNNN_rRRRRR.vtu`, and once every piece is complete
/// rank 0 writes the parallel file `STEM_NNNNN.pvtu` that lists them and adds it to
/// the `.pvd` series. Each file is written atomically (sphfem/io), and the `.pvtu`
/// only after every rank reported its piece written, so a frame is complete or
/// absent from the series.

#include <bit>
#include <cmath>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Core>

#include <sphfem/core/error.hpp>
#include <sphfem/io/atomic_file.hpp>
#include <sphfem/io/vtk.hpp>
#include <sphfem/mpi/distributed_fluid.hpp>

namespace sphfem::mpi {

/// Writes frames of a `DistributedFluid` at a fixed rate of simulated time: the
/// pieces with the point fields `rho` (kg/m³), `p` (Pa), `v` (m/s), `id` and `rank`,
/// the `.pvtu` and the `.pvd` series (ParaView opens `DIR/STEM.pvd`). Collective.
class FrameWriter {
 public:
  /// `frames_per_second` is per simulated second (>= 0, finite; 0 writes nothing);
  /// `series` is the `.pvd` file (empty: `DIR/STEM.pvd`). Throws
  /// `std::invalid_argument` for a bad rate or an empty stem.
  FrameWriter(std::filesystem::path dir, std::string stem, double frames_per_second, std::filesystem::path series = {})
      : dir_(std::move(dir)),
        stem_(std::move(stem)),
        fps_(frames_per_second),
        series_(series.empty() ? dir_ / (stem_ + ".pvd") : std::move(series)) {
    require(std::isfinite(fps_) && fps_ >= 0, "mpi::FrameWriter", "frames_per_second", "be finite and >= 0", fps_);
    require(!stem_.empty(), "mpi::FrameWriter", "stem", "be non-empty", "\"\"");
  }

  /// Writes a frame when the fluid's time reached the next frame time (the first at
  /// t = 0); returns whether it wrote one.
  template <class D>
  bool maybe_write(const D& fluid) {
    if (fps_ == 0 || fluid.time() + 1e-12 < static_cast<double>(frames_) / fps_) return false;
    write(fluid);
    return true;
  }

  /// Writes a frame of the current state now (unless the rate is 0). Throws
  /// `std::runtime_error` on every rank when any rank's piece could not be written
  /// (the frame is then left out of the series).
  template <class D>
  void write(const D& fluid) {
    if (fps_ == 0) return;
    const std::string frame = number(frames_, 5);
    const std::string piece = stem_ + "_" + frame + "_r" + number(fluid.rank(), 6) + ".vtu";
    std::string failure;
    try {
      const auto own = fluid.owned_particles();
      const Eigen::MatrixXd x = own.x().template cast<double>();
      std::vector<io::Field> fields;
      fields.push_back(io::make_field("rho", own.rho().transpose()));
      fields.push_back(io::make_field("p", own.p().transpose()));
      fields.push_back(io::make_field("v", own.v()));
      fields.push_back(io::make_field("id", own.id().transpose()));
      fields.push_back(io::make_field("rank", Eigen::RowVectorXd::Constant(own.size(), fluid.rank())));
      io::write_vtu_points(dir_ / piece, x, fields);
    } catch (const std::exception& e) {
      failure = e.what();
    }
    int bad = failure.empty() ? 0 : 1;
    detail::check(MPI_Allreduce(MPI_IN_PLACE, &bad, 1, MPI_INT, MPI_MAX, fluid.communicator()), "MPI_Allreduce");
    if (bad) throw std::runtime_error(failure.empty() ? "sphfem::mpi::FrameWriter: another rank could not write its piece of frame " + frame : failure);
    if (fluid.rank() == 0) {
      const std::filesystem::path file = dir_ / (stem_ + "_" + frame + ".pvtu");
      const int dims = D::dim;
      io::write_atomically(file, [&](std::ostream& os) {
        os << "<?xml version=\"1.0\"?>\n"
           << "<VTKFile type=\"PUnstructuredGrid\" version=\"1.0\" byte_order=\""
           << (std::endian::native == std::endian::little ? "LittleEndian" : "BigEndian")
           << "\" header_type=\"UInt64\">\n  <PUnstructuredGrid GhostLevel=\"0\">\n    <PPointData>\n"
           << "      <PDataArray type=\"Float64\" Name=\"rho\" NumberOfComponents=\"1\"/>\n"
           << "      <PDataArray type=\"Float64\" Name=\"p\" NumberOfComponents=\"1\"/>\n"
           << "      <PDataArray type=\"Float64\" Name=\"v\" NumberOfComponents=\"" << (dims == 2 ? 3 : dims) << "\"/>\n"
           << "      <PDataArray type=\"Float64\" Name=\"id\" NumberOfComponents=\"1\"/>\n"
           << "      <PDataArray type=\"Float64\" Name=\"rank\" NumberOfComponents=\"1\"/>\n"
           << "    </PPointData>\n    <PPoints>\n"
           << "      <PDataArray type=\"Float64\" Name=\"Points\" NumberOfComponents=\"3\"/>\n    </PPoints>\n";
        for (int q = 0; q < fluid.ranks(); ++q)
          os << "    <Piece Source=\"" << io::detail::xml_escape(stem_ + "_" + frame + "_r" + number(q, 6) + ".vtu")
             << "\"/>\n";
        os << "  </PUnstructuredGrid>\n</VTKFile>\n";
      });
      series_.add(fluid.time(), file);
    }
    ++frames_;
  }

  /// Frames written so far.
  [[nodiscard]] long long frames() const { return frames_; }
  /// The `.pvd` file (written by rank 0).
  [[nodiscard]] const std::filesystem::path& pvd() const { return series_.file(); }
  /// Writes or reads (`Ar::loading`, sphfem/io/checkpoint.hpp) the frames so far: the
  /// count and rank 0's series (local: each rank archives its own copy).
  template <class Ar>
  void serialize(Ar& ar) {
    ar(series_, frames_);
  }

 private:
  static std::string number(long long k, std::size_t width) {
    std::string s = std::to_string(k);
    s.insert(0, s.size() < width ? width - s.size() : 0, '0');
    return s;
  }

  std::filesystem::path dir_;
  std::string stem_;
  double fps_;
  io::PvdSeries series_;
  long long frames_ = 0;
};

}  // namespace sphfem::mpi
