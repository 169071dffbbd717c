// Example 03: the paper's Fig. 12-13 case. A constant 50 N force is suddenly
// applied at the tip of the 10 mm rubber plate (E = 5 MPa, rho = 1300 kg/m³),
// clamped at its base; the plate is run damped (Rayleigh, zeta = 12 % at modes
// 1 and 2) and undamped with nonlinear Wilson-θ (θ = 1.42). Writes the tip
// displacement and the energy histories as CSV (and PNG through plot.py when
// /usr/bin/python3 with matplotlib is there), and measures the damping ratio
// back from the damped record with the paper's eq. 23.
//
// Run `03_rubber_plate_step_load --help` for the options.
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <numbers>
#include <optional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include <sphfem/fem.hpp>
#include <sphfem/io/csv.hpp>
#include <sphfem/scenes/paper.hpp>

#include "../common/cli.hpp"

using S = sphfem::Space2d;
using sphfem::Index;
namespace fem = sphfem::fem;
using VectorX = Eigen::VectorXd;
using Eas = fem::Q4Eas<S>;

namespace {

struct Options {
  std::filesystem::path out = "out/03_rubber_plate_step_load";
  bool quick = false;
  double end_time = 0.5;  // s, about 5.6 periods of the first mode
  double dt = sphfem::scenes::paper_dt;                          // s
  double height = sphfem::scenes::paper_plate().shape.height;    // m
  double nu = sphfem::scenes::paper_plate().material.nu;         // the paper does not give it
};

/// Reads the command line (CLI11: --help, types, ranges). Returns the exit status
/// when the program should stop here (0 after --help, non-zero after a bad option).
std::optional<int> parse(int argc, char** argv, Options& o) {
  CLI::App app{"The paper's 50 N step load on the tip of the 10 mm rubber plate, damped (Rayleigh, zeta = 12 %) and\n"
               "undamped, Wilson-theta 1.42; writes tip_displacement.csv and energy.csv and measures zeta back."};
  app.option_defaults()->always_capture_default();
  app.add_flag("--quick", o.quick, "dt = 2e-4 s (unless --dt) to 0.3 s (unless --end-time), and check the result");
  app.add_option("--out", o.out, "output folder");
  app.add_option("--end-time", o.end_time, "simulated time, s")->check(examples::above(0, 100));
  app.add_option("--dt", o.dt, "time step, s (the paper's)")->check(examples::above(0, 0.1));
  app.add_option("--height", o.height, "the plate's height, m (the paper's)")->check(examples::above(0, 10));
  app.add_option("--nu", o.nu, "Poisson's ratio (the paper gives none)")->check(examples::strictly_between(-1, 0.5));
  CLI11_PARSE(app, argc, argv);
  if (o.quick) {
    if (app.count("--end-time") == 0) o.end_time = 0.3;
    if (app.count("--dt") == 0) o.dt = 2e-4;
  }
  return std::nullopt;
}

struct Record {
  std::vector<double> t, ux, uy, kinetic, strain, dissipated, work, step_work;
};

template <class D>
Record run(const fem::Structure<S, Eas>& st, D damping, const VectorX& f, const Options& o, Index tip,
           fem::RayleighCoefficients* coef = nullptr) {
  fem::Solver<S, Eas, fem::WilsonTheta, D> s(st, {}, damping);
  if (coef) *coef = s.damping_coefficients();
  // "Suddenly applied": the load is present from t = 0 (committed), so the
  // first step starts from the equilibrium acceleration M a = f.
  s.set_load(f);
  s.set_state(VectorX::Zero(s.num_dofs()), VectorX::Zero(s.num_dofs()));
  Record r;
  auto sample = [&] {
    const fem::Energy e = s.energy();
    r.t.push_back(s.time());
    r.ux.push_back(s.displacement()[2 * tip]);
    r.uy.push_back(s.displacement()[2 * tip + 1]);
    r.kinetic.push_back(e.kinetic);
    r.strain.push_back(e.strain);
    r.dissipated.push_back(e.dissipated);
    r.work.push_back(e.external_work);
    r.step_work.push_back(e.step_external_work);
  };
  sample();
  const long long steps = std::llround(o.end_time / o.dt);
  for (long long n = 0; n < steps; ++n) {
    s.step(o.dt, f);
    sample();
  }
  return r;
}

// Successive maxima of x - x_eq and their times (parabolic interpolation).
std::vector<double> peaks(const std::vector<double>& t, const std::vector<double>& x, double x_eq,
                          std::vector<double>& times) {
  std::vector<double> p;
  for (std::size_t i = 1; i + 1 < x.size(); ++i)
    if (x[i] > x[i - 1] && x[i] >= x[i + 1] && x[i] > x_eq) {
      const double a = x[i - 1] - x_eq, b = x[i] - x_eq, c = x[i + 1] - x_eq;
      const double den = a - 2 * b + c;
      p.push_back(den != 0 ? b - (a - c) * (a - c) / (8 * den) : b);
      times.push_back(den != 0 ? t[i] + (t[i + 1] - t[i]) * (a - c) / (2 * den) : t[i]);
    }
  return p;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    Options o;
    if (const auto status = parse(argc, argv, o)) return *status;
    // The paper's plate on its own, its base at the origin.
    sphfem::scenes::Plate spec = sphfem::scenes::paper_plate();
    spec.shape.x0 = 0;
    spec.shape.height = o.height;
    spec.material.nu = o.nu;
    const double thickness = spec.shape.width, force = 50;  // m, N (per metre of depth, plane strain)
    const fem::Rectangle<S> r = sphfem::scenes::plate_rectangle<S>(spec);
    fem::Constraints<S> c;
    c.clamp(r.edge_nodes(fem::Edge::bottom));
    const fem::Structure<S, Eas> st(fem::make_rectangle(r), sphfem::scenes::plate_material<S>(spec), c);
    const Index tip = st.mesh().nearest_node({thickness / 2, o.height});
    // 50 N horizontal, spread uniformly over the tip edge (a point load on one
    // node of a continuum would dent it locally).
    VectorX f = VectorX::Zero(st.num_dofs());
    st.add_edge_traction(f, r.edge_nodes(fem::Edge::top),
                         [&](const S::Vector&) { return S::Vector(force / thickness, 0); });

    const VectorX w = st.natural_frequencies(3);
    std::cout << "plate " << thickness * 1e3 << " mm x " << o.height << " m, " << spec.nx << " x " << spec.ny
              << " Q4Eas, plane strain, nu = " << o.nu
              << "\nnatural frequencies: " << w[0] / (2 * std::numbers::pi) << ", " << w[1] / (2 * std::numbers::pi)
              << ", " << w[2] / (2 * std::numbers::pi) << " Hz\n";
    const VectorX u_static = st.solve_static(f, 5);
    const double ux_static = u_static[2 * tip];
    std::cout << "static tip deflection under 50 N: " << ux_static * 1e3 << " mm (linear beam theory: "
              << force * std::pow(o.height, 3) / (3 * st.material().bending_modulus() * std::pow(thickness, 3) / 12) * 1e3
              << " mm)\n";

    fem::RayleighCoefficients coef;
    const Record damped = run(st, sphfem::scenes::plate_damping(spec), f, o, tip, &coef);
    const Record undamped = run(st, fem::NoDamping{}, f, o, tip);
    std::cout << "Rayleigh alpha0 = " << coef.alpha0 << " 1/s, alpha1 = " << coef.alpha1 << " s\n";

    sphfem::io::CsvSeries tip_csv({"t_s", "ux_damped_m", "uy_damped_m", "ux_undamped_m", "uy_undamped_m"});
    sphfem::io::CsvSeries energy_csv({"t_s", "kinetic_damped_J", "strain_damped_J", "dissipated_damped_J",
                                      "work_damped_J", "step_work_damped_J", "kinetic_undamped_J",
                                      "strain_undamped_J", "work_undamped_J", "step_work_undamped_J"});
    for (std::size_t i = 0; i < damped.t.size(); ++i) {
      tip_csv.add_row({damped.t[i], damped.ux[i], damped.uy[i], undamped.ux[i], undamped.uy[i]});
      energy_csv.add_row({damped.t[i], damped.kinetic[i], damped.strain[i], damped.dissipated[i], damped.work[i],
                          damped.step_work[i], undamped.kinetic[i], undamped.strain[i], undamped.work[i],
                          undamped.step_work[i]});
    }
    tip_csv.write(o.out / "tip_displacement.csv");
    energy_csv.write(o.out / "energy.csv");

    // Damping ratio back from the damped record (eq. 23) about the static deflection.
    std::vector<double> tp;
    const std::vector<double> p = peaks(damped.t, damped.ux, ux_static, tp);
    auto eq23 = [](double x0, double x1) {
      const double eta = std::log(x0 / x1);
      return eta / std::sqrt(4 * std::numbers::pi * std::numbers::pi + eta * eta);
    };
    const double zeta = p.size() >= 2 ? eq23(p[0], p[1]) : std::nan("");
    std::cout << "peaks of the damped tip deflection above the static one (mm):";
    for (double x : p) std::cout << ' ' << x * 1e3;
    std::cout << "\nzeta from successive peaks (eq. 23):";
    for (std::size_t i = 0; i + 1 < p.size(); ++i) std::cout << ' ' << eq23(p[i], p[i + 1]);
    std::cout << "\n";
    // Rayleigh damping is frequency dependent: zeta(w) = alpha0/(2w) + alpha1 w/2.
    // The loaded plate oscillates about its deflected shape, whose tangent
    // frequency differs from the unloaded w1 the coefficients were fitted to.
    double zeta_expected = std::nan(""), zeta_late = std::nan("");
    if (p.size() >= 3) {
      const double Td = (tp.back() - tp.front()) / double(tp.size() - 1);
      zeta_late = eq23(p[p.size() - 2], p.back());
      const double wn = 2 * std::numbers::pi / Td / std::sqrt(1 - zeta_late * zeta_late);
      zeta_expected = coef.alpha0 / (2 * wn) + coef.alpha1 * wn / 2;
      std::cout << "damped period about the loaded state " << Td << " s (unloaded T1 = " << 2 * std::numbers::pi / w[0]
                << " s): Rayleigh zeta at that frequency " << zeta_expected << ", measured (last peaks) " << zeta_late
                << "\n";
    }
    double max_d = 0, max_u = 0, wmax_d = 0, wmax_u = 0;
    for (double x : damped.ux) max_d = std::max(max_d, x);
    for (double x : undamped.ux) max_u = std::max(max_u, x);
    for (double x : damped.work) wmax_d = std::max(wmax_d, x);
    for (double x : undamped.work) wmax_u = std::max(wmax_u, x);
    std::cout << "max tip deflection: damped " << max_d * 1e3 << " mm, undamped " << max_u * 1e3 << " mm\n"
              << "largest energy transferred: damped " << wmax_d << " J, undamped " << wmax_u << " J\n"
              << "damping ratio measured back (eq. 23, first two peaks about the static deflection): " << zeta
              << " (set 0.12)\n"
              << "wrote " << (o.out / "tip_displacement.csv").string() << ", " << (o.out / "energy.csv").string() << "\n";

    const std::string script = std::string(SPHFEM_SOURCE_DIR) + "/examples/03_rubber_plate_step_load/plot.py";
    const std::string cmd = "/usr/bin/python3 \"" + script + "\" \"" + o.out.string() + "\"";
    if (std::system(cmd.c_str()) != 0)
      std::cerr << "warning: plotting failed (" << cmd << "); the CSV files are complete\n";

    // Regression checks (this example runs under ctest with --quick).
    const bool ok = max_d < max_u && wmax_d < wmax_u && std::abs(zeta / 0.12 - 1) < 0.15 &&
                    std::abs(zeta_late / zeta_expected - 1) < 0.03;
    if (!ok) {
      std::cerr << "regression check failed: expected damped < undamped, zeta within 15 % of 0.12 and the late"
                   " decay within 3 % of Rayleigh's zeta at the measured frequency\n";
      return 1;
    }
    return 0;
  } catch (const std::exception& e) {
    std::cerr << e.what() << "\n";
    return 1;
  }
}
