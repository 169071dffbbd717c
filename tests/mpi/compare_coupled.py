#!/usr/bin/env python3
"""The coupled scene on 1, 2 and 4 ranks against each other and the single process.

Usage: compare_coupled.py NP1 NP2 NP4

Each argument is an output folder of examples/09_mpi_dam_break_on_plate (tip.csv,
pressure.csv, energy.csv at 1 kHz); NP1, run with --reference, also holds the
single-process runs from the same start (reference_*.csv) and from a start whose
positions were scaled by 1 + 1e-15 (perturbed_*.csv). A deviation is max |a - b|
over the rows, divided by the largest |value| of that column in the one-rank run.
Fails (exit 1) unless:

1. one rank equals the single process in every printed digit (the CSVs carry 10);
2. before the first contact (transferred energy still 0), 2 and 4 ranks equal one
   rank within 1e-9 of each column's peak: the fluid's round-off alone;
3. after it, each file's largest deviation of 2 and 4 ranks from one rank is at most
   10x that of the perturbed single-process run from the reference: the contact
   solve turns a position's round-off into a force difference (the gap is a small
   difference of positions), and the run carries it on; a rank count may do that no
   worse than a 1e-15 change of the start does.

It also reports, with no bound, the largest difference of the whole fluid 50 steps
after the first contact (contact_state.csv, every digit).
"""
import sys

import numpy as np

FILES = ("tip", "pressure", "energy")


def load(folder, name):
    return np.genfromtxt(f"{folder}/{name}.csv", delimiter=",", names=True)


def deviation(a, b, ref, rows):
    """Largest deviation over the columns (but time) of a from b on `rows`, scaled by ref's peaks."""
    worst, where = 0.0, ""
    for c in ref.dtype.names[1:]:
        peak = np.abs(ref[c]).max()
        if peak == 0 or not rows.any():
            continue
        d = np.abs(a[c][rows] - b[c][rows]).max() / peak
        if d > worst:
            worst, where = d, c
    return worst, where


def main(np1, np2, np4):
    ok = True
    energy = load(np1, "energy")
    touched = np.nonzero(energy["transferred_J"] != 0)[0]
    first = touched[0] if touched.size else len(energy)
    t_contact = energy["t_s"][first] if touched.size else float("inf")
    print(f"first contact at t = {t_contact} s (row {first})")
    for name in FILES:
        one, ref = load(np1, name), load(np1, f"reference_{name}")
        if one.shape != ref.shape:
            print(f"{name}: one rank and the single process have different rows")
            return 1
        before = np.arange(len(one)) < first
        after = ~before
        d_ref, c_ref = deviation(one, ref, ref, np.ones(len(one), bool))
        print(f"{name}: one rank vs single process: {d_ref:.3g} {c_ref}")
        ok &= d_ref == 0
        d_pert, c_pert = deviation(load(np1, f"perturbed_{name}"), ref, ref, after)
        print(f"{name}: single process, start perturbed by 1e-15 vs not, after first contact: {d_pert:.3g} {c_pert}")
        for label, folder in (("2 ranks", np2), ("4 ranks", np4)):
            other = load(folder, name)
            d_before, c_before = deviation(other, one, one, before)
            d_after, c_after = deviation(other, one, one, after)
            good = d_before <= 1e-9 and d_after <= 10 * d_pert
            print(f"{name}: {label} vs one rank: before contact {d_before:.3g} {c_before} (bound 1e-9), "
                  f"after {d_after:.3g} {c_after} (bound {10 * d_pert:.3g}){'' if good else '  FAILED'}")
            ok &= good
    # Reported, not bounded: the whole fluid 50 steps after the first contact, every digit.
    state = {f: np.genfromtxt(f"{f}/contact_state.csv", delimiter=",", skip_header=2) for f in (np1, np2, np4)}
    state["ref"] = np.genfromtxt(f"{np1}/reference_contact_state.csv", delimiter=",", skip_header=2)
    for label, key in (("one process", "ref"), ("2 ranks", np2), ("4 ranks", np4)):
        a, b = state[key], state[np1]
        if a.shape == b.shape and (a[:, 0] == b[:, 0]).all():
            print(f"fluid 50 steps after the first contact, {label} vs one rank: largest |dx| {np.abs(a[:, 1:3] - b[:, 1:3]).max():.3g} m,"
                  f" |dv| {np.abs(a[:, 3:5] - b[:, 3:5]).max():.3g} m/s")
    print("compare_coupled:", "passed" if ok else "FAILED")
    return 0 if ok else 1


if __name__ == "__main__":
    if len(sys.argv) != 4:
        print(__doc__)
        sys.exit(2)
    sys.exit(main(*sys.argv[1:]))
