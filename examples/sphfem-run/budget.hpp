#pragma once
/// \file
/// What a scene will cost `sphfem-run` before anything is allocated: the peak
/// memory (particles with their neighbour lists, mirror ghosts, the plate's sparse
/// factorisation and its dense modal analysis, the CSV rows not yet flushed) and
/// the volume written (VTU frames, CSV rows). `check_budget` refuses a scene above
/// the limits, naming the estimate, its largest part and the keys to change. The
/// per-item sizes are for 2-D in double (a 3-D scene counts its particles, pairs,
/// wall images and plate dofs in 3-D with the same sizes per item); docs/reliability.md
/// compares the estimate with the measured peak of real runs.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <system_error>

#include <sphfem/contact/reservation.hpp>
#include <sphfem/core/error.hpp>
#include <sphfem/scenes/scene.hpp>

namespace sphfem_run {

/// The runner flushes its CSV logs at least every this many samples, so that the
/// rows held in memory are bounded whatever the frame rate and the wall time.
inline constexpr long long csv_flush_rows = 4096;

/// The estimate of one run, bytes (and its counts).
struct Budget {
  double particles = 0;         ///< fluid particles at the start
  double ghosts = 0;            ///< mirror ghosts and wall particles, at most (every wall wetted to the support)
  double plate_dofs = 0;        ///< structural degrees of freedom (2 per node, before clamping)
  double fluid_bytes = 0;       ///< particles, packed copies, neighbour lists, scatter, ghosts
  double structure_bytes = 0;   ///< sparse matrices and factorisation of the plate
  double contact_bytes = 0;     ///< the contact solve's storage, reserved for the plate's whole boundary
  double modal_bytes = 0;       ///< the dense generalised eigen-analysis of the dry plate (natural frequencies)
  double series_bytes = 0;      ///< the CSV rows held in memory between flushes
  double checkpoint_bytes = 0;  ///< one checkpoint, in memory and on disk (a run that writes or resumes one), else 0
  double memory_bytes = 0;      ///< peak resident memory, all of the above plus the program's own
  double frames = 0;            ///< VTU frames (fluid and structure each)
  double sample_rows = 0;       ///< rows of each CSV series
  double output_bytes = 0;      ///< bytes written to --out
};

/// Limits `check_budget` enforces, bytes (> 0).
struct BudgetLimits {
  double max_memory_bytes = 0;  ///< refuse a scene whose `memory_bytes` is above this
  double max_output_bytes = 0;  ///< refuse a scene whose `output_bytes` is above this
};

namespace budget_detail {

// Sizes per item (docs/reliability.md, "Memory and output estimates", checks them).
inline constexpr double program_bytes = 6e6;         ///< resident size of sphfem-run before the scene
inline constexpr double particle_bytes = 600;        ///< per particle, besides its listed pairs
inline constexpr double pair_bytes = 20 * 1.3;       ///< per listed pair (id, ∇W/r, r), with the lists' growth slack
inline constexpr double ghost_bytes = 120;           ///< per mirror ghost (packed copy, cell entry, source)
inline constexpr double vtu_particle_bytes = 76;     ///< per particle and fluid frame
inline constexpr double csv_value_bytes = 8;         ///< per value of a series in memory
inline constexpr double csv_text_bytes = 14;         ///< per value written (10 significant digits and a comma)
inline constexpr double checkpoint_particle_bytes = 150;  ///< per particle in a checkpoint (fields, integrator, crossing state)

/// Support radius over h of a scene kernel.
[[nodiscard]] inline double support(sphfem::scenes::KernelType k) {
  return k == sphfem::scenes::KernelType::quintic ? 3.0 : 2.0;
}

}  // namespace budget_detail

/// The estimate for scene `s` (valid). Counts as the builders do: particles on the
/// lattice of each water block, `(nx + 1)(ny + 1)` nodes per plate. `checkpoints`:
/// the run writes checkpoints or resumes one, and holds one in memory (a stop by
/// signal also writes one, which a run without checkpoint options is not budgeted for).
[[nodiscard]] inline Budget estimate_budget(const sphfem::scenes::Scene& s, bool checkpoints = false) {
  using namespace budget_detail;
  namespace sc = sphfem::scenes;
  Budget b;
  const bool three = s.dimension == 3;
  const auto cells = [&](double extent) { return std::floor(extent / s.dx + 1e-6); };
  for (const sc::Rect& w : s.water) b.particles += cells(w.width) * cells(w.height) * (three ? cells(w.depth) : 1.0);
  const double radius = support(s.numerics.kernel) * s.numerics.h_over_dx;  // in dx
  // Half of the neighbours inside the support (each pair is listed once), plus the
  // ghosts inside it for the particles next to a wall.
  const double pairs = three ? 4.18879 * radius * radius * radius / 2 : 3.14159 * radius * radius / 2;
  const sc::Edges& walls = s.tank.walls;
  // The walls' length in 2-D; in 3-D their area over dx, so that over dx it counts sites.
  const double d = three ? s.tank.depth / s.dx : 1.0;
  const double wall_length = ((walls.bottom ? s.tank.width : 0) + (walls.top ? s.tank.width : 0) +
                              (walls.left ? s.tank.height : 0) + (walls.right ? s.tank.height : 0)) * d +
                             (three ? (double(walls.front) + double(walls.back)) * s.tank.width * s.tank.height / s.dx : 0.0);
  // A solid's wall particles: its perimeter, the same layers deep (their images
  // across a mirror wall are within this for a solid on the floor).
  double solid_length = 0;
  for (const sc::Solid& so : s.solids)
    for (std::size_t k = 0; k < so.vertices.size(); ++k) {
      const sc::Point& a = so.vertices[k];
      const sc::Point& c = so.vertices[(k + 1) % so.vertices.size()];
      solid_length += std::hypot(c[0] - a[0], c[1] - a[1]);
    }
  b.ghosts = std::min(b.particles * 4, wall_length / s.dx * std::ceil(radius)) + solid_length / s.dx * std::ceil(radius);
  b.fluid_bytes = b.particles * (particle_bytes + pairs * pair_bytes) + b.ghosts * (ghost_bytes + 2 * pairs * 4);
  double free_dofs = 0, boundary_dofs = 0;
  for (const sc::Plate& p : s.plates) {
    if (three) {
      // Hexahedra: 3 dofs a node; K, M and the tangent with 27 × 3 entries a row; the
      // LDLT factor's fill about the two smaller grid sides' node count a row.
      std::array<double, 3> n{static_cast<double>(p.nx), static_cast<double>(p.ny), static_cast<double>(p.nd)};
      std::sort(n.begin(), n.end());
      const double nodes = (n[0] + 1) * (n[1] + 1) * (n[2] + 1);
      b.plate_dofs += 3 * nodes;
      b.structure_bytes += 3 * nodes * (3 * 81 * 12 + 3 * (n[0] + 2) * (n[1] + 2) * 12);
      free_dofs += 3 * nodes;  // the clamped faces' nodes counted too: an upper bound
      boundary_dofs += 3 * 2 * ((n[0] + 1) * (n[1] + 1) + (n[1] + 1) * (n[2] + 1) + (n[0] + 1) * (n[2] + 1));
      continue;
    }
    const double nodes = static_cast<double>(p.nx + 1) * static_cast<double>(p.ny + 1);
    b.plate_dofs += 2 * nodes;
    // K, M and the tangent (18 entries per row: 9 nodes × 2 of a quad patch, value
    // and index), the LDLT factor with the fill of the band (2 (nx + 2) per row).
    const double band = 2.0 * static_cast<double>(std::min(p.nx, p.ny) + 2);
    b.structure_bytes += 2 * nodes * (3 * 18 * 12 + band * 12);
    const double nx = static_cast<double>(p.nx), ny = static_cast<double>(p.ny);
    const sc::Edges& c = p.clamped;
    const double clamped_rows = double(c.bottom) + double(c.top), clamped_columns = double(c.left) + double(c.right);
    const double clamped_nodes =
        clamped_rows * (nx + 1) + clamped_columns * (ny + 1) - clamped_rows * clamped_columns;  // corners once
    free_dofs += 2 * (nodes - clamped_nodes);
    boundary_dofs += 4 * (nx + ny);
  }
  // The contact solve's storage, reserved for every boundary dof of the one mesh
  // that holds every plate (ContactMechanics::reserve).
  b.contact_bytes = sphfem::contact::reservation_bytes(b.plate_dofs, free_dofs, boundary_dofs, 8.0);
  // GeneralizedSelfAdjointEigenSolver: K and M dense, the Cholesky factor of M, the
  // reduced matrix, the eigenvectors and the tridiagonalisation's work: six n².
  b.modal_bytes = s.plates.empty() ? 0 : 6 * 8 * b.plate_dofs * b.plate_dofs;
  const double t_end = s.numerics.end_time;
  b.sample_rows = std::floor(t_end * s.probes.rate_hz) + 2;
  const double probe_columns = static_cast<double>(s.probes.pressure.size());
  double columns = 0;  // CSV columns written per sample, over every series
  if (!s.probes.pressure.empty()) columns += 2 * (1 + probe_columns);  // sensor and point series
  if (!s.probes.water_gauges.empty()) columns += 1 + static_cast<double>(s.probes.water_gauges.size());
  if (s.probes.surge_front) columns += 2;
  if (!s.plates.empty()) columns += three ? 4 + 9 + 6 : 3 + 9 + 5;  // tip, energy, contact
  if (!s.solids.empty()) columns += 1 + 3 * static_cast<double>(s.solids.size());  // loads on the solids
  b.series_bytes = std::min(b.sample_rows, static_cast<double>(csv_flush_rows)) * columns * csv_value_bytes;
  // A checkpoint: the particles' state, the structure's matrices and vectors, and
  // the CSVs' text (not the contact storage: working space). It is built in one
  // archive string (its capacity beyond the size is never touched, so not
  // resident) and written as one file.
  if (checkpoints)
    b.checkpoint_bytes =
        b.particles * checkpoint_particle_bytes + b.structure_bytes + b.sample_rows * columns * csv_text_bytes;
  b.memory_bytes =
      program_bytes + b.fluid_bytes + b.structure_bytes + b.contact_bytes + b.modal_bytes + b.series_bytes +
      b.checkpoint_bytes;
  // One frame per 1/fps from t = 0, and the last step's (a run ends with a frame).
  b.frames = s.output.frames_per_second > 0 ? std::floor(t_end * s.output.frames_per_second) + 2 : 0;
  b.output_bytes = b.frames * (b.particles * vtu_particle_bytes + 2 * 1024 + b.plate_dofs * 40) +
                   b.sample_rows * columns * csv_text_bytes + b.checkpoint_bytes;
  return b;
}

/// The memory the system can give now, bytes (`MemAvailable` of /proc/meminfo;
/// 0 when it cannot be read).
[[nodiscard]] inline double available_memory_bytes() {
  std::ifstream is("/proc/meminfo");
  std::string key;
  double kb = 0;
  std::string unit;
  while (is >> key >> kb >> unit)
    if (key == "MemAvailable:") return kb * 1024;
  return 0;
}

/// Free space on the file system that will hold `out` (its nearest existing
/// parent), bytes (0 when unknown).
[[nodiscard]] inline double free_disk_bytes(std::filesystem::path out) {
  std::error_code ec;
  out = std::filesystem::absolute(out, ec);
  while (!out.empty() && !std::filesystem::exists(out, ec)) out = out.parent_path();
  const auto sp = std::filesystem::space(out.empty() ? std::filesystem::path(".") : out, ec);
  return ec ? 0.0 : static_cast<double>(sp.available);
}

/// Bytes as text (`3.2 GB`).
[[nodiscard]] inline std::string show_bytes(double b) {
  char t[32];
  if (b >= 1e9) std::snprintf(t, sizeof t, "%.3g GB", b / 1e9);
  else if (b >= 1e6) std::snprintf(t, sizeof t, "%.3g MB", b / 1e6);
  else std::snprintf(t, sizeof t, "%.3g kB", b / 1e3);
  return t;
}

/// Throws `std::invalid_argument` (prefix `sphfem-run:`) when `b` is above `limits`:
/// the estimate, its largest part and the scene keys that set it.
inline void check_budget(const Budget& b, const BudgetLimits& limits) {
  using sphfem::detail::cat;
  if (b.memory_bytes > limits.max_memory_bytes) {
    std::string part;
    const double plates = b.structure_bytes + b.contact_bytes;
    if (b.modal_bytes >= std::max({b.fluid_bytes, plates, b.series_bytes}))
      part = cat("the plates' dense modal analysis: ", show_bytes(b.modal_bytes), " for ", b.plate_dofs,
                 " degrees of freedom; lower /plates/k/divisions");
    else if (b.fluid_bytes >= std::max(plates, b.series_bytes))
      part = cat("the fluid: ", show_bytes(b.fluid_bytes), " for ", b.particles,
                 " particles; raise /dx or make /water smaller");
    else if (plates >= b.series_bytes)
      part = cat("the plates' matrices and contact storage: ", show_bytes(plates), " for ", b.plate_dofs,
                 " degrees of freedom; lower /plates/k/divisions");
    else
      part = cat("the CSV series: ", show_bytes(b.series_bytes), " for ", b.sample_rows,
                 " rows; lower /probes/rate_hz or /numerics/end_time");
    throw std::invalid_argument(cat("sphfem-run: the scene needs about ", show_bytes(b.memory_bytes),
                                    " of memory, above the limit of ", show_bytes(limits.max_memory_bytes),
                                    " (--max-memory); the largest part is ", part));
  }
  if (b.output_bytes > limits.max_output_bytes)
    throw std::invalid_argument(cat("sphfem-run: the run would write about ", show_bytes(b.output_bytes), " (",
                                    b.frames, " VTU frames of ", b.particles, " particles, ", b.sample_rows,
                                    " CSV rows), above the limit of ", show_bytes(limits.max_output_bytes),
                                    " (--max-output); lower /output/frames_per_second or /probes/rate_hz"));
}

}  // namespace sphfem_run
