#!/usr/bin/python3
"""PNG maps of the stability sweep: plot_stability.py DIR reads DIR/*.csv (from
07_stability_map) and writes DIR/*.png. Each figure is skipped when its CSV is absent."""
import csv
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def read(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def num(x):
    try:
        return float(x)
    except ValueError:
        return math.nan


def save(fig, out, name):
    fig.tight_layout()
    fig.savefig(os.path.join(out, name), dpi=80)
    plt.close(fig)
    print("wrote", os.path.join(out, name))


def fluid_edges(d):
    p = os.path.join(d, "fluid_edges.csv")
    if not os.path.exists(p):
        return
    rows = read(p)
    labels = sorted({(r["scene"], "dx=" + r["dx"], r["kernel"], r["integrator"]) for r in rows})
    cols = sorted({(num(r["c0_factor"]), num(r["alpha"])) for r in rows})
    grid = [[math.nan] * len(cols) for _ in labels]
    for r in rows:
        i = labels.index((r["scene"], "dx=" + r["dx"], r["kernel"], r["integrator"]))
        j = cols.index((num(r["c0_factor"]), num(r["alpha"])))
        s, u = num(r["courant_stable"]), num(r["courant_unstable"])
        grid[i][j] = 0.5 * (s + u) if math.isfinite(u) else s
    fig, ax = plt.subplots(figsize=(9, 4))
    im = ax.imshow(grid, cmap="viridis", aspect="auto")
    for i in range(len(labels)):
        for j in range(len(cols)):
            ax.text(j, i, f"{grid[i][j]:.2f}", ha="center", va="center", color="w", fontsize=7)
    ax.set_yticks(range(len(labels)), [" ".join(l) for l in labels], fontsize=7)
    ax.set_xticks(range(len(cols)), [f"c0x{c:g}\nα={a:g}" for c, a in cols], fontsize=7)
    ax.set_title("fluid: measured Courant edge C = Δt (c0 + v_ff)/h (theory: CFL ~ 1; library default 0.25)",
                 fontsize=9)
    fig.colorbar(im, ax=ax, label="C at the edge")
    save(fig, d, "stability_fluid_edges.png")


def wilson(d):
    p = os.path.join(d, "wilson_map.csv")
    e = os.path.join(d, "wilson_edges.csv")
    if not os.path.exists(p):
        return
    rows = read(p)
    fig, ax = plt.subplots(figsize=(6, 4))
    st = [(num(r["theta"]), num(r["dt_over_Tmin"])) for r in rows if r["stable"] == "1"]
    un = [(num(r["theta"]), num(r["dt_over_Tmin"])) for r in rows if r["stable"] == "0"]
    if st:
        ax.scatter(*zip(*st), s=12, c="tab:green", label="bounded")
    if un:
        ax.scatter(*zip(*un), s=12, c="tab:red", marker="x", label="grows")
    if os.path.exists(e):
        ed = [(num(r["theta"]), num(r["theory_dt_over_Tmin"])) for r in read(e)]
        ed = [x for x in ed if math.isfinite(x[1])]
        if ed:
            ax.plot(*zip(*sorted(ed)), "k-", label="theory: ρ(A) = 1")
    ax.axvline(1.366, color="gray", ls="--", lw=1)
    ax.text(1.37, 0.15, "θ = 1.366", fontsize=7)
    ax.set_yscale("log")
    ax.set_xlabel("θ")
    ax.set_ylabel("Δt / T_min")
    ax.set_title("Wilson-θ on the rubber plate (linear, undamped)", fontsize=9)
    ax.legend(fontsize=7)
    save(fig, d, "stability_wilson_map.png")


def central_difference(d):
    p = os.path.join(d, "central_difference_edges.csv")
    if not os.path.exists(p):
        return
    rows = read(p)
    fig, ax = plt.subplots(figsize=(6, 3.5))
    marks = {"rubber_plate": "o", "cantilever": "s"}
    colors = {0.0: "tab:blue", 0.05: "tab:orange", 0.25: "tab:red"}
    seen = set()
    for r in rows:
        z = num(r["zeta"])
        lab = f"{r['structure']} ζ={z:g}"
        ax.scatter(num(r["E_Pa"]), num(r["edge_over_limit"]), marker=marks.get(r["structure"], "^"),
                   c=colors.get(z, "k"), label=None if lab in seen else lab)
        seen.add(lab)
    ax.axhline(1.0, color="k", lw=1)
    ax.set_xscale("log")
    ax.set_xlabel("E, Pa")
    ax.set_ylabel("measured edge / (2/ω_max)")
    ax.set_title("central difference: measured edge vs 2/ω_max", fontsize=9)
    ax.legend(fontsize=6)
    save(fig, d, "stability_central_difference.png")


def coupled(d):
    p = os.path.join(d, "coupled_runs.csv")
    if not os.path.exists(p):
        return
    rows = read(p)
    fig, axs = plt.subplots(1, 2, figsize=(9, 3.5))
    deepest = max(num(r["max_penetration_dx"]) for r in rows)
    colours = {"wilson": "tab:blue", "newmark": "tab:orange"}
    for r in rows:
        ok = r["stable"] == "1"
        axs[0].scatter(num(r["courant"]), num(r["speed_m_s"]) + 0.05 * math.log10(num(r["E_Pa"])),
                       c="tab:green" if ok else "tab:red", marker="o" if ok else "x", s=14)
        integ = r.get("integrator", "wilson")
        axs[1].scatter(num(r["added_mass_ratio"]), max(100 * num(r["energy_excess"]), 0.01),
                       c=colours.get(integ, "k"), marker="o" if ok else "x", s=14)
    axs[0].set_xlabel("Courant number C")
    axs[0].set_ylabel("impact speed, m/s (offset by log E)")
    axs[0].set_title(f"coupled: bounded (o) / stopped (x); deepest particle {deepest:.2g} dx", fontsize=9)
    axs[1].axhline(5, color="k", lw=1)
    axs[1].set_xscale("log")
    axs[1].set_yscale("log")
    axs[1].set_xlabel("added-mass ratio ρ_f L/(ρ_s t)")
    axs[1].set_ylabel("largest energy growth, % of scale")
    for name, c in colours.items():
        axs[1].scatter([], [], c=c, s=14, label=name)
    axs[1].legend(fontsize=7)
    axs[1].set_title("energy growth vs added mass (x: stopped; line: 5 %)", fontsize=9)
    save(fig, d, "stability_coupled.png")


def long_runs(d):
    import glob
    rows = []
    for p in sorted(glob.glob(os.path.join(d, "long_runs*.csv"))):
        rows += read(p)
    if not rows:
        return
    fig, ax = plt.subplots(figsize=(6, 3.5))
    for name in sorted({r["run"] for r in rows}):
        pts = [(num(r["t_s"]), num(r["energy_drift"])) for r in rows if r["run"] == name]
        ax.plot(*zip(*pts), marker=".", label=name)
    ax.axhline(0, color="k", lw=0.5)
    ax.set_xlabel("t, s")
    ax.set_ylabel("energy drift / energy scale")
    ax.set_title("long runs: energy drift (negative: dissipated by viscosity)", fontsize=9)
    ax.legend(fontsize=7)
    save(fig, d, "stability_long_runs.png")


def main():
    d = sys.argv[1] if len(sys.argv) > 1 else "."
    for f in (fluid_edges, wilson, central_difference, coupled, long_runs):
        try:
            f(d)
        except Exception as exc:  # a figure that fails must not hide the others
            print(f"warning: {f.__name__}: {exc}")


if __name__ == "__main__":
    main()
