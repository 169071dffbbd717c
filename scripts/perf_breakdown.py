#!/usr/bin/python3
"""Groups a `perf report --stdio --no-children --sort symbol -g none` listing into
the phases of a step (pair loop, neighbour build, mirrors, ...).

usage: perf report -i perf.data --stdio --no-children --sort symbol -g none | scripts/perf_breakdown.py
"""
import re
import sys

# First match wins; order matters (pair_loop before the generic Fluid entries).
PHASES = [
    ("pair loop: density pass (half-stencil search, lists, drho/dt, chunk sums)", r"::density_pass"),
    ("pair loop: force pass (pressure, viscosity, XSPH, chunk sums)", r"::force_pass"),
    ("chunk plan and density refresh between the passes", r"::plan_chunks|::refresh_packed_density|Packed::refresh"),
    ("mirrors (ghost generation)", r"MirrorGhosts<.*>::generate"),
    ("reorder (cell-list build + permute by cell)", r"::reorder|Particles<.*>::reorder|CellList<.*>::build"),
    ("neighbour build + packing (ghost cell list, packed arrays, P/rho^2)", r"Fluid<.*>::evaluate"),
    ("integrator updates", r"LeapFrog::advance|Verlet<.*>::advance|reflect_into_tank"),
    ("end of step (EOS, CFL maxima, blow-up check)", r"Fluid<.*>::finish"),
    ("contact (search + solve + exchange)", r"sphfem::contact::"),
    ("FEM (assembly, factorisation, solve)", r"sphfem::fem::|Eigen::Simplicial|Eigen::internal::.*[Ss]parse|SparseMatrix|ldlt"),
    ("probes + output", r"Probes|sphfem::io::|CsvSeries|ostream|write_atomically|vtk"),
    ("set-up (dense eigen-solve for modal Rayleigh coefficients, once per run)",
     r"gebp_kernel|Tridiagonal|tridiagonal|[Hh]ouseholder|partial_lu|outer_product_selector|selfadjoint_matrix_vector"),
    ("OpenMP runtime / kernel / libc", r"libgomp|GOMP_|\[k\]|omp_|memmove|memset|memcpy"),
]


def main():
    totals = {name: 0.0 for name, _ in PHASES}
    other = 0.0
    for line in sys.stdin:
        m = re.match(r"\s*([0-9.]+)%\s+(.*)$", line)
        if not m:
            continue
        pct, sym = float(m.group(1)), m.group(2)
        for name, pat in PHASES:
            if re.search(pat, sym):
                totals[name] += pct
                break
        else:
            other += pct
    print("| phase | share of samples |\n|---|---|")
    for name, _ in PHASES:
        if totals[name] > 0:
            print(f"| {name} | {totals[name]:.1f} % |")
    print(f"| other | {other:.1f} % |")


if __name__ == "__main__":
    main()
