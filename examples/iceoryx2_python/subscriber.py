#!/usr/bin/env python3
"""Print the probes and body loads an `isph-iox2 run` publishes, live.

    pip install -r examples/iceoryx2_python/requirements.txt
    isph-iox2 run cases/dam_break_2d.toml &
    python3 examples/iceoryx2_python/subscriber.py --prefix isph/dam_break_2d

Stops after --steps steps, or when nothing arrives for --idle seconds. --csv writes
what it received (t, then one column per probe, as in the adapter's probes.csv).
"""

import argparse
import sys

from isph_iox2 import Consumer


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--prefix", required=True, help="service prefix, e.g. isph/dam_break_2d")
    ap.add_argument("--steps", type=int, default=0, help="stop after this many steps (0: until idle)")
    ap.add_argument("--idle", type=float, default=5.0, help="stop when nothing arrives for this long (s)")
    ap.add_argument("--wait", type=float, default=30.0, help="wait this long for the adapter to start (s)")
    ap.add_argument("--csv", help="write the received probes here")
    ap.add_argument("--lockstep", action="store_true", help="send the go-ahead after every step")
    ap.add_argument("--quiet", action="store_true", help="do not print every step")
    a = ap.parse_args()

    c = Consumer(a.prefix, wait_s=a.wait)
    probes = [p["name"] for p in c.layout["probes"]]
    bodies = [b["name"] for b in c.layout["bodies"]]
    unit = c.layout["force_unit"]
    print(f"connected to {a.prefix}: case {c.layout['case']}, probes {probes}, bodies {bodies}", flush=True)
    out = open(a.csv, "w") if a.csv else None
    if out:
        out.write(",".join(["t"] + probes) + "\n")
    n = 0
    while a.steps == 0 or n < a.steps:
        got = c.next_step(a.idle)
        if got is None:
            break
        step, t, values, loads, _ = got
        n += 1
        if out:
            out.write(",".join(repr(v) for v in [t] + values) + "\n")
            out.flush()
        if not a.quiet:
            ps = " ".join(f"{k}={v:.6g}" for k, v in zip(probes, values))
            fs = " ".join(f"{b}=({l.force[0]:.1f},{l.force[1]:.1f}) {unit}" for b, l in zip(bodies, loads))
            print(f"step {step} t={t:.4f} s {ps} | {fs}", flush=True)
        if a.lockstep:
            c.send(step, [])
    print(f"received {n} steps", flush=True)
    return 0 if n > 0 else 1


if __name__ == "__main__":
    sys.exit(main())
