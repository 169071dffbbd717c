#!/usr/bin/python3
"""Plots the time series a sphfem-run leaves in its output folder.

usage: plot_run.py OUT_DIR [--png-dir DIR]

Reads (each optional, at least one must exist)
  tip.csv       t_s, ux_m, uy_m (3-D: and uz_m)       -> tip.png
  pressure.csv  t_s, then one column per probe (p_y0.26m, ...; 3-D p_z0.26m) in Pa -> pressure.png
  energy.csv    t_s, kinetic_J, strain_J, dissipated_J, transferred_J (algorithmic_J, residual_J) -> energy.png
and writes the PNGs into OUT_DIR (or --png-dir). Exit code 1 when none of the
CSV files exists or one cannot be read.
"""
import argparse
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def read_csv(path):
    """Header names and a (rows, columns) array."""
    with open(path) as fh:
        header = fh.readline().strip().split(",")
    data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    if data.size and data.shape[1] != len(header):
        raise ValueError(f"{path}: {data.shape[1]} columns, header names {len(header)}")
    return header, data.reshape(-1, len(header))


def column(header, data, name, path):
    if name not in header:
        raise ValueError(f"{path}: no column {name} (has {', '.join(header)})")
    return data[:, header.index(name)]


def probe_label(name):
    # p_y0.26m -> y = 0.26 m (3-D: p_z0.26m -> z = 0.26 m)
    if (name.startswith("p_y") or name.startswith("p_z")) and name.endswith("m") and "_" not in name[2:]:
        return f"{name[2]} = {name[3:-1]} m"
    return name


def plot_tip(path, png):
    h, d = read_csv(path)
    t = column(h, d, "t_s", path)
    fig, ax = plt.subplots(figsize=(7, 4))
    ax.plot(t, 1e3 * column(h, d, "ux_m", path), label="$u_x$")
    ax.plot(t, 1e3 * column(h, d, "uy_m", path), label="$u_y$")
    if "uz_m" in h:
        ax.plot(t, 1e3 * column(h, d, "uz_m", path), label="$u_z$")
    ax.set_xlabel("t (s)")
    ax.set_ylabel("tip displacement (mm)")
    ax.grid(True, alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(png, dpi=120)
    plt.close(fig)


def plot_pressure(path, png):
    h, d = read_csv(path)
    t = column(h, d, "t_s", path)
    probes = [n for n in h if n != "t_s"]
    fig, ax = plt.subplots(figsize=(8, 4.5))
    colors = plt.cm.viridis(np.linspace(0, 1, max(len(probes), 1)))
    for c, name in zip(colors, probes):
        ax.plot(t, 1e-3 * d[:, h.index(name)], color=c, lw=0.9, label=probe_label(name))
    ax.set_xlabel("t (s)")
    ax.set_ylabel("wall pressure (kPa)")
    ax.grid(True, alpha=0.3)
    if probes:
        ax.legend(fontsize=7, ncol=2 if len(probes) > 10 else 1, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    fig.tight_layout()
    fig.savefig(png, dpi=120)
    plt.close(fig)


def energy_unit(out_dir):
    """J per m of depth (2-D), or J where summary.json says so (3-D)."""
    try:
        import json
        with open(os.path.join(out_dir, "summary.json")) as fh:
            return "J" if json.load(fh).get("energy_unit") == "J" else "J per m of depth"
    except (OSError, ValueError):
        return "J per m of depth"


def plot_energy(path, png):
    h, d = read_csv(path)
    t = column(h, d, "t_s", path)
    fig, ax = plt.subplots(figsize=(7, 4))
    for name, label in (("kinetic_J", "kinetic"), ("strain_J", "strain"), ("dissipated_J", "dissipated"),
                        ("transferred_J", "transferred from the fluid")):
        ax.plot(t, column(h, d, name, path), label=label)
    # Optional columns: the structure's own dissipation and what its balance leaves.
    for name, label in (("algorithmic_J", "integrator's own dissipation"), ("residual_J", "balance residual")):
        if name in h:
            ax.plot(t, column(h, d, name, path), label=label, linestyle="--")
    ax.set_xlabel("t (s)")
    ax.set_ylabel(f"plate energy ({energy_unit(os.path.dirname(path))})")
    ax.grid(True, alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(png, dpi=120)
    plt.close(fig)


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("out_dir")
    ap.add_argument("--png-dir", default=None)
    a = ap.parse_args(argv)
    png_dir = a.png_dir or a.out_dir
    os.makedirs(png_dir, exist_ok=True)
    jobs = (("tip.csv", "tip.png", plot_tip), ("pressure.csv", "pressure.png", plot_pressure),
            ("energy.csv", "energy.png", plot_energy))
    done = 0
    try:
        for csv_name, png_name, fn in jobs:
            path = os.path.join(a.out_dir, csv_name)
            if not os.path.isfile(path):
                print(f"plot_run: no {path}, skipped")
                continue
            fn(path, os.path.join(png_dir, png_name))
            print(f"plot_run: wrote {os.path.join(png_dir, png_name)}")
            done += 1
    except (OSError, ValueError) as e:
        print(f"plot_run: {e}", file=sys.stderr)
        return 1
    if done == 0:
        print(f"plot_run: none of tip.csv, pressure.csv, energy.csv in {a.out_dir}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
