// Example 09: the paper's coupled problem (example 04) on MPI ranks (sphfem::mpi,
// built where MPI is found). Run it under mpirun: `mpirun -np 2 09_mpi_dam_break_on_plate`.
// The fluid is split into slabs (example 08); the rubber plate is small, so every rank
// holds the same copy and solves it the same way, and each step the particles near
// the plate are gathered from every rank for the contact solve. Rank 0 writes
// tip.csv, pressure.csv and energy.csv once, complete or absent; `--reference` also
// runs the single-process system on rank 0, from the same start and from a start
// changed by 1e-15, and writes their CSVs beside them (reference_*.csv,
// perturbed_*.csv), which tests/mpi/compare_coupled.py compares.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include <sphfem/contact.hpp>
#include <sphfem/fem.hpp>
#include <sphfem/io/atomic_file.hpp>
#include <sphfem/io/csv.hpp>
#include <sphfem/mpi/distributed_coupled.hpp>
#include <sphfem/scenes/paper.hpp>
#include <sphfem/sph.hpp>
#include <sphfem/sph/pressure_sensor.hpp>
#include <sphfem/sph/stability.hpp>

#include "../common/cli.hpp"
#include "../common/mpi_main.hpp"

namespace fs = std::filesystem;
using namespace sphfem;
using S = Space2d;  // per metre of depth
using V = S::Vector;
using FluidT = sph::Fluid<S>;
using Plate = fem::Solver<S, fem::Q4Eas<S>, fem::WilsonTheta, fem::RayleighModal>;
using Sensors = sph::SensorArray<S, FluidT::KernelType>;

namespace {

struct Options {
  fs::path out = "out/09_mpi_dam_break_on_plate";
  bool quick = false, reference = false;
  double dx = 0.002, end_time = 1.0;
  int threads = 0;  // per rank; 0: OpenMP's default
};

// The scene of example 04: the column, the tank, the plate (scenes/paper.hpp).
struct Scene {
  double g = 9.81, H = 0.4;
  sph::Tait eos;
  sph::FluidParams<S> params;
  FluidT::Models models{};
  explicit Scene(double dx)
      : eos{.rho0 = 1000, .c0 = sph::default_sound_speed(g, H), .gamma = 7},
        params{.h = 1.33 * dx, .dx = dx, .gravity = V(0, -g), .tank = {.box = Box<S>{V(0, 0), V(0.8, 0.6)}}} {
    models.eos = eos;
    models.viscosity = sph::Monaghan{.alpha = 1.0, .beta = 0.2};
    models.xsph = sph::XSPH{.eps = 0.05};
  }
  double perturb = 0;  // relative change of every initial position (the sensitivity run)
  [[nodiscard]] sph::Particles<S> column() const {
    sph::Particles<S> p = sph::water_block(Box<S>{V(0, 0), V(0.2, H)}, params.dx, eos, g);
    if (perturb != 0) p.x() *= 1 + perturb;
    return p;
  }
  [[nodiscard]] static Plate plate() {
    const scenes::Plate spec = scenes::paper_plate();
    const fem::Rectangle<S> r = scenes::plate_rectangle<S>(spec);
    fem::Constraints<S> clamp;
    clamp.clamp(r.edge_nodes(fem::Edge::bottom));
    fem::Structure<S, fem::Q4Eas<S>> rubber(fem::make_rectangle(r), scenes::plate_material<S>(spec), clamp);
    return Plate(std::move(rubber), fem::WilsonTheta{.theta = 1.42}, scenes::plate_damping(spec));
  }
  // Point probes where the water is before the peak deflection: the left wall, the
  // floor up to the plate, and the downstream wall of the paper's scene files.
  [[nodiscard]] Sensors sensors() const {
    const std::vector<V> at{V(0, 0.02), V(0, 0.1), V(0, 0.2), V(0.1, 0), V(0.2, 0), V(0.3, 0), V(0.38, 0),
                            V(0.8, 0.02), V(0.8, 0.1)};
    return Sensors(params.tank, at, sph::SensorParams{}, params.h);
  }
};

// The box around every sensor's reach, m: the particles a reading can see.
Box<S> sensor_box(const Sensors& s) {
  Box<S> b{V::Constant(1e300), V::Constant(-1e300)};
  for (std::size_t k = 0; k < s.size(); ++k) {
    b.lo = b.lo.cwiseMin(s.sensor(k).centre() - V::Constant(s.sensor(k).reach()));
    b.hi = b.hi.cwiseMax(s.sensor(k).centre() + V::Constant(s.sensor(k).reach()));
  }
  return b;
}

// The three outputs at 1 kHz: the plate tip, the wall pressures, the energies.
struct Outputs {
  io::CsvSeries tip{{"t_s", "ux_m", "uy_m"}};
  io::CsvSeries pressure;
  io::CsvSeries energy{{"t_s", "fluid_kinetic_J", "plate_kinetic_J", "plate_strain_J", "rayleigh_J", "algorithmic_J",
                        "transferred_J"}};
  double peak_tip = 0, peak_tip_t = 0;
  double wall_s = 0;  // the steps' wall time, s
  static std::vector<std::string> pressure_columns(std::size_t n) {
    std::vector<std::string> c{"t_s"};
    for (std::size_t k = 0; k < n; ++k) c.push_back("p" + std::to_string(k + 1) + "_Pa");
    return c;
  }
  explicit Outputs(std::size_t sensors) : pressure(pressure_columns(sensors)) {}
  void add(double t, const V& u, const std::vector<Sensors::Reading>& p, double fluid_kinetic, const fem::Energy& e,
           double transferred) {
    if (u.norm() > peak_tip) peak_tip = u.norm(), peak_tip_t = t;
    tip.add_row({t, u.x(), u.y()});
    std::vector<double> row{t};
    for (const auto& r : p) row.push_back(r.pressure);
    pressure.add_row(row);
    energy.add_row({t, fluid_kinetic, e.kinetic, e.strain, e.dissipated, e.algorithmic, transferred});
  }
  void write(const fs::path& dir, const std::string& prefix) const {
    tip.write(dir / (prefix + "tip.csv"));
    pressure.write(dir / (prefix + "pressure.csv"));
    energy.write(dir / (prefix + "energy.csv"));
  }
};

// The fluid a few steps after the first contact: `contact_state.csv`.
constexpr long long state_after_contact = 50;

// Every particle's id, x and v with 17 significant digits (all of a double), by id.
void write_state(const fs::path& path, const sph::Particles<S>& p, long long step, double t) {
  std::vector<Index> order(static_cast<std::size_t>(p.size()));
  for (Index i = 0; i < p.size(); ++i) order[static_cast<std::size_t>(i)] = i;
  std::sort(order.begin(), order.end(), [&](Index a, Index b) { return p.id()[a] < p.id()[b]; });
  io::write_atomically(path, [&](std::ostream& f) {
    f << std::setprecision(17) << "# step " << step << ", t = " << t << " s\nid,x_m,y_m,vx_m_s,vy_m_s\n";
    for (const Index i : order)
      f << p.id()[i] << ',' << p.x()(0, i) << ',' << p.x()(1, i) << ',' << p.v()(0, i) << ',' << p.v()(1, i) << '\n';
  });
}

// Steps of the paper's Δt to `end_time`; `sample()` every millisecond of simulated time.
template <class Step, class Sample>
long long run_steps(double end_time, Step&& step, Sample&& sample) {
  const double dt = scenes::paper_dt;
  const long long steps = std::llround(end_time / dt), every = std::max(1LL, std::llround(1e-3 / dt));
  for (long long k = 1; k <= steps; ++k) {
    step(dt);
    if (k % every == 0) sample();
  }
  return steps;
}

// The single-process system from the scene's start, on this rank only; its state after
// the first contact goes to `state` (empty: not written).
Outputs run_single(const Options& o, const Scene& scene, const fs::path& state) {
  const FluidT::Models& m = scene.models;
  FluidT fluid(scene.column(), scene.params, m.eos, m.viscosity, m.xsph, m.diffusion, m.kernel, m.integrator);
  Plate plate = Scene::plate();
  const Index tip = plate.nearest_node(V(0.4, 0.1));
  contact::CoupledSystem<FluidT, Plate> sys(fluid, plate, contact::ContactMechanics<S>{});
  sys.set_structure_load(plate.structure().body_force(V(0, -scene.g)));
  Sensors sensors = scene.sensors();
  Outputs out(sensors.size());
  long long first_contact = -1;
  const auto t0 = std::chrono::steady_clock::now();
  run_steps(o.end_time,
            [&](double dt) {
              const auto rec = sys.step(dt);
              if (first_contact < 0 && rec.contacts > 0) first_contact = rec.step;
              if (!state.empty() && first_contact >= 0 && rec.step == first_contact + state_after_contact)
                write_state(state, fluid.particles(), rec.step, rec.time);
            },
            [&] {
              out.add(fluid.time(), plate.node_displacement(tip), sensors.read(fluid.particles()),
                      sph::fluid_energy(fluid).kinetic, plate.energy(), sys.transferred_energy());
            });
  out.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

int run(const Options& o, int rank, int ranks) {
  const Scene scene(o.dx);
  // Rank 0 builds the column; the constructor hands every particle to its owner.
  mpi::DistributedFluid<FluidT> fluid(MPI_COMM_WORLD, rank == 0 ? scene.column() : sph::Particles<S>(0), scene.params,
                                      scene.models);
  Plate plate = Scene::plate();  // every rank builds the same plate
  const Index tip = plate.nearest_node(V(0.4, 0.1));
  mpi::DistributedCoupledSystem<FluidT, Plate> sys(fluid, plate, contact::ContactMechanics<S>{});
  sys.set_structure_load(plate.structure().body_force(V(0, -scene.g)));
  Sensors sensors = scene.sensors();
  const Box<S> near_sensors = sensor_box(sensors);
  Outputs out(sensors.size());
  const long long n = fluid.count();
  if (rank == 0)
    std::cout << "09_mpi_dam_break_on_plate: " << n << " particles, dx = " << o.dx << " m, " << ranks << " rank(s) x "
              << num_threads() << " thread(s), to t = " << o.end_time << " s\n";
  long long max_near = 0, contacts = 0, first_contact = -1;
  MPI_Barrier(MPI_COMM_WORLD);
  const auto t0 = std::chrono::steady_clock::now();
  const long long steps = run_steps(
      o.end_time,
      [&](double dt) {
        const auto rec = sys.step(dt);
        max_near = std::max<long long>(max_near, sys.neighbourhood_size());
        contacts = std::max<long long>(contacts, rec.contacts);
        if (first_contact < 0 && rec.contacts > 0) first_contact = rec.step;
        // The whole fluid a few steps into the impact, every digit: what a contact
        // impulse written to the wrong particles would change first.
        if (first_contact >= 0 && rec.step == first_contact + state_after_contact) {
          const sph::Particles<S> all = fluid.gather(0);
          if (rank == 0) {
            fs::create_directories(o.out);
            write_state(o.out / "contact_state.csv", all, rec.step, rec.time);
          }
        }
        if (rec.particles_inside > 0)
          throw std::runtime_error("09_mpi_dam_break_on_plate: " + std::to_string(rec.particles_inside) +
                                   " particle(s) inside the plate at t = " + std::to_string(rec.time) + " s");
      },
      [&] {
        // Each sample gathers the particles near the sensors on rank 0 and reads them there.
        const sph::Particles<S> near = fluid.gather_in(near_sensors, 0);
        const double kinetic = fluid.kinetic_energy();
        if (rank == 0)
          out.add(fluid.time(), plate.node_displacement(tip), sensors.read(near), kinetic, plate.energy(),
                  sys.transferred_energy());
      });
  MPI_Barrier(MPI_COMM_WORLD);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const mpi::ExchangeStats& st = fluid.stats();
  const double bytes = fluid.sum(static_cast<double>(st.bytes_sent));
  const double comp_max = fluid.max(st.compute_s), comp_sum = fluid.sum(st.compute_s);
  const double imbalance = comp_sum > 0 ? comp_max / (comp_sum / ranks) - 1 : 0;
  if (rank != 0) return 0;
  fs::create_directories(o.out);
  out.write(o.out, "");
  std::printf("09_mpi_dam_break_on_plate: %lld steps, wall %.2f s (%.3g ms per step)\n", steps, wall, 1e3 * wall / steps);
  std::printf("  peak tip displacement %.3f mm at t = %.4f s; energy transferred to the plate %.4f J/m\n",
              1e3 * out.peak_tip, out.peak_tip_t, sys.transferred_energy());
  std::printf("  halo bytes per step %.3g in all; compute imbalance %.1f %%; up to %lld particles gathered near the "
              "plate, %lld in contact\n",
              bytes / static_cast<double>(steps), 100.0 * imbalance, max_near, contacts);
  std::printf("  wrote tip.csv, pressure.csv, energy.csv in %s\n", o.out.string().c_str());
  if (o.reference) {
    const Outputs ref = run_single(o, scene, o.out / "reference_contact_state.csv");
    ref.write(o.out, "reference_");
    Scene moved = scene;
    moved.perturb = 1e-15;
    const Outputs pert = run_single(o, moved, {});
    pert.write(o.out, "perturbed_");
    std::printf("  the single-process run: wall %.2f s (%.3g ms per step), peak tip %.3f mm at t = %.4f s; from a start "
                "perturbed by 1e-15: %.3f mm at t = %.4f s; wrote reference_*.csv, perturbed_*.csv\n",
                ref.wall_s, 1e3 * ref.wall_s / static_cast<double>(steps), 1e3 * ref.peak_tip, ref.peak_tip_t,
                1e3 * pert.peak_tip, pert.peak_tip_t);
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  CLI::App app{"The paper's dam break on a 10 mm rubber plate on MPI ranks (SPH + FEM + contact)."};
  app.option_defaults()->always_capture_default();
  app.add_flag("--quick", o.quick, "dx = 10 mm to 0.32 s (the peak deflection)");
  app.add_flag("--reference", o.reference,
               "also run the single-process system on rank 0, from the same start (reference_*.csv) and from every "
               "position scaled by 1 + 1e-15 (perturbed_*.csv)");
  app.add_option("--out", o.out, "output folder");
  app.add_option("--dx", o.dx, "particle spacing, m (the paper: 0.002)")->check(examples::in_range(0.001, 0.02));
  app.add_option("--end-time", o.end_time, "simulated time, s")->check(examples::in_range(1e-3, 10.0));
  app.add_option("--threads", o.threads, "OpenMP threads per rank (0: default)")->check(CLI::Range(0, 1024));
  return examples::mpi_main(argc, argv, app, [&](int rank, int ranks) {
    if (o.quick) {
      if (app.count("--dx") == 0) o.dx = 0.01;
      if (app.count("--end-time") == 0) o.end_time = 0.32;
    }
    if (o.threads > 0) set_num_threads(o.threads);
    return run(o, rank, ranks);
  });
}
