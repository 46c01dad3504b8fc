#!/usr/bin/env python3
"""Run the isph FMU of the spring-plate dam break with FMPy, drive the plate through its
velocity input, and plot the wall and plate forces.

    cargo fmu --case examples/iceoryx2_rigid_body/case.toml   # target/fmu/isph_spring_plate_2d.fmu
    .venv/bin/pip install -r examples/fmu_fmpy/requirements.txt
    .venv/bin/python examples/fmu_fmpy/drive_plate.py

The plate (a movable body of the case) is held still, then pushed toward the oncoming
surge at 0.5 m/s (−x) from t = 0.10 s to 0.15 s, then held again; the FMU's outputs are the
forces on it and on the tank walls. Writes forces.csv and forces.png next to --out.
"""

import argparse
import csv
import sys

import numpy as np
from fmpy import read_model_description, simulate_fmu


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--fmu", default="target/fmu/isph_spring_plate_2d.fmu")
    ap.add_argument("--d0", type=float, default=0.02, help="particle spacing (m)")
    ap.add_argument("--stop-time", type=float, default=0.3)
    ap.add_argument("--out", default="forces", help="output stem: STEM.csv and STEM.png")
    ap.add_argument("--no-plot", action="store_true")
    a = ap.parse_args()

    md = read_model_description(a.fmu)
    names = {v.name for v in md.modelVariables}
    if "body.plate.vx" not in names:
        sys.exit(f"{a.fmu} has no input body.plate.vx: build it from examples/iceoryx2_rigid_body/case.toml")
    # The plate's velocity inputs: at rest, then -0.5 m/s (toward the surge) over
    # [0.10, 0.15] s, then at rest again. FMPy interpolates inputs linearly; repeated
    # times make steps.
    v = -0.5
    signal = np.array(
        [(0.0, 0.0, 0.0), (0.10, 0.0, 0.0), (0.10, v, 0.0), (0.15, v, 0.0), (0.15, 0.0, 0.0),
         (a.stop_time, 0.0, 0.0)],
        dtype=[("time", np.float64), ("body.plate.vx", np.float64), ("body.plate.vy", np.float64)],
    )
    outputs = ["body.plate.fx", "body.tank.right.fx", "probe.p_corner"]
    res = simulate_fmu(
        a.fmu,
        start_values={"d0": a.d0},
        stop_time=a.stop_time,
        output_interval=0.005,
        input=signal,
        output=outputs,
    )
    with open(a.out + ".csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["t"] + outputs)
        for r in res:
            w.writerow([repr(float(r["time"]))] + [repr(float(r[o])) for o in outputs])
    peak = max(res["body.plate.fx"])
    print(f"{len(res)} points to t = {res['time'][-1]:.3f} s; peak plate force {peak:.1f} N/m, "
          f"peak right-wall force {max(res['body.tank.right.fx']):.1f} N/m")
    if not a.no_plot:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        fig, ax = plt.subplots(figsize=(8, 4.5))
        ax.plot(res["time"], res["body.plate.fx"], label="plate (driven at 0.5 m/s toward the surge over 0.10–0.15 s)")
        ax.plot(res["time"], res["body.tank.right.fx"], label="right tank wall")
        ax.axvspan(0.10, 0.15, color="0.9")
        ax.set_xlabel("t (s)")
        ax.set_ylabel("horizontal force $F_x$ (N/m)")
        ax.set_title(f"isph FMU in FMPy, d0 = {a.d0} m")
        ax.grid(True)
        ax.legend()
        fig.tight_layout()
        fig.savefig(a.out + ".png", dpi=100)
        print(f"wrote {a.out}.png")
    return 0


if __name__ == "__main__":
    sys.exit(main())
