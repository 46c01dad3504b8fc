"""isph coupled two-way to MuJoCo (examples/python_mujoco): Archimedes, sinking, and the
same trajectory through the iceoryx2 adapter as in-process.

Needs PyPI `mujoco` (.ci/run installs it; elsewhere these tests skip), and for the
iceoryx2 test the `isph-iox2` binary and PyPI `iceoryx2`.
"""

import os
import pathlib
import subprocess
import sys

import pytest

REPO = pathlib.Path(__file__).resolve().parents[3]
EXAMPLE = REPO / "examples" / "python_mujoco"


def need(module):
    try:
        return __import__(module)
    except ImportError:
        if os.environ.get("CI"):
            raise
        pytest.skip(f"no {module} (pip install -r {EXAMPLE / 'requirements.txt'})")


@pytest.fixture(scope="module")
def fb():
    need("mujoco")
    sys.path.insert(0, str(EXAMPLE))
    import floating_box

    return floating_box


def test_half_density_box_floats_at_the_archimedes_draft(fb):
    # d0 = 0.01 m: the draft (5 cm) is five spacings.
    t, y, level, box = fb.run(0.5, d0=0.01, t_end=5.0)
    bottom, lv, draft = fb.settled(t, y, level)
    archimedes = 0.5 * fb.HEIGHT
    print(f"draft {draft:.4f} m against {archimedes:.4f} m ({100 * (draft / archimedes - 1):+.2f} %)")
    assert abs(draft / archimedes - 1) < 0.02, (draft, bottom, lv)
    # The water level is the one mass conservation gives: 0.396 m² of water plus the
    # 0.01 m² the box displaces, over the 1 m tank.
    assert abs(lv - 0.406) < 0.002, lv


def test_twice_the_density_box_sinks_to_the_floor(fb):
    t, y, level, box = fb.run(2.0, d0=0.02, t_end=2.0)
    assert y[0] > 0.4
    bottom = y[-1] - fb.HEIGHT / 2
    assert abs(bottom) < 0.005, bottom


def test_the_iceoryx2_coupling_gives_the_in_process_trajectory(fb):
    need("iceoryx2")
    exe = REPO / "target" / "release" / "isph-iox2"
    if not exe.exists():
        pytest.skip(f"{exe} missing: cargo build --release -p isph-iox2")
    sys.path.insert(0, str(REPO / "examples" / "iceoryx2_python"))
    from isph_iox2 import Consumer

    prefix = f"isph/test_mujoco_{os.getpid()}"
    adapter = subprocess.Popen(
        [str(exe), "run", str(EXAMPLE / "floating_box.toml"), "--lockstep", "--prefix", prefix,
         "--set", "particles.d0=0.02", "--set", "time.end=0.3", "--out",
         str(REPO / "target" / "test-scratch" / "mujoco_iox2")],
        stdout=subprocess.PIPE, stderr=subprocess.STDOUT)
    try:
        c = Consumer(prefix, wait_s=30)
        box = fb.mujoco_box(0.5, 0.005)
        body = [b["name"] for b in c.layout["bodies"]].index("box")
        ys = []
        while True:
            got = c.next_step(10)
            if got is None:
                break
            step, t, values, loads, _ = got
            if step > 0:
                load = loads[body]
                box.advance((load.force[0], load.force[1], load.moment[2]))
                ys.append(box.state()[0][1])
            c.send(step, [(body, *box.motion())])
    finally:
        out, _ = adapter.communicate(timeout=60)
    assert adapter.returncode == 0, out.decode()
    _, y, _, _ = fb.run(0.5, d0=0.02, t_end=0.3)
    assert len(ys) == len(y) == 60
    assert list(ys) == list(y)
