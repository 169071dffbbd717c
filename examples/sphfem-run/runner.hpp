#pragma once
/// \file
/// The scene runner, generic in a configuration `C` (configurations.hpp); one
/// generated translation unit instantiates `run<C>` for every configuration. Builds the fluid (and the plates'
/// structure and the coupling), marches to the end time with the probes, frames
/// and progress lines, and writes the CSV series (appended atomically at every
/// frame, at least every `RunOptions::flush_s` of wall time and every
/// `csv_flush_rows` samples, and at the end).
/// summary.json is written by main.cpp from the returned `RunResult`, at the end only.
/// Checkpoints (`RunOptions::checkpoint_every_s`, `checkpoint_at`, and a stop by
/// signal) hold the whole state at a step boundary: `march`'s `state` lists it once
/// for writing and for resuming.
/// How the fluid is held is a launch policy `L`: `Local` here (one process), or
/// `Distributed` (runner_mpi.hpp: the fluid on MPI ranks, the structure replicated).
/// `march` reaches the fluid through it where the two differ: the particles a probe
/// reads, the frames, the crossing detector, and the agreement of the ranks on a
/// failed write or a stop.

#include <algorithm>
#include <chrono>
#include <csignal>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <numbers>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include <sphfem/contact/contact_mechanics.hpp>
#include <sphfem/contact/coupled.hpp>
#include <sphfem/contact/crossing.hpp>
#include <sphfem/contact/stability.hpp>
#include <sphfem/core/box.hpp>
#include <sphfem/core/error.hpp>
#include <sphfem/core/parallel.hpp>
#include <sphfem/core/space.hpp>
#include <sphfem/fem/damping/no_damping.hpp>
#include <sphfem/fem/damping/rayleigh.hpp>
#include <sphfem/fem/integrators/central_difference.hpp>
#include <sphfem/fem/integrators/newmark.hpp>
#include <sphfem/fem/integrators/wilson_theta.hpp>
#include <sphfem/fem/modal.hpp>
#include <sphfem/fem/solver.hpp>
#include <sphfem/fem/structure.hpp>
#include <sphfem/io/checkpoint.hpp>
#include <sphfem/io/csv.hpp>
#include <sphfem/io/vtk.hpp>
#include <sphfem/scenes/build.hpp>
#include <sphfem/scenes/scene.hpp>
#include <sphfem/sph/diffusion.hpp>
#include <sphfem/sph/fluid.hpp>
#include <sphfem/sph/integrator.hpp>
#include <sphfem/sph/pressure_sensor.hpp>
#include <sphfem/sph/probes.hpp>
#include <sphfem/sph/viscosity.hpp>
#include <sphfem/sph/xsph.hpp>

#include "budget.hpp"
#include "configurations.hpp"

namespace sphfem_run {

namespace fs = std::filesystem;
namespace sph = sphfem::sph;
namespace fem = sphfem::fem;
namespace ct = sphfem::contact;
namespace sc = sphfem::scenes;
using sphfem::Index;
using S = sphfem::Space2d;
using V = S::Vector;

/// The library types of configuration `C` in space `Sp` (2-D, or 3-D with the
/// policies through `In3d`): the fluid (XSPH in every configuration) and the
/// structure's solver (the launch policy couples them).
template <class C, class Sp = S>
struct Types {
  template <class P>
  using At = std::conditional_t<Sp::dim == 3, typename In3d<P>::type, P>;
  using Kernel = At<typename C::Kernel>;
  using Element = At<typename C::Element>;
  static_assert(Sp::dim == 2 || !std::is_same_v<typename C::Element, PlateElements>,
                "sphfem-run: per-plate elements are 2-D only (compiled_3d must not list this configuration)");
  using Fluid = sph::Fluid<Sp, Kernel, typename C::Eos, typename C::Viscosity, sph::XSPH, typename C::Diffusion,
                           At<typename C::FluidIntegrator>>;
  using Solver = fem::Solver<Sp, Element, typename C::StructureIntegrator, typename C::Damping>;
};

namespace detail {

/// A number as it appears in a column name (`0.26`, `0.4`).
inline std::string short_number(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.6g", v);
  return b;
}

/// The scene's structural integrator as the configuration's policy type (one
/// overload per integrator: a new one fails to compile until it says what it reads).
inline fem::WilsonTheta structure_integrator(const sc::Scene& s, std::type_identity<fem::WilsonTheta>) {
  return {.theta = s.numerics.structure.theta};
}
inline fem::Newmark structure_integrator(const sc::Scene& s, std::type_identity<fem::Newmark>) {
  return {.beta = s.numerics.structure.beta, .gamma = s.numerics.structure.gamma};
}
inline fem::CentralDifference structure_integrator(const sc::Scene&, std::type_identity<fem::CentralDifference>) {
  return {};
}

/// The scene's density diffusion, viscosity, equation of state and fluid integrator
/// as the configuration's policy types (one overload each, as for the structure).
inline sph::NoDiffusion diffusion(const sc::Scene&, std::type_identity<sph::NoDiffusion>) { return {}; }
inline sph::DeltaSph diffusion(const sc::Scene& s, std::type_identity<sph::DeltaSph>) {
  return {.delta = s.numerics.delta};
}
inline sph::Monaghan viscosity(const sc::Scene& s, std::type_identity<sph::Monaghan>) {
  return {.alpha = s.numerics.alpha, .beta = s.numerics.beta};
}
inline sph::Morris viscosity(const sc::Scene& s, std::type_identity<sph::Morris>) { return {.nu = s.numerics.nu}; }
inline sph::Tait eos(const sc::Scene& s, double c0, std::type_identity<sph::Tait>) {
  return {.rho0 = s.numerics.eos.rho0, .c0 = c0, .gamma = s.numerics.eos.gamma};
}
inline sph::Linear eos(const sc::Scene& s, double c0, std::type_identity<sph::Linear>) {
  return {.rho0 = s.numerics.eos.rho0, .c0 = c0};
}
inline sph::LeapFrog fluid_integrator(const sc::Scene&, std::type_identity<sph::LeapFrog>) { return {}; }
inline sph::Verlet<S> fluid_integrator(const sc::Scene&, std::type_identity<sph::Verlet<S>>) { return {}; }
inline sph::Verlet<S3> fluid_integrator(const sc::Scene&, std::type_identity<sph::Verlet<S3>>) { return {}; }

/// Stand-in for "no structure" (a fluid-only scene).
struct NoStructure {};

/// The modal split of a coupled system's plate (`int` without one).
template <class Sys>
struct ModalFor {
  using type = fem::ModalEnergy<std::remove_cvref_t<decltype(std::declval<Sys&>().structure().structure())>>;
};
template <>
struct ModalFor<NoStructure> {
  using type = int;
};

/// Mean of the displacements of `nodes`, m.
template <class Solver>
auto mean_displacement(const Solver& p, const std::vector<Index>& nodes) {
  using Vec = std::remove_cvref_t<decltype(p.node_displacement(0))>;
  Vec u = Vec::Zero();
  for (Index n : nodes) u += p.node_displacement(n);
  return Vec(u / static_cast<double>(nodes.size()));
}

/// Stand-in for the crossing detector in 3-D, where it does not exist (its
/// boundary is a 2-D polygon): nothing to observe or to save.
struct NoCrossing {
  template <class Ar>
  void serialize(Ar&) {}
};

/// The crossing detector of space `Sp`: `ct::CrossingDetector` in 2-D, none in 3-D.
template <class Sp>
using CrossingFor = std::conditional_t<Sp::dim == 2, ct::CrossingDetector<sphfem::Space2d>, NoCrossing>;

/// The scene's point `(x, y)` of the section (3-D: at depth `d`) in space `Sp`.
template <class Sp>
typename Sp::Vector scene_point(double x, double y, double d) {
  if constexpr (Sp::dim == 3) return sc::point_3d<Sp>(x, y, d);
  else return typename Sp::Vector(x, y);
}

/// The fluid frames of one process: `DIR/LEAF_NNNNNN.vtu` with velocity, pressure,
/// density and id, listed in the `.pvd` series.
class LocalFrames {
 public:
  LocalFrames(fs::path dir, std::string leaf, fs::path pvd) : dir_(std::move(dir)), leaf_(std::move(leaf)), pvd_(std::move(pvd)) {}
  /// Writes frame `frame` of `fluid` and adds it to the series.
  template <class Fluid>
  void write(const Fluid& fluid, long long frame) {
    char name[64];
    std::snprintf(name, sizeof name, "_%06lld.vtu", frame);
    const auto& pa = fluid.particles();
    const fs::path file = dir_ / (leaf_ + name);
    sphfem::io::write_vtu_points(file, pa.x().template cast<double>(),
                                 {sphfem::io::make_field("velocity", pa.v()), sphfem::io::make_field("pressure", pa.p().transpose()),
                                  sphfem::io::make_field("density", pa.rho().transpose()),
                                  sphfem::io::make_field("id", pa.id().transpose())});
    pvd_.add(fluid.time(), file);
  }
  /// Writes or reads (`Ar::loading`) the series.
  template <class Ar>
  void serialize(Ar& ar) {
    ar(pvd_);
  }

 private:
  fs::path dir_;
  std::string leaf_;
  sphfem::io::PvdSeries pvd_;
};

}  // namespace detail

/// The launch policy of one process: the fluid is an `sph::Fluid`, every probe reads
/// all of it, and a failure is this process's own.
struct Local {
  static constexpr bool distributed = false;
  template <class Fluid>
  using Handle = Fluid;
  /// The coupled system of an `sph::Fluid` type and a structure's solver.
  template <class Fluid, class Solver>
  using Coupled = ct::CoupledSystem<Fluid, Solver>;
  using Frames = detail::LocalFrames;

  /// The fluid over `water`.
  template <class Fluid>
  static Fluid make(sph::Particles<typename Fluid::Space> water, const sph::FluidParams<typename Fluid::Space>& params,
                    const typename Fluid::Models& m, const RunOptions&) {
    return Fluid(std::move(water), params, m.eos, m.viscosity, m.xsph, m.diffusion, m.kernel, m.integrator);
  }
  /// Whether this process writes the files and prints (always).
  template <class Fluid>
  static bool root(const Fluid&) { return true; }
  /// Where the checkpoints go in `dir`.
  template <class Fluid>
  static fs::path checkpoint_file(const Fluid&, const fs::path& dir) { return checkpoint_path(dir, false, 0); }
  /// The `sph::Fluid`.
  template <class Fluid>
  static const Fluid& local(const Fluid& f) { return f; }
  /// Particles in the whole fluid.
  template <class Fluid>
  static long long count(const Fluid& f) { return f.particles().size(); }
  /// The particles a probe inside `boxes` reads: all of them.
  template <class Fluid>
  static const auto& near(const Fluid& f, std::span<const sphfem::Box<typename Fluid::Space>>) { return f.particles(); }
  /// Throws `failure` unless it is empty.
  template <class Fluid>
  static void agree(const Fluid&, const std::string& failure) {
    if (!failure.empty()) throw std::runtime_error(failure);
  }
  /// `value` (one process: nothing to agree on).
  template <class Fluid>
  static int most(const Fluid&, int value) { return value; }
  static Frames frames(const fs::path& dir, const std::string& leaf, const fs::path& pvd) { return Frames(dir, leaf, pvd); }
  /// `crossing.observe` on the whole fluid.
  template <class Detector, class Fluid, class Structure>
  static auto observe(Detector& crossing, const Fluid& fluid, const Structure& structure, double) {
    return crossing.observe(fluid, structure);
  }
  /// The figures of a distributed run (none here).
  template <class Fluid>
  static void finish(const Fluid&, RunResult&) {}
};

namespace detail {

/// The boxes a probe reads particles from, m: each pressure sensor's reach (and the
/// kernel support around its centre for the point value), the band above the floor
/// (the surge front) and each water gauge's column.
template <class Sp, class Sensors>
std::vector<sphfem::Box<Sp>> probe_boxes(const sc::Scene& s, const Sensors& sensors, double support, bool with_sensors) {
  using Vec = typename Sp::Vector;
  std::vector<sphfem::Box<Sp>> b;
  const double big = 1e300;
  if (with_sensors)
    for (std::size_t k = 0; k < sensors.size(); ++k) {
      const double r = std::max(static_cast<double>(sensors.sensor(k).reach()), support);
      b.push_back({sensors.sensor(k).centre() - Vec::Constant(r), sensors.sensor(k).centre() + Vec::Constant(r)});
    }
  if (s.probes.surge_front) {
    Vec hi = Vec::Constant(big);
    hi[Sp::dim - 1] = 2 * s.dx;
    b.push_back({Vec::Constant(-big), hi});
  }
  if constexpr (Sp::dim == 2)
    for (double x : s.probes.water_gauges) b.push_back({Vec(x - s.dx, -big), Vec(x + s.dx, big)});
  return b;
}

/// Marches fluid (and structure, when `sys` is a coupled system) to the end time,
/// with the fluid held as launch policy `L` says.
template <class L, class Fluid, class Sys>
void march(const sc::Scene& s, const RunOptions& o, Fluid& fluid, Sys* sys, std::vector<Index> tip, RunResult& r) {
  constexpr bool coupled = !std::is_same_v<Sys, NoStructure>;
  // The space of the run: the scene's 2-D section, or the 3-D box (z up).
  using Sp = typename std::remove_cvref_t<decltype(L::local(fluid))>::Space;
  using Vec = typename Sp::Vector;
  constexpr bool three = Sp::dim == 3;
  const double end = s.numerics.end_time;
  const double dx = s.dx;
  const long long n = L::count(fluid);
  const bool root = L::root(fluid);  // writes the files and prints
  r.particles = n;
  r.threads = sphfem::num_threads();

  // Series (kept in memory; each file on disk is complete or absent).
  std::vector<std::string> pcols{"t_s"};
  {
    std::vector<std::string> names;
    // Named by the probe's height (y in 2-D, z in 3-D), by every coordinate where two share one.
    const std::string up = three ? "z" : "y";
    for (const auto& q : s.probes.pressure) names.push_back("p_" + up + short_number(q[1]) + "m");
    for (std::size_t k = 0; k < names.size(); ++k) {
      const bool dup = std::count(names.begin(), names.end(), names[k]) > 1;
      const auto& q = s.probes.pressure[k];
      const std::string depth = three ? "_y" + short_number(s.probes.pressure_depth[k]) : "";
      pcols.push_back(dup ? "p_x" + short_number(q[0]) + depth + "_" + up + short_number(q[1]) + "m" : names[k]);
    }
  }
  std::vector<std::string> gcols{"t_s"};
  for (double x : s.probes.water_gauges) gcols.push_back("h_x" + short_number(x) + "m");
  std::vector<std::string> scols{"t_s"};
  for (std::size_t k = 0; k < s.solids.size(); ++k)
    for (const char* c : {"_fx_N", "_fy_N", "_moment_Nm"}) scols.push_back("solid" + std::to_string(k) + c);
  // The pressure probes read through sensors (scene probes.sensor); unless they are
  // bare points, pressure_point.csv keeps the instantaneous point value next to them.
  const sc::PressureSensor& sensor_spec = s.probes.sensor;
  const bool point_series = sensor_spec != sc::PressureSensor{};
  std::vector<Vec> sensor_centres;
  for (std::size_t k = 0; k < s.probes.pressure.size(); ++k)
    sensor_centres.push_back(scene_point<Sp>(s.probes.pressure[k][0], s.probes.pressure[k][1],
                                             three ? s.probes.pressure_depth[k] : 0.0));
  const auto& single = L::local(fluid);  // this process's sph::Fluid (all of it, or a rank's share)
  using Kernel = typename std::remove_cvref_t<decltype(single)>::KernelType;
  sph::SensorArray<Sp, Kernel> sensors(
      sc::tank<Sp>(s), sensor_centres,
      sph::SensorParams{.diameter = sensor_spec.diameter,
                        .face_points = sensor_spec.face_points,
                        .min_support = sensor_spec.min_support,
                        .tension = sensor_spec.tension == sc::Tension::clip ? sph::Tension::clip : sph::Tension::report},
      single.smoothing_length(), single.kernel());
  const double support = sph::support_radius(single.kernel(), single.smoothing_length());
  const std::vector<sphfem::Box<Sp>> sensor_boxes = probe_boxes<Sp>(s, sensors, support, true);
  const std::vector<sphfem::Box<Sp>> sample_boxes = probe_boxes<Sp>(s, sensors, support, !s.probes.pressure.empty());
  const std::vector<sphfem::Box<Sp>> no_boxes;
  const bool probing = !s.probes.pressure.empty() || s.probes.surge_front || !s.probes.water_gauges.empty();
  // Each series is a log appended to its file at every flush (every frame, every
  // o.flush_s of wall time, every csv_flush_rows samples): memory holds only the rows
  // since the last flush, and every append is atomic, so an interrupted run leaves
  // CSVs complete up to the last flush.
  using Log = sphfem::io::CsvLog;
  Log pressure_point(pcols, o.out / "pressure_point.csv"), pressure(pcols, o.out / "pressure.csv"),
      gauges(gcols, o.out / "gauges.csv"), front({"t_s", "front_m"}, o.out / "front.csv"),
      tip_csv(three ? std::vector<std::string>{"t_s", "ux_m", "uy_m", "uz_m"} : std::vector<std::string>{"t_s", "ux_m", "uy_m"},
              o.out / "tip.csv"),
      energy({"t_s", "kinetic_J", "strain_J", "dissipated_J", "algorithmic_J", "transferred_J", "load_work_J",
              "residual_J", "kinetic_above_1kHz_J"},
             o.out / "energy.csv"),
      contact(three ? std::vector<std::string>{"t_s", "contacts", "force_fluid_x_N", "force_fluid_y_N", "force_fluid_z_N",
                                               "max_penetration_over_dx"}
                    : std::vector<std::string>{"t_s", "contacts", "force_fluid_x_N", "force_fluid_y_N", "max_penetration_over_dx"},
              o.out / "contact.csv"),
      solid_csv(scols, o.out / "solids.csv");
  const bool want_tip = coupled && s.probes.plate_tip;
  auto flush = [&] {
    if (!s.probes.pressure.empty()) pressure.flush();
    if (!s.probes.pressure.empty() && point_series) pressure_point.flush();
    if (s.probes.surge_front) front.flush();
    if (!s.probes.water_gauges.empty()) gauges.flush();
    if (want_tip) tip_csv.flush();
    if (!s.solids.empty()) solid_csv.flush();
    if constexpr (coupled) {
      energy.flush();
      contact.flush();
    }
  };
  long long samples_since_flush = 0;

  // Frames.
  const fs::path fluid_dir = o.out / s.output.fluid_folder, structure_dir = o.out / s.output.structure_folder;
  typename L::Frames fluid_frames = L::frames(fluid_dir, s.output.fluid_folder.substr(s.output.fluid_folder.rfind('/') + 1),
                                              o.out / (s.output.fluid_folder + ".pvd"));
  sphfem::io::PvdSeries structure_pvd(o.out / (s.output.structure_folder + ".pvd"));
  long long frame_count = 0;
  // A write that only the root makes (a structure frame, a CSV flush) records its
  // failure here; the ranks agree on it at the step boundary (L::agree).
  std::string failure;
  auto root_only = [&](auto&& write) {
    if (!root || !failure.empty()) return;
    try {
      write();
    } catch (const std::runtime_error& e) {
      failure = e.what();
    }
  };
  auto write_frame = [&] {
    char name[64];
    std::snprintf(name, sizeof name, "_%06lld.vtu", frame_count);
    fluid_frames.write(fluid, frame_count);
    if constexpr (coupled) root_only([&] {
      const auto& p = sys->structure();
      const Index nn = p.num_nodes();
      constexpr int dim = Sp::dim, corners = 1 << dim;  // the element's nodes and its Gauss points (2^dim)
      Eigen::MatrixXd x(dim, nn), u(dim, nn);
      for (Index k = 0; k < nn; ++k) {
        x.col(k) = p.node_position(k).template cast<double>();
        u.col(k) = p.node_displacement(k).template cast<double>();
      }
      const auto& mesh = p.structure().mesh();
      std::vector<Index> conn;
      const int voigt = three ? 6 : 3;
      Eigen::MatrixXd stress(voigt, mesh.num_elements());
      for (Index e = 0; e < mesh.num_elements(); ++e) {
        for (Index k : mesh.element(e)) conn.push_back(k);
        Eigen::VectorXd sum = Eigen::VectorXd::Zero(voigt);
        for (int q = 0; q < corners; ++q) sum += p.structure().stress(p.displacement(), e, q).template cast<double>();
        stress.col(e) = sum / corners;
      }
      Eigen::MatrixXd vel = Eigen::Map<const Eigen::MatrixXd>(p.velocity().data(), dim, nn);
      const fs::path sf =
          structure_dir / (s.output.structure_folder.substr(s.output.structure_folder.rfind('/') + 1) + name);
      sphfem::io::write_vtu_mesh(sf, x, conn, corners, three ? sphfem::io::vtk_hexahedron : sphfem::io::vtk_quad,
                                 {sphfem::io::make_field("displacement", u), sphfem::io::make_field("velocity", vel)},
                                 {sphfem::io::make_field(three ? "stress_PK2_xx_yy_zz_yz_xz_xy" : "stress_PK2_xx_yy_xy", stress)});
      structure_pvd.add(fluid.time(), sf);
    });
    ++frame_count;
  };

  double last_sample_t = -1;
  // The plate's kinetic energy in modes above 1 kHz (its dry modes; the flow's own time
  // scales are milliseconds and longer): the energy a coupling feeds the highest modes.
  constexpr double high_mode_cut_hz = 1000.0;
  using Modal = typename ModalFor<Sys>::type;
  std::optional<Modal> modal;
  if constexpr (coupled) modal.emplace(sys->structure().structure(), high_mode_cut_hz);
  auto sample = [&] {
    const double t = fluid.time();
    last_sample_t = t;
    ++samples_since_flush;
    // The particles the probes read and the solids' loads (collective on ranks:
    // gathered to the root, summed over the ranks).
    const auto& near = L::near(fluid, probing ? std::span(sample_boxes) : std::span(no_boxes));
    std::vector<sph::SolidLoad<Sp>> loads;
    if constexpr (!three)
      if (!s.solids.empty()) loads = fluid.solid_loads();
    if (!root) return;
    if (probing) {
      // Probes bin their particles: none (dry probes on ranks) reads as nothing there.
      std::optional<sph::Probes<Sp, Kernel>> probes;
      if (near.size() > 0) probes.emplace(near, single.smoothing_length(), single.kernel());
      const double lowest = -std::numeric_limits<double>::infinity();
      if (!s.probes.pressure.empty()) {
        // A time-averaged sample is the mean over the interval that ends now.
        const auto readings = sensor_spec.time_average ? sensors.take_average(near) : sensors.read(near);
        std::vector<double> row{t}, point_row{t};
        for (std::size_t k = 0; k < readings.size(); ++k) {
          const auto& q = s.probes.pressure[k];
          const double pv = readings[k].pressure;
          row.push_back(pv);
          if (point_series) point_row.push_back(probes ? probes->pressure_at(sensor_centres[k]) : 0.0);
          if (!r.has_pressure || pv > r.peak_pressure_Pa) {
            r.has_pressure = true;
            r.peak_pressure_Pa = pv;
            r.peak_pressure_height_m = q[1];
            r.peak_pressure_x_m = q[0];
            r.peak_pressure_time_s = t;
          }
        }
        pressure.add_row(row);
        if (point_series) pressure_point.add_row(point_row);
      }
      if (s.probes.surge_front) front.add_row({t, probes ? probes->surge_front(0.0, 2 * dx) : lowest});
      if constexpr (!three)
        if (!s.probes.water_gauges.empty()) {
          std::vector<double> row{t};
          for (double x : s.probes.water_gauges) {
            const double h = probes ? probes->water_height_at(Vec(x, 0), dx) : lowest;
            row.push_back(std::isfinite(h) ? h : 0.0);
          }
          gauges.add_row(row);
        }
    }
    if constexpr (!three)
      if (!s.solids.empty()) {
        std::vector<double> row{t};
        for (const auto& load : loads) {
          row.push_back(load.force.x());
          row.push_back(load.force.y());
          row.push_back(load.moment);
        }
        solid_csv.add_row(row);
      }
    if constexpr (coupled) {
      const auto& p = sys->structure();
      if (want_tip) {
        const Vec u = mean_displacement(p, tip);
        std::vector<double> row{t};
        for (int k = 0; k < Sp::dim; ++k) row.push_back(u[k]);
        tip_csv.add_row(row);
      }
      const fem::Energy e = p.energy();
      const double transferred = sys->transferred_energy(), residual = e.residual();
      const double high = modal->split(p.velocity()).high;
      r.peak_high_mode_kinetic_J = std::max(r.peak_high_mode_kinetic_J, high);
      energy.add_row({t, e.kinetic, e.strain, e.dissipated, e.algorithmic, transferred,
                      e.external_work - transferred, residual, high});
      r.energy_balance_residual_J = std::max(r.energy_balance_residual_J, std::abs(residual));
      r.peak_plate_energy_J = std::max(r.peak_plate_energy_J, e.kinetic + e.strain - e.initial);
    }
  };

  const double rate = s.probes.rate_hz, fps = s.output.frames_per_second;
  long long k_sample = 0, k_frame = 0;
  const auto t0 = std::chrono::steady_clock::now();
  auto wall = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); };
  double last_progress = 0, last_flush = 0;
  bool flush_now = false;
  long long last_contacts = 0;
  r.dt_min_s = std::numeric_limits<double>::infinity();
  auto due = [&](double next) { return fluid.time() >= next - 1e-9 / rate; };
  // The energy of fluid + structure is checked every 10 steps (its sum over the
  // particles costs about a tenth of a step); tolerance 0 only records it.
  using Monitor = std::conditional_t<coupled, ct::CoupledMonitor<std::conditional_t<coupled, Sys, int>>, int>;
  std::optional<Monitor> monitor;
  if constexpr (coupled)
    monitor.emplace(*sys, ct::CoupledMonitorParams{.energy_tolerance = o.energy_tolerance > 0 ? o.energy_tolerance : 1e300,
                                                   .every = 10});
  // Penetration as crossing: each particle followed by id against the deformed
  // plate, step to step (the nearest-face depth cannot see a particle that went
  // right through).
  CrossingFor<Sp> crossing;
  if constexpr (coupled && !three) (void)L::observe(crossing, fluid, sys->structure(), dx);

  // The whole state at a step boundary, in one list for writing and for reading: the
  // fluid, the structure's solver, the coupling driver and its policy, the energy
  // monitor, the crossing detector, the sensors' time averages, every series, the
  // frame lists, the loop's counters and the result's accumulators. Everything else
  // (the modal split, the sensor geometry, the columns) is rebuilt from the scene.
  double wall_before = 0;  // wall seconds of the runs this one resumes
  auto state = [&](auto& ar) {
    ar(fluid);
    if constexpr (coupled) ar(sys->structure(), *sys, *monitor);
    ar(crossing, sensors, pressure_point, pressure, gauges, front, tip_csv, energy, contact, solid_csv, fluid_frames,
       structure_pvd);
    ar(frame_count, last_sample_t, k_sample, k_frame, last_contacts, r);
  };
  // One file per process (on ranks each holds the rank's share); a failure on any
  // rank stops every rank.
  const fs::path checkpoint_file = L::checkpoint_file(fluid, o.out);
  auto write_checkpoint = [&] {
    r.wall_time_s = wall_before + wall();
    ++r.checkpoints;
    std::string failed;
    try {
      sphfem::io::CheckpointWriter ar;
      state(ar);
      sphfem::io::write_checkpoint(checkpoint_file, o.scene_hash, ar.bytes());
    } catch (const std::exception& e) {
      failed = e.what();
    }
    L::agree(fluid, failed);
    if (root) {
      std::printf("  checkpoint at step %lld, t = %.6g s -> %s\n", fluid.step_count(), fluid.time(),
                  checkpoint_file.string().c_str());
      std::fflush(stdout);
    }
  };
  if (o.resume) {
    std::string failed;
    try {
      sphfem::io::CheckpointReader ar(*o.resume, o.resume_file);
      state(ar);
      ar.finish();
    } catch (const std::exception& e) {
      failed = sphfem::detail::cat("sphfem-run: ", e.what());
    }
    L::agree(fluid, failed);
    wall_before = r.wall_time_s;
    r.threads = sphfem::num_threads();
    r.resumed_at_s = fluid.time();
    if (root) {
      std::printf("  resumed from %s at step %lld, t = %.6g s\n", o.resume_file.string().c_str(), fluid.step_count(),
                  fluid.time());
      std::fflush(stdout);
    }
  }

  // The next --checkpoint-at time still ahead (a resumed run has passed the earlier ones).
  std::size_t next_at = 0;
  while (next_at < o.checkpoint_at.size() && fluid.time() >= o.checkpoint_at[next_at]) ++next_at;
  double last_checkpoint = 0;
  const long long first_step = fluid.step_count();
  try {
    for (;;) {
      const double t = fluid.time();
      if (due(static_cast<double>(k_sample) / rate)) {
        sample();
        while (due(static_cast<double>(k_sample) / rate)) ++k_sample;
      }
      if (fps > 0 && fluid.time() >= static_cast<double>(k_frame) / fps - 1e-9 / fps) {
        write_frame();
        while (fluid.time() >= static_cast<double>(k_frame) / fps - 1e-9 / fps) ++k_frame;
        flush_now = true;
      }
      if (flush_now || wall() - last_flush >= o.flush_s || samples_since_flush >= csv_flush_rows) {
        const auto f0 = std::chrono::steady_clock::now();
        root_only(flush);
        r.flushes += 1;
        r.flush_wall_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - f0).count();
        last_flush = wall();
        flush_now = false;
        samples_since_flush = 0;
      }
      L::agree(fluid, failure);
      const double left = end - t;
      double dt = s.numerics.dt ? *s.numerics.dt : static_cast<double>(fluid.stable_dt());
      // The summed step times drift from the end time by round-off (4e-10 s after
      // 10^6 steps of 2e-5 s); a step of that size would ask Newton for a
      // displacement below its tolerance. Such a remainder (< 1e-3 of a step) ends the run.
      if (left <= 1e-3 * dt) break;
      dt = std::min(dt, left);
      r.dt_min_s = std::min(r.dt_min_s, dt);
      r.dt_max_s = std::max(r.dt_max_s, dt);
      if (s.tank.moves()) {
        // The tank's frame: g − a at the end of the step, where the forces are evaluated.
        const Vec g = sc::frame_gravity<Sp>(s, t + dt);
        fluid.set_gravity(g);
        if constexpr (coupled) sys->set_structure_load(sys->structure().structure().body_force(g));
      }
      if constexpr (coupled) {
        const auto rec = monitor->step(*sys, dt);
        r.max_energy_excess = monitor->max_excess();
        r.max_structure_excess = monitor->max_structure_excess();
        const double ff = rec.force_on_fluid.norm();
        const double res = (rec.force_on_fluid + rec.force_on_structure).norm();
        r.max_action_reaction_N = std::max(r.max_action_reaction_N, res);
        r.max_action_reaction_rel = std::max(r.max_action_reaction_rel, res / std::max(ff, 1.0));
        r.peak_contact_force_N = std::max(r.peak_contact_force_N, ff);
        if (rec.max_penetration > r.max_penetration_m) {
          r.max_penetration_m = rec.max_penetration;
          r.max_penetration_time_s = rec.time;
        }
        r.max_particles_inside = std::max<long long>(r.max_particles_inside, rec.particles_inside);
        if constexpr (!three) {
          const auto seen = L::observe(crossing, fluid, sys->structure(), dx);
          r.crossings = crossing.total_crossings();
          r.inside_by_id = crossing.total_inside();
          if (!seen.crossings.empty() && r.first_crossing_time_s < 0) {
            r.first_crossing_time_s = rec.time;
            r.first_crossing_id = seen.crossings.front().id;
          }
        }
        r.max_contacts = std::max<long long>(r.max_contacts, rec.contacts);
        last_contacts = rec.contacts;
        if (!rec.converged) ++r.unconverged_steps;
        r.newton_stalled_steps = sys->structure().stalled_steps();
        if (want_tip) {
          const Vec u = mean_displacement(sys->structure(), tip);
          if (u.norm() > r.peak_tip_displacement_m) {
            r.peak_tip_displacement_m = u.norm();
            r.peak_tip_time_s = rec.time;
            r.peak_tip_ux_m = u[0];
            r.peak_tip_uy_m = u[1];
            if constexpr (three) r.peak_tip_uz_m = u[2];
          }
        }
        if (root && due(static_cast<double>(k_sample) / rate)) {
          std::vector<double> row{rec.time, static_cast<double>(rec.contacts)};
          for (int k = 0; k < Sp::dim; ++k) row.push_back(rec.force_on_fluid[k]);
          row.push_back(rec.max_penetration / dx);
          contact.add_row(row);
        }
      } else {
        fluid.step(dt);
      }
      if (sensor_spec.time_average && !s.probes.pressure.empty()) {
        const auto& near = L::near(fluid, std::span(sensor_boxes));
        if (root) sensors.accumulate(near, dt);
      }
      // A step boundary: the state here is what a checkpoint holds (the next
      // iteration's sample and frame belong to the resumed run). On ranks one
      // agreement stops every rank after the same step and has every rank write its
      // checkpoint: the largest signal any rank got (times 2), plus 1 when any
      // rank's clock says a checkpoint is due.
      const int signal = o.stop_request ? static_cast<int>(*o.stop_request) : 0;
      const bool checkpoint_due = o.checkpoint_every_s > 0 && wall() - last_checkpoint >= o.checkpoint_every_s;
      const int agreed = L::most(fluid, signal * 2 + (checkpoint_due ? 1 : 0));
      const bool stop = agreed >= 2;
      bool checkpoint = agreed != 0;
      for (; next_at < o.checkpoint_at.size() && fluid.time() >= o.checkpoint_at[next_at]; ++next_at) checkpoint = true;
      if (checkpoint) {
        write_checkpoint();
        last_checkpoint = wall();
      }
      if (stop) {
        r.stopped_by_signal = agreed / 2;
        break;
      }
      if (root && wall() - last_progress >= o.progress_s) {
        last_progress = wall();
        const double ps = static_cast<double>(n) * static_cast<double>(fluid.step_count() - first_step) / last_progress;
        std::printf("  step %lld, t = %.4f s of %.4g, wall %.1f s, %.3g particle-steps/s", fluid.step_count(),
                    fluid.time(), end, last_progress, ps);
        if constexpr (coupled) {
          std::printf(", contacts %lld", last_contacts);
          if (want_tip) {
            const Vec u = mean_displacement(sys->structure(), tip);
            if constexpr (three)
              std::printf(", tip (%.3g, %.3g, %.3g) mm", 1e3 * u[0], 1e3 * u[1], 1e3 * u[2]);
            else
              std::printf(", tip (%.3g, %.3g) mm", 1e3 * u.x(), 1e3 * u.y());
          }
        }
        std::printf("\n");
        std::fflush(stdout);
      }
    }
    // A stopped run's last step is sampled and framed too: its outputs end where it ended.
    if (last_sample_t < fluid.time()) sample();  // the end time, unless the loop just sampled it
    if (fps > 0) write_frame();
    L::agree(fluid, failure);
    r.completed = r.stopped_by_signal == 0;
    if (!r.completed)
      r.error = sphfem::detail::cat("sphfem-run: stopped by signal ", r.stopped_by_signal, " (",
                                    r.stopped_by_signal == SIGINT ? "SIGINT" : r.stopped_by_signal == SIGTERM ? "SIGTERM" : "other",
                                    ") after step ", fluid.step_count(), " at t = ", fluid.time(), " s");
  } catch (const std::runtime_error& e) {
    r.completed = false;
    r.error = e.what();
  }
  if constexpr (coupled) {
    r.max_energy_excess = monitor->max_excess();
    r.max_structure_excess = monitor->max_structure_excess();
    r.energy_scale_J = monitor->energy_scale();
  }
  r.wall_time_s = wall_before + wall();
  r.steps = fluid.step_count();
  r.simulated_time_s = fluid.time();
  r.particle_steps_per_second =
      wall() > 0 ? static_cast<double>(n) * static_cast<double>(r.steps - first_step) / wall() : 0;
  if (!std::isfinite(r.dt_min_s)) r.dt_min_s = 0;
  r.max_penetration_over_dx = r.max_penetration_m / dx;
  if constexpr (!three) r.solid_crossings = fluid.solid_crossings();
  L::finish(fluid, r);
  if constexpr (coupled) {
    const fem::Energy e = sys->structure().energy();
    r.final_kinetic_J = e.kinetic;
    r.final_strain_J = e.strain;
    r.final_dissipated_J = e.dissipated;
    r.final_algorithmic_J = e.algorithmic;
    r.energy_transferred_J = sys->transferred_energy();
    r.load_work_J = e.external_work - r.energy_transferred_J;
    r.energy_balance_residual_J = std::max(r.energy_balance_residual_J, std::abs(e.residual()));
    r.peak_plate_energy_J = std::max(r.peak_plate_energy_J, e.kinetic + e.strain - e.initial);
  }

  // The last flush of the series; when it fails (disk full) the files keep their
  // previous, complete contents and the run reports the write that failed.
  if (!root) return;
  try {
    flush();
  } catch (const std::runtime_error& e) {
    if (r.error.empty()) r.error = e.what();
    r.completed = false;
  }
}

}  // namespace detail

/// Runs scene `s` in configuration `C` with the fluid held as launch policy `L`
/// (`Local`, or `Distributed` of runner_mpi.hpp), in space `Sp` (the scene's dimension).
template <class C, class L, class Sp = S>
RunResult run_with(const sc::Scene& s, const RunOptions& o) {
  using T = Types<C, Sp>;
  using FluidT = typename T::Fluid;
  RunResult r;
  r.configuration = C::name;
  const double c0 = sc::sound_speed(s);
  r.sound_speed_m_s = c0;
  r.h_m = s.numerics.h_over_dx * s.dx;
  const typename C::Eos eos = detail::eos(s, c0, std::type_identity<typename C::Eos>{});
  auto water = sc::water<Sp>(s, eos);
  if (o.perturb_over_dx > 0) {
    // Each particle moved by perturb_over_dx·dx in a direction fixed by its id (the
    // golden-angle sequence) in the section's plane, so the perturbed start is the
    // same on every run.
    const double eps = o.perturb_over_dx * s.dx;
    for (Index i = 0; i < water.size(); ++i) {
      const double a = 2.399963229728653 * static_cast<double>(water.id()[i]);
      water.x()(0, i) += eps * std::cos(a);
      water.x()(Sp::dim - 1, i) += eps * std::sin(a);
    }
  }
  const typename FluidT::Models models{.kernel = typename T::Kernel{},
                                       .eos = eos,
                                       .viscosity = detail::viscosity(s, std::type_identity<typename C::Viscosity>{}),
                                       .xsph = sph::XSPH{.eps = s.numerics.xsph_eps},
                                       .diffusion = detail::diffusion(s, std::type_identity<typename C::Diffusion>{}),
                                       .integrator = detail::fluid_integrator(s, std::type_identity<typename C::FluidIntegrator>{})};
  typename L::template Handle<FluidT> fluid = L::template make<FluidT>(std::move(water), sc::fluid_params<Sp>(s), models, o);
  if (s.plates.empty()) {
    if (L::root(fluid)) fs::create_directories(o.out);
    detail::NoStructure* none = nullptr;
    detail::march<L>(s, o, fluid, none, {}, r);
    return r;
  }

  sc::PlateMesh<Sp> pm = sc::plate_mesh<Sp>(s);
  std::vector<Index> tip = sc::tip_nodes(s.plates.front(), pm.plates.front());
  fem::Structure<Sp, typename T::Element> st = std::move(pm).template structure<typename T::Element>();
  if (s.tank.structure_walls) st.set_walls(sc::structure_walls<Sp>(s));
  r.elements = st.mesh().num_elements();
  r.nodes = st.mesh().num_nodes();
  const Eigen::VectorXd omega = st.natural_frequencies(std::min<Index>(6, st.num_free())).template cast<double>();
  for (Index k = 0; k < omega.size(); ++k) r.natural_frequencies_hz.push_back(omega[k] / (2 * std::numbers::pi));
  typename C::Damping damping{};
  if constexpr (C::Damping::active) {
    const std::vector<fem::RayleighCoefficients> rc = sc::plate_rayleigh(s, st);
    damping = sc::rayleigh_policy(rc);
    r.alpha0 = rc.front().alpha0;
    r.alpha1 = rc.front().alpha1;
    for (const fem::RayleighCoefficients& c : rc) r.plate_alpha0.push_back(c.alpha0), r.plate_alpha1.push_back(c.alpha1);
  }
  using SI = typename C::StructureIntegrator;
  if constexpr (SI::explicit_scheme) {
    const double h = (s.numerics.dt ? *s.numerics.dt : 0.0) / s.numerics.structure.substeps;
    const double limit = 2.0 / static_cast<double>(st.max_frequency());
    if (h > limit)
      std::printf("sphfem-run: warning: structure step %.3g s exceeds the central-difference limit 2/omega_max = %.3g s "
                  "(raise numerics.structure.substeps to %d)\n",
                  h, limit, static_cast<int>(std::ceil(*s.numerics.dt / limit)));
  }
  typename T::Solver plate(std::move(st), detail::structure_integrator(s, std::type_identity<SI>{}), damping);
  r.structure_walls = plate.structure().walls().has_value();
  const ct::ContactParams cp{.contact_radius = s.coupling.radius_over_dx,
                             .max_solver_iterations = s.coupling.max_iterations,
                             .kick = s.coupling.kick == sc::ContactKickType::before_drift
                                         ? ct::ContactKick::before_drift
                                         : ct::ContactKick::held_over_step};
  typename L::template Coupled<FluidT, typename T::Solver> sys(
      fluid, plate, ct::ContactMechanics<Sp>(cp), ct::CoupledParams{.structure_substeps = s.numerics.structure.substeps});
  sys.set_structure_load(plate.structure().body_force(sc::frame_gravity<Sp>(s, 0.0)));
  // The contact solve's storage for the plate's whole boundary, set now, so that a
  // long run's memory does not grow with the contact set (budget.hpp counts it).
  (void)sys.coupling().reserve(sys.structure());
  if (L::root(fluid)) fs::create_directories(o.out);
  detail::march<L>(s, o, fluid, &sys, std::move(tip), r);
  return r;
}

template <class C>
RunResult run(const sc::Scene& s, const RunOptions& o) {
  return run_with<C, Local>(s, o);
}

template <class C>
RunResult run_3d(const sc::Scene& s, const RunOptions& o) {
  return run_with<C, Local, S3>(s, o);
}

}  // namespace sphfem_run
