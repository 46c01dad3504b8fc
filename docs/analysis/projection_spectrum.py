#!/usr/bin/env python3
"""Spectral radius of the discrete velocity projection of isph (issue 2 diagnosis).

One step maps the predicted fluid velocity u* to u = u* - (dt/rho0) G p with
A p = -(rho0/dt) D u* (alpha = 0 part of the PPE), i.e. u = M u*,
M = I + G A^-1 D. An exact projection has eigenvalues 0 and 1; an eigenvalue with
|lambda| > 1 grows by that factor every step, whatever dt is. This script builds
D, A and G as crates/isph-core/src/solver.rs does (quintic kernel, h = 1.3 d0,
Morris Laplacian with eta^2 = 0.01 h^2, density free-surface test rho < 0.95 rho_lat,
dry dummies excluded) for the 2D still tank of cases/hydrostatic_2d.toml at
d0 = 0.02 m (a lattice, or a VTP frame written by `isph run`), and prints the
largest |lambda| - 1 and where its eigenvector lives.

  python3 docs/analysis/projection_spectrum.py                       # t = 0 lattice
  python3 docs/analysis/projection_spectrum.py --frame RUN/frames/frame_00004.vtp
  ... --gradient symamb --divergence nearadj                         # the adjoint pair

Gradient forms (fluid rows): mixed = ambient (Asai Eq. 2.14) next to the free surface,
kernel-corrected difference elsewhere (what the solver does); ambient; sym
(sum V (p_i + p_j) grad W, the adjoint of the difference divergence); symamb = sym
in the bulk, ambient next to the surface; diff; corrected.
Divergence forms (PPE rows): diff (Eq. 2.18, what the solver does); adj (no self
term, the adjoint of the ambient gradient); nearadj = adj for fluid rows next to the
free surface, diff elsewhere. Needs numpy only; about 20 s.
"""
import argparse
import re

import numpy as np

ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
ap.add_argument("--frame", help="VTP frame of a d0 = 0.02 hydrostatic_2d run")
ap.add_argument("--gradient", default="mixed",
                choices=["mixed", "ambient", "sym", "symamb", "diff", "corrected"])
ap.add_argument("--divergence", default="diff", choices=["diff", "adj", "nearadj"])
ap.add_argument("--fluid-only-surface", action="store_true",
                help="apply the free-surface test to fluid only (spec 5.2 (a))")
args = ap.parse_args()

d0 = 0.02
h = 1.3 * d0
R = 3 * h
V = d0 * d0
eta2 = 0.01 * h * h
dt, rho0, gacc = 1e-4, 1000.0, 9.81


def lattice():
    W, Ht, Hw, nl = 0.8, 0.6, 0.4, 4
    nx, ny, nw = round(W / d0), round(Ht / d0), round(Hw / d0)
    pts, kind = [], []
    for i in range(-nl, nx + nl):
        for j in range(-nl, ny):
            inside = 0 <= i < nx and 0 <= j < ny
            if inside and j >= nw:
                continue
            pts.append(((i + 0.5) * d0, (j + 0.5) * d0))
            kind.append(0 if inside else 1)
    return np.array(pts), np.array(kind)


def read_vtp(path):
    t = open(path).read()
    arrs = {m.group(1): np.array(m.group(2).split(), dtype=float)
            for m in re.finditer(r'<DataArray[^>]*Name="([^"]+)"[^>]*>(.*?)</DataArray>', t, re.S)}
    m = re.search(r"<Points>\s*<DataArray[^>]*>(.*?)</DataArray>", t, re.S)
    pts = np.array(m.group(1).split(), dtype=float).reshape(-1, 3)[:, :2]
    return pts, arrs["kind"].astype(int)


P, K = read_vtp(args.frame) if args.frame else lattice()
sig = 7 / (478 * np.pi * h * h)


def w5(q):
    return sig * (np.where(q < 3, (3 - q) ** 5, 0) - 6 * np.where(q < 2, (2 - q) ** 5, 0)
                  + 15 * np.where(q < 1, (1 - q) ** 5, 0))


def dw5(q):
    return sig * (-5 * np.where(q < 3, (3 - q) ** 4, 0) + 30 * np.where(q < 2, (2 - q) ** 4, 0)
                  - 75 * np.where(q < 1, (1 - q) ** 4, 0)) / h


dx = P[:, None, :] - P[None, :, :]
r = np.hypot(dx[..., 0], dx[..., 1])
nb = (r < R) & (r > 0)
F = np.where(nb, dw5(r / h) / np.where(r > 0, r, 1), 0.0)  # (dW/dr)/r
g1 = np.arange(-5, 6) * d0
rho_lat = w5(np.hypot(*np.meshgrid(g1, g1)) / h).sum()
rho = (w5(r / h) * (r < R)).sum(1) / rho_lat
fluid = K == 0
touched = fluid | (nb & fluid[None, :]).any(1)
fs = touched & (rho < 0.95) & (fluid if args.fluid_only_surface else True)
active = touched & ~fs
excl = ~touched
A_idx, F_idx = np.where(active)[0], np.where(fluid)[0]
ia = {i: k for k, i in enumerate(A_idx)}
fi = {i: k for k, i in enumerate(F_idx)}
near = np.array([fs[i] or fs[nb[i]].any() for i in range(len(P))])
c = np.where(nb, -2 * V * F * r * r / (r * r + eta2), 0.0)
nA, nF = len(A_idx), len(F_idx)
A = np.zeros((nA, nA))
D = np.zeros((nA, 2 * nF))
for k, i in enumerate(A_idx):
    A[k, k] = c[i, ~excl].sum()
    self_term = fluid[i] and (args.divergence == "diff"
                              or (args.divergence == "nearadj" and not near[i]))
    for j in np.where(nb[i])[0]:
        if active[j]:
            A[k, ia[j]] -= c[i, j]
        wv = V * F[i, j] * dx[i, j]
        if fluid[j]:
            D[k, 2 * fi[j]:2 * fi[j] + 2] += wv
        if self_term:
            D[k, 2 * fi[i]:2 * fi[i] + 2] -= wv
G = np.zeros((2 * nF, nA))
for k, i in enumerate(F_idx):
    js = np.where(nb[i])[0]
    form = args.gradient
    if form == "mixed":
        form = "ambient" if near[i] else "corrected"
    if form == "symamb":
        form = "ambient" if near[i] else "sym"
    L = np.eye(2)
    if form == "corrected":
        m = -sum(V * F[i, j] * np.outer(dx[i, j], dx[i, j]) for j in js)
        Li = np.linalg.inv(m)
        L = Li if np.linalg.norm(Li) < 10 * np.sqrt(2) else np.eye(2)
    for j in js:
        wv = L @ (V * F[i, j] * dx[i, j])
        if active[j]:
            G[2 * k:2 * k + 2, ia[j]] += wv
        if active[i] and form in ("sym",):
            G[2 * k:2 * k + 2, ia[i]] += wv
        if active[i] and form in ("diff", "corrected"):
            G[2 * k:2 * k + 2, ia[i]] -= wv
M = np.eye(2 * nF) + G @ np.linalg.solve(A, D)
vals, vecs = np.linalg.eig(M)
order = np.argsort(-np.abs(vals))
print(f"{args.frame or 'lattice'}: gradient {args.gradient}, divergence {args.divergence}, "
      f"{nF} fluid, {nA} PPE unknowns, {fs.sum()} free surface ({(fs & ~fluid).sum()} dummies)")
print("largest |lambda| - 1:", " ".join(f"{abs(vals[o]) - 1:.3e}" for o in order[:4]))
amp = np.abs(vecs[:, order[0]]).reshape(-1, 2).sum(1)
top = np.argsort(-amp)[:6]
print("its eigenvector lives at (column, row) of d0:",
      [tuple(int(v) for v in np.floor(P[F_idx[t]] / d0)) for t in top])
ust = np.zeros(2 * nF)
ust[1::2] = -gacc * dt
sp = np.hypot(*(M @ ust).reshape(-1, 2).T)
print(f"still water, one step from u* = g dt: max |u| {sp.max():.2e} m/s, rms {np.sqrt((sp ** 2).mean()):.2e}")
