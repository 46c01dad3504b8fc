#!/usr/bin/env python3
"""The floating box of floating_box.py, with MuJoCo in its own process, coupled to the
isph iceoryx2 adapter over shared memory.

    cargo build --release -p isph-iox2 --bin isph-iox2
    target/release/isph-iox2 run examples/python_mujoco/floating_box.toml --lockstep \\
        --set particles.d0=0.02 &
    python examples/python_mujoco/floating_box_iceoryx2.py --density-ratio 0.5

The adapter publishes the loads of each coupling step (the mean over the step) and, in
lockstep, waits for this process's command before the next: the same staggered
sequence as the in-process coupling (MuJoCo integrates the step the fluid has just
taken with its load, then sends the motion the fluid takes over the next step), so the
two give the same trajectory up to the adapter's step-0 offset.
"""

import argparse
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
sys.path.insert(0, os.path.join(HERE, "..", "iceoryx2_python"))

from floating_box import HEIGHT, mujoco_box, settled  # noqa: E402
from isph_iox2 import Consumer  # noqa: E402

import numpy as np  # noqa: E402


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--density-ratio", type=float, default=0.5)
    ap.add_argument("--prefix", default="isph/floating_box")
    ap.add_argument("--h", type=float, default=0.005, help="the adapter's coupling step (s)")
    ap.add_argument("--timeout", type=float, default=30.0)
    a = ap.parse_args()
    c = Consumer(a.prefix, wait_s=a.timeout)
    names = [b["name"] for b in c.layout["bodies"]]
    probes = [p["name"] for p in c.layout["probes"]]
    body = names.index("box")
    left, right = probes.index("level_left"), probes.index("level_right")
    box = mujoco_box(a.density_ratio, a.h)
    ts, ys, levels = [], [], []
    while True:
        got = c.next_step(a.timeout)
        if got is None:
            break  # the run ended (or stalled): what was received is kept
        step, t, values, loads, _ = got
        if step > 0:
            # The loads of the step that just ended, averaged over it.
            l = loads[body]
            box.advance((l.force[0], l.force[1], l.moment[2]))
            (x, y, th), _ = box.state()
            ts.append(t)
            ys.append(y)
            levels.append(0.5 * (values[left] + values[right]))
        pos, q, vel, omega = box.motion()
        c.send(step, [(body, pos, q, vel, omega)])
    t, y, level = map(np.array, (ts, ys, levels))
    bottom, lv, draft = settled(t, y, level, window=min(2.0, 0.4 * t[-1]))
    print(f"density ratio {a.density_ratio}: {len(t)} coupling steps to t = {t[-1]:.3f} s, "
          f"bottom at {bottom:.4f} m, level {lv:.4f} m, draft {draft:.4f} m "
          f"(Archimedes {a.density_ratio * HEIGHT:.4f} m)")


if __name__ == "__main__":
    main()
