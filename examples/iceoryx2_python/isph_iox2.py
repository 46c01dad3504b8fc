"""ctypes mirrors of the isph iceoryx2 wire layout (docs/iceoryx2.md), layout version 1.

Works with the PyPI package `iceoryx2==0.10.0` (pinned in requirements.txt).
"""

import ctypes
import json
import time

import iceoryx2 as iox2

LAYOUT_VERSION = 1
COMMAND_LAST = 1
COMMAND_MOTION = 2


class StepHeaderV1(ctypes.Structure):
    """User header of every probe, load and free-surface sample."""

    _fields_ = [
        ("layout_version", ctypes.c_uint32),
        ("dimension", ctypes.c_uint32),
        ("step", ctypes.c_uint64),
        ("solver_steps", ctypes.c_uint64),
        ("time", ctypes.c_double),
        ("n_probes", ctypes.c_uint32),
        ("n_bodies", ctypes.c_uint32),
        ("n_free_surface", ctypes.c_uint32),
        ("reserved", ctypes.c_uint32),
    ]

    @staticmethod
    def type_name():
        return "isph::StepHeaderV1"


class BodyLoadV1(ctypes.Structure):
    """Force and moment (about `reference`) and pose of one body."""

    _fields_ = [
        ("force", ctypes.c_double * 3),
        ("moment", ctypes.c_double * 3),
        ("reference", ctypes.c_double * 3),
        ("orientation", ctypes.c_double * 4),
        ("velocity", ctypes.c_double * 3),
        ("angular_velocity", ctypes.c_double * 3),
    ]

    @staticmethod
    def type_name():
        return "isph::BodyLoadV1"


class SurfaceParticleV1(ctypes.Structure):
    """A free-surface particle."""

    _fields_ = [("position", ctypes.c_double * 3), ("velocity", ctypes.c_double * 3)]

    @staticmethod
    def type_name():
        return "isph::SurfaceParticleV1"


class BodyCommandV1(ctypes.Structure):
    """Motion of a movable body for the step that starts from `step`."""

    _fields_ = [
        ("step", ctypes.c_uint64),
        ("body", ctypes.c_uint32),
        ("flags", ctypes.c_uint32),
        ("position", ctypes.c_double * 3),
        ("orientation", ctypes.c_double * 4),
        ("velocity", ctypes.c_double * 3),
        ("angular_velocity", ctypes.c_double * 3),
    ]

    @staticmethod
    def type_name():
        return "isph::BodyCommandV1"


def _retry(make, wait_s):
    """Call `make` until it succeeds (the adapter creates the services) or time runs out."""
    deadline = time.monotonic() + wait_s
    while True:
        try:
            return make()
        except Exception:  # the binding raises one exception type per failure kind
            if time.monotonic() >= deadline:
                raise
            time.sleep(0.02)


def _slice(sample):
    """The elements of a slice sample (the 0.10.0 binding's len() counts bytes)."""
    payload = sample.payload()
    return [payload[i] for i in range(sample.header.number_of_elements)]


class Consumer:
    """Reads one adapter prefix: layout, probes, loads (and optionally the free surface)."""

    def __init__(self, prefix, wait_s=10.0, free_surface=False):
        iox2.set_log_level_from_env_or(iox2.LogLevel.Error)
        self.node = iox2.NodeBuilder.new().create(iox2.ServiceType.Ipc)
        self.node.try_cleanup_dead_nodes() if hasattr(self.node, "try_cleanup_dead_nodes") else None
        sb = self.node.service_builder
        name = lambda s: iox2.ServiceName.new(f"{prefix}/{s}")

        def sub(service, payload, header=True):
            def make():
                b = sb(name(service)).publish_subscribe(payload)
                if header:
                    b = b.user_header(StepHeaderV1)
                return b.open()

            return _retry(make, wait_s).subscriber_builder().create()

        layout = sub("layout", iox2.Slice[ctypes.c_uint8], header=False)
        self.probes = sub("probes", iox2.Slice[ctypes.c_double])
        self.loads = sub("loads", iox2.Slice[BodyLoadV1])
        self.surface = sub("free_surface", iox2.Slice[SurfaceParticleV1]) if free_surface else None
        self.listener = _retry(lambda: sb(name("step")).event().open(), wait_s).listener_builder().create()
        self.commands = _retry(
            lambda: sb(name("commands")).publish_subscribe(BodyCommandV1).open(), wait_s
        ).publisher_builder().create()
        self.command_event = _retry(lambda: sb(name("command")).event().open(), wait_s).notifier_builder().create()
        # The layout is kept for late joiners (history 1).
        deadline = time.monotonic() + wait_s
        self.layout = None
        while self.layout is None:
            s = layout.receive()
            if s is not None:
                self.layout = json.loads(bytes(_slice(s)).decode("utf-8"))
            elif time.monotonic() > deadline:
                raise TimeoutError(f"no layout on {prefix}/layout within {wait_s} s")
            else:
                time.sleep(0.02)
        if self.layout["layout_version"] != LAYOUT_VERSION:
            raise RuntimeError(f"layout version {self.layout['layout_version']}, expected {LAYOUT_VERSION}")
        self._q = {"probes": [], "loads": [], "surface": []}

    def _pull(self):
        for key, sub in (("probes", self.probes), ("loads", self.loads), ("surface", self.surface)):
            if sub is None:
                continue
            while True:
                s = sub.receive()
                if s is None:
                    break
                h = s.user_header().contents
                self._q[key].append((h.step, h.time, _slice(s)))

    def next_step(self, timeout_s):
        """The next step whose probes and loads (and surface) all arrived, or None.

        Returns (step, time, probes, loads, surface)."""
        deadline = time.monotonic() + timeout_s
        keys = ["probes", "loads"] + (["surface"] if self.surface is not None else [])
        while True:
            self._pull()
            while all(self._q[k] for k in keys):
                steps = [self._q[k][0][0] for k in keys]
                m = max(steps)
                if all(s == m for s in steps):
                    heads = [self._q[k].pop(0) for k in keys]
                    surface = heads[2][2] if len(heads) > 2 else []
                    return heads[0][0], heads[0][1], heads[0][2], heads[1][2], surface
                for k in keys:  # drop samples of steps overwritten elsewhere
                    if self._q[k][0][0] < m:
                        self._q[k].pop(0)
            left = deadline - time.monotonic()
            if left <= 0:
                return None
            self.listener.timed_wait(iox2.Duration.from_millis(int(min(left, 0.05) * 1000) + 1))

    def send(self, step, motions):
        """Send motions [(body, position, orientation, velocity, angular_velocity)] for the
        step that starts from `step`; the last is marked COMMAND_LAST (none: a go-ahead)."""
        cmds = []
        for k, (body, pos, q, vel, omega) in enumerate(motions):
            c = BodyCommandV1(step=step, body=body, flags=COMMAND_MOTION | (COMMAND_LAST if k + 1 == len(motions) else 0))
            c.position[:] = pos
            c.orientation[:] = q
            c.velocity[:] = vel
            c.angular_velocity[:] = omega
            cmds.append(c)
        if not cmds:
            c = BodyCommandV1(step=step, flags=COMMAND_LAST)
            c.orientation[:] = (1.0, 0.0, 0.0, 0.0)
            cmds.append(c)
        for c in cmds:
            self.commands.send_copy(c)
        self.command_event.notify()
