#!/usr/bin/python3
"""Plots of 06_tradeoff's CSV: error against cost per problem, with the Pareto front.

usage: plot_tradeoff.py tradeoff.csv OUTDIR  -> OUTDIR/tradeoff_<problem>.png, OUTDIR/pareto.md
"""
import csv
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def load(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    for r in rows:
        for k in ("resolution", "cfl", "size", "steps", "particle_steps", "wall_s", "cpu_s", "error", "error2"):
            try:
                r[k] = float(r[k])
            except ValueError:
                r[k] = float("nan")
    return rows


def label(r):
    if r["problem"] in ("dam_break", "tank"):
        return f'{r["kernel"]} / {r["integrator"]} / CFL {r["cfl"]:g}'
    if r["problem"] == "cantilever":
        return r["element"]
    if r["problem"] == "plate":
        return f'{r["integrator"]} / {r["element"]} / dt {r["cfl"]:g} s'
    return r["integrator"] + (" (mesh %d dofs)" % r["size"] if r["size"] != 306 else "")


def pareto(points):
    """Non-dominated (cost, error) points, cheapest first."""
    front, best = [], math.inf
    for c, e, r in sorted(points, key=lambda p: (p[0], p[1])):
        if e < best:
            front.append((c, e, r))
            best = e
    return front


def describe(r):
    if r["problem"] == "dam_break":
        return f'{r["kernel"]}, {r["integrator"]}, a/dx = {r["resolution"]:g}, CFL {r["cfl"]:g}'
    if r["problem"] == "tank":
        return f'{r["kernel"]}, {r["integrator"]}, H/dx = {r["resolution"]:g}, CFL {r["cfl"]:g}'
    if r["problem"] == "cantilever":
        k = int(r["resolution"])
        return f'{r["element"]}, {4 * k} x {k} elements'
    if r["problem"] == "plate":
        return f'{r["integrator"]}, {r["element"]}, dx = {0.2 / r["resolution"] * 1e3:.3g} mm, dt = {r["cfl"]:g} s'
    return f'{r["integrator"]}, T1/dt = {r["resolution"]:.3g}, {int(r["size"])} dofs'


def main():
    path, out = sys.argv[1], sys.argv[2]
    rows = load(path)
    titles = {
        "dam_break": "Dam break: surge front vs Martin & Moyce",
        "tank": "Hydrostatic tank: bottom pressure vs rho g H",
        "cantilever": "Cantilever: tip deflection vs 0.0089",
        "vibration": "Cantilever vibration: first period vs Euler-Bernoulli",
        "plate": "Paper's plate scene: peak tip displacement vs the finest run",
    }
    md = []
    for problem, title in titles.items():
        rs = [r for r in rows if r["problem"] == problem and math.isfinite(r["error"]) and r["error"] > 0]
        if not rs:
            continue
        fig, ax = plt.subplots(figsize=(6.4, 4.4), dpi=80)
        groups = {}
        for r in rs:
            groups.setdefault(label(r), []).append(r)
        markers = "os^vD<>ph*"
        for k, (name, g) in enumerate(sorted(groups.items())):
            g.sort(key=lambda r: r["cpu_s"])
            ax.loglog([max(r["cpu_s"], 1e-4) for r in g], [100 * r["error"] for r in g], marker=markers[k % len(markers)],
                      linestyle="-", linewidth=0.8, markersize=5, label=name)
        front = pareto([(max(r["cpu_s"], 1e-4), r["error"], r) for r in rs])
        ax.step([c for c, _, _ in front], [100 * e for _, e, _ in front], where="post", color="k", linewidth=1.6,
                alpha=0.35, label="Pareto front")
        ax.set_xlabel("cost: CPU time of the run, s")
        ax.set_ylabel("error, %")
        ax.set_title(title, fontsize=10)
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=7)
        fig.tight_layout()
        fig.savefig(os.path.join(out, f"tradeoff_{problem}.png"))
        plt.close(fig)
        md.append(f"### {title}\n\n| choice | error % | CPU s | steps | particle-steps |\n|---|---|---|---|---|")
        for c, e, r in front:
            ps = f'{r["particle_steps"]:.3g}' if r["particle_steps"] > 0 else "-"
            md.append(f'| {describe(r)} | {100 * e:.3g} | {c:.3g} | {int(r["steps"])} | {ps} |')
        md.append("")
    with open(os.path.join(out, "pareto.md"), "w") as f:
        f.write("\n".join(md) + "\n")


if __name__ == "__main__":
    main()
