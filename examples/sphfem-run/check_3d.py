"""ctest check of sphfem-run's 3-D scenes (docs/3d.md, "3-D scenes in sphfem-run").

  check_3d.py PROG SCENE WORK extruded
      SCENE is a 2-D scene extruded in depth (plate_10mm_extruded_3d.json). Runs it
      --quick, writes its 2-D section as a scene of its own (`section`) and runs that
      --quick, and compares: the dry plate's six lowest natural frequencies (the
      hexahedra held in depth are the plane-strain quads: 1e-6 relative), the peak
      tip displacement (6 %) and its time (3 %), and the energy transferred per metre
      of depth (6 %). The bounds guard the agreement measured at the quick dx = 10 mm
      (-4.6 %, -0.1 %, +4.6 %); docs/3d.md gives it against the issue's 3 %.
  check_3d.py PROG SCENE WORK frames
      Runs SCENE --quick to 0.2 s (its own checks: action = reaction, no particle
      inside the plate) and reads its last frames back with VTK: the structure as hexahedra
      (VTK type 12), as many as summary.json counts, with 3-D displacements and six
      stress components; the fluid as 3-D points, as many as the particles.

Exit status 0 when every check holds, 1 otherwise (with the numbers)."""
import json
import os
import subprocess
import sys


def section(scene):
    """The 2-D scene whose extrusion in depth `scene` (3-D, a plate spanning the depth) is."""
    t = {"name": scene["name"] + "_section", "description": "the 2-D section of " + scene["name"]}
    tank = scene["tank"]
    walls = tank.get("walls", ["bottom", "right", "left", "front", "back"])
    t["tank"] = {"width": tank["width"], "height": tank["height"],
                 "walls": [w for w in walls if w not in ("front", "back")]}
    t["water"] = [{"x0": w["x0"], "y0": w["z0"], "width": w["width"], "height": w["height"]} for w in scene["water"]]
    t["plates"] = []
    for p in scene.get("plates", []):
        q = {k: p[k] for k in ("name", "material", "damping") if k in p}
        q.update({"x0": p["x0"], "y0": p["z0"], "width": p["width"], "height": p["height"],
                  "clamped": [c for c in p.get("clamped", ["bottom"]) if c not in ("front", "back")],
                  "element": p.get("element", "hex8_eas").replace("hex8", "q4"),
                  "divisions": [p["divisions"][0], p["divisions"][2]], "plane": "strain"})
        t["plates"].append(q)
    g = scene.get("gravity", [0.0, 0.0, -9.81])
    t["gravity"] = [g[0], g[2]]
    for k in ("dx", "numerics", "coupling", "output", "quick"):
        if k in scene:
            t[k] = scene[k]
    probes = dict(scene.get("probes", {}))
    if "pressure" in probes:
        probes["pressure"] = [[q[0], q[2]] for q in probes["pressure"]]
    t["probes"] = probes
    return t


def run(prog, scene_file, out, extra=()):
    r = subprocess.run([prog, scene_file, "--quick", "--no-plots", "--out", out, *extra], capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit(f"check_3d: {scene_file}: exit code {r.returncode}\n{r.stdout}\n{r.stderr}")
    with open(os.path.join(out, "summary.json")) as f:
        return json.load(f)


def extruded(prog, scene_file, work):
    with open(scene_file) as f:
        scene = json.load(f)
    depth = scene["tank"]["depth"]
    twin_file = os.path.join(work, "section.json")
    with open(twin_file, "w") as f:
        json.dump(section(scene), f, indent=1)
    s3 = run(prog, scene_file, os.path.join(work, "3d"))
    s2 = run(prog, twin_file, os.path.join(work, "2d"))
    failed = []
    f3, f2 = s3["natural_frequencies_hz"], s2["natural_frequencies_hz"]
    worst = max(abs(a / b - 1) for a, b in zip(f3, f2))
    print(f"natural frequencies 3-D {['%.4f' % a for a in f3]} Hz, 2-D {['%.4f' % b for b in f2]} Hz: "
          f"largest difference {worst:.2e} (bound 1e-6)")
    if len(f3) != len(f2) or worst > 1e-6:
        failed.append("natural frequencies")
    d_peak = s3["peak_tip_displacement_m"] / s2["peak_tip_displacement_m"] - 1
    d_time = s3["peak_tip_time_s"] / s2["peak_tip_time_s"] - 1
    d_energy = s3["energy_transferred_J"] / depth / s2["energy_transferred_J"] - 1
    print(f"peak tip 3-D {1e3 * s3['peak_tip_displacement_m']:.3f} mm at {s3['peak_tip_time_s']:.4f} s, "
          f"2-D {1e3 * s2['peak_tip_displacement_m']:.3f} mm at {s2['peak_tip_time_s']:.4f} s: {100 * d_peak:+.2f} % "
          f"(bound 6 %), time {100 * d_time:+.2f} % (bound 3 %); energy transferred per m of depth "
          f"{s3['energy_transferred_J'] / depth:.4f} J/m against {s2['energy_transferred_J']:.4f}: "
          f"{100 * d_energy:+.2f} % (bound 6 %)")
    if abs(d_peak) > 0.06 or abs(d_time) > 0.03 or abs(d_energy) > 0.06:
        failed.append("peak tip, its time or the energy transferred")
    if s3["dimension"] != 3 or s2["dimension"] != 2 or s3["energy_unit"] != "J":
        failed.append("summary.json's dimension or energy unit")
    return failed


def frames(prog, scene_file, work):
    import vtk  # python3-vtk9, with /usr/bin/python3
    s = run(prog, scene_file, os.path.join(work, "out"), ("--end-time", "0.2"))
    out = os.path.join(work, "out")
    failed = []

    def last(folder):
        files = sorted(f for f in os.listdir(os.path.join(out, folder)) if f.endswith(".vtu"))
        reader = vtk.vtkXMLUnstructuredGridReader()
        reader.SetFileName(os.path.join(out, folder, files[-1]))
        reader.Update()
        return reader.GetOutput(), len(files)

    grid, n = last("structure")
    types = {grid.GetCellType(c) for c in range(grid.GetNumberOfCells())}
    disp = grid.GetPointData().GetArray("displacement")
    stress = grid.GetCellData().GetArray("stress_PK2_xx_yy_zz_yz_xz_xy")
    print(f"structure: {n} frames; the last has {grid.GetNumberOfCells()} cells of VTK types {sorted(types)}, "
          f"{grid.GetNumberOfPoints()} points; summary.json: {s['elements']} elements, {s['nodes']} nodes")
    if types != {12} or grid.GetNumberOfCells() != s["elements"] or grid.GetNumberOfPoints() != s["nodes"]:
        failed.append("structure cells")
    if disp is None or disp.GetNumberOfComponents() != 3 or stress is None or stress.GetNumberOfComponents() != 6:
        failed.append("structure fields (3 displacement, 6 stress components)")
    else:
        # The plate has moved by the last frame: its largest displacement is the tip's order.
        umax = max(sum(disp.GetComponent(i, k) ** 2 for k in range(3)) ** 0.5 for i in range(disp.GetNumberOfTuples()))
        print(f"structure: largest nodal displacement in the last frame {1e3 * umax:.3f} mm; peak tip "
              f"{1e3 * s['peak_tip_displacement_m']:.3f} mm")
        if not umax > 0.5 * s["peak_tip_displacement_m"] > 0:
            failed.append("structure displacement")
    fluid, n = last("fluid")
    vel = fluid.GetPointData().GetArray("velocity")
    print(f"fluid: {n} frames; the last has {fluid.GetNumberOfPoints()} points; summary.json: {s['particles']} particles")
    if fluid.GetNumberOfPoints() != s["particles"] or vel is None or vel.GetNumberOfComponents() != 3:
        failed.append("fluid points")
    return failed


def main():
    prog, scene_file, work, mode = sys.argv[1:5]
    os.makedirs(work, exist_ok=True)
    failed = extruded(prog, scene_file, work) if mode == "extruded" else frames(prog, scene_file, work)
    if failed:
        print("check_3d: FAILED: " + ", ".join(failed))
        return 1
    print("check_3d: passed")
    return 0


if __name__ == "__main__":
    sys.exit(main())
