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
a and s: least squares over every `reduce` line (N >= 2).
Usage: bench_reduce --local > l.txt; mpirun -n N bench_reduce >> r.txt ...;
       /usr/bin/python3 bench/fit_reduce.py l.txt r.txt
"""
import fileinput
import math

import numpy as np

local, red = {}, []
for line in fileinput.input():
    f = line.split()
    if not f:
        continue
    if f[0] == "local":
        w, h = int(f[1]), int(f[2])
        local[(w, h)] = dict(B=float(f[3]) * 1e6, export=float(f[4]), add=float(f[5]), sum=float(f[6]))
    elif f[0] == "reduce":
        red.append(dict(N=int(f[1]), w=int(f[2]), h=int(f[3]), B=float(f[4]) * 1e6, t=float(f[5]), tmin=float(f[6])))

L = lambda n: math.ceil(math.log2(n))
B_all = np.array([v["B"] for v in local.values()])
e = np.sum([v["export"] + v["add"] for v in local.values()]) / B_all.sum()
inv_gamma = np.sum([v["sum"] for v in local.values()]) / B_all.sum()
A = np.array([[L(r["N"]), L(r["N"]) * r["B"]] for r in red])
y = np.array([r["t"] - r["B"] * e for r in red])
(a, s), *_ = np.linalg.lstsq(A, y, rcond=None)
inv_beta = s - inv_gamma
print(f"e = {e * 1e9:.3f} ns/byte ({1 / e / 1e9:.2f} GB/s: export + add_state)")
print(f"1/gamma = {inv_gamma * 1e9:.3f} ns/byte (MPI_SUM's add alone: {1 / inv_gamma / 1e9:.2f} GB/s)")
print(f"a = {a * 1e6:.0f} us per level, s = {s * 1e9:.3f} ns/byte per level "
      f"(transfer alone 1/beta = {inv_beta * 1e9:.3f} ns/byte"
      + (f", beta = {1 / inv_beta / 1e9:.2f} GB/s)" if inv_beta > 0 else ")"))
print()
print("| ranks | image | MB per rank | measured (median, min) | model | model / measured |")
print("| --- | --- | --- | --- | --- | --- |")
for r in sorted(red, key=lambda r: (r["B"], r["N"])):
    p = r["B"] * e + L(r["N"]) * (a + r["B"] * s)
    print(f"| {r['N']} | {r['w']} x {r['h']} | {r['B'] / 1e6:.1f} | {r['t']:.3f} s, {r['tmin']:.3f} s | "
          f"{p:.3f} s | {p / r['t']:.2f} |")

# Real nodes: the transfer at the link's rate, the adds and copies at this
# machine's rates (e, gamma), per-level latency as assumed below. A pass of
# S spp at r samples/s per node: C = S W H / r on one node, C / N on N.
S, rate, f = 256, 13.4e6, 0.10
print()
print(f"10 % of a pass (S = {S} spp per pass, {rate / 1e6:.1f} M samples/s per node):")
print("| link (assumed) | 1080p: per pass on N nodes at N | 4K |")
print("| --- | --- | --- |")
for name, beta, lat in (("10 GbE: 1.25 GB/s, 50 us", 1.25e9, 50e-6), ("100 Gb/s InfiniBand: 12.5 GB/s, 2 us", 12.5e9, 2e-6),
                        ("this machine (fitted)", 1 / inv_beta if inv_beta > 0 else float("inf"), a)):
    cells = []
    for w, h in ((1920, 1080), (3840, 2160)):
        B = 80.0 * w * h
        C = S * w * h / rate
        for n in range(2, 1 << 16):
            red_t = B * e + L(n) * (lat + B / beta + B * inv_gamma)
            if red_t / (C / n + red_t) >= f:
                cells.append(f"N = {n} (reduction {red_t:.2f} s, compute {C / n:.2f} s)")
                break
    print(f"| {name} | {cells[0]} | {cells[1]} |")
