#!/usr/bin/env python3
"""The dam break hits a box standing on the floor; MuJoCo carries it.

    python examples/python_mujoco/dam_break_box.py --png dam_break_box.png

The 2D dam break of cases/dam_break_2d.toml (a 0.2 m × 0.4 m column at the left wall of
a 0.8 m tank) with a box 0.08 m wide and 0.05 m high, half the water's density, resting
on the dry floor at x = 0.45 m: the surge hits it, lifts and carries it. Writes the
trajectory and the load history (CSV with --csv, a plot with --png).
"""

import argparse
import csv
import os
import sys

import numpy as np

import isph

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from coupling import BoxCoupling, MujocoBox  # noqa: E402

REPO = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", ".."))
W, H = 0.08, 0.05
X0 = 0.45
BOX = f"""
[[obstacles]]
name = "box"
min = [{X0 - W / 2}, 0.0]
max = [{X0 + W / 2}, {H}]
movable = true
"""


def run(d0=0.01, t_end=1.0, h=0.005, density_ratio=0.5):
    with open(os.path.join(REPO, "cases", "dam_break_2d.toml")) as f:
        text = f.read() + BOX
    c = isph.Component.from_toml(
        text, set={"particles.d0": d0, "time.end": t_end, "time.grid": h})
    c.initialize()
    m_a = 1000.0 * np.pi * (W / 2) ** 2 / 2
    mbox = MujocoBox(W, H, density_ratio * 1000.0, (X0, H / 2), h,
                     added_mass=(0.5 * m_a, m_a, m_a * W ** 2 / 12), walls=(0.0, 0.8))
    box = BoxCoupling(c, "box", mbox)
    rows = []
    while c.time < t_end - 1e-9:
        fx, fy, mz = box.step()
        (x, y, th), _ = mbox.state()
        rows.append((c.time, x, y, th, fx, fy, mz))
    return np.array(rows)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--d0", type=float, default=0.01)
    ap.add_argument("--t-end", type=float, default=1.0)
    ap.add_argument("--csv")
    ap.add_argument("--png")
    a = ap.parse_args()
    r = run(a.d0, a.t_end)
    hit = r[np.argmax(np.abs(r[:, 4]) > 1.0), 0]
    print(f"surge hits the box at t = {hit:.3f} s; at t = {r[-1, 0]:.2f} s the box is at "
          f"x = {r[-1, 1]:.3f} m, y = {r[-1, 2]:.3f} m, θ = {np.degrees(r[-1, 3]):.1f}°; "
          f"peak |F_x| {np.abs(r[:, 4]).max():.1f} N/m")
    if a.csv:
        with open(a.csv, "w", newline="") as f:
            w = csv.writer(f)
            w.writerow(["t", "x", "y", "theta", "fx", "fy", "mz"])
            w.writerows(r.tolist())
    if a.png:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        fig, ax = plt.subplots(2, 1, figsize=(7, 6), sharex=True)
        ax[0].plot(r[:, 0], r[:, 1], label="x (m)")
        ax[0].plot(r[:, 0], r[:, 2], label="y (m)")
        ax[0].plot(r[:, 0], r[:, 3], label="θ (rad)")
        ax[0].set_ylabel("box centre")
        ax[0].legend()
        ax[1].plot(r[:, 0], r[:, 4], label="F_x")
        ax[1].plot(r[:, 0], r[:, 5], label="F_y")
        ax[1].set_ylabel("fluid load (N/m)")
        ax[1].set_xlabel("t (s)")
        ax[1].legend()
        fig.suptitle(f"dam break against a box of half the water's density (d0 = {a.d0} m)")
        fig.tight_layout()
        fig.savefig(a.png, dpi=110)


if __name__ == "__main__":
    main()
