#pragma once
/// \file
/// The policy configurations `sphfem-run` is compiled with: one type list
/// (`Compiled`, one line per configuration) from which the names, the descriptions,
/// the matching of a scene, `--help` and `--list-configurations` are derived, and
/// the refusal of a scene whose combination is not compiled (naming the nearest
/// configurations and the line to add; those run-time parts are in registry.hpp). The program's CMake code reads the names
/// from the list to instantiate every configuration (one generated translation unit)
/// and to give each its ctest.
/// See docs/scenes.md, "Configurations".

#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <csignal>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <string_view>
#include <tuple>
#include <type_traits>
#include <utility>
#include <vector>

#include <sphfem/core/error.hpp>
#include <sphfem/core/space.hpp>
#include <sphfem/fem/damping/no_damping.hpp>
#include <sphfem/fem/damping/rayleigh.hpp>
#include <sphfem/fem/elements/hex8.hpp>
#include <sphfem/fem/elements/q4.hpp>
#include <sphfem/fem/elements/q4_eas.hpp>
#include <sphfem/fem/integrators/central_difference.hpp>
#include <sphfem/fem/integrators/newmark.hpp>
#include <sphfem/fem/integrators/wilson_theta.hpp>
#include <sphfem/fem/material.hpp>
#include <sphfem/scenes/elements.hpp>
#include <sphfem/scenes/scene.hpp>
#include <sphfem/sph/diffusion.hpp>
#include <sphfem/sph/eos/linear.hpp>
#include <sphfem/sph/eos/tait.hpp>
#include <sphfem/sph/integrator.hpp>
#include <sphfem/sph/kernels/cubic_spline.hpp>
#include <sphfem/sph/kernels/quintic_spline.hpp>
#include <sphfem/sph/kernels/wendland_c2.hpp>
#include <sphfem/sph/viscosity.hpp>

namespace sphfem_run {

namespace sph = sphfem::sph;
namespace fem = sphfem::fem;
namespace sc = sphfem::scenes;
using S = sphfem::Space2d;
using S3 = sphfem::Space3d;

/// What the program was asked to do besides the scene.
struct RunOptions {
  std::filesystem::path out;   ///< output folder (created only once everything is built)
  bool quick = false;          ///< --quick: enforce the validation checks (exit 1 when violated)
  double progress_s = 2.0;     ///< wall seconds between progress lines (> 0)
  double flush_s = 30.0;       ///< at most this many wall seconds between CSV flushes (> 0; also at every frame)
  /// contact::CoupledMonitor's tolerance (> 0, fraction of the releasable energy);
  /// 0: record the energy growth without stopping.
  double energy_tolerance = 0.05;
  /// Moves each initial particle by this fraction of dx (>= 0; 0: none), in a fixed
  /// direction per particle: a round-off-sized change of the start, to test whether
  /// an output depends on it.
  double perturb_over_dx = 0.0;
  /// Set asynchronously (a signal handler) to ask the run to stop after the current
  /// step: the signal's number, 0 while running. Null: the run is never asked.
  const volatile std::sig_atomic_t* stop_request = nullptr;
  /// Write a checkpoint (`checkpoint_path(out, ...)`) at least every this many wall
  /// seconds (> 0; 0: never by wall time; on ranks, when any rank's clock says so).
  double checkpoint_every_s = 0;
  /// Write a checkpoint at the first step boundary at or after each of these
  /// simulated times (s, > 0, ascending).
  std::vector<double> checkpoint_at;
  /// The hash the checkpoints carry and a resumed run must match (`scene_hash`).
  std::uint64_t scene_hash = 0;
  /// The payload of the checkpoint to resume from (`io::read_checkpoint`, already
  /// checked against `scene_hash`); none: start at t = 0.
  std::optional<std::string> resume;
  /// The checkpoint file `resume` came from, for messages.
  std::filesystem::path resume_file;
  /// On MPI ranks: rebalance the regions by particle count (a run then repeats bit for
  /// bit, and a resumed one equals the uninterrupted run), not by measured work.
  bool balance_by_count = false;
  /// On MPI ranks: cut space by recursive bisection, not into slabs.
  bool bisection = false;
};

/// The checkpoint sphfem-run writes in `dir` and resumes from: `checkpoint.bin` in one
/// process, one `checkpoint.rRRRRRR.ckpt` per rank on MPI ranks (`rank` >= 0).
inline std::filesystem::path checkpoint_path(const std::filesystem::path& dir, bool on_ranks, int rank) {
  if (!on_ranks) return dir / "checkpoint.bin";
  std::string r = std::to_string(rank);
  r.insert(0, r.size() < 6 ? 6 - r.size() : 0, '0');
  return dir / ("checkpoint.r" + r + ".ckpt");
}

/// What a run did (the numbers of summary.json). Energies in J, forces in N,
/// both per metre of depth.
struct RunResult {
  std::string configuration;              ///< configuration name
  bool completed = false;                 ///< reached the end time
  std::string error;                      ///< why the run stopped early (run_failure, a failed write, a signal)
  int stopped_by_signal = 0;              ///< the signal that stopped the run (SIGINT, SIGTERM), 0: none
  long long particles = 0, elements = 0, nodes = 0, steps = 0;
  bool structure_walls = false;           ///< the structure had the tank's walls (Structure::set_walls)
  double simulated_time_s = 0, wall_time_s = 0, particle_steps_per_second = 0;
  int threads = 1;
  double sound_speed_m_s = 0, h_m = 0;
  double dt_min_s = 0, dt_max_s = 0;      ///< steps used (equal for a fixed dt)
  std::vector<double> natural_frequencies_hz;  ///< lowest natural frequencies of the dry clamped structure
  double alpha0 = 0, alpha1 = 0;          ///< Rayleigh coefficients of the first plate, 1/s and s
  std::vector<double> plate_alpha0, plate_alpha1;  ///< those of every plate, 1/s and s (empty: undamped)
  double peak_tip_displacement_m = 0, peak_tip_time_s = 0, peak_tip_ux_m = 0, peak_tip_uy_m = 0;
  double peak_tip_uz_m = 0;               ///< 3-D: the tip's z (vertical) displacement at the peak, m
  bool has_pressure = false;
  double peak_pressure_Pa = 0, peak_pressure_height_m = 0, peak_pressure_x_m = 0, peak_pressure_time_s = 0;
  double energy_transferred_J = 0;        ///< work of the coupling forces on the structure
  double final_kinetic_J = 0, final_strain_J = 0, final_dissipated_J = 0;
  double final_algorithmic_J = 0;         ///< the structural integrator's own dissipation (fem::Energy::algorithmic)
  double load_work_J = 0;                 ///< work of the other structure loads (the plate's weight)
  double energy_balance_residual_J = 0;   ///< largest |fem::Energy::residual()| over the samples and the end
  double peak_plate_energy_J = 0;         ///< largest kinetic + strain energy of the plate above its start
  double peak_high_mode_kinetic_J = 0;    ///< largest kinetic energy of the plate in its dry modes above 1 kHz
  double max_penetration_m = 0, max_penetration_over_dx = 0, max_penetration_time_s = 0;
  long long max_particles_inside = 0;
  long long crossings = 0;                ///< crossings of the plate's outline, particles followed by id (contact::CrossingDetector)
  long long inside_by_id = 0;             ///< particle-steps inside the deformed outline (ray casting, no depth limit)
  double first_crossing_time_s = -1;      ///< time of the first crossing, s (-1: none)
  long long first_crossing_id = -1;       ///< id of a particle that crossed then (-1: none)
  double max_action_reaction_N = 0;       ///< max over steps |F_fluid + F_structure|
  double max_action_reaction_rel = 0;     ///< the same over max(|F_fluid|, 1 N)
  long long max_contacts = 0, unconverged_steps = 0;
  long long newton_stalled_steps = 0;  ///< structure steps accepted with a stalled Newton residual (fem::Newton::stall_factor)
  double max_energy_excess = 0;        ///< largest growth of fluid + structure energy, fraction of the monitor's scale
  double max_structure_excess = 0;     ///< largest energy the structure created by itself, same fraction
  double energy_scale_J = 0;           ///< that scale (releasable energy), J
  double peak_contact_force_N = 0;        ///< max over steps |F_fluid|
  long long flushes = 0;                  ///< CSV flushes (appends) during the run (the final one not counted)
  double flush_wall_s = 0;                ///< wall time spent in them, s
  long long checkpoints = 0;              ///< checkpoints written (this run and the runs it resumes)
  double resumed_at_s = -1;               ///< simulated time this run resumed at, s (-1: started at t = 0)
  long long solid_crossings = 0;          ///< particles put back out of a rigid solid (sph::Fluid::solid_crossings)
  int ranks = 1;                          ///< MPI ranks the fluid was split over (1: one process)
  double halo_bytes_per_step = 0;         ///< bytes the ranks sent per step, all ranks together (exchanges and rebalances)
  double exchange_s_per_step = 0;         ///< wall time of a step's exchange, s, mean over the ranks
  double load_imbalance = 0;              ///< the ranks' compute time, max / mean − 1
  long long halo_particles_max = 0;       ///< largest halo a rank held at the end
  int rebalances = 0;                     ///< rebalances (recuts of the ranks' regions) done

  /// Writes or reads (`Ar::loading`, sphfem/io/checkpoint.hpp) every field, so a
  /// resumed run's summary carries the maxima and counts of the run before it.
  template <class Ar>
  void serialize(Ar& ar) {
    ar(configuration, completed, error, stopped_by_signal, particles, elements, nodes, steps, structure_walls,
       simulated_time_s, wall_time_s, particle_steps_per_second, threads, sound_speed_m_s, h_m, dt_min_s, dt_max_s,
       natural_frequencies_hz, alpha0, alpha1, plate_alpha0, plate_alpha1, peak_tip_displacement_m, peak_tip_time_s, peak_tip_ux_m, peak_tip_uy_m,
       has_pressure, peak_pressure_Pa, peak_pressure_height_m, peak_pressure_x_m, peak_pressure_time_s,
       energy_transferred_J, final_kinetic_J, final_strain_J, final_dissipated_J, final_algorithmic_J, load_work_J,
       energy_balance_residual_J, peak_plate_energy_J, peak_high_mode_kinetic_J, max_penetration_m,
       max_penetration_over_dx, max_penetration_time_s, max_particles_inside, crossings, inside_by_id,
       first_crossing_time_s, first_crossing_id, max_action_reaction_N, max_action_reaction_rel, max_contacts,
       unconverged_steps, newton_stalled_steps, max_energy_excess, max_structure_excess, energy_scale_J,
       peak_contact_force_N, flushes, flush_wall_s, checkpoints, resumed_at_s, solid_crossings, ranks,
       halo_bytes_per_step, exchange_s_per_step, load_imbalance, halo_particles_max, rebalances, peak_tip_uz_m);
  }
};

// ---------------------------------------------------------------------------
// The policies a scene can name: one registration each (its family, its JSON value,
// its C++ spelling for the line to add, a word for the descriptions).

/// The eight choices a configuration fixes, in the order of `Choice`'s fields: the
/// fluid's five (`fluid_family_count`), then the structure's three.
enum class Family { kernel, eos, fluid_integrator, diffusion, viscosity, element, structure_integrator, damping };
inline constexpr std::size_t family_count = 8;
/// The families a scene without plates chooses.
inline constexpr std::size_t fluid_family_count = 5;

/// A family's name as the refusal message spells it.
[[nodiscard]] constexpr std::string_view family_name(Family f) {
  constexpr std::array<std::string_view, family_count> names{
      "kernel", "eos", "fluid_integrator", "diffusion", "viscosity", "element", "structure integrator", "damping"};
  return names[static_cast<std::size_t>(f)];
}

/// Registration of a policy type for scenes: `family`, `value` (the scene's choice
/// as an integer: the enumerator, or 0/1 for off/on), `cpp` (how the type is
/// spelled in the list below), `text` (a few words), `tag` (a suffix for a
/// suggested configuration name). Unregistered types fail to compile in `Compiled`.
template <class P>
struct Registered;

/// The enhanced-strain quad with the neo-Hookean law (a name without a comma, for
/// the registration macro).
using Q4EasNeoHookean = fem::Q4Eas<S, fem::NeoHookeanLaw>;
/// Every element formulation, one per plate (`scenes::PlateElements`).
using PlateElements = sc::PlateElements<S>;
/// The element choice of a scene whose plates differ in element: one past the
/// last `ElementType` (the value `PlateElements` is registered under).
inline constexpr int per_plate_elements = static_cast<int>(sc::ElementType::q4_eas_neo_hookean) + 1;
static_assert(std::string_view(sc::to_string(static_cast<sc::ElementType>(per_plate_elements))) == "?",
              "per_plate_elements must lie past the last ElementType");

/// The scene name of element choice `v` (`"per_plate"` for plates that differ).
[[nodiscard]] inline std::string_view element_name(int v) {
  return v == per_plate_elements ? "per_plate" : sc::to_string(static_cast<sc::ElementType>(v));
}

#define SPHFEM_RUN_REGISTER(TYPE, FAMILY, VALUE, TEXT, TAG)                                    \
  template <>                                                                                  \
  struct Registered<TYPE> {                                                                    \
    static constexpr Family family = Family::FAMILY;                                           \
    static constexpr int value = static_cast<int>(VALUE);                                      \
    static constexpr std::string_view cpp = #TYPE, text = TEXT, tag = TAG;                     \
  }
SPHFEM_RUN_REGISTER(sph::CubicSpline<S>, kernel, sc::KernelType::cubic_spline, "cubic spline", "cubic");
SPHFEM_RUN_REGISTER(sph::WendlandC2<S>, kernel, sc::KernelType::wendland_c2, "Wendland C2", "wendland_c2");
SPHFEM_RUN_REGISTER(sph::QuinticSpline<S>, kernel, sc::KernelType::quintic, "quintic spline", "quintic");
SPHFEM_RUN_REGISTER(sph::CubicSplineTC<S>, kernel, sc::KernelType::cubic_spline_tc, "cubic spline with a flat core",
                    "cubic_tc");
SPHFEM_RUN_REGISTER(sph::Tait, eos, sc::EosType::tait, "Tait", "tait");
SPHFEM_RUN_REGISTER(sph::Linear, eos, sc::EosType::linear, "linear EOS", "linear_eos");
SPHFEM_RUN_REGISTER(sph::LeapFrog, fluid_integrator, sc::FluidIntegrator::leapfrog, "leap-frog", "leapfrog");
SPHFEM_RUN_REGISTER(sph::Verlet<S>, fluid_integrator, sc::FluidIntegrator::verlet, "Verlet", "verlet");
SPHFEM_RUN_REGISTER(sph::NoDiffusion, diffusion, false, "no diffusion", "no_diffusion");
SPHFEM_RUN_REGISTER(sph::DeltaSph, diffusion, true, "delta-SPH diffusion", "delta_sph");
SPHFEM_RUN_REGISTER(sph::Monaghan, viscosity, sc::ViscosityModel::monaghan, "Monaghan viscosity", "monaghan");
SPHFEM_RUN_REGISTER(sph::Morris, viscosity, sc::ViscosityModel::laminar, "laminar viscosity", "laminar");
SPHFEM_RUN_REGISTER(fem::Q4<S>, element, sc::ElementType::q4, "Q4 (full integration)", "q4");
SPHFEM_RUN_REGISTER(fem::Q4Eas<S>, element, sc::ElementType::q4_eas, "Q4-EAS", "q4_eas");
SPHFEM_RUN_REGISTER(Q4EasNeoHookean, element, sc::ElementType::q4_eas_neo_hookean, "Q4-EAS neo-Hookean",
                    "neo_hookean");
SPHFEM_RUN_REGISTER(PlateElements, element, per_plate_elements, "each plate its own element", "per_plate");
SPHFEM_RUN_REGISTER(fem::WilsonTheta, structure_integrator, sc::StructureIntegrator::wilson, "Wilson-theta", "wilson");
SPHFEM_RUN_REGISTER(fem::Newmark, structure_integrator, sc::StructureIntegrator::newmark, "Newmark", "newmark");
SPHFEM_RUN_REGISTER(fem::CentralDifference, structure_integrator, sc::StructureIntegrator::central_difference,
                    "central difference (sub-steps)", "central_difference");
SPHFEM_RUN_REGISTER(fem::NoDamping, damping, false, "no damping", "undamped");
SPHFEM_RUN_REGISTER(fem::Rayleigh, damping, true, "Rayleigh damping", "damped");
#undef SPHFEM_RUN_REGISTER

/// Every registered policy, by family (the reverse map: a scene's choice to a type).
template <class... P>
struct TypeList {};
using RegisteredPolicies =
    TypeList<sph::CubicSpline<S>, sph::WendlandC2<S>, sph::QuinticSpline<S>, sph::CubicSplineTC<S>, sph::Tait, sph::Linear,
             sph::LeapFrog, sph::Verlet<S>, sph::NoDiffusion, sph::DeltaSph, sph::Monaghan, sph::Morris, fem::Q4<S>, fem::Q4Eas<S>,
             Q4EasNeoHookean, PlateElements, fem::WilsonTheta, fem::Newmark, fem::CentralDifference,
             fem::NoDamping, fem::Rayleigh>;

/// The paper's policy of each family: what a configuration does not name.
using PaperPolicies = TypeList<sph::CubicSpline<S>, sph::Tait, sph::LeapFrog, sph::NoDiffusion, sph::Monaghan,
                               fem::Q4Eas<S>, fem::WilsonTheta, fem::Rayleigh>;

namespace detail {

/// The first of `Given...` in family `F`, else `Default`.
template <Family F, class Default, class... Given>
struct Pick {
  using type = Default;
};
template <Family F, class Default, class First, class... Rest>
struct Pick<F, Default, First, Rest...> {
  using type = std::conditional_t<Registered<First>::family == F, First, typename Pick<F, Default, Rest...>::type>;
};

/// Number of `Given...` in family `F`.
template <Family F, class... Given>
inline constexpr int count_in = ((Registered<Given>::family == F ? 1 : 0) + ... + 0);

}  // namespace detail

/// A configuration name as a template argument (a string literal).
template <std::size_t N>
struct Name {
  char text[N]{};
  constexpr Name(const char (&s)[N]) { std::copy_n(s, N, text); }  // NOLINT: implicit by design
  [[nodiscard]] constexpr std::string_view view() const { return {text, N - 1}; }
};

/// A configuration: the paper's policies (`PaperPolicies`) with those named in
/// `Given...` in their place (at most one per family). XSPH is the same in every
/// configuration (ε = 0 switches it off), and so is Monaghan's viscosity where a
/// configuration does not name the laminar one (α = β = 0 switches it off).
template <Name N, class... Given>
struct Configuration {
  static_assert(((detail::count_in<Registered<Given>::family, Given...> == 1) && ...),
                "sphfem-run: a configuration names at most one policy of each family");
  static constexpr std::string_view name = N.view();  ///< configuration name (JSON-safe: [a-z0-9_])
  using Kernel = typename detail::Pick<Family::kernel, sph::CubicSpline<S>, Given...>::type;  ///< SPH kernel
  using Eos = typename detail::Pick<Family::eos, sph::Tait, Given...>::type;                   ///< equation of state
  using FluidIntegrator = typename detail::Pick<Family::fluid_integrator, sph::LeapFrog, Given...>::type;  ///< fluid
  using Diffusion = typename detail::Pick<Family::diffusion, sph::NoDiffusion, Given...>::type;  ///< density diffusion
  using Viscosity = typename detail::Pick<Family::viscosity, sph::Monaghan, Given...>::type;     ///< viscosity
  using Element = typename detail::Pick<Family::element, fem::Q4Eas<S>, Given...>::type;          ///< plate element
  using StructureIntegrator =
      typename detail::Pick<Family::structure_integrator, fem::WilsonTheta, Given...>::type;  ///< structure
  using Damping = typename detail::Pick<Family::damping, fem::Rayleigh, Given...>::type;      ///< structural damping
  /// The policies in `Family` order.
  using Policies = TypeList<Kernel, Eos, FluidIntegrator, Diffusion, Viscosity, Element, StructureIntegrator, Damping>;
};

/// The 3-D counterpart of a policy: the kernels, the Verlet integrator and the
/// elements over `Space3d` (the quads become the hexahedra of the same formulation);
/// a policy without a dimension (EOS, viscosity, diffusion, structural integrator,
/// damping) is itself. `PlateElements` has none (a 3-D scene's plates share one element).
template <class P>
struct In3d {
  using type = P;
};
template <>
struct In3d<sph::CubicSpline<S>> {
  using type = sph::CubicSpline<S3>;
};
template <>
struct In3d<sph::CubicSplineTC<S>> {
  using type = sph::CubicSplineTC<S3>;
};
template <>
struct In3d<sph::WendlandC2<S>> {
  using type = sph::WendlandC2<S3>;
};
template <>
struct In3d<sph::QuinticSpline<S>> {
  using type = sph::QuinticSpline<S3>;
};
template <>
struct In3d<sph::Verlet<S>> {
  using type = sph::Verlet<S3>;
};
template <>
struct In3d<fem::Q4<S>> {
  using type = fem::Hex8<S3>;
};
template <>
struct In3d<fem::Q4Eas<S>> {
  using type = fem::Hex8Eas<S3>;
};
template <>
struct In3d<Q4EasNeoHookean> {
  using type = fem::Hex8Eas<S3, fem::NeoHookeanLaw>;
};

// ---------------------------------------------------------------------------
// The compiled configurations. Adding one is adding a line: CMake reads the names
// from the lines below (one configuration per line), gives each its translation
// unit and its ctest (examples/sphfem-run/example.cmake). Names: [a-z0-9_].
using Compiled = std::tuple<
    Configuration<"paper">,
    Configuration<"paper_undamped", fem::NoDamping>,
    Configuration<"wendland_c2", sph::WendlandC2<S>>,
    Configuration<"quintic", sph::QuinticSpline<S>>,
    Configuration<"delta_sph", sph::DeltaSph>,
    Configuration<"delta_sph_tc", sph::CubicSplineTC<S>, sph::DeltaSph>,
    Configuration<"newmark", fem::Newmark>,
    Configuration<"newmark_undamped", fem::Newmark, fem::NoDamping>,
    Configuration<"central_difference", fem::CentralDifference>,
    Configuration<"q4", fem::Q4<S>>,
    Configuration<"neo_hookean", Q4EasNeoHookean>,
    Configuration<"laminar_delta_sph", sph::Morris, sph::DeltaSph>,
    Configuration<"per_plate_elements", PlateElements>
>;
// The configurations also compiled in 3-D (their policies through `In3d`), which a
// 3-D scene can run: a name from the list above, on this one line (CMake reads it).
inline constexpr std::array<std::string_view, 3> compiled_3d{"paper", "paper_undamped", "neo_hookean"};
// ---------------------------------------------------------------------------

/// Whether configuration `name` is compiled in 3-D (`compiled_3d`).
[[nodiscard]] constexpr bool in_3d(std::string_view name) {
  return std::find(compiled_3d.begin(), compiled_3d.end(), name) != compiled_3d.end();
}

/// Runs scene `s` (valid, and matching `C`) into `o.out` (runner.hpp). Returns the
/// result also when the run went unstable (`completed = false`, `error` set; the
/// series up to then are written). Throws `std::invalid_argument` before anything
/// is written when the scene cannot be built. Instantiated once per configuration,
/// all in one generated translation unit.
template <class C>
RunResult run(const sc::Scene& s, const RunOptions& o);

/// `run` with the fluid on the ranks of MPI_COMM_WORLD (runner_mpi.hpp; built where
/// MPI is found): collective, every rank with the same scene and options; the root
/// writes the files. Throws `std::invalid_argument` on every rank, before any work,
/// for what is not distributed (runner_mpi.hpp says what).
template <class C>
RunResult run_distributed(const sc::Scene& s, const RunOptions& o);

/// `run` for a 3-D scene (`dimension` 3): the configuration's policies through `In3d`.
/// Instantiated for the configurations of `compiled_3d`.
template <class C>
RunResult run_3d(const sc::Scene& s, const RunOptions& o);

/// A run function (an instantiation of `run`, `run_distributed` or `run_3d`).
using RunFunction = RunResult (*)(const sc::Scene&, const RunOptions&);

/// The choices of a scene or of a configuration, one integer per `Family`.
using Choice = std::array<int, family_count>;

/// A compiled configuration at run time.
struct ConfigurationInfo {
  std::string_view name;    ///< configuration name
  std::string description;  ///< its policies, in words
  Choice choice;            ///< what it fixes
  RunFunction run;          ///< its instantiation
  RunFunction run_distributed = nullptr;  ///< its instantiation on MPI ranks (null: built without MPI)
  RunFunction run_3d = nullptr;           ///< its 3-D instantiation (null: not in `compiled_3d`)
};

namespace detail {

template <class... P>
Choice choice_of(TypeList<P...>) {
  return {Registered<P>::value...};
}
template <class... P>
std::string description_of(TypeList<P...>) {
  std::string s;
  ((s += (s.empty() ? "" : ", ") + std::string(Registered<P>::text)), ...);
  return s;
}

/// Compile-time lookup of a configuration type by name (for the generated unit).
template <Name N, class Tuple>
struct Named;
template <Name N, class... C>
struct Named<N, std::tuple<C...>> {
  static constexpr std::array<bool, sizeof...(C)> hits{(C::name == N.view())...};
  static_assert(std::count(hits.begin(), hits.end(), true) == 1, "sphfem-run: no (or more than one) configuration of this name");
  static constexpr std::size_t index = static_cast<std::size_t>(std::find(hits.begin(), hits.end(), true) - hits.begin());
  using type = std::tuple_element_t<index, std::tuple<C...>>;
};

/// Whether every enumerator of a scene enum `E` (those `to_string` names) has a
/// registered policy of family `F`.
template <Family F, class E, class... P>
constexpr bool covers(TypeList<P...>) {
  for (int k = 0; std::string_view(sc::to_string(static_cast<E>(k))) != "?"; ++k)
    if (((Registered<P>::family == F && Registered<P>::value == k) || ...) == false) return false;
  return true;
}

/// The C++ spelling and the name tag of the registered policy of family `F` with value `v`.
template <class... P>
std::pair<std::string_view, std::string_view> spelling(Family f, int v, TypeList<P...>) {
  std::pair<std::string_view, std::string_view> r{"?", "?"};
  ((Registered<P>::family == f && Registered<P>::value == v ? (r = {Registered<P>::cpp, Registered<P>::tag}, 0) : 0), ...);
  return r;
}

}  // namespace detail

/// The configuration type named `N` (a compile error when none or several are).
template <Name N>
using ConfigurationNamed = typename detail::Named<N, Compiled>::type;

static_assert(detail::covers<Family::kernel, sc::KernelType>(RegisteredPolicies{}), "a KernelType has no registered policy");
static_assert(detail::covers<Family::eos, sc::EosType>(RegisteredPolicies{}), "an EosType has no registered policy");
static_assert(detail::covers<Family::fluid_integrator, sc::FluidIntegrator>(RegisteredPolicies{}),
              "a FluidIntegrator has no registered policy");
static_assert(detail::covers<Family::viscosity, sc::ViscosityModel>(RegisteredPolicies{}),
              "a ViscosityModel has no registered policy");
static_assert(detail::covers<Family::element, sc::ElementType>(RegisteredPolicies{}),
              "an ElementType has no registered policy");
static_assert(detail::covers<Family::structure_integrator, sc::StructureIntegrator>(RegisteredPolicies{}),
              "a StructureIntegrator has no registered policy");

}  // namespace sphfem_run
