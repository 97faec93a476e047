#!/usr/bin/env python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""A plain numpy implementation of the same reduced model, for the speed
ratio: the energy, gradient and Hessian from the same coefficient tensors
(einsum), and the same exhaustive sweep (eliminate all but the last
coordinate with numpy.polynomial, numpy.roots, Newton polish). It reads
DIR/energy.json and DIR/cpp.json written by benchShellModel in the same run
and prints both timings and their ratios, plus the equilibrium count of
each implementation as a check that they solve the same problem."""
import json
import sys
import time

import numpy as np
from numpy.polynomial import polynomial as P

d = sys.argv[1]
E = json.load(open(f"{d}/energy.json"))
cpp = json.load(open(f"{d}/cpp.json"))
n = E["n"]
c0, c1 = E["c0"], np.array(E["c1"])
C2 = np.array(E["c2"]).reshape(n, n)
C3 = np.array(E["c3"]).reshape(n, n, n)
C4 = np.array(E["c4"]).reshape(n, n, n, n)
tip = np.array(E["tip"])


def evaluate(q):
    A4 = np.einsum("ijkl,k,l->ij", C4, q, q)
    A3 = np.einsum("ijk,k->ij", C3, q)
    H = C2 + A3 + 0.5 * A4
    g = c1 + C2 @ q + 0.5 * A3 @ q + A4 @ q / 6.0
    e = c0 + c1 @ q + 0.5 * q @ C2 @ q + q @ A3 @ q / 6.0 + q @ A4 @ q / 24.0
    return e, g, H


# Evaluation timing.
q = np.array([13.3, -39.3, -10.4])
reps = 20000
t0 = time.perf_counter()
for _ in range(reps):
    q[0] += 1e-9
    evaluate(q)
eval_s = (time.perf_counter() - t0) / reps

# The sweep: E = e(s) + f(s).p + 1/2 p.P(s).p with s = q[n-1] (physical units).
s = n - 1
o = list(range(n - 1))
e_s = np.array([c0, c1[s], C2[s, s] / 2, C3[s, s, s] / 6, C4[s, s, s, s] / 24])
f0 = [np.array([c1[a], C2[a, s], C3[a, s, s] / 2, C4[a, s, s, s] / 6]) for a in o]
Pm = [[np.array([C2[a, b], C3[a, b, s], C4[a, b, s, s] / 2]) for b in o] for a in o]
det = P.polysub(P.polymul(Pm[0][0], Pm[1][1]), P.polymul(Pm[0][1], Pm[1][0]))
adj = [[Pm[1][1], -Pm[0][1]], [-Pm[1][0], Pm[0][0]]]


def equilibria(F):
    Q = F * tip
    f = [P.polysub(f0[a], [Q[o[a]]]) for a in range(2)]
    de = P.polysub(P.polyder(e_s), [Q[s]])
    u = [P.polyadd(P.polymul(adj[a][0], f[0]), P.polymul(adj[a][1], f[1])) for a in range(2)]
    fu = P.polyadd(P.polymul(P.polyder(f0[0]), u[0]), P.polymul(P.polyder(f0[1]), u[1]))
    uPu = np.zeros(1)
    for a in range(2):
        for b in range(2):
            uPu = P.polyadd(uPu, P.polymul(P.polymul(u[a], P.polyder(Pm[a][b])), u[b]))
    G = P.polyadd(P.polysub(P.polymul(P.polymul(det, det), de), P.polymul(det, fu)), 0.5 * uPu)
    roots = np.roots(G[::-1])
    out = []
    for r in roots[np.abs(roots.imag) < 1e-6 * (1 + np.abs(roots.real))].real:
        Pr = np.array([[P.polyval(r, Pm[a][b]) for b in range(2)] for a in range(2)])
        fr = np.array([P.polyval(r, f[a]) for a in range(2)])
        qq = np.empty(n)
        qq[o] = -np.linalg.solve(Pr, fr)
        qq[s] = r
        for _ in range(5):
            _, g, H = evaluate(qq)
            qq = qq - np.linalg.solve(H, g - Q)
        if not any(np.linalg.norm(qq - x) < 1e-6 * (1 + np.linalg.norm(x)) for x in out):
            out.append(qq)
    return out


t0 = time.perf_counter()
count = sum(len(equilibria(F)) for F in np.linspace(0.0, 40.0, 601))
sweep_s = time.perf_counter() - t0

print(f"{'':28s} {'C++':>12s} {'numpy':>12s} {'ratio':>8s}")
print(f"{'energy+gradient+Hessian':28s} {cpp['eval_s'] * 1e9:10.1f} ns {eval_s * 1e6:9.2f} us {eval_s / cpp['eval_s']:8.0f}x")
print(f"{'sweep, 601 loads, all equil.':28s} {cpp['sweep_s'] * 1e3:10.2f} ms {sweep_s:10.3f} s {sweep_s / cpp['sweep_s']:8.0f}x")
print(f"{'equilibria found':28s} {cpp['equilibria']:12d} {count:12d}")
