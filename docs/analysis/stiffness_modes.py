#!/usr/bin/env python3
"""Read the one-step stiffness K written by `isph-validate stiffness --npy` (issue 2).

`isph-validate --out DIR stiffness ... --npy` writes DIR/stiffness_k.npy (K, 2N x 2N,
rows and columns ordered x0, y0, x1, y1, ... over the fluid particles sorted by id) and
DIR/stiffness_pos.npy (N x 2 positions). Near the still lattice the fluid moves as
x'' = K x. This script prints

  1. the fastest modes of K (sigma = |Re sqrt(lambda)|, as the tool does), and the
     displacement of the fastest one in the top rows next to the left wall;
  2. the Rayleigh quotient xi.K.xi / xi.xi of the linear sloshing modes of the tank,
     xi = grad(cos(k x) cosh(k y)), k = m pi / L, against the linear wave theory,
     lambda = -g k tanh(k H): how stiff the discrete free surface is against waves.
     The quotient weighs in the strongly compressive part of K that a sampled
     analytic mode excites, so it is a check of the order and trend, not an
     eigenvalue; the residual |K xi - q xi| / |K xi| says how far xi is from a mode.

  python3 docs/analysis/stiffness_modes.py DIR [--width 0.8] [--depth 0.4]

With `isph-validate stiffness --velocity --npy` the folder holds the whole one-step
map J = d(x', u')/d(x, u) instead (DIR/stiffness_j.npy, 4N x 4N, positions then
velocities). The script then prints the fastest modes of the generator (J - I)/dt,
growth ln|1 + dt nu|/dt, and for each the row-by-row shape of its displacement: the
rms horizontal and vertical part per lattice row and the sign pattern of the vertical
part along the row (the odd-even "+-+-" of an hourglass mode shows there).

  python3 docs/analysis/stiffness_modes.py DIR --dt 1e-4 [--d0 0.02]

Needs numpy only; a 1600 x 1600 K (d0 = 0.02 tank) takes a few seconds, a 3200 x 3200
J about a minute.
"""
import argparse

import numpy as np


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("dir", help="the --out folder of `isph-validate stiffness --npy`")
    ap.add_argument("--width", type=float, default=0.8, help="tank width L (m)")
    ap.add_argument("--depth", type=float, default=0.4, help="still-water depth H (m)")
    ap.add_argument("--gravity", type=float, default=9.81, help="g (m/s^2)")
    ap.add_argument("--modes", type=int, default=6, help="fastest modes to print")
    ap.add_argument("--dt", type=float, default=1e-4, help="time step of the measured J (s)")
    ap.add_argument("--d0", type=float, default=0.02, help="lattice spacing (m), for the rows")
    args = ap.parse_args()
    import os

    if os.path.exists(f"{args.dir}/stiffness_j.npy"):
        map_modes(args)
        return
    k_mat = np.load(f"{args.dir}/stiffness_k.npy")
    pos = np.load(f"{args.dir}/stiffness_pos.npy")
    n = pos.shape[0]
    if k_mat.shape != (2 * n, 2 * n):
        raise SystemExit(f"K is {k_mat.shape}, expected {(2 * n, 2 * n)} for {n} particles")
    lam, vec = np.linalg.eig(k_mat)
    growth = np.abs(np.sqrt(lam.astype(complex)).real)
    order = np.argsort(-growth)
    print(f"{n} fluid particles, |K - K^T| / |K| = "
          f"{np.linalg.norm(k_mat - k_mat.T) / np.linalg.norm(k_mat):.3f}")
    print("fastest modes: sigma (1/s), lambda (1/s^2)")
    for m in order[: args.modes]:
        print(f"  {growth[m]:7.3f}  {lam[m].real:+12.2f} {lam[m].imag:+10.2f}i")
    # Displacement of the fastest mode, top rows next to the left wall.
    v = vec[:, order[0]].real.reshape(n, 2)
    v /= np.abs(v).max()
    xs = np.unique(np.round(pos[:, 0], 6))
    ys = np.unique(np.round(pos[:, 1], 6))
    at = {(round(p[0], 6), round(p[1], 6)): i for i, p in enumerate(pos)}
    print("fastest mode, (dx, dy) x 100 of its largest component, top rows, left wall:")
    for y in ys[::-1][:6]:
        cells = []
        for x in xs[:10]:
            i = at.get((x, y))
            cells.append("     .     " if i is None else f"{100 * v[i, 0]:+5.0f},{100 * v[i, 1]:+5.0f}")
        print(f"  y {y:.3f} " + " ".join(cells))
    # Sloshing modes against linear wave theory.
    g, width, depth = args.gravity, args.width, args.depth
    x, y = pos[:, 0], pos[:, 1]
    print("sloshing mode m: Rayleigh quotient, theory -g k tanh(kH), residual")
    for m in (1, 2, 4, 6, 8, 10, 14, 20, 26, 32, 38):
        k = m * np.pi / width
        xi = np.stack([-k * np.sin(k * x) * np.cosh(k * y), k * np.cos(k * x) * np.sinh(k * y)], 1).ravel()
        kxi = k_mat @ xi
        q = xi @ kxi / (xi @ xi)
        res = np.linalg.norm(kxi - q * xi) / np.linalg.norm(kxi)
        print(f"  {m:3d}: {q:9.2f}  {-g * k * np.tanh(k * depth):9.2f}  {res:.2f}")


def map_modes(args):
    """Fastest modes of the one-step map J and their shape, row by row."""
    j_mat = np.load(f"{args.dir}/stiffness_j.npy")
    pos = np.load(f"{args.dir}/stiffness_pos.npy")
    n = pos.shape[0]
    if j_mat.shape != (4 * n, 4 * n):
        raise SystemExit(f"J is {j_mat.shape}, expected {(4 * n, 4 * n)} for {n} particles")
    dt, d0 = args.dt, args.d0
    nu, vec = np.linalg.eig((j_mat - np.eye(4 * n)) / dt)
    growth = np.log(np.abs(1 + dt * nu)) / dt
    order = np.argsort(-growth)
    y0, x0 = pos[:, 1].min(), pos[:, 0].min()
    row = np.round((pos[:, 1] - y0) / d0).astype(int)
    col = np.round((pos[:, 0] - x0) / d0).astype(int)
    print(f"{n} fluid particles; fastest modes of (J - I)/dt: sigma (1/s), nu (1/s)")
    shown = []
    for m in order:
        if len(shown) >= args.modes:
            break
        if any(abs(nu[m] - np.conj(s)) < 1e-9 * (1 + abs(s)) for s in shown):
            continue
        shown.append(nu[m])
        print(f"  {growth[m]:7.3f}  {nu[m].real:+9.3f} {nu[m].imag:+9.3f}i")
        x = vec[: 2 * n, m].reshape(n, 2)
        # Rotate the complex eigenvector so that its largest component is real.
        flat = x.ravel()
        x = (x / flat[np.argmax(np.abs(flat))]).real
        for r in sorted(set(row), reverse=True)[:6]:
            sel = np.where(row == r)[0]
            sel = sel[np.argsort(col[sel])]
            dx = np.sqrt((x[sel, 0] ** 2).mean())
            dy = np.sqrt((x[sel, 1] ** 2).mean())
            signs = "".join("+" if v > 0.05 else "-" if v < -0.05 else "." for v in x[sel, 1])
            print(f"    row y {y0 + r * d0:.3f}: rms dx {dx:.3f} dy {dy:.3f}  dy {signs}")


if __name__ == "__main__":
    main()
