"""Projects the measured cost of the fluid on MPI ranks (scripts/mpi_scaling.sh's
scaling.csv) to a cluster: a 3-D dam break of 1e8 particles, strong scaling with slabs
and with recursive bisection (both built), and weak scaling (1e5 particles per rank,
up to 1 024 ranks) with bisection, for the halo that is built and for a thinner one.
The bisection tables cut the column's geometry as mpi::Cuts::bisection does (each cut
halves a part's rank range across its longest side) without the code's rounding of
the cuts to cell edges, and take the rank with the largest halo as the pace.
Every assumption is printed with the tables (docs/distributed.md quotes them).
usage: project_scaling.py SCALING_CSV"""
import csv
import math
import statistics
import sys

rows = list(csv.DictReader(open(sys.argv[1])))


def med(dim, ranks, threads, key, cuts="slabs"):
    v = [float(r[key]) for r in rows if int(r["dim"]) == dim and int(r["ranks"]) == ranks
         and int(r["threads_per_rank"]) == threads and r.get("cuts", "slabs") == cuts]
    return statistics.median(v)


def have(dim, ranks, cuts):
    return any(int(r["dim"]) == dim and int(r["ranks"]) == ranks and r.get("cuts", "slabs") == cuts for r in rows)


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
for p in (2, 4):
    if have(3, p, "bisection"):
        print(f"  {p} ranks: halo mean {med(3, p, 1, 'halo_mean', 'bisection'):.0f} per rank with bisection, "
              f"{med(3, p, 1, 'halo_mean'):.0f} with slabs (the end of the run)")
print(f"assumed: {threads} threads per rank at efficiency {eff}, latency {alpha * 1e6:.0f} us, "
      f"bandwidth {beta / 1e9:.0f} GB/s per rank, {reductions} allreduces of 2 log2(P) latencies per step,")
print("  two neighbour collectives (counts, data) per step; the packing and copying at the one-thread cost measured,")
print("  or that cost spread over the rank's threads at the same OpenMP efficiency (its loops are threaded; their")
print("  scaling is not measured on this 2-core machine)")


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
      "packing at the one-thread cost, efficiency = T(1) / (P T(P)):")
print(head)
t1 = sum(step_time(N, 0, True, 0, 1))
for p in [1, 2, 4, 8, 16, 32, 64, 128]:
    s = nx / p
    halo = min(2 * w_built, nx - s) * ny * nz if p > 1 else 0
    if p > 1 and s < 2 * 1.33:
        break
    row(p, N / p, max(halo, 1e-9), True, 2 if p > 1 else 0, t1 / p)
print("  (slabs end at P = nx / (kappa h / dx) = %.0f: a slab must be one cell thick)" % (nx / (2 * 1.33)))


def bisect(lo, hi, p):
    """The boxes of p ranks: each cut halves the rank range across the longest side, at its share of the volume."""
    if p == 1:
        return [(lo, hi)]
    ext = [h - l for l, h in zip(lo, hi)]
    a = ext.index(max(ext))
    nl = p // 2
    cut = lo[a] + ext[a] * nl / p
    below, above = list(hi), list(lo)
    below[a], above[a] = cut, cut
    return bisect(lo, below, nl) + bisect(above, hi, p - nl)


def worst_rank(domain, p, w):
    """Owned, halo (the box widened by w, clipped to the domain, less the box: a uniformly filled
    domain) and neighbours (boxes within 2 w on every axis) of the rank with the largest halo."""
    boxes = bisect([0.0] * 3, list(domain), p)
    best = (0.0, 0.0, 0)
    for k, (lo, hi) in enumerate(boxes):
        own = math.prod(h - l for l, h in zip(lo, hi))
        wide = math.prod(min(h + w, d) - max(l - w, 0.0) for l, h, d in zip(lo, hi, domain))
        if p > 1 and wide - own > best[1]:
            near = sum(1 for j, (l2, h2) in enumerate(boxes) if j != k and all(
                l2[c] - w < hi[c] + w and lo[c] - w < h2[c] + w for c in range(3)))
            best = (own, wide - own, near)
    return best if p > 1 else (math.prod(domain), 0.0, 0)


print(f"\nstrong scaling, recursive bisection (built), the same column; the rank with the largest halo sets "
      "the pace; packing at the one-thread cost, efficiency = T(1) / (P T(P)):")
print(head)
for p in [1, 2, 4, 8, 16, 32, 64, 128, 256, 512, 1024]:
    owned, halo, near = worst_rank((nx, ny, nz), p, w_built)
    row(p, owned, max(halo, 1e-9), True, near, t1 / p)

# Weak scaling with bisection, 1e5 particles per rank: the column's shape (1 : 0.5 : 2) grown to P x 1e5.
n_local = 1e5
for name, w, computed, ct in [
        ("the halo as built (2.5 support radii, computed); packing at the one-thread cost", w_built, True, 1),
        ("the halo as built; packing spread over the rank's threads", w_built, True, threads * eff),
        ("a halo of 1.25 support radii, exchanged twice per step, not computed (not built); packing spread over "
         "the rank's threads", w_thin, False, threads * eff)]:
    print(f"\nweak scaling, recursive bisection, {n_local:.0e} particles per rank, {name}; "
          "efficiency = T(1 rank, no halo) / T(P):")
    print(head)
    t1 = sum(step_time(n_local, 0, True, 0, 1))
    for p in [1, 8, 27, 64, 512, 1024]:
        k = (p * n_local / (1 * 0.5 * 2)) ** (1 / 3)
        owned, halo, near = worst_rank((k, 0.5 * k, 2 * k), p, w)
        row(p, owned, max(halo, 1e-9), computed, near, t1, ct)
