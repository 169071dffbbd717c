// sphfem-run: runs a JSON scene (docs/scenes.md) — water, tank, elastic plates —
// with the contact-mechanics coupling, and writes summary.json, CSV series,
// ParaView frames and PNG plots into --out. `sphfem-run --help` for the options.
// Started by an MPI launcher (mpirun) in a build with MPI, it splits the fluid over
// the ranks (runner_mpi.hpp); rank 0 writes and prints.
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <sphfem/core/error.hpp>
#include <sphfem/core/parallel.hpp>
#include <sphfem/io/atomic_file.hpp>
#include <sphfem/io/checkpoint.hpp>
#include <sphfem/scenes/scene.hpp>

#ifdef SPHFEM_RUN_MPI
#include <sphfem/mpi/distributed_fluid.hpp>  // <mpi.h>, C API only
#endif

#include "budget.hpp"
#include "registry.hpp"
#include "scene_json.hpp"

namespace fs = std::filesystem;
namespace sc = sphfem::scenes;
using sphfem::detail::cat;

static_assert(std::tuple_size_v<sphfem_run::Compiled> == SPHFEM_RUN_CONFIGURATION_LINES,
              "sphfem-run: examples/sphfem-run/example.cmake found a different number of configuration lines than "
              "the list `Compiled` holds: write each configuration on one line");

namespace {

/// This process's MPI rank and the rank count (0 and 1 unless started by an MPI launcher).
int mpi_rank = 0, mpi_ranks = 1;

/// The process count an MPI launcher started (its environment: Open MPI, PMI, PMIx),
/// 0 when none did.
int launched_ranks() {
  for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_SIZE", "MPI_LOCALNRANKS"})
    if (const char* n = std::getenv(v)) return std::max(1, std::atoi(n));
  return std::getenv("PMIX_RANK") || std::getenv("PMI_RANK") ? 1 : 0;
}

/// MPI for the life of `main` when an MPI launcher started the program (and the
/// build has MPI); a launch of several processes without MPI built in is refused.
class MpiSession {
 public:
  MpiSession(int& argc, char**& argv) {
    const int launched = launched_ranks();
#ifdef SPHFEM_RUN_MPI
    if (launched == 0) return;
    MPI_Init(&argc, &argv);
    active_ = true;
    MPI_Comm_rank(MPI_COMM_WORLD, &mpi_rank);
    MPI_Comm_size(MPI_COMM_WORLD, &mpi_ranks);
#else
    (void)argc, (void)argv;
    if (launched > 1)
      throw std::invalid_argument(cat("sphfem-run: started by an MPI launcher as ", launched,
                                      " processes, but built without MPI (CMake found none): install libopenmpi-dev "
                                      "openmpi-bin and rebuild, or run it without mpirun"));
#endif
  }
  MpiSession(const MpiSession&) = delete;
  MpiSession& operator=(const MpiSession&) = delete;
  /// Before the program exits with `status`: mpirun ends every rank as soon as one
  /// exits with a status other than 0, so the ranks first meet here, and rank 0's
  /// last files and messages are not cut short. A failure only this rank met
  /// (`alone`), or ranks that do not come within 10 minutes, abort the job instead.
  void end(int status, bool alone) {
#ifdef SPHFEM_RUN_MPI
    if (!active_) return;
    if (alone) MPI_Abort(MPI_COMM_WORLD, status);
    MPI_Request meeting = MPI_REQUEST_NULL;
    MPI_Ibarrier(MPI_COMM_WORLD, &meeting);
    const auto start = std::chrono::steady_clock::now();
    for (int met = 0; !met;) {
      MPI_Test(&meeting, &met, MPI_STATUS_IGNORE);
      if (met) break;
      if (std::chrono::steady_clock::now() - start > std::chrono::minutes(10)) MPI_Abort(MPI_COMM_WORLD, status);
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
#else
    (void)status, (void)alone;
#endif
  }
  ~MpiSession() {
#ifdef SPHFEM_RUN_MPI
    if (active_) MPI_Finalize();
#endif
  }
  /// Whether the run goes on MPI ranks (a launcher started it, one rank or more).
  [[nodiscard]] bool active() const { return active_; }
  /// Throws `std::runtime_error` on every rank with the first failing rank's message
  /// when `failure` (this rank's; empty: none) is not empty on any rank (collective
  /// on ranks).
  void agree(const std::string& failure) const {
#ifdef SPHFEM_RUN_MPI
    if (active_) return sphfem::mpi::agree_or_throw(MPI_COMM_WORLD, failure);
#endif
    if (!failure.empty()) throw std::runtime_error(failure);
  }

 private:
  bool active_ = false;
};

/// The signal that asked the run to stop (SIGINT, SIGTERM), 0 while none has.
volatile std::sig_atomic_t stop_signal = 0;

/// The first SIGINT / SIGTERM asks for a clean stop; a second one ends the program
/// at once (the default action is restored), as a user pressing Ctrl-C twice expects.
extern "C" void request_stop(int sig) {
  stop_signal = sig;
  std::signal(sig, SIG_DFL);
}

struct Cli {
  fs::path scene = fs::path(SPHFEM_SOURCE_DIR) / "examples/scenes/quick_plate.json";
  fs::path out;  // default: out/<scene name>
  bool quick = false;
  int threads = 0;
  double end_time = -1;
  double flush_every = 30;
  double energy_tolerance = 0.05;
  double perturb = 0.0;
  bool plots = true;
  std::string list;  // --list-configurations: "", "text" or "json"
  std::uint64_t max_memory = 0;  // bytes; 0: 80 % of the memory available at the start
  std::uint64_t max_output = 0;  // bytes; 0: 90 % of the free space where --out goes
  double checkpoint_every = 0;   // wall seconds; 0: none
  std::vector<double> checkpoint_at;  // simulated seconds
  fs::path resume;               // folder holding the checkpoint; empty: start at t = 0
  std::string balance = "work";  // on MPI ranks: rebalance the regions by "work" or "count"
  std::string cuts = "slabs";    // on MPI ranks: "slabs" or "bisection"
};

/// The hash a checkpoint carries: the scene as run (after --quick and --end-time)
/// and the start's perturbation, which together fix the trajectory.
std::uint64_t scene_hash(const sc::Scene& s, double perturb) {
  char p[40];
  std::snprintf(p, sizeof p, "\nperturb %.17g", perturb);
  return sphfem::io::fnv1a64(p, sphfem::io::fnv1a64(sc::to_json(s).dump()));
}

/// What each configuration fixes, as the scene keys that select it.
nlohmann::ordered_json configurations_json() {
  namespace sr = sphfem_run;
  using sr::Family;
  nlohmann::ordered_json all = nlohmann::ordered_json::array();
  for (const sr::ConfigurationInfo& c : sr::configurations()) {
    auto at = [&](Family f) { return c.choice[static_cast<std::size_t>(f)]; };
    nlohmann::ordered_json j;
    j["name"] = std::string(c.name);
    j["description"] = c.description;
    j["kernel"] = sc::to_string(static_cast<sc::KernelType>(at(Family::kernel)));
    j["eos"] = sc::to_string(static_cast<sc::EosType>(at(Family::eos)));
    j["fluid_integrator"] = sc::to_string(static_cast<sc::FluidIntegrator>(at(Family::fluid_integrator)));
    j["diffusion"] = at(Family::diffusion) != 0;
    j["viscosity"] = sc::to_string(static_cast<sc::ViscosityModel>(at(Family::viscosity)));
    j["element"] = std::string(sphfem_run::element_name(at(Family::element)));
    j["structure"] = sc::to_string(static_cast<sc::StructureIntegrator>(at(Family::structure_integrator)));
    j["damped"] = at(Family::damping) != 0;
    all.push_back(j);
  }
  return all;
}

/// A CLI11 check: the value is a finite number > 0 (a time in s), with a message that
/// says so (CLI::PositiveNumber's names the largest double).
std::string positive_seconds(const std::string& v) {
  std::size_t used = 0;
  double x = 0;
  try {
    x = std::stod(v, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != v.size() || !std::isfinite(x) || !(x > 0)) return cat("must be a time in s, finite and > 0 (got \"", v, "\")");
  return {};
}

/// Reads the command line (CLI11: --help, types, ranges). Returns the exit status
/// when the program should stop here (0 after --help, 1 after a bad option).
std::optional<int> parse(int argc, char** argv, Cli& c) {
  CLI::App app{"sphfem-run: runs a scene (format: docs/scenes.md; default examples/scenes/quick_plate.json) and writes\n"
               "summary.json, tip.csv, pressure.csv, energy.csv, front.csv, gauges.csv, contact.csv, ParaView series\n"
               "(<fluid_folder>.pvd, <structure_folder>.pvd), PNG plots and checkpoint.bin (--checkpoint-every,\n"
               "--checkpoint-at, a signal; read by --resume; on MPI ranks checkpoint.rRRRRRR.ckpt per rank) into --out.\n"
               "Started by mpirun it runs on MPI ranks (docs/scenes.md, \"On MPI ranks\").\n"
               "Exit status: 0 done; 1 bad input (nothing written), an unstable run, a failed write, or a failed --quick\n"
               "check; 128 + N when stopped by signal N (SIGINT, SIGTERM: the step in flight ends, a checkpoint and\n"
               "every output are written).",
               "sphfem-run"};
  app.add_option("scene", c.scene, "the scene file (JSON)");
  app.add_option("--out", c.out, "output folder (default out/<scene name>)")->check([](const std::string& v) {
    return v.empty() ? std::string("must be a non-empty path") : std::string();
  });
  app.add_flag("--quick", c.quick,
               "the scene's quick form (coarser dx, short end time) and enforce the checks: action = reaction every "
               "step, no particle deeper than 0.5 dx in a plate, none crossing the plate's outline or inside it "
               "(followed by id)");
  app.add_option("--threads", c.threads, "OpenMP threads (default: OpenMP's)")->check(CLI::Range(1, 4096));
  app.add_option("--end-time", c.end_time, "simulated time, s (overrides numerics.end_time, also with --quick)")
      ->check(CLI::PositiveNumber);
  app.add_option("--flush-every", c.flush_every,
                 "append to the CSVs at least every S wall seconds (default 30; also at every frame), so an "
                 "interrupted run leaves them complete up to then (summary.json is written at the end only)")
      ->check(CLI::PositiveNumber);
  app.add_option("--energy-tolerance", c.energy_tolerance,
                 "stop a coupled run whose fluid + structure energy grows by more than F times the energy the fluid "
                 "can release (contact::CoupledMonitor, checked every 10 steps; default 0.05; 0: only report the "
                 "growth in summary.json)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--perturb", c.perturb,
                 "move each initial particle by F dx (F in [0, 0.1]) in a direction fixed by its id: does an output "
                 "depend on round-off-sized changes of the start?")
      ->check(CLI::Range(0.0, 0.1));
  bool no_plots = false;
  app.add_flag("--no-plots", no_plots, "do not call scripts/plot_run.py");
  app.add_option("--max-memory", c.max_memory,
                 "refuse, before anything is built, a scene whose estimated peak memory is above this (bytes, or "
                 "with a unit: 8GB, 512MB; default: 80 % of the memory available at the start)")
      ->transform(CLI::AsSizeValue(false));
  app.add_option("--max-output", c.max_output,
                 "refuse a scene that would write more than this into --out (bytes or with a unit; default: 90 % of "
                 "the free space there)")
      ->transform(CLI::AsSizeValue(false));
  app.add_option("--checkpoint-every", c.checkpoint_every,
                 "write a checkpoint (<out>/checkpoint.bin: the whole state, for --resume) at least every S wall "
                 "seconds, at a step boundary")
      ->check(positive_seconds);
  app.add_option("--checkpoint-at", c.checkpoint_at,
                 "write a checkpoint at the first step boundary at or after simulated time T (s, below the end "
                 "time); may be given several times or as a list: 0.1,0.2")
      ->delimiter(',')
      ->check(positive_seconds);
  app.add_option("--resume", c.resume,
                 "continue the run whose checkpoint is DIR/checkpoint.bin (same scene file and --quick, --end-time, "
                 "--perturb; written by a checkpoint option or a stop by SIGINT/SIGTERM; on MPI ranks each rank's "
                 "DIR/checkpoint.rRRRRRR.ckpt, on the rank count that wrote them); --out defaults to DIR")
      ->check(CLI::ExistingDirectory);
  app.add_option("--cuts", c.cuts,
                 "on MPI ranks, cut space into slabs along the tank's longest axis (slabs, the default) or into boxes "
                 "by recursive bisection (bisection: less halo from about 4 ranks on, up to 8 neighbours in 2-D and "
                 "26 in 3-D); a resumed run must use the same; no effect in one process")
      ->check(CLI::IsMember({"slabs", "bisection"}));
  app.add_option("--balance", c.balance,
                 "on MPI ranks, rebalance the regions by measured compute time (work, the default) or by particle count "
                 "(count: a run repeats bit for bit, and a resumed run equals the uninterrupted one); no effect in "
                 "one process")
      ->check(CLI::IsMember({"work", "count"}));
  app.add_option("--list-configurations", c.list,
                 "print the compiled configurations and exit: as text (the default) or as JSON (the scene values "
                 "each one fixes)")
      ->expected(0, 1)
      ->default_str("text")
      ->check(CLI::IsMember({"text", "json"}));
  app.footer("Configurations (chosen from the scene's numerics and plates; docs/scenes.md, \"Configurations\"):\n" +
             sphfem_run::configuration_list());
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // On MPI ranks rank 0 alone prints the help or the error.
    const int rc = mpi_rank == 0 ? app.exit(e) : e.get_exit_code();
    return rc == 0 ? 0 : 1;
  }
  c.plots = !no_plots;
  if (app.count("--list-configurations") > 0) {
    if (mpi_rank != 0) return 0;
    if (c.list.empty()) c.list = "text";
    if (c.list == "json")
      std::cout << configurations_json().dump(2) << '\n';
    else
      std::cout << sphfem_run::configuration_list();
    return 0;
  }
  return std::nullopt;
}

/// The largest resident set of this process so far, bytes (getrusage).
double peak_resident_bytes() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return 1024.0 * static_cast<double>(u.ru_maxrss);  // Linux: kB
}

/// Bytes of the files under `dir`.
double bytes_under(const fs::path& dir) {
  double b = 0;
  std::error_code ec;
  for (auto it = fs::recursive_directory_iterator(dir, ec); !ec && it != fs::recursive_directory_iterator(); it.increment(ec))
    if (it->is_regular_file(ec)) b += static_cast<double>(it->file_size(ec));
  return b;
}

nlohmann::ordered_json summary(const sphfem::scenes::Scene& s, const sphfem_run::RunResult& r, const Cli& cli,
                               const sphfem_run::Budget& budget, double output_bytes) {
  nlohmann::ordered_json j;
  auto or_null = [](bool has, double v) { return has ? nlohmann::ordered_json(v) : nlohmann::ordered_json(nullptr); };
  const bool plates = !s.plates.empty();
  const bool tip = plates && s.probes.plate_tip;
  // The crossing detector follows particles against a 2-D outline: none in 3-D.
  const bool crossing = plates && s.dimension == 2;
  j["name"] = s.name;
  j["dimension"] = s.dimension;
  // Energies and forces per metre of depth in 2-D, whole in 3-D.
  j["energy_unit"] = s.dimension == 3 ? "J" : "J/m";
  j["configuration"] = r.configuration;
  j["completed"] = r.completed;
  if (!r.completed) j["error"] = r.error;
  j["stopped_by_signal"] = r.stopped_by_signal != 0 ? nlohmann::ordered_json(r.stopped_by_signal) : nlohmann::ordered_json(nullptr);
  j["quick"] = cli.quick;
  j["scene_file"] = cli.scene.string();
  j["particles"] = r.particles;
  j["elements"] = r.elements;
  j["structure_walls"] = r.structure_walls;
  j["nodes"] = r.nodes;
  j["dx_m"] = s.dx;
  j["h_m"] = r.h_m;
  j["sound_speed_m_s"] = r.sound_speed_m_s;
  j["dt_min_s"] = r.dt_min_s;
  j["dt_max_s"] = r.dt_max_s;
  j["steps"] = r.steps;
  j["simulated_time_s"] = r.simulated_time_s;
  j["wall_time_s"] = r.wall_time_s;
  j["particle_steps_per_second"] = r.particle_steps_per_second;
  j["csv_flushes"] = r.flushes;
  j["csv_flush_wall_s"] = r.flush_wall_s;
  j["threads"] = r.threads;
  j["natural_frequencies_hz"] = r.natural_frequencies_hz;
  j["rayleigh_alpha0_per_s"] = r.alpha0;
  j["rayleigh_alpha1_s"] = r.alpha1;
  j["plate_rayleigh_alpha0_per_s"] = r.plate_alpha0;
  j["plate_rayleigh_alpha1_s"] = r.plate_alpha1;
  j["peak_tip_displacement_m"] = or_null(tip, r.peak_tip_displacement_m);
  j["peak_tip_time_s"] = or_null(tip, r.peak_tip_time_s);
  j["peak_tip_ux_m"] = or_null(tip, r.peak_tip_ux_m);
  j["peak_tip_uy_m"] = or_null(tip, r.peak_tip_uy_m);
  j["peak_tip_uz_m"] = or_null(tip && s.dimension == 3, r.peak_tip_uz_m);
  j["peak_pressure_Pa"] = or_null(r.has_pressure, r.peak_pressure_Pa);
  j["peak_pressure_height_m"] = or_null(r.has_pressure, r.peak_pressure_height_m);
  j["peak_pressure_x_m"] = or_null(r.has_pressure, r.peak_pressure_x_m);
  j["peak_pressure_time_s"] = or_null(r.has_pressure, r.peak_pressure_time_s);
  j["energy_transferred_J"] = or_null(plates, r.energy_transferred_J);
  j["final_plate_kinetic_J"] = or_null(plates, r.final_kinetic_J);
  j["final_plate_strain_J"] = or_null(plates, r.final_strain_J);
  j["final_plate_dissipated_J"] = or_null(plates, r.final_dissipated_J);
  j["final_plate_algorithmic_J"] = or_null(plates, r.final_algorithmic_J);
  j["plate_load_work_J"] = or_null(plates, r.load_work_J);
  j["peak_plate_energy_J"] = or_null(plates, r.peak_plate_energy_J);
  j["energy_balance_residual_J"] = or_null(plates, r.energy_balance_residual_J);
  j["peak_high_mode_kinetic_J"] = or_null(plates, r.peak_high_mode_kinetic_J);
  j["max_penetration_m"] = or_null(plates, r.max_penetration_m);
  j["max_penetration_over_dx"] = or_null(plates, r.max_penetration_over_dx);
  j["max_penetration_time_s"] = or_null(plates, r.max_penetration_time_s);
  j["max_particles_inside"] = r.max_particles_inside;
  j["solid_crossings"] = or_null(!s.solids.empty(), static_cast<double>(r.solid_crossings));
  j["plate_crossings"] = or_null(crossing, static_cast<double>(r.crossings));
  j["particle_steps_inside_by_id"] = or_null(crossing, static_cast<double>(r.inside_by_id));
  j["first_crossing_time_s"] = or_null(crossing && r.crossings > 0, r.first_crossing_time_s);
  j["first_crossing_particle_id"] = or_null(crossing && r.crossings > 0, static_cast<double>(r.first_crossing_id));
  j["max_action_reaction_residual_N"] = or_null(plates, r.max_action_reaction_N);
  j["max_action_reaction_residual_relative"] = or_null(plates, r.max_action_reaction_rel);
  j["peak_contact_force_N"] = or_null(plates, r.peak_contact_force_N);
  j["max_contacts"] = r.max_contacts;
  j["unconverged_contact_steps"] = r.unconverged_steps;
  j["newton_stalled_steps"] = r.newton_stalled_steps;
  j["max_energy_growth_fraction"] = or_null(plates, r.max_energy_excess);
  j["max_structure_energy_creation_fraction"] = or_null(plates, r.max_structure_excess);
  j["energy_monitor_scale_J"] = or_null(plates, r.energy_scale_J);
  j["energy_tolerance"] = cli.energy_tolerance;
  j["estimated_memory_bytes"] = budget.memory_bytes;
  j["peak_resident_bytes"] = peak_resident_bytes();
  j["estimated_output_bytes"] = budget.output_bytes;
  j["output_bytes"] = output_bytes;
  j["perturb_over_dx"] = cli.perturb;
  j["checkpoints_written"] = r.checkpoints;
  j["resumed_at_s"] = r.resumed_at_s >= 0 ? nlohmann::ordered_json(r.resumed_at_s) : nlohmann::ordered_json(nullptr);
  j["ranks"] = r.ranks;
  j["balance"] = cli.balance;
  j["cuts"] = cli.cuts;
  j["halo_bytes_per_step"] = r.halo_bytes_per_step;
  j["exchange_wall_s_per_step"] = r.exchange_s_per_step;
  j["load_imbalance"] = r.load_imbalance;
  j["halo_particles_max"] = r.halo_particles_max;
  j["rebalances"] = r.rebalances;
  j["scene"] = nlohmann::ordered_json::parse(sphfem::scenes::to_json(s).dump());
  return j;
}

}  // namespace

/// Reads and checks (format, scene, checksum; on ranks the rank, the rank count and
/// the cuts it holds against `cuts`, the --cuts value) the checkpoint this process
/// resumes from, before any work. Throws `std::runtime_error` naming the file and
/// the rule (on ranks: on every rank).
std::string read_resume_state(const fs::path& dir, const fs::path& file, std::uint64_t hash, const MpiSession& mpi,
                              const std::string& cuts) {
  std::string failure, state;
  try {
    state = sphfem::io::read_checkpoint(file, hash);
    if (mpi.active()) {
      // A rank's checkpoint starts with the rank and the rank count that wrote it, then
      // how space was cut (mpi::DistributedFluid::serialize: 0 slabs, 1 bisection).
      sphfem::io::CheckpointReader ar(state, file);
      int ranks = 0, rank = 0, kind = 0;
      ar(ranks, rank, kind);
      const std::string written = kind == 0 ? "slabs" : "bisection";
      if (ranks != mpi_ranks || rank != mpi_rank)
        failure = cat("sphfem-run: checkpoint ", file.string(), " holds rank ", rank, " of ", ranks,
                      " ranks: resume it under mpirun -np ", ranks, " (this run has ", mpi_ranks, ")");
      else if (written != cuts)
        failure = cat("sphfem-run: checkpoint ", file.string(), " was cut by ", written, ": resume it with --cuts ",
                      written, " (this run has --cuts ", cuts, ")");
    }
  } catch (const std::exception& e) {
    failure = cat("sphfem-run: ", e.what());
    // The other kind of checkpoint in the folder: say so.
    if (!fs::exists(file) && mpi.active() && fs::exists(sphfem_run::checkpoint_path(dir, false, 0)))
      failure += " (the folder holds one process's checkpoint.bin: resume it without mpirun)";
    if (!fs::exists(file) && !mpi.active() && fs::exists(sphfem_run::checkpoint_path(dir, true, 0)))
      failure += " (the folder holds checkpoints of MPI ranks: resume them under mpirun, on the rank count that wrote them)";
  }
  mpi.agree(failure);
  return state;
}

/// The program, after MPI (if any) is up; returns the exit status. Throws on bad
/// input and on failures (main prints them).
int run_main(int argc, char** argv, const MpiSession& mpi) {
  Cli cli;
  if (const std::optional<int> stop = parse(argc, argv, cli)) return *stop;
  // Everything is read, validated and chosen before anything is built or written.
  sphfem::scenes::Scene scene = sphfem::scenes::load_scene(cli.scene);
  if (cli.quick) scene = sphfem::scenes::quick_version(scene);
  if (cli.end_time > 0) {
    scene.numerics.end_time = cli.end_time;
    sphfem::scenes::validate(scene);
  }
  for (double t : cli.checkpoint_at)
    if (!(t < scene.numerics.end_time))
      throw std::invalid_argument(cat("sphfem-run: --checkpoint-at ", t, " must lie before the end time ",
                                      scene.numerics.end_time, " s (numerics.end_time, --end-time)"));
  std::sort(cli.checkpoint_at.begin(), cli.checkpoint_at.end());
  const sphfem_run::ConfigurationInfo& config = sphfem_run::select_configuration(scene);
  const bool three = scene.dimension == 3;
  if (three && mpi.active())
    throw std::invalid_argument(cat("sphfem-run: ", cli.scene.string(),
                                    " is a 3-D scene, which runs in one process only (not on MPI ranks): run it "
                                    "without mpirun"));
  const bool root = mpi_rank == 0;  // writes summary.json and the plots, and prints
  const fs::path out_dir = !cli.out.empty() ? cli.out : !cli.resume.empty() ? cli.resume : fs::path("out") / scene.name;
  // A checkpoint to resume from is read and checked (format, scene, checksum) before any work.
  const std::uint64_t hash = scene_hash(scene, cli.perturb);
  std::optional<std::string> resume_state;
  const fs::path resume_file = sphfem_run::checkpoint_path(cli.resume, mpi.active(), mpi_rank);
  if (!cli.resume.empty()) resume_state = read_resume_state(cli.resume, resume_file, hash, mpi, cli.cuts);
  const sphfem_run::Budget budget =
      sphfem_run::estimate_budget(scene, cli.checkpoint_every > 0 || !cli.checkpoint_at.empty() || !cli.resume.empty());
  {
    const double avail = sphfem_run::available_memory_bytes(), disk = sphfem_run::free_disk_bytes(out_dir);
    const double inf = std::numeric_limits<double>::infinity();
    sphfem_run::check_budget(
        budget, {.max_memory_bytes = cli.max_memory > 0 ? static_cast<double>(cli.max_memory) : avail > 0 ? 0.8 * avail : inf,
                 .max_output_bytes = cli.max_output > 0 ? static_cast<double>(cli.max_output) : disk > 0 ? 0.9 * disk : inf});
  }
  if (cli.threads > 0) sphfem::set_num_threads(cli.threads);
  // SIGINT / SIGTERM end the run after the step in flight, with every output
  // written; a file-size limit (SIGXFSZ) becomes a failed write that names the file.
  std::signal(SIGINT, request_stop);
  std::signal(SIGTERM, request_stop);
  std::signal(SIGXFSZ, SIG_IGN);
  sphfem_run::RunOptions o{.out = out_dir, .quick = cli.quick,
                             .flush_s = cli.flush_every, .energy_tolerance = cli.energy_tolerance,
                             .perturb_over_dx = cli.perturb, .stop_request = &stop_signal,
                             .checkpoint_every_s = cli.checkpoint_every, .checkpoint_at = cli.checkpoint_at,
                             .scene_hash = hash, .resume = std::move(resume_state), .resume_file = resume_file,
                             .balance_by_count = cli.balance == "count", .bisection = cli.cuts == "bisection"};

  if (root) {
    std::printf("sphfem-run: %s%s, configuration %s, dx = %g m, until t = %g s, ", scene.name.c_str(),
                cli.quick ? " (quick)" : "", std::string(config.name).c_str(), scene.dx, scene.numerics.end_time);
    if (mpi.active()) std::printf("%d MPI rank(s) x ", mpi_ranks);
    std::printf("%d thread(s) -> %s\n", sphfem::num_threads(), o.out.string().c_str());
    if (scene.tank.structure_walls && !scene.plates.empty())
      std::printf("  structure walls: the tank's solid walls hold the plates' nodes (penalty 1000 E)\n");
    std::fflush(stdout);
  }
  sphfem_run::RunResult r;
  try {
    r = mpi.active() ? config.run_distributed(scene, o) : three ? config.run_3d(scene, o) : config.run(scene, o);
  } catch (const sphfem::io::CheckpointError& e) {
    throw std::runtime_error(cat("sphfem-run: ", e.what()));
  }
  if (!root) return r.completed ? 0 : r.stopped_by_signal != 0 ? 128 + r.stopped_by_signal : 1;

  const double written = bytes_under(o.out);
  try {
    sphfem::io::write_atomically(o.out / "summary.json",
                                 [&](std::ostream& os) { os << summary(scene, r, cli, budget, written).dump(2) << '\n'; });
  } catch (const std::exception& e) {
    // The run's own error, if any, is the one to report first.
    if (!r.completed) std::cerr << r.error << '\n';
    throw;
  }
  std::printf("sphfem-run: %s: %lld particles, %lld elements, %lld steps to t = %.4g s in %.1f s wall (%.3g particle-steps/s, "
              "%d thread(s))\n",
              r.completed ? "done" : "STOPPED", r.particles, r.elements, r.steps, r.simulated_time_s, r.wall_time_s,
              r.particle_steps_per_second, r.threads);
  std::printf("  CSVs flushed %lld times during the run, %.3f s wall in all (%.2f %% of the run)\n", r.flushes,
              r.flush_wall_s, r.wall_time_s > 0 ? 100 * r.flush_wall_s / r.wall_time_s : 0.0);
  if (mpi.active())
    std::printf("  %d MPI rank(s) x %d thread(s), %s: %.3g bytes sent per step (all ranks), exchange %.3g ms per step, "
                "compute imbalance %.1f %% (max/mean - 1), largest halo %lld particles, %d rebalance(s)\n",
                r.ranks, r.threads, cli.cuts.c_str(), r.halo_bytes_per_step, 1e3 * r.exchange_s_per_step,
                100 * r.load_imbalance, r.halo_particles_max, r.rebalances);
  if (!scene.plates.empty()) {
    std::printf("  natural frequencies (dry):");
    for (double f : r.natural_frequencies_hz) std::printf(" %.2f", f);
    std::printf(" Hz; Rayleigh alpha0 = %.4g 1/s, alpha1 = %.4g s", r.alpha0, r.alpha1);
    for (std::size_t k = 1; k < r.plate_alpha0.size(); ++k)
      std::printf("; plate %zu: %.4g 1/s, %.4g s", k, r.plate_alpha0[k], r.plate_alpha1[k]);
    std::printf("\n");
    if (scene.probes.plate_tip)
      std::printf("  peak tip displacement %.4g mm at t = %.4f s\n", 1e3 * r.peak_tip_displacement_m, r.peak_tip_time_s);
    const char* per = three ? "" : "/m";
    std::printf("  energy transferred to the structure %.4g J%s; deepest particle %.3g dx (t = %.4f s); "
                "max |F_fluid + F_structure| = %.3g N%s (relative %.2e); %lld unconverged contact steps; %lld structure steps with a stalled Newton residual\n",
                r.energy_transferred_J, per, r.max_penetration_over_dx, r.max_penetration_time_s, r.max_action_reaction_N,
                per, r.max_action_reaction_rel, r.unconverged_steps, r.newton_stalled_steps);
    if (three)
      std::printf("  most particles inside the plate after a step (nearest face): %lld\n", r.max_particles_inside);
    else
      std::printf("  particles followed by id: %lld crossings of the plate, %lld particle-steps inside it\n", r.crossings,
                  r.inside_by_id);
    char tol[32] = "off";
    if (cli.energy_tolerance > 0) std::snprintf(tol, sizeof tol, "%g %%", 100 * cli.energy_tolerance);
    std::printf("  largest growth of fluid + structure energy %.3g %% of the %.4g J the fluid can release "
                "(tolerance %s)\n",
                100 * r.max_energy_excess, r.energy_scale_J, tol);
  }
  if (r.has_pressure)
    std::printf("  peak wall pressure %.4g Pa at %s = %.3g m, t = %.4f s\n", r.peak_pressure_Pa, three ? "z" : "y",
                r.peak_pressure_height_m, r.peak_pressure_time_s);
  std::fflush(stdout);

  if (cli.plots) {
    const std::string cmd = cat("/usr/bin/python3 \"", SPHFEM_SOURCE_DIR, "/scripts/plot_run.py\" \"", o.out.string(), "\"");
    if (std::system(cmd.c_str()) != 0) std::fprintf(stderr, "sphfem-run: warning: plotting failed (%s)\n", cmd.c_str());
  }
  if (!r.completed) {
    std::cerr << r.error << '\n';
    return r.stopped_by_signal != 0 ? 128 + r.stopped_by_signal : 1;
  }
  if (cli.quick && !scene.plates.empty()) {
    bool ok = true;
    if (r.max_penetration_over_dx > 0.5) {
      std::cerr << "sphfem-run: check failed: a particle ended a step " << r.max_penetration_over_dx
                << " dx inside the structure (bound 0.5 dx)\n";
      ok = false;
    }
    if (three && r.max_particles_inside > 0) {
      std::cerr << "sphfem-run: check failed: " << r.max_particles_inside
                << " particles ended a step inside the plate (nearest face; bound 0)\n";
      ok = false;
    }
    if (r.crossings > 0 || r.inside_by_id > 0) {
      std::cerr << "sphfem-run: check failed: " << r.crossings << " crossings of the plate (first at t = "
                << r.first_crossing_time_s << " s, particle id " << r.first_crossing_id << ") and " << r.inside_by_id
                << " particle-steps inside it, followed by id (bound 0)\n";
      ok = false;
    }
    if (r.max_action_reaction_rel > 1e-9) {
      std::cerr << "sphfem-run: check failed: action != reaction, max |F_fluid + F_structure| / max(|F_fluid|, 1 N) = "
                << r.max_action_reaction_rel << " (bound 1e-9)\n";
      ok = false;
    }
    if (!ok) return 1;
    std::printf("sphfem-run: checks passed (action = reaction to %.1e, deepest particle %.3g dx <= 0.5 dx, %s)\n",
                r.max_action_reaction_rel, r.max_penetration_over_dx,
                three ? "no particle ended a step inside the plate (nearest face)"
                      : "no particle crossed the plate or ended a step inside it");
  }
  return 0;
}

int main(int argc, char** argv) {
  std::optional<MpiSession> mpi;
  int status = 1;
  bool alone = false;  // a failure only this rank met
  try {
    mpi.emplace(argc, argv);
    status = run_main(argc, argv, *mpi);
  } catch (const std::exception& e) {
    // On MPI ranks the bad input and the failures the ranks agree on are the same on
    // every rank: rank 0 prints them; another rank prints what only it met.
    const bool shared = dynamic_cast<const std::invalid_argument*>(&e) || dynamic_cast<const std::runtime_error*>(&e);
    if (mpi_rank == 0)
      std::cerr << e.what() << '\n';
    else if (!shared)
      std::cerr << "sphfem-run [rank " << mpi_rank << "]: " << e.what() << '\n';
    alone = !shared;
    status = 1;
  }
  if (mpi) mpi->end(status, alone);
  return status;
}
