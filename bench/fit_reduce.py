#!/usr/bin/python3
"""bench/fit_reduce.py: fits the reduction model of docs/distributed.md to
bench_reduce's lines (stdin or the files named) and prints predicted against
measured, then the node counts at which the reduction is 10 % of a pass.

Model of one pass's reduction over N ranks, B bytes of film per rank:
    t(N, B) = B e + L(N) (a + B s),   L(N) = ceil(log2 N)
e: once per pass, every rank's export_state and rank 0's add_state, per byte
   (measured by `bench_reduce --local`, not fitted);
a: latency per tree level; s = 1/beta + 1/gamma: per byte and level, the
   transfer (beta) and MPI_SUM's add (gamma, measured alone by --local).
a and s: least squares of the relative residuals over every `reduce` line
(N >= 2; several rounds: the median of each point's rounds); the `raw` lines
(a plain MPI_Reduce: no copies, e = 0) are fitted the same way.
Usage: bench_reduce --local > l.txt; mpirun -n N bench_reduce >> r.txt ...;
       /usr/bin/python3 bench/fit_reduce.py l.txt r.txt
"""
import fileinput
import math

import numpy as np

local, runs = {}, {"reduce": [], "raw": []}
for line in fileinput.input():
    f = line.split()
    if not f:
        continue
    if f[0] == "local":
        w, h = int(f[1]), int(f[2])
        local.setdefault((w, h), []).append(dict(B=float(f[3]) * 1e6, export=float(f[4]), add=float(f[5]),
                                                 sum=float(f[6])))
    elif f[0] in runs:
        runs[f[0]].append(dict(N=int(f[1]), w=int(f[2]), h=int(f[3]), B=float(f[4]) * 1e6, t=float(f[5]),
                               tmin=float(f[6])))


FIT_MIN_BYTES = 40e6  # above the 32 MB L3 cache of this machine (lscpu)


def L(n):
    return math.ceil(math.log2(n))


def med(xs):
    xs = sorted(xs)
    return xs[len(xs) // 2]


# Several rounds (files) of one configuration: the median of the rounds' medians.
loc = {k: {q: med([r[q] for r in v]) for q in ("B", "export", "add", "sum")} for k, v in local.items()}
B_all = sum(v["B"] for v in loc.values())
e = sum(v["export"] + v["add"] for v in loc.values()) / B_all
inv_gamma = sum(v["sum"] for v in loc.values()) / B_all
print(f"e = {e * 1e9:.3f} ns/byte ({1 / e / 1e9:.2f} GB/s: export_state + add_state, once per pass)")
print(f"1/gamma = {inv_gamma * 1e9:.3f} ns/byte (y += x alone, MPI_SUM's loop: {1 / inv_gamma / 1e9:.2f} GB/s)")

fits = {}
for kind, fixed in (("reduce", e), ("raw", 0.0)):
    groups = {}
    for r in runs[kind]:
        groups.setdefault((r["N"], r["w"], r["h"]), []).append(r)
    pts = [dict(N=k[0], w=k[1], h=k[2], B=v[0]["B"], t=med([x["t"] for x in v]), lo=min(x["t"] for x in v),
                hi=max(x["t"] for x in v), n=len(v)) for k, v in groups.items()]
    if not pts:
        continue
    # Least squares of the relative residuals (each point weighted by
    # 1 / t) over the films larger than the last-level cache (FIT_MIN_BYTES):
    # a film that fits in it moves at cache speed, below the per-byte cost
    # of the real images' films (tens to hundreds of MB).
    fit = [p for p in pts if p["B"] >= FIT_MIN_BYTES]
    wt = np.array([1.0 / p["t"] for p in fit])
    A = np.array([[L(p["N"]), L(p["N"]) * p["B"]] for p in fit]) * wt[:, None]
    y = np.array([p["t"] - p["B"] * fixed for p in fit]) * wt
    (a, s), *_ = np.linalg.lstsq(A, y, rcond=None)
    note = ""
    if a < 0.0:
        # Guard: a latency below the noise fits negative; it is then 0 and s
        # is fitted alone.
        a, note = 0.0, " (the latency fitted negative, below the noise: fixed at 0)"
        (s,), *_ = np.linalg.lstsq(A[:, 1:], y, rcond=None)
    fits[kind] = (a, s)
    inv_beta = s - inv_gamma
    print()
    print(f"{kind}: t = {'B e + ' if fixed else ''}L(N) (a + B s), a = {a * 1e6:.0f} us, s = {s * 1e9:.3f} ns/byte "
          f"({1 / s / 1e9:.2f} GB/s per level; transfer alone 1/beta = s - 1/gamma = {inv_beta * 1e9:.3f} ns/byte)"
          + note)
    print("| ranks | image | MB per rank | measured: median (range over rounds) | model | model / measured |")
    print("| --- | --- | --- | --- | --- | --- |")
    for p in sorted(pts, key=lambda p: (p["B"], p["N"])):
        m = p["B"] * fixed + L(p["N"]) * (a + p["B"] * s)
        rng = f" ({p['lo']:.3f} to {p['hi']:.3f})" if p["n"] > 1 else ""
        print(f"| {p['N']} | {p['w']} x {p['h']} | {p['B'] / 1e6:.1f} | {p['t']:.3f} s{rng} | {m:.3f} s | "
              f"{m / p['t']:.2f}{'' if p['B'] >= FIT_MIN_BYTES else ' (not fitted: in cache)'} |")

# Real nodes: per tree level the link's latency and bandwidth (assumed) and
# MPI_SUM's add at this machine's rate (gamma); once per pass odraz's copies
# (e). A pass of S spp at r samples/s per node: C = S W H / r on one node.
S, rate, f = 256, 13.4e6, 0.10
print()
print(f"The reduction at 10 % of a pass (S = {S} spp per pass, {rate / 1e6:.1f} M samples/s per node):")
print("| link (assumed) | 1080p | 4K |")
print("| --- | --- | --- |")
for name, lat, per_byte in (("10 GbE: 1.25 GB/s, 50 us", 50e-6, 1 / 1.25e9 + inv_gamma),
                            ("100 Gb/s InfiniBand: 12.5 GB/s, 2 us", 2e-6, 1 / 12.5e9 + inv_gamma),
                            ("this machine's fit of odraz's reduce", *fits.get("reduce", (0.0, 0.0)))):
    cells = []
    for w, h in ((1920, 1080), (3840, 2160)):
        B = 80.0 * w * h
        C = S * w * h / rate
        for n in range(2, 1 << 16):
            red_t = B * e + L(n) * (lat + B * per_byte)
            if red_t / (C / n + red_t) >= f:
                cells.append(f"N = {n} (reduction {red_t:.2f} s, compute {C / n:.2f} s)")
                break
        else:
            cells.append("never")
    print(f"| {name} | {cells[0]} | {cells[1]} |")
