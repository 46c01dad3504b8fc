#!/usr/bin/env python3
"""A box released in still water, its dynamics computed by MuJoCo, its load by isph.

    python examples/python_mujoco/floating_box.py --density-ratio 0.5
    python examples/python_mujoco/floating_box.py --density-ratio 2.0

A box 0.2 m wide and 0.1 m high (floating_box.toml) is released with its bottom 2 cm
under the still level (0.4 m) of a 1.0 m tank. At half the water's density it settles at the Archimedes draft,
half its height; at twice it sinks to the floor. Prints the final draft (or the height
of its bottom) and writes box.csv (t, x, y, θ and the load) with --csv.
"""

import argparse
import csv
import os
import sys

import numpy as np

import isph

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from coupling import BoxCoupling, MujocoBox  # noqa: E402

WIDTH, HEIGHT = 0.2, 0.1
LEVEL = 0.4
CASE = os.path.join(os.path.dirname(os.path.abspath(__file__)), "floating_box.toml")


def mujoco_box(density_ratio, h, added_mass=None):
    """The MuJoCo box of the case, with its artificial added mass and dashpots."""
    rho = 1000.0
    if added_mass is None:
        # Of the order of the fluid's reaction (a flat plate's heave added mass is
        # ρ π (w/2)² / 2 per metre); sway and roll smaller.
        m_a = rho * np.pi * (WIDTH / 2) ** 2 / 2
        added_mass = (0.2 * m_a, m_a, m_a * WIDTH ** 2 / 12)
    # A dashpot of 30 % of critical in heave (with the hydrostatic stiffness ρ g w and
    # the mass with its added mass) so that the box settles: it does not move the
    # equilibrium, which is what is measured.
    mass = density_ratio * rho * WIDTH * HEIGHT
    c_heave = 2 * 0.3 * np.sqrt(rho * 9.81 * WIDTH * (mass + added_mass[1]))
    return MujocoBox(WIDTH, HEIGHT, density_ratio * rho, (0.5, LEVEL - 0.02 + HEIGHT / 2),
                     h, added_mass=added_mass, walls=(0.0, 1.0),
                     damping=(0.2 * c_heave, c_heave, 0.2 * c_heave * WIDTH ** 2))


def run(density_ratio, d0=0.01, t_end=5.0, h=0.005, added_mass=None, rows=None):
    """Release the box and couple to `t_end`; returns (times, centre y, level, box)."""
    c = isph.Component.from_file(
        CASE, set={"particles.d0": d0, "time.end": t_end, "time.grid": h})
    c.initialize()
    mbox = mujoco_box(density_ratio, h, added_mass)
    box = BoxCoupling(c, "box", mbox)
    ts, ys, levels = [], [], []
    while c.time < t_end - 1e-9:
        load = box.step()
        (x, y, th), _ = mbox.state()
        p = c.probes
        level = 0.5 * (p["level_left"] + p["level_right"])
        ts.append(c.time)
        ys.append(y)
        levels.append(level)
        if rows is not None:
            rows.append((c.time, x, y, th, *load, level))
    return np.array(ts), np.array(ys), np.array(levels), mbox


def settled(t, y, level, window=2.0):
    """The box bottom's height, the water level and the draft, averaged over the last
    `window` seconds (several periods of the sloshing the release leaves in the tank,
    whose antinodes the wall-side gauges sit at)."""
    last = t > t[-1] - window
    bottom = y[last].mean() - HEIGHT / 2
    lv = level[last].mean()
    return bottom, lv, lv - bottom


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--density-ratio", type=float, default=0.5)
    ap.add_argument("--d0", type=float, default=0.01)
    ap.add_argument("--t-end", type=float, default=5.0)
    ap.add_argument("--csv", help="write t, x, y, theta, fx, fy, mz, level here")
    a = ap.parse_args()
    rows = []
    t, y, level, box = run(a.density_ratio, a.d0, a.t_end, rows=rows)
    bottom, level, draft = settled(t, y, level)
    if bottom < 0.01:
        print(f"density ratio {a.density_ratio}: mass {box.mass:.2f} kg/m, rests on the "
              f"floor (bottom at {bottom:.4f} m)")
    else:
        print(f"density ratio {a.density_ratio}: mass {box.mass:.2f} kg/m, bottom at "
              f"{bottom:.4f} m, level {level:.4f} m, draft {draft:.4f} m "
              f"(Archimedes {a.density_ratio * HEIGHT:.4f} m)")
    if a.csv:
        with open(a.csv, "w", newline="") as f:
            w = csv.writer(f)
            w.writerow(["t", "x", "y", "theta", "fx", "fy", "mz", "level"])
            w.writerows(rows)


if __name__ == "__main__":
    main()
