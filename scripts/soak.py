#!/usr/bin/env python3
"""Soak run of sphfem-run (docs/reliability.md): quick_plate.json coarse (dx = 10 mm,
its fixed step of 2e-5 s: 10^6 steps for 20 s) for a long simulated time on 2
threads, one frame per second, probes at 100 Hz, its resident memory sampled once
a second.

  /usr/bin/python3 scripts/soak.py PROG [--end-time 20] [--threads 2] [--out DIR]

Reports, and exits 1 unless all hold: the run completed (the energy monitor at its
default tolerance did not stop it), no particle ended a step inside the plate or
crossed it, every particle of the last frame is inside the tank, and the resident
memory after the first simulated second stays within 1 % of its value there.
"""
import argparse
import json
import os
import re
import subprocess
import sys
import threading
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def rss_bytes(pid):
    """(VmRSS, RssAnon, RssFile) in bytes, or None when the process is gone."""
    keys = {"VmRSS:": 0, "RssAnon:": 1, "RssFile:": 2}
    out = [None, None, None]
    try:
        with open(f"/proc/{pid}/status") as f:
            for line in f:
                k = line.split(":")[0] + ":"
                if k in keys:
                    out[keys[k]] = 1024 * int(line.split()[1])
    except OSError:
        return None
    return None if None in out else tuple(out)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("prog")
    ap.add_argument("--end-time", type=float, default=20.0)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--out", default=os.path.join(ROOT, "out", "soak"))
    a = ap.parse_args()
    with open(os.path.join(ROOT, "examples", "scenes", "quick_plate.json")) as f:
        scene = json.load(f)
    scene["name"] = "soak_plate"
    scene["dx"] = 0.01
    scene["numerics"]["end_time"] = a.end_time
    scene["output"]["frames_per_second"] = 1.0
    scene["probes"]["rate_hz"] = 100.0
    os.makedirs(a.out, exist_ok=True)
    scene_file = os.path.join(a.out, "soak_plate.json")
    with open(scene_file, "w") as f:
        json.dump(scene, f, indent=1)
    run_dir = os.path.join(a.out, "run")
    cmd = [a.prog, scene_file, "--threads", str(a.threads), "--no-plots", "--out", run_dir]
    print("soak:", " ".join(cmd), flush=True)
    p = subprocess.Popen(cmd, stdout=subprocess.PIPE, text=True, bufsize=1)
    samples = []  # (simulated t, (rss, anonymous, file-backed))
    state = {"t": 0.0}

    def follow():  # the progress lines carry the simulated time
        for line in p.stdout:
            m = re.search(r"t = ([0-9.eE+-]+) s of", line)
            if m:
                state["t"] = float(m.group(1))

    reader = threading.Thread(target=follow, daemon=True)
    reader.start()
    t0 = time.time()
    while p.poll() is None:
        r = rss_bytes(p.pid)
        if r is not None:
            samples.append((state["t"], r))
        time.sleep(1.0)
    reader.join(timeout=5)
    rc = p.returncode
    wall = time.time() - t0
    with open(os.path.join(run_dir, "summary.json")) as f:
        s = json.load(f)
    later = [r[0] for t, r in samples if t >= 1.0]
    ok = True
    lines = [f"soak: exit {rc}, {s['steps']} steps to t = {s['simulated_time_s']:.3f} s in {wall:.0f} s wall, "
             f"{s['particles']} particles, {a.threads} threads"]
    if later:
        base = later[0]
        spread = (max(later) - min(later)) / base
        lines.append(f"  resident memory after t = 1 s: {len(later)} samples, first {base / 1e6:.2f} MB, "
                     f"min {min(later) / 1e6:.2f}, max {max(later) / 1e6:.2f} MB: spread {100 * spread:.3f} % (bound 1 %)")
        ok &= spread <= 0.01
        for i, what in ((1, "anonymous (heap, stacks)"), (2, "file-backed (code, libraries)")):
            part = [r[i] for t, r in samples if t >= 1.0]
            lines.append(f"    of which {what}: first {part[0] / 1e6:.2f} MB, min {min(part) / 1e6:.2f}, "
                         f"max {max(part) / 1e6:.2f} MB")
    else:
        lines.append("  resident memory: no sample after t = 1 s")
        ok = False
    lines.append(f"  completed {s['completed']}; largest growth of fluid + structure energy "
                 f"{100 * s['max_energy_growth_fraction']:.3g} % of {s['energy_monitor_scale_J']:.4g} J "
                 f"(tolerance {100 * s['energy_tolerance']:.3g} %)")
    ok &= bool(s["completed"]) and s["max_energy_growth_fraction"] <= s["energy_tolerance"]
    lines.append(f"  plate: {s['plate_crossings']:.0f} crossings, {s['particle_steps_inside_by_id']:.0f} particle-steps "
                 f"inside, deepest particle {s['max_penetration_over_dx']:.3g} dx")
    ok &= s["plate_crossings"] == 0 and s["particle_steps_inside_by_id"] == 0
    # Every particle of the last frame inside the tank (python3-vtk9).
    try:
        import glob
        import numpy as np
        from vtkmodules.vtkIOXML import vtkXMLUnstructuredGridReader
        from vtkmodules.util.numpy_support import vtk_to_numpy
        last = sorted(glob.glob(os.path.join(run_dir, scene["output"]["fluid_folder"], "*.vtu")))[-1]
        rd = vtkXMLUnstructuredGridReader()
        rd.SetFileName(last)
        rd.Update()
        x = vtk_to_numpy(rd.GetOutput().GetPoints().GetData())
        w, h = scene["tank"]["width"], scene["tank"]["height"]
        inside = np.isfinite(x).all(axis=1) & (x[:, 0] >= 0) & (x[:, 0] <= w) & (x[:, 1] >= 0)
        above = int((x[:, 1] > h).sum())
        lines.append(f"  last frame {os.path.basename(last)}: {int(inside.sum())} of {len(x)} particles in the tank "
                     f"(x in [0, {w}], y >= 0; {above} above its top, which is open)")
        ok &= int(inside.sum()) == len(x) == s["particles"]
    except Exception as e:  # noqa: BLE001 (the report says what could not be checked)
        lines.append(f"  last frame: not checked ({e})")
        ok = False
    print("\n".join(lines))
    with open(os.path.join(a.out, "soak_report.txt"), "w") as f:
        f.write("\n".join(lines) + "\n")
    with open(os.path.join(a.out, "rss.csv"), "w") as f:
        f.write("t_s,rss_bytes,rss_anon_bytes,rss_file_bytes\n" +
                "".join(f"{t},{r[0]},{r[1]},{r[2]}\n" for t, r in samples))
    return 0 if ok and rc == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
