#!/usr/bin/python3
"""Runs scripts/plot_run.py and scripts/compare_paper.py on synthetic runs with
known numbers and checks the PNGs exist and the Markdown tables carry exactly
those numbers (to the printed precision).

usage: check_plot_scripts.py SOURCE_DIR WORK_DIR
"""
import json
import math
import os
import shutil
import subprocess
import sys

import numpy as np

SRC, WORK = sys.argv[1], sys.argv[2]
PY = "/usr/bin/python3"
failures = []


def check(cond, what):
    if not cond:
        failures.append(what)
        print("FAIL:", what)


def is_png(path):
    if not os.path.isfile(path):
        return False
    with open(path, "rb") as fh:
        return fh.read(8) == b"\x89PNG\r\n\x1a\n" and os.path.getsize(path) > 2000


def run(args):
    p = subprocess.run([PY] + args, capture_output=True, text=True)
    if p.returncode not in (0, 1):
        print(p.stdout, p.stderr)
    return p


shutil.rmtree(WORK, ignore_errors=True)
os.makedirs(WORK)

# Known inputs: undamped peak tip A (m) per plate and the relative change of the damped run.
AMP = {5: 0.020, 10: 0.030, 15: 0.010}
CHANGE = {5: -0.05, 10: +0.02, 15: -0.15}  # -> -5.0 %, +2.0 %, -15.0 %
ZETA = {5: 0.25, 10: 0.12, 15: 0.37}
t = np.arange(0.0, 1.0 + 1e-9, 1e-3)
expected = {}
folders = []
for mm in (5, 10, 15):
    for damped in (True, False):
        name = f"plate_{mm:02d}mm_{'damped' if damped else 'undamped'}"
        # Half the folders are named arbitrarily and identified by summary.json's scene echo.
        folder = os.path.join(WORK, "runs", name if mm != 10 else f"run_{len(folders)}")
        os.makedirs(folder)
        folders.append(folder)
        a = AMP[mm] * (1 + CHANGE[mm]) if damped else AMP[mm]
        f = 3.0 + mm / 5.0
        t_peak = 0.25 / f
        ux = a * np.sin(2 * np.pi * f * t) * np.exp(-0.5 * t)
        uy = -0.1 * ux ** 2
        np.savetxt(os.path.join(folder, "tip.csv"), np.column_stack([t, ux, uy]), delimiter=",",
                   header="t_s,ux_m,uy_m", comments="", fmt="%.10g")
        probes = [0.26, 0.28, 0.30]
        p = np.column_stack([t] + [1000 * (1 + k) * np.exp(-((t - 0.5) / 0.05) ** 2) for k in range(3)])
        np.savetxt(os.path.join(folder, "pressure.csv"), p, delimiter=",",
                   header="t_s," + ",".join(f"p_y{y:.2f}m" for y in probes), comments="", fmt="%.10g")
        e_total = 0.5 * mm + (0.1 if damped else 0.0)
        transferred = e_total * t  # linear: the value at t_peak is e_total * t_peak
        np.savetxt(os.path.join(folder, "energy.csv"),
                   np.column_stack([t, 0.3 * transferred, 0.5 * transferred, 0.2 * transferred, transferred]),
                   delimiter=",", header="t_s,kinetic_J,strain_J,dissipated_J,transferred_J", comments="",
                   fmt="%.10g")
        s = {"peak_tip_displacement_m": a, "peak_tip_time_s": t_peak,
             "peak_pressure_Pa": 3000.0 + 123.4 * mm + (17.0 if damped else 0.0),
             "peak_pressure_height_m": 0.26 + 0.02 * (mm // 5 - 1), "peak_pressure_time_s": 0.5 + 0.001 * mm,
             "energy_transferred_J": e_total, "steps": 50000}
        if mm == 10:
            s["scene"] = {"name": name, "plates": [{"damping": ({"type": "zeta", "zeta": ZETA[mm]} if damped
                                                                 else {"type": "none"})}]}
        with open(os.path.join(folder, "summary.json"), "w") as fh:
            json.dump(s, fh)
        expected[(mm, damped)] = dict(s, to_peak=e_total * t_peak)

# ---- plot_run.py on one run ------------------------------------------------------
p = run([os.path.join(SRC, "scripts", "plot_run.py"), folders[0]])
check(p.returncode == 0, f"plot_run.py exit code {p.returncode}: {p.stderr}")
for png in ("tip.png", "pressure.png", "energy.png"):
    check(is_png(os.path.join(folders[0], png)), f"plot_run.py wrote {png}")
empty = os.path.join(WORK, "empty")
os.makedirs(empty)
check(run([os.path.join(SRC, "scripts", "plot_run.py"), empty]).returncode == 1, "plot_run.py fails on an empty folder")

# ---- compare_paper.py on the six runs ----------------------------------------------
out = os.path.join(WORK, "comparison")
p = run([os.path.join(SRC, "scripts", "compare_paper.py"), "--out", out] + folders)
check(p.returncode == 0, f"compare_paper.py exit code {p.returncode}: {p.stderr}")
for png in ("tip_histories.png", "energy.png"):
    check(is_png(os.path.join(out, png)), f"compare_paper.py wrote {png}")
md_path = os.path.join(out, "comparison.md")
check(os.path.isfile(md_path), "compare_paper.py wrote comparison.md")
md = open(md_path).read() if os.path.isfile(md_path) else ""


def table_after(title):
    """Rows (lists of cells) of the first Markdown table after the heading `title`."""
    lines = md.splitlines()
    if title not in lines:
        check(False, f"heading {title!r} in comparison.md")
        return []
    k = lines.index(title) + 1
    while k < len(lines) and not lines[k].startswith("|"):
        k += 1
    rows = []
    k += 2  # header and separator
    while k < len(lines) and lines[k].startswith("|"):
        rows.append([c.strip() for c in lines[k].strip("|").split("|")])
        k += 1
    return rows


def close(cell, value, tol, what):
    try:
        ok = abs(float(cell) - value) <= tol
    except ValueError:
        ok = False
    check(ok, f"{what}: table says {cell!r}, input {value}")


rows = table_after("## Table 2 analogue: peak pressure on the downstream wall")
check(len(rows) == 6, f"Table 2 analogue has 6 rows (has {len(rows)})")
for r in rows:
    mm, damped = int(r[0].split()[0]), r[1] == "damped"
    e = expected[(mm, damped)]
    close(r[3], e["peak_pressure_Pa"] / 1e3, 5e-4, f"{mm} mm {r[1]} peak pressure kPa")
    close(r[4], e["peak_pressure_height_m"] * 100, 0.05, f"{mm} mm {r[1]} peak pressure height cm")
    close(r[5], e["peak_pressure_time_s"], 5e-5, f"{mm} mm {r[1]} peak pressure time")
    if mm == 10:
        close(r[2], ZETA[10] if damped else 0.0, 5e-3, f"10 mm {r[1]} zeta")
    else:
        check(r[2] == "—", f"{mm} mm zeta unknown without a scene echo (got {r[2]!r})")

rows = table_after("## Peak tip displacement, damped vs undamped")
check(len(rows) == 3, f"tip table has 3 rows (has {len(rows)})")
for r in rows:
    mm = int(r[0].split()[0])
    u, d = expected[(mm, False)], expected[(mm, True)]
    close(r[1], u["peak_tip_displacement_m"] * 1e3, 5e-4, f"{mm} mm undamped peak tip mm")
    close(r[3], d["peak_tip_displacement_m"] * 1e3, 5e-4, f"{mm} mm damped peak tip mm")
    close(r[2], u["peak_tip_time_s"], 5e-5, f"{mm} mm undamped peak tip time")
    close(r[5], 100 * CHANGE[mm], 0.05, f"{mm} mm change %")

rows = table_after("## Energy transferred from the fluid to the plate (Fig. 14 analogue: `energy.png`)")
check(len(rows) == 6, f"energy table has 6 rows (has {len(rows)})")
for r in rows:
    mm, damped = int(r[0].split()[0]), r[1] == "damped"
    e = expected[(mm, damped)]
    close(r[2], e["energy_transferred_J"], 1e-3 * e["energy_transferred_J"], f"{mm} mm {r[1]} energy")
    close(r[3], e["to_peak"], 1e-3 * e["to_peak"], f"{mm} mm {r[1]} energy until peak tip")

check("-5.0 % (5 mm), +2.0 % (10 mm), -15.0 % (15 mm)" in md, "conclusion states the three changes")
check("exceeds ±10 % for 15 mm (within it for 5 mm, 10 mm)" in md, "conclusion names the plate beyond 10 %")
check("5 mm: yes, 10 mm: yes, 15 mm: yes" in md, "energy until peak: damped more in every synthetic pair")

# ---- bad input ----------------------------------------------------------------------
os.remove(os.path.join(folders[1], "summary.json"))
check(run([os.path.join(SRC, "scripts", "compare_paper.py"), "--out", out] + folders).returncode == 1,
      "compare_paper.py fails when a summary.json is missing")
check(run([os.path.join(SRC, "scripts", "compare_paper.py"), "--out", out, folders[0], folders[0]]).returncode == 1,
      "compare_paper.py fails on two runs of the same case")

if failures:
    print(f"{len(failures)} check(s) failed")
    sys.exit(1)
print("plot_run.py and compare_paper.py: all checks passed")
