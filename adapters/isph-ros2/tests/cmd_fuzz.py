"""A hostile ROS 2 commander (Cyclone DDS) for the isph-ros2 tests: floods a movable
body's cmd_pose and cmd_twist topics with bad commands, then commands a good pose.

Bad: NaN and infinite numbers, huge ones, non-unit quaternions, out-of-plane motions
in 2D, and messages of another type published under the cmd_pose topic's name (a
struct whose CDR bytes do not decode as a PoseStamped). Then the pose (X, Y, 0) every
50 ms until --duration. Prints {"flooded": N} once the bad ones are out.

    cmd_fuzz.py --domain D --namespace NS --body NAME --pose X Y [--count N]
"""

import argparse
import json
import math
import random
import sys
import time
from dataclasses import dataclass

from cyclonedds.core import Policy, Qos
from cyclonedds.domain import DomainParticipant
from cyclonedds.idl import IdlStruct
from cyclonedds.idl.types import int8
from cyclonedds.pub import DataWriter
from cyclonedds.sub import DataReader
from cyclonedds.topic import Topic
from cyclonedds.util import duration

sys.path.insert(0, str(__import__("pathlib").Path(__file__).resolve().parents[3] / "examples/ros2_python_listener"))
import ros2_types as T  # noqa: E402

RELIABLE = Qos(Policy.Reliability.Reliable(duration(seconds=1)), Policy.History.KeepLast(100))
LATCHED = Qos(
    Policy.Reliability.Reliable(duration(seconds=1)),
    Policy.Durability.TransientLocal,
    Policy.History.KeepLast(1),
)


@dataclass
class NotAPose(IdlStruct, typename="geometry_msgs::msg::dds_::PoseStamped_"):
    """Another type under PoseStamped's name: one byte, which does not decode as one."""

    junk: int8


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--domain", type=int, default=0)
    ap.add_argument("--namespace", default="/isph")
    ap.add_argument("--body", required=True)
    ap.add_argument("--pose", nargs=2, type=float, required=True)
    ap.add_argument("--count", type=int, default=3000)
    ap.add_argument("--duration", type=float, default=60.0)
    a = ap.parse_args()
    rng = random.Random(7)
    deadline = time.monotonic() + a.duration
    dp = DomainParticipant(a.domain)
    lr = DataReader(dp, Topic(dp, "rt" + a.namespace.rstrip("/") + "/layout", T.String), qos=LATCHED)
    layout = None
    while layout is None and time.monotonic() < deadline:
        for s in lr.take(N=1):
            layout = json.loads(s.data)
        time.sleep(0.02)
    if layout is None:
        print("no layout", file=sys.stderr)
        return 1
    _, _, pose_topic, twist_topic = next(b for b in layout["topics"]["bodies"] if b[0] == a.body)
    pw = DataWriter(dp, Topic(dp, "rt" + pose_topic, T.PoseStamped), qos=RELIABLE)
    tw = DataWriter(dp, Topic(dp, "rt" + twist_topic, T.TwistStamped), qos=RELIABLE)
    # The wrong type needs its own participant (one topic name, one type, per participant).
    dp2 = DomainParticipant(a.domain)
    ww = DataWriter(dp2, Topic(dp2, "rt" + pose_topic, NotAPose), qos=RELIABLE)
    while any(w.get_publication_matched_status().current_count == 0 for w in (pw, tw, ww)):
        if time.monotonic() > deadline:
            print("the command topics did not match", file=sys.stderr)
            return 1
        time.sleep(0.02)
    frame = layout["frame_id"]
    bad_numbers = [math.nan, math.inf, -math.inf, 1e308, -1e308]

    def junk():
        v = [rng.uniform(-1, 1) for _ in range(3)]
        v[rng.randrange(3)] = rng.choice(bad_numbers + [0.5])
        return v

    for i in range(a.count):
        k = i % 5
        if k == 0:
            p, q = junk(), [1.0, 0.0, 0.0, 0.0]
            q[rng.randrange(4)] = rng.choice(bad_numbers + [2.0])
            pw.write(T.PoseStamped(header=T.Header(frame_id=frame),
                                   pose=T.Pose(position=T.Point(*p), orientation=T.Quaternion(q[1], q[2], q[3], q[0]))))
        elif k == 1:
            # In the plane but a quaternion far from unit length, or out of the plane.
            pw.write(T.PoseStamped(header=T.Header(frame_id=frame),
                                   pose=T.Pose(position=T.Point(0.4, 0.3, rng.choice([0.0, 0.2])),
                                               orientation=T.Quaternion(0.0, 0.0, 0.0, rng.choice([0.2, 3.0])))))
        elif k == 2:
            lin, ang = junk(), junk()
            tw.write(T.TwistStamped(header=T.Header(frame_id=frame),
                                    twist=T.Twist(linear=T.Vector3(*lin), angular=T.Vector3(*ang))))
        else:
            ww.write(NotAPose(junk=rng.randrange(-128, 128)))
    # The flood leaves a bad twist behind as the newest: replace it with rest.
    tw.write(T.TwistStamped(header=T.Header(frame_id=frame), twist=T.Twist()))
    print(json.dumps({"flooded": a.count}), flush=True)
    good = T.PoseStamped(header=T.Header(frame_id=frame),
                         pose=T.Pose(position=T.Point(a.pose[0], a.pose[1], 0.0)))
    while time.monotonic() < deadline:
        pw.write(good)
        time.sleep(0.05)
    return 0


if __name__ == "__main__":
    sys.exit(main())
