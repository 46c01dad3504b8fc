#!/usr/bin/env python3
"""Listen to every topic an isph run publishes over ROS 2, with Cyclone DDS (the DDS of
rmw_cyclonedds), no ROS installation needed.

    pip install -r examples/ros2_python_listener/requirements.txt
    isph-ros2 run cases/dam_break_2d.toml &
    python3 examples/ros2_python_listener/listener.py --namespace /isph

It reads the run's layout (`NS/layout`, transient local), subscribes to the probes,
every body wrench, the free-surface point cloud and /clock, and prints one JSON line per
message (`--quiet` prints only a summary). `--cmd-pose BODY X Y Z` also publishes a
geometry_msgs/PoseStamped for a movable body every 50 ms.

ROS 2 topic `/a/b` is DDS topic `rt/a/b`.
"""

import argparse
import json
import struct
import sys
import time

from cyclonedds.core import Policy, Qos
from cyclonedds.domain import DomainParticipant
from cyclonedds.pub import DataWriter
from cyclonedds.sub import DataReader
from cyclonedds.topic import Topic
from cyclonedds.util import duration

import ros2_types as T

RELIABLE = Qos(Policy.Reliability.Reliable(duration(seconds=1)), Policy.History.KeepLast(100))
LATCHED = Qos(
    Policy.Reliability.Reliable(duration(seconds=1)),
    Policy.Durability.TransientLocal,
    Policy.History.KeepLast(1),
)
SENSOR = Qos(Policy.Reliability.BestEffort, Policy.History.KeepLast(100))


def dds(topic):
    return "rt" + topic


def stamp(h):
    return [h.stamp.sec, h.stamp.nanosec]


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--namespace", default="/isph")
    ap.add_argument("--domain", type=int, default=0)
    ap.add_argument("--duration", type=float, default=30.0, help="listen this long at most (s)")
    ap.add_argument("--wrenches", type=int, default=0, help="stop after this many wrench messages of the first body")
    ap.add_argument("--until", type=float, default=None, help="stop after the /clock message of this time (s)")
    ap.add_argument("--cmd-pose", nargs=4, metavar=("BODY", "X", "Y", "Z"))
    ap.add_argument("--quiet", action="store_true")
    a = ap.parse_args()

    dp = DomainParticipant(a.domain)
    layout_topic = a.namespace.rstrip("/") + "/layout"
    lr = DataReader(dp, Topic(dp, dds(layout_topic), T.String), qos=LATCHED)
    deadline = time.monotonic() + a.duration
    layout = None
    while layout is None:
        for s in lr.take(N=1):
            layout = json.loads(s.data)
        if layout is None:
            if time.monotonic() > deadline:
                print(f"no layout on {layout_topic}", file=sys.stderr)
                return 1
            time.sleep(0.02)
    topics = layout["topics"]
    readers = []  # (kind, name, reader)
    for (name, topic, ty) in topics["probes"]:
        readers.append(("probe", name, DataReader(dp, Topic(dp, dds(topic), T.TYPES[ty]), qos=RELIABLE)))
    for (name, wrench, _pose, _twist) in topics["bodies"]:
        readers.append(("wrench", name, DataReader(dp, Topic(dp, dds(wrench), T.WrenchStamped), qos=RELIABLE)))
    readers.append(("free_surface", "", DataReader(dp, Topic(dp, dds(topics["free_surface"]), T.PointCloud2), qos=SENSOR)))
    readers.append(("clock", "", DataReader(dp, Topic(dp, "rt/clock", T.Clock), qos=RELIABLE)))
    writer = None
    if a.cmd_pose:
        body, x, y, z = a.cmd_pose
        pose_topic = next(p for (n, _w, p, _t) in topics["bodies"] if n == body)
        if not pose_topic:
            print(f"body {body} is not movable", file=sys.stderr)
            return 1
        writer = DataWriter(dp, Topic(dp, dds(pose_topic), T.PoseStamped), qos=RELIABLE)
        cmd = T.PoseStamped(
            header=T.Header(frame_id=layout["frame_id"]),
            pose=T.Pose(position=T.Point(float(x), float(y), float(z))),
        )
    print(json.dumps({"ready": layout["case"], "topics": len(readers)}), flush=True)
    # Wait until every reader has matched its publisher (discovery), then report.
    while any(r.get_subscription_matched_status().current_count == 0 for (_k, _n, r) in readers):
        if time.monotonic() > deadline:
            print("not all topics matched", file=sys.stderr)
            return 1
        time.sleep(0.02)
    print(json.dumps({"matched": len(readers)}), flush=True)

    counts = {}
    done = False
    first_body = topics["bodies"][0][0] if topics["bodies"] else None
    last_cmd = 0.0
    while time.monotonic() < deadline:
        if writer is not None and time.monotonic() - last_cmd > 0.05:
            writer.write(cmd)
            last_cmd = time.monotonic()
        got = False
        for (kind, name, r) in readers:
            for s in r.take(N=100):
                got = True
                if kind == "probe":
                    if hasattr(s, "fluid_pressure"):
                        rec = {"probe": name, "stamp": stamp(s.header), "value": s.fluid_pressure, "frame_id": s.header.frame_id}
                    else:
                        rec = {"probe": name, "value": s.data}
                elif kind == "wrench":
                    f, m = s.wrench.force, s.wrench.torque
                    rec = {"wrench": name, "stamp": stamp(s.header), "force": [f.x, f.y, f.z], "torque": [m.x, m.y, m.z]}
                elif kind == "free_surface":
                    data = bytes(s.data)
                    names = [f.name for f in s.fields]
                    pts = [struct.unpack_from("<6f", data, k * s.point_step) for k in range(s.width)]
                    rec = {"free_surface": s.width, "stamp": stamp(s.header), "fields": names,
                           "point_step": s.point_step, "first": list(pts[0]) if pts else []}
                else:
                    rec = {"clock": [s.clock.sec, s.clock.nanosec]}
                    if a.until is not None and s.clock.sec + 1e-9 * s.clock.nanosec >= a.until - 1e-9:
                        done = True
                key = kind + ":" + name
                counts[key] = counts.get(key, 0) + 1
                if not a.quiet:
                    print(json.dumps(rec), flush=True)
        if a.wrenches and first_body and counts.get("wrench:" + first_body, 0) >= a.wrenches:
            break
        if done:
            # The last step's messages on the other topics may still be in flight
            # (no order across topics): keep taking for 0.3 s more.
            deadline = min(deadline, time.monotonic() + 0.3)
            done = False
        if not got:
            time.sleep(0.005)
    print(json.dumps({"counts": counts}), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
