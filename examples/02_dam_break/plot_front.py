"""Plots front.csv of 02_dam_break against Martin & Moyce (1952): plot_front.py OUT_DIR DATA_DIR."""
import csv
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt


def read(path):
    with open(path) as f:
        rows = list(csv.reader(f))[1:]
    return [[float(v) for v in r] for r in rows if r]


out, data = sys.argv[1], sys.argv[2]
sim = read(f"{out}/front.csv")
mm = read(f"{data}/martin_moyce_1952_front.csv")
plt.plot([r[2] for r in sim], [r[3] for r in sim], "-", label="sphfem")
plt.plot([r[0] for r in mm], [r[1] for r in mm], "o", label="Martin & Moyce 1952")
plt.xlabel("T = t sqrt(2g/a)")
plt.ylabel("Z = front / a")
plt.legend()
plt.grid(True)
plt.savefig(f"{out}/front.png", dpi=120)
