"""The `isph` Python package against the C ABI and against bad input.

Run by .ci/run after `pip install .`:  python -m pytest adapters/isph-python/tests
The C ABI side is target/release/libisph.so (`cargo build --release -p isph-capi`).
"""

import ctypes
import os
import pathlib
import threading
import time

import numpy as np
import pytest

import isph

REPO = pathlib.Path(__file__).resolve().parents[3]
DAM_BREAK = REPO / "cases" / "dam_break_2d.toml"
BOX = """
[[obstacles]]
name = "box"
min = [0.5, 0.0]
max = [0.6, 0.1]
movable = true
"""
H = 0.01
T_END = 0.4


def coarse_text():
    text = DAM_BREAK.read_text()
    assert "d0 = 0.01\n" in text
    return text.replace("d0 = 0.01\n", "d0 = 0.04\n")


def run_python(c, t_end=T_END):
    c.initialize()
    rows = []
    while c.time < t_end - 1e-12:
        c.do_step(c.time, H)
        rows.append((c.time, dict(c.probes), {b: c.body_mean_load(b) for b in c.bodies}))
    return rows


class Load(ctypes.Structure):
    _fields_ = [("force", ctypes.c_double * 3), ("moment", ctypes.c_double * 3)]


class Report(ctypes.Structure):
    _fields_ = [
        ("substeps", ctypes.c_uint32),
        ("cg_iterations_max", ctypes.c_uint32),
        ("cg_iterations", ctypes.c_uint64),
        ("cg_residual", ctypes.c_double),
        ("n_free_surface", ctypes.c_uint32),
        ("max_speed", ctypes.c_double),
    ]


def run_c_abi(text, t_end=T_END):
    lib_path = REPO / "target" / "release" / "libisph.so"
    if not lib_path.exists():
        pytest.skip(f"{lib_path} missing: cargo build --release -p isph-capi")
    lib = ctypes.CDLL(str(lib_path))
    P = ctypes.c_void_p
    lib.isph_component_new_from_toml.argtypes = [ctypes.c_char_p, ctypes.POINTER(P)]
    lib.isph_initialize.argtypes = [P]
    lib.isph_do_step.argtypes = [P, ctypes.c_double, ctypes.c_double, ctypes.POINTER(Report)]
    lib.isph_time.argtypes = [P, ctypes.POINTER(ctypes.c_double)]
    lib.isph_probe_count.argtypes = [P, ctypes.POINTER(ctypes.c_size_t)]
    lib.isph_probe_value.argtypes = [P, ctypes.c_size_t, ctypes.POINTER(ctypes.c_double)]
    lib.isph_body_count.argtypes = [P, ctypes.POINTER(ctypes.c_size_t)]
    lib.isph_body_mean_load.argtypes = [P, ctypes.c_size_t, ctypes.POINTER(Load)]
    lib.isph_component_free.argtypes = [P]
    h = P()
    assert lib.isph_component_new_from_toml(text.encode(), ctypes.byref(h)) == 0
    assert lib.isph_initialize(h) == 0
    n_p, n_b = ctypes.c_size_t(), ctypes.c_size_t()
    assert lib.isph_probe_count(h, ctypes.byref(n_p)) == 0
    assert lib.isph_body_count(h, ctypes.byref(n_b)) == 0
    rows, t = [], ctypes.c_double(0.0)
    rep, v, load = Report(), ctypes.c_double(), Load()
    while t.value < t_end - 1e-12:
        assert lib.isph_do_step(h, t.value, H, ctypes.byref(rep)) == 0
        assert lib.isph_time(h, ctypes.byref(t)) == 0
        probes, loads = [], []
        for k in range(n_p.value):
            assert lib.isph_probe_value(h, k, ctypes.byref(v)) == 0
            probes.append(v.value)
        for b in range(n_b.value):
            assert lib.isph_body_mean_load(h, b, ctypes.byref(load)) == 0
            loads.append((tuple(load.force), tuple(load.moment)))
        rows.append((t.value, probes, loads))
    lib.isph_component_free(h)
    return rows


def test_values_equal_the_c_abi_bit_for_bit():
    text = coarse_text()
    py = run_python(isph.Component.from_toml(text))
    c = run_c_abi(text)
    assert len(py) == len(c) == round(T_END / H)
    for (tp, probes, loads), (tc, cprobes, cloads) in zip(py, c):
        assert tp == tc
        assert list(probes.values()) == cprobes
        assert [(tuple(f), tuple(m)) for f, m in loads.values()] == cloads
    # The dam break has hit the right wall by 0.4 s: the values are not trivial.
    assert py[-1][1]["p_corner"] > 100.0


def test_from_file_with_overrides_equals_the_edited_text():
    a = run_python(isph.Component.from_file(str(DAM_BREAK), set={"particles.d0": 0.04}), 0.05)
    b = run_python(isph.Component.from_toml(coarse_text()), 0.05)
    assert a == b


def test_save_restore_then_step_equals_straight_stepping():
    c = isph.Component.from_toml(coarse_text(), set={"time.end": 0.3})
    c.initialize()
    for _ in range(5):
        c.do_step(c.time, H)
    state = c.save_state()
    assert isinstance(state, bytes) and len(state) > 1000
    for _ in range(5):
        c.do_step(c.time, H)
    straight = (c.time, c.probes, c.body_load("tank.right"))
    c.restore_state(state)
    assert c.time == pytest.approx(0.05)
    for _ in range(5):
        c.do_step(c.time, H)
    assert (c.time, c.probes, c.body_load("tank.right")) == straight


def test_free_surface_is_two_float64_arrays():
    c = isph.Component.from_toml(coarse_text())
    c.initialize()
    c.do_step(0.0, 0.05)
    pos, vel = c.free_surface()
    assert pos.dtype == np.float64 and vel.dtype == np.float64
    assert pos.shape == vel.shape and pos.shape[1] == 3 and pos.shape[0] > 5
    assert pos.flags["C_CONTIGUOUS"] and vel.flags["C_CONTIGUOUS"]
    assert np.all(pos[:, 2] == 0.0) and np.all(vel[:, 2] == 0.0)
    # Inside the tank (0.8 m × 0.6 m), and the water at the surface is moving.
    assert pos[:, 0].min() > -0.01 and pos[:, 0].max() < 0.81 and pos[:, 1].max() < 0.45
    assert np.abs(vel).max() > 0.1


def test_movable_body_follows_its_motion():
    c = isph.Component.from_toml(coarse_text() + BOX, set={"time.end": 0.05})
    c.initialize()
    assert c.bodies[-1] == "box"
    # The box rises at 0.2 m/s from its centre (0.55, 0.05): after 0.02 s it has moved
    # 4 mm, which the next motion continues from.
    c.set_body_motion("box", (0.55, 0.05, 0.0), velocity=(0.0, 0.2, 0.0))
    c.do_step(0.0, 0.01)
    c.do_step(0.01, 0.01)
    (fx, fy, fz), (mx, my, mz) = c.body_load("box")
    assert all(np.isfinite([fx, fy, fz, mx, my, mz])) and fz == 0.0
    with pytest.raises(ValueError, match="not a unit quaternion"):
        c.set_body_motion("box", (0.55, 0.054, 0.0), orientation=(2.0, 0.0, 0.0, 0.0))
    with pytest.raises(ValueError, match="x–y plane"):
        c.set_body_motion("box", (0.55, 0.054, 0.5))


def test_stepping_releases_the_gil():
    c = isph.Component.from_toml(coarse_text())
    c.initialize()
    counter = [0]
    stop = threading.Event()

    def count():
        while not stop.is_set():
            counter[0] += 1

    th = threading.Thread(target=count)
    th.start()
    time.sleep(0.05)
    before = counter[0]
    t0 = time.perf_counter()
    c.do_step(0.0, 0.1)
    spent = time.perf_counter() - t0
    during = counter[0] - before
    stop.set()
    th.join()
    # With the GIL held the counter would stand still for the whole step (CPython
    # switches threads only between bytecodes).
    assert spent > 0.05 and during > 1000, (spent, during)


def test_bad_input_raises_and_never_crashes():
    with pytest.raises(isph.CaseError, match="line"):
        isph.Component.from_toml("name = 'x'\ndimension = 2\n[particles]\nd0 = -1\n")
    with pytest.raises(isph.CaseError):
        isph.Component.from_toml("this is not TOML")
    with pytest.raises(isph.IsphError):
        isph.Component.from_file(str(REPO / "cases" / "no_such_case.toml"))
    with pytest.raises(isph.CaseError, match="nope"):
        isph.Component.from_file(str(DAM_BREAK), set={"nope.key": 1})
    with pytest.raises(isph.CaseError, match="particles.d0"):
        isph.Component.from_file(str(DAM_BREAK), set={"particles.d0": float("nan")})
    with pytest.raises(ValueError, match="override value"):
        isph.Component.from_file(str(DAM_BREAK), set={"time.end": object()})
    c = isph.Component.from_toml(coarse_text())
    with pytest.raises(isph.IsphError, match="initialize"):
        c.do_step(0.0, H)
    c.initialize()
    with pytest.raises(ValueError, match="component is at t = 0"):
        c.do_step(0.5, H)  # not the current time
    with pytest.raises(ValueError):
        c.do_step(0.0, float("nan"))
    with pytest.raises(KeyError):
        c.body_load("no such body")
    with pytest.raises(ValueError, match="movable"):
        c.set_body_motion("tank.right", (0.0, 0.0, 0.0))
    with pytest.raises(isph.IsphError):
        c.restore_state(b"not a state")
    with pytest.raises(TypeError):
        c.do_step("zero", H)
    # Nothing was lost: the component steps on from where it was.
    c.do_step(0.0, H)
    assert c.time == pytest.approx(H)
    c.terminate()
    with pytest.raises(isph.IsphError, match="terminate"):
        c.do_step(c.time, H)
