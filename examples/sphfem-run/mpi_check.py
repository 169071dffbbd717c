#!/usr/bin/env python3
"""sphfem-run under mpirun against the same scene in one process.

Usage: mpi_check.py SINGLE PERTURBED NP1 NP2 NP4

Each argument is an --out folder of sphfem-run on the same scene and options:
SINGLE in one process (no launcher), PERTURBED the same with --perturb 1e-13 (every
start position moved by 1e-13 dx), NP1, NP2 and NP4 under `mpirun -np 1, 2, 4`.
A column's deviation is max |a - b| over the rows, divided by the largest |value|
of that column in SINGLE. Fails (exit 1) unless, for every CSV series SINGLE wrote:

1. one rank equals the single process in every printed digit;
2. with plates, 2 and 4 ranks equal the single process within 1e-9 before the first
   contact (the fluid's round-off alone);
3. over the whole run, each column of 2 and 4 ranks deviates from the single process
   by at most 10x what the perturbed single-process run does: a rank count may change
   the trajectory no more than a round-off-sized change of the start does. A column
   that the perturbation alone changes by more than a tenth of its peak (the contact
   forces, the plate's energy above 1 kHz: impulses that a round-off moves by a step)
   is reported, not bounded: 10x that would bound nothing.

And for each rank count: summary.json says completed, the ranks, the same particle
count and configuration, bytes sent per step (> 0 on 2 and 4 ranks, 0 on one), a
load imbalance in [0, 1), on one rank the single process's count of particles put
back out of solids (reported on 2 and 4); the fluid series lists as many frames as the single
process's, each a .pvtu of one piece per rank, and VTK's parallel reader finds every
particle, each id once, in the last one.
"""
import json
import os
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "tests", "mpi"))
from compare_coupled import deviation, load  # noqa: E402

SERIES = ("tip", "energy", "contact", "pressure", "pressure_point", "front", "gauges", "solids")


def first_contact_row(single):
    """The first row whose transferred energy is not 0 (the series length without plates or contact)."""
    path = os.path.join(single, "energy.csv")
    if not os.path.exists(path):
        return None
    e = load(single, "energy")
    touched = np.nonzero(e["transferred_J"] != 0)[0]
    return touched[0] if touched.size else len(e)


def check_series(single, perturbed, runs):
    ok = True
    first = first_contact_row(single)
    for name in SERIES:
        if not os.path.exists(os.path.join(single, f"{name}.csv")):
            continue
        ref, pert = load(single, name), load(perturbed, name)
        rows = np.ones(len(ref), bool)
        if pert.shape != ref.shape:
            print(f"{name}: the perturbed run wrote {pert.shape[0]} rows, the single process {ref.shape[0]}  FAILED")
            ok = False
            continue
        for ranks, folder in runs:
            other = load(folder, name)
            if other.shape != ref.shape:
                print(f"{name}: {ranks} rank(s) wrote {other.shape[0]} rows, the single process {ref.shape[0]}  FAILED")
                ok = False
                continue
            if ranks == 1:
                d, c = deviation(other, ref, ref, rows)
                good = d == 0
                print(f"{name}: 1 rank vs single process: {d:.3g} {c} (bound 0){'' if good else '  FAILED'}")
                ok &= good
                continue
            good = True
            text = f"{name}: {ranks} ranks vs single process:"
            if first is not None:
                # Series sampled with the energy (1 row per sample); contact.csv has no t = 0 row.
                offset = len(ref) - len(load(single, "energy"))
                before = np.arange(len(ref)) < first + offset
                d_b, c_b = deviation(other, ref, ref, before)
                good &= d_b <= 1e-9
                text += f" before contact {d_b:.3g} {c_b} (bound 1e-9);"
            bounded, free = [], []
            for c in ref.dtype.names[1:]:
                peak = np.abs(ref[c]).max()
                if peak == 0:
                    good &= bool((other[c] == 0).all())
                    continue
                d = np.abs(other[c] - ref[c]).max() / peak
                p = np.abs(pert[c] - ref[c]).max() / peak
                if 10 * p >= 1:
                    free.append(f"{c} {d:.3g} (perturbed {p:.3g})")
                else:
                    bounded.append(f"{c} {d:.3g} <= {10 * p:.3g}")
                    good &= d <= 10 * p
            print(f"{text} bounded: {', '.join(bounded) or 'none'}; reported: {', '.join(free) or 'none'}"
                  f"{'' if good else '  FAILED'}")
            ok &= good
    return ok


def check_summary_and_frames(single, runs):
    import vtk  # python3-vtk9
    from vtk.util.numpy_support import vtk_to_numpy

    ok = True
    s1 = json.load(open(os.path.join(single, "summary.json")))
    pvd_single = open(os.path.join(single, "fluid.pvd")).read().count("<DataSet")
    for ranks, folder in runs:
        s = json.load(open(os.path.join(folder, "summary.json")))
        sent = s["halo_bytes_per_step"]
        problems = []
        if not s["completed"]:
            problems.append("not completed")
        if s["ranks"] != ranks:
            problems.append(f"ranks {s['ranks']}")
        if s["particles"] != s1["particles"] or s["configuration"] != s1["configuration"]:
            problems.append("another particle count or configuration")
        if (sent > 0) != (ranks > 1):
            problems.append(f"{sent} bytes sent per step")
        if not 0 <= s["load_imbalance"] < 1:
            problems.append(f"load imbalance {s['load_imbalance']}")
        if ranks == 1 and s.get("solid_crossings") != s1.get("solid_crossings"):
            problems.append(f"{s.get('solid_crossings')} solid crossings (single process {s1.get('solid_crossings')})")
        pvd = open(os.path.join(folder, "fluid.pvd")).read()
        frames = [line.split('file="')[1].split('"')[0] for line in pvd.splitlines() if "<DataSet" in line]
        if len(frames) != pvd_single or not all(f.endswith(".pvtu") for f in frames):
            problems.append(f"{len(frames)} frames (single process {pvd_single})")
        else:
            last = os.path.join(folder, frames[-1])
            pieces = open(last).read().count("<Piece ")
            reader = vtk.vtkXMLPUnstructuredGridReader()
            reader.SetFileName(last)
            reader.Update()
            grid = reader.GetOutput()
            ids = np.sort(vtk_to_numpy(grid.GetPointData().GetArray("id")))
            if pieces != ranks or grid.GetNumberOfPoints() != s1["particles"] or len(np.unique(ids)) != len(ids):
                problems.append(f"last frame: {pieces} pieces, {grid.GetNumberOfPoints()} points")
        crossings = f", {s['solid_crossings']} solid crossings (single process {s1['solid_crossings']})" \
            if s1.get("solid_crossings") else ""
        print(f"{ranks} rank(s): summary and frames {'ok' if not problems else 'FAILED: ' + '; '.join(problems)}"
              f" ({sent:.3g} bytes sent per step, imbalance {100 * s['load_imbalance']:.1f} %{crossings})")
        ok &= not problems
    return ok


def main(single, perturbed, np1, np2, np4):
    runs = ((1, np1), (2, np2), (4, np4))
    ok = check_series(single, perturbed, runs)
    ok &= check_summary_and_frames(single, runs)
    print("mpi_check:", "passed" if ok else "FAILED")
    return 0 if ok else 1


if __name__ == "__main__":
    if len(sys.argv) != 6:
        print(__doc__)
        sys.exit(2)
    sys.exit(main(*sys.argv[1:]))
