"""Plots example 03's CSV files (tip displacement, energies) into PNG files.
Usage: /usr/bin/python3 plot.py OUTDIR"""
import csv
import os
import sys

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt


def read(path):
    with open(path) as f:
        rows = list(csv.reader(f))
    head, data = rows[0], [[float(x) for x in r] for r in rows[1:]]
    return {h: [r[i] for r in data] for i, h in enumerate(head)}


out = sys.argv[1]
tip = read(os.path.join(out, "tip_displacement.csv"))
en = read(os.path.join(out, "energy.csv"))

fig, ax = plt.subplots(figsize=(6, 3.5))
ax.plot(tip["t_s"], [1e3 * x for x in tip["ux_undamped_m"]], label="undamped")
ax.plot(tip["t_s"], [1e3 * x for x in tip["ux_damped_m"]], label="damped, $\\zeta$ = 12 %")
ax.set_xlabel("t (s)")
ax.set_ylabel("tip displacement (mm)")
ax.set_title("10 mm plate, 50 N suddenly applied (cf. paper Fig. 12)")
ax.legend()
fig.tight_layout()
fig.savefig(os.path.join(out, "tip_displacement.png"), dpi=120)

fig, (a, b) = plt.subplots(1, 2, figsize=(10, 3.5))
a.plot(en["t_s"], en["work_undamped_J"], label="undamped")
a.plot(en["t_s"], en["work_damped_J"], label="damped")
a.set_xlabel("t (s)")
a.set_ylabel("energy transferred (J)")
a.set_title("total (cf. Fig. 13a)")
a.legend()
b.plot(en["t_s"], en["step_work_undamped_J"], label="undamped")
b.plot(en["t_s"], en["step_work_damped_J"], label="damped")
b.set_xlabel("t (s)")
b.set_ylabel("energy per step (J)")
b.set_title("per step (cf. Fig. 13b)")
b.legend()
fig.tight_layout()
fig.savefig(os.path.join(out, "energy.png"), dpi=120)
print("wrote", os.path.join(out, "tip_displacement.png"), "and energy.png")
