#!/usr/bin/env python3
"""Wall models of the exact projection: hydrostatic balance against near-wall locking
(issue 2 diagnosis, docs/research/2026-12-21-architecture-record.md, "Exact projection").

The exact projection (ppe.exact_projection, crates/isph-core/src/solver.rs) maps the
predicted fluid velocity u* to u = u* - G q with D G q = D u*, G = -D^T, where D is
the difference divergence (Asai 2012, Eq. (2.18)) over fluid, air ghosts (parent
velocity) and dummy wall particles. Two properties decide whether it is usable:

  * the still lattice is a fixed point: one gravity step u* = g dt is removed
    entirely ("gravity left", as a fraction of g dt; the Morris PPE leaves 0.58);
  * a smooth divergence-free near-wall flow is left alone: the share of the energy
    of u = curl(psi), psi = y exp(-((x - 0.4)^2 + y^2)/0.08^2) (slip along the
    floor, no flow through it) that the projection keeps ("energy kept"; 1 is ideal).

Dummy velocity models in D: `zero` (what the solver does: dummies at rest), `mirror`
(free-slip mirror: the Shepard-interpolated fluid velocity at the dummy's reflection
through the wall, normal component reversed) and `mls` (the same with linear
moving-least-squares interpolation). Each with the dummy rows as constraints (and
their multipliers as dummy pressures, as the solver does) or without them.

Geometry: the 2D still tank of cases/hydrostatic_2d.toml at d0 = 0.02 m (0.8 m wide,
0.4 m of water, 4 wall layers, the 3 rows of air ghosts within 3h of the surface),
quintic kernel, h = 1.3 d0. As in the solver, a dummy is a constraint (a PPE unknown)
when fluid within 3h reaches its level to within d0/2; the wall above the waterline is
air (p = 0, no row). Not modelled: the eps L regularisation (the limit eps -> 0 is
shown), the separate alpha solve and the corrector's no-tension clamp.

  python3 docs/analysis/wall_locking.py                 # all models, about 2 min
  python3 docs/analysis/wall_locking.py --models zero
"""
import argparse
import numpy as np

ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
ap.add_argument("--models", default="zero,mirror,mls")
ap.add_argument("--d0", type=float, default=0.02)
args = ap.parse_args()
d0 = args.d0; h = 1.3*d0; R = 3*h; V = d0*d0
Wt, Ht, Hw, nl, ngh = 0.8, 0.6, 0.4, 4, 3
nx, ny, nw = round(Wt/d0), round(Ht/d0), round(Hw/d0)
pts, kind = [], []
for i in range(-nl, nx+nl):
    for j in range(-nl, ny):
        inside = 0 <= i < nx and 0 <= j < ny
        if inside and j >= nw:
            if j < nw+ngh:
                pts.append(((i+.5)*d0, (j+.5)*d0)); kind.append(2)
            continue
        pts.append(((i+.5)*d0, (j+.5)*d0)); kind.append(0 if inside else 1)
P = np.array(pts); K = np.array(kind)
sig = 7/(478*np.pi*h*h)  # quintic spline, 2D normalisation


def w5(q):
    return sig*(np.where(q < 3, (3-q)**5, 0)-6*np.where(q < 2, (2-q)**5, 0)+15*np.where(q < 1, (1-q)**5, 0))


def dw5(q):
    return sig*(-5*np.where(q < 3, (3-q)**4, 0)+30*np.where(q < 2, (2-q)**4, 0)-75*np.where(q < 1, (1-q)**4, 0))/h


dx = P[:, None, :]-P[None, :, :]; r = np.hypot(dx[..., 0], dx[..., 1])
nb = (r < R) & (r > 0); F = np.where(nb, dw5(r/h)/np.where(r > 0, r, 1), 0.0)
fluid = K == 0; wall = K == 1; ghost = K == 2
F_idx = np.where(fluid)[0]; fi = {i: k for k, i in enumerate(F_idx)}; nF = len(F_idx)
# dummies that are PPE unknowns: fluid within 3h reaches their level (solver.rs,
# densities_and_flags, air ghosts on)
reach = wall & (nb & fluid[None, :] & (P[None, :, 1] - P[:, None, 1] > -0.5*d0)).any(1)


def vmap(model):
    """Velocity of every particle as a linear map of the fluid velocities."""
    M = {}
    for i in range(len(P)):
        if fluid[i]:
            M[i] = [(fi[i], np.eye(2))]
        elif ghost[i]:  # the nearest fluid particle's velocity
            M[i] = [(fi[int(np.argmin(np.where(fluid, r[i], np.inf)))], np.eye(2))]
        elif model == "zero":
            M[i] = []
        else:
            x, y = P[i]; S = np.eye(2)
            if x < 0: x = -x; S[0, 0] = -1
            if x > Wt: x = 2*Wt-x; S[0, 0] = -1
            if y < 0: y = -y; S[1, 1] = -1
            rm = np.hypot(P[:, 0]-x, P[:, 1]-y); w = np.where(fluid & (rm < R), w5(rm/h), 0)
            js = np.where(w > 0)[0]
            if len(js) == 0:
                M[i] = []; continue
            A = None
            if model == "mls" and len(js) >= 6:
                Z = np.stack([np.ones(len(js)), P[js, 0]-x, P[js, 1]-y], 1)
                A = (Z*w[js, None]).T @ Z
            if A is None or np.linalg.cond(A) > 1e8:  # Shepard
                M[i] = [(fi[j], S*w[j]/w.sum()) for j in js]
            else:
                psi = w[js]*(Z @ np.linalg.solve(A, np.array([1.0, 0, 0])))
                M[i] = [(fi[j], S*psi[k]) for k, j in enumerate(js)]
    return M


def build(model, dummy_rows):
    M = vmap(model)
    rows = [i for i in range(len(P)) if fluid[i] or (dummy_rows and reach[i])]
    D = np.zeros((len(rows), 2*nF))
    for k, i in enumerate(rows):
        for j in np.where(nb[i])[0]:
            wv = V*F[i, j]*dx[i, j]
            for (q, B) in M[j]:
                D[k, 2*q:2*q+2] += wv @ B
            for (q, B) in M[i]:
                D[k, 2*q:2*q+2] -= wv @ B
    return D, rows


s = 0.08; X, Y = P[F_idx, 0], P[F_idx, 1]; E = np.exp(-((X-.4)**2+Y**2)/s**2)
u_test = np.zeros(2*nF)
u_test[0::2] = E*(1-2*Y*Y/s**2)          # u = d psi / dy
u_test[1::2] = 2*(X-.4)/s**2*Y*E          # v = -d psi / dx
g = np.zeros(2*nF); g[1::2] = -1.0
print(f"{'dummy velocity':15s} {'dummy rows':10s} {'rows':>5s} {'energy kept':>11s} {'gravity left':>12s}  worst gravity residual at")
for model in args.models.split(","):
    for dr in (True, False):
        D, rows = build(model, dr)
        G = -D.T

        def proj(u):
            q, *_ = np.linalg.lstsq(D @ G, D @ u, rcond=None)
            return u - G @ q
        ut = proj(u_test); kept = (ut @ u_test)/(u_test @ u_test)
        ug = proj(g).reshape(-1, 2); sp = np.hypot(*ug.T); k = int(np.argmax(sp))
        print(f"{model:15s} {str(dr):10s} {len(rows):5d} {kept:11.3f} {sp.max():12.2e}  "
              f"({P[F_idx[k], 0]:.2f}, {P[F_idx[k], 1]:.2f}) m, median {np.median(sp):.1e}")
