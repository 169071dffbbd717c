"""Projects the measured cost of the fluid on MPI ranks (scripts/mpi_scaling.sh's
scaling.csv) to a cluster: a 3-D dam break of 1e8 particles, strong scaling with the
slabs that are built, and weak scaling (1e5 particles per rank, 1 024 ranks) with a
3-D (cubic) decomposition, for the halo that is built and for a thinner one.
Every assumption is printed with the tables (docs/distributed.md quotes them).
usage: project_scaling.py SCALING_CSV"""
import csv
import math
import statistics
import sys

rows = list(csv.DictReader(open(sys.argv[1])))


def med(dim, ranks, threads, key):
    v = [float(r[key]) for r in rows if int(r["dim"]) == dim and int(r["ranks"]) == ranks
         and int(r["threads_per_rank"]) == threads]
    return statistics.median(v)


# ---- what was measured here (medians) ------------------------------------------
r1 = med(3, 1, 1, "particle_steps_per_s")            # one thread, no halo
r2 = med(3, 1, 2, "particle_steps_per_s")
n3 = med(3, 2, 1, "particles")
halo2 = med(3, 2, 1, "halo_mean")
owned2 = n3 / 2
local_ms = med(3, 2, 1, "exchange_local_ms_per_step")
bytes_step = med(3, 2, 1, "bytes_per_step")
c = 1.0 / r1                                            # s per particle-step, one thread
copy = local_ms * 1e-3 / (owned2 + halo2)               # s per local particle per exchange
rec = bytes_step / (2 * halo2)                          # bytes per halo record
# Halo depth in particle layers: (2 + margin) support radii, kappa h = 2 x 1.33 dx.
w_built = 2.5 * 2 * 1.33
w_thin = 1.25 * 2 * 1.33                                # one support radius + a quarter: two exchanges per step

# ---- assumed for the cluster ------------------------------------------------------
threads, eff = 16, 0.85          # one rank per 16-core socket, OpenMP efficiency
alpha, beta = 2e-6, 10e9         # per-message latency (s), per-rank bandwidth (B/s)
reductions = 3                   # allreduces per step: the step limit, two failure checks

print("measured here (3-D, medians):")
print(f"  one thread {r1 / 1e6:.3f} M particle-steps/s; two threads {r2 / 1e6:.3f} M "
      f"(OpenMP efficiency {r2 / (2 * r1):.2f})")
print(f"  2 ranks: halo {halo2:.0f} per rank = {100 * halo2 / owned2:.1f} % of the owned {owned2:.0f}; "
      f"{rec:.0f} B per halo record; packing and copying {copy * 1e9:.0f} ns per local particle per step")
print(f"assumed: {threads} threads per rank at efficiency {eff}, latency {alpha * 1e6:.0f} us, "
      f"bandwidth {beta / 1e9:.0f} GB/s per rank, {reductions} allreduces of 2 log2(P) latencies per step,")
print("  two neighbour collectives (counts, data) per step; the packing runs on one thread as measured")


def step_time(owned, halo, computed, neighbours, p, copy_threads=1):
    comp = c * (owned + (halo if computed else 0)) / (threads * eff)
    local = copy * (owned + halo) / copy_threads if p > 1 else 0.0
    net = (2 * neighbours * alpha + halo * rec / beta) if p > 1 else 0.0
    red = reductions * 2 * math.ceil(math.log2(p)) * alpha if p > 1 else 0.0
    return comp, local, net, red


def row(p, owned, halo, computed, neighbours, t1, copy_threads=1):
    comp, local, net, red = step_time(owned, halo, computed, neighbours, p, copy_threads)
    t = comp + local + net + red
    print(f"  {p:5d} {owned:12.3g} {halo / owned * 100:8.1f} % {comp * 1e3:9.2f} {local * 1e3:8.2f} "
          f"{net * 1e3:8.3f} {red * 1e3:7.3f} {t * 1e3:9.2f} {t1 / t:7.3f}")
    return t


head = "      P        owned     halo    comp ms  copy ms   net ms  red ms   step ms     eff"

# Strong scaling, slabs along x, of the column 1 x 0.5 x 2 m at 1e8 particles.
N = 1e8
dx = (1.0 / N) ** (1 / 3)
nx, ny, nz = 1 / dx, 0.5 / dx, 2 / dx
print(f"\nstrong scaling, slabs (built), 3-D column of {N:.0e} particles ({nx:.0f} x {ny:.0f} x {nz:.0f} layers), "
      "efficiency = T(1) / (P T(P)):")
print(head)
t1 = sum(step_time(N, 0, True, 0, 1))
for p in [1, 2, 4, 8, 16, 32, 64, 128]:
    s = nx / p
    halo = min(2 * w_built, nx - s) * ny * nz if p > 1 else 0
    if p > 1 and s < 2 * 1.33:
        break
    row(p, N / p, max(halo, 1e-9), True, 2 if p > 1 else 0, t1 / p)
print("  (slabs end at P = nx / (kappa h / dx) = %.0f: a slab must be one cell thick)" % (nx / (2 * 1.33)))

# Weak scaling, cubic decomposition (not built), 1e5 particles per rank.
n_local = 1e5
s = n_local ** (1 / 3)
for name, w, computed, ct in [
        ("the halo as built (2.5 support radii, computed; packing on one thread)", w_built, True, 1),
        ("a halo of 1.25 support radii, exchanged twice per step, not computed; packing on one thread", w_thin, False, 1),
        ("the same thin halo, packing on the rank's threads", w_thin, False, threads * eff)]:
    print(f"\nweak scaling, cubic decomposition (not built), {n_local:.0e} particles per rank, {name}; "
          "efficiency = T(1 rank, no halo) / T(P):")
    print(head)
    t1 = sum(step_time(n_local, 0, True, 0, 1))
    for p in [1, 8, 64, 512, 1024]:
        # a rank inside the block has 26 neighbours and the full shell; the worst rank sets the pace
        halo = ((s + 2 * w) ** 3 - s ** 3) if p >= 27 else ((s + w) ** 3 - s ** 3 if p > 1 else 0)
        row(p, n_local, max(halo, 1e-9), computed, 26 if p >= 27 else 7, t1, ct)
