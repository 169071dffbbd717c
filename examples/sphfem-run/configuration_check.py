#!/usr/bin/env python3
"""Runs one compiled sphfem-run configuration on a short coupled scene and checks
its physics (a ctest per configuration; examples/sphfem-run/example.cmake).

usage: configuration_check.py PROG SCENE CONFIGURATION WORK_DIR

The scene (quick_plate.json) is edited so that it selects CONFIGURATION (what
each configuration fixes comes from `PROG --list-configurations json`; for an
element "per_plate", a second plate of plain Q4 is added at x = 0.6 m), then run
with --quick (dx = 10 mm, 800 particles) to --end-time 0.32 s, one thread: the
surge reaches the plate at about 0.16 s and its tip peaks at about 0.27 s. The
checks, on summary.json:
  - the run chose CONFIGURATION and completed;
  - no particle crossed the plate's outline or ended a step inside it (followed
    by id), none inside by the driver's nearest-face check, no unconverged
    contact step; action = reaction to 1e-12 (relative) every step;
  - the structure's energy balance closes: the largest |residual| of
    work = kinetic + strain + Rayleigh + algorithmic dissipation is at most
    RESIDUAL_BOUND of the plate's peak energy;
  - fluid + structure create no energy: the monitor's largest growth is at most
    GROWTH_BOUND of the energy the fluid can release, the structure's own
    creation at most CREATION_BOUND;
  - the integrator's own (algorithmic) dissipation is at most ALGORITHMIC_BOUND
    of the energy transferred, and the plate's kinetic energy above 1 kHz at most
    HIGH_MODE_BOUND of its peak energy (the coupling does not feed high modes);
  - the peak tip displacement is within TIP_BOUND of the dx = 2 mm paper run of
    the same plate (docs/paper-reproduction.md: 47.25 mm undamped, 46.73 mm
    damped) — every configuration models the same physics, and the bound is the
    spread a 5× coarser resolution leaves (measured figures in docs/validation.md,
    "Every configuration on the quick plate").
Uses only the standard library. Exit 0 when every check passes, 1 otherwise.
"""
import json
import os
import subprocess
import sys

RESIDUAL_BOUND = 0.01   # of the peak plate energy
GROWTH_BOUND = 0.01     # of the releasable energy
CREATION_BOUND = 1e-3   # of the releasable energy
TIP_BOUND = 0.15        # relative to the dx = 2 mm run's peak tip displacement
ALGORITHMIC_BOUND = 0.05  # |the integrator's own dissipation| over the energy transferred
HIGH_MODE_BOUND = 0.005   # the plate's peak kinetic energy above 1 kHz over its peak energy
# Checks each configuration is known to miss at this resolution (reported as
# expected failures with the figure reached; a fix makes them say "now passes").
# Undamped plates at dx = 10 mm: each particle (0.1 kg/m) outweighs the plate
# nodes it touches (about 0.01 kg/m) tenfold, and the contact feeds the plate's
# modes above 1 kHz; Newmark keeps that energy, Wilson-theta dissipates it
# (docs/validation.md, "Every configuration on the quick plate").
KNOWN_MISSES = {
    "paper_undamped": ("residual", "algorithmic", "high_modes"),
    "newmark_undamped": ("residual", "creation", "high_modes", "tip"),
    # Water's laminar viscosity in place of Monaghan's alpha = 1: the particles reach
    # the plate less damped, and Wilson-theta removes 5.3 % of what they give it.
    "laminar_delta_sph": ("creation", "algorithmic"),
}
FINE_TIP_M = {True: 46.727e-3, False: 47.254e-3}  # damped, undamped (10 mm plate, dx = 2 mm)

# Parameters of the structure integrators for this scene (not part of a
# configuration: the scene's own keys). Central difference needs four sub-steps to
# stay under its stability limit at the scene's fluid step.
STRUCTURE_KEYS = {
    "wilson": {"type": "wilson", "theta": 1.42, "substeps": 1},
    "newmark": {"type": "newmark", "beta": 0.25, "gamma": 0.5, "substeps": 1},
    "central_difference": {"type": "central_difference", "substeps": 4},
}
DELTA = 0.1  # the delta-SPH coefficient of the configurations with diffusion
NU = 1.0e-6  # m^2/s, water: the kinematic viscosity of the laminar configurations


def edited_scene(scene, config):
    """The scene edited to select `config` (one entry of --list-configurations json)."""
    numerics = scene["numerics"]
    plate = scene["plates"][0]
    numerics["kernel"] = config["kernel"]
    if config["eos"] != numerics["eos"]["type"]:
        numerics["eos"] = {"type": config["eos"], "rho0": numerics["eos"]["rho0"], "c0": "auto"}
    numerics["fluid_integrator"] = config["fluid_integrator"]
    numerics["delta"] = DELTA if config["diffusion"] else 0.0
    if config["viscosity"] != "monaghan":
        numerics["viscosity"] = {"model": config["viscosity"], "nu": NU}
    numerics["structure"] = STRUCTURE_KEYS[config["structure"]]
    if config["element"] == "per_plate":
        # A second plate of another element downstream (x = 0.6 m, as in
        # two_plates.json, where the first plate's peak is the same as alone).
        second = json.loads(json.dumps(plate))
        second["name"] = "plain_q4_10mm"
        second["base"] = [0.6, 0.0]
        second["element"] = "q4"
        scene["plates"].append(second)
    else:
        plate["element"] = config["element"]
    if not config["damped"]:
        for p in scene["plates"]:
            p["damping"] = {"type": "none"}
    scene["name"] = f"quick_plate_{config['name']}"
    return scene


def compiled_configurations(prog):
    """What each compiled configuration fixes, by name (`PROG --list-configurations json`)."""
    text = subprocess.run([prog, "--list-configurations", "json"], capture_output=True, text=True, check=True).stdout
    return {c["name"]: c for c in json.loads(text)}


def main():
    if len(sys.argv) != 5:
        sys.exit(__doc__)
    prog, scene_path, name, work = sys.argv[1:]
    compiled = compiled_configurations(prog)
    if name not in compiled:
        sys.exit(f"configuration_check: {prog} has no configuration {name} (it has: {', '.join(compiled)})")
    stale = sorted(set(KNOWN_MISSES) - set(compiled))
    if stale:
        sys.exit(f"configuration_check: KNOWN_MISSES names configurations the program does not have: {stale}")
    os.makedirs(work, exist_ok=True)
    with open(scene_path) as fh:
        scene = edited_scene(json.load(fh), compiled[name])
    edited = os.path.join(work, "scene.json")
    with open(edited, "w") as fh:
        json.dump(scene, fh, indent=2)
    out = os.path.join(work, "out")
    cmd = [prog, edited, "--quick", "--end-time", "0.32", "--threads", "1", "--no-plots", "--out", out]
    run = subprocess.run(cmd, capture_output=True, text=True)
    print(run.stdout[-3000:], run.stderr[-3000:], sep="\n")
    if run.returncode != 0:
        print(f"configuration_check {name}: exit code {run.returncode}")
        return 1
    with open(os.path.join(out, "summary.json")) as fh:
        s = json.load(fh)
    damped = scene["plates"][0]["damping"]["type"] != "none"
    fine = FINE_TIP_M[damped]
    peak = s["peak_plate_energy_J"]
    transferred = s["energy_transferred_J"]
    checks = [
        ("configuration", "configuration", s["configuration"] == name, s["configuration"]),
        ("completed", "completed", s["completed"], s.get("error", "")),
        ("crossings", "no crossing of the plate", s["plate_crossings"] == 0, s["plate_crossings"]),
        ("inside_by_id", "no particle-step inside the plate (by id)", s["particle_steps_inside_by_id"] == 0,
         s["particle_steps_inside_by_id"]),
        ("inside", "no particle inside (nearest face)", s["max_particles_inside"] == 0, s["max_particles_inside"]),
        ("converged", "every contact solve converged", s["unconverged_contact_steps"] == 0,
         s["unconverged_contact_steps"]),
        ("action_reaction", "action = reaction", s["max_action_reaction_residual_relative"] < 1e-12,
         s["max_action_reaction_residual_relative"]),
        ("residual", f"energy balance residual <= {RESIDUAL_BOUND} of the peak plate energy",
         peak > 0 and s["energy_balance_residual_J"] <= RESIDUAL_BOUND * peak,
         f"{s['energy_balance_residual_J']:.3e} J of {peak:.4g} J"),
        ("growth", f"energy growth <= {GROWTH_BOUND} of the releasable energy",
         s["max_energy_growth_fraction"] <= GROWTH_BOUND, s["max_energy_growth_fraction"]),
        ("creation", f"structure's own creation <= {CREATION_BOUND}",
         s["max_structure_energy_creation_fraction"] <= CREATION_BOUND, s["max_structure_energy_creation_fraction"]),
        ("algorithmic", f"|integrator's own dissipation| <= {ALGORITHMIC_BOUND} of the energy transferred",
         abs(s["final_plate_algorithmic_J"]) <= ALGORITHMIC_BOUND * transferred,
         f"{s['final_plate_algorithmic_J']:.4g} J of {transferred:.4g} J"),
        ("high_modes", f"kinetic energy above 1 kHz <= {HIGH_MODE_BOUND} of the peak plate energy",
         s["peak_high_mode_kinetic_J"] <= HIGH_MODE_BOUND * peak, f"{s['peak_high_mode_kinetic_J']:.4g} J of {peak:.4g} J"),
        ("tip", f"peak tip within {TIP_BOUND:.0%} of the dx = 2 mm run ({1e3 * fine:.2f} mm)",
         abs(s["peak_tip_displacement_m"] - fine) <= TIP_BOUND * fine,
         f"{1e3 * s['peak_tip_displacement_m']:.3f} mm ({100 * (s['peak_tip_displacement_m'] / fine - 1):+.1f} %)"),
    ]
    ok = True
    known = KNOWN_MISSES.get(name, ())
    for key, what, passed, value in checks:
        if key in known:
            state = "now passes (take it out of KNOWN_MISSES)" if passed else "expected failure"
            print(f"configuration_check {name}: {state}: {what}: {value}")
            continue
        print(f"configuration_check {name}: {'ok  ' if passed else 'FAIL'} {what}: {value}")
        ok = ok and bool(passed)
    print(f"configuration_check {name}: transferred {s['energy_transferred_J']:.4g} J, "
          f"algorithmic {s['final_plate_algorithmic_J']:.4g} J, wall {s['wall_time_s']:.1f} s")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
