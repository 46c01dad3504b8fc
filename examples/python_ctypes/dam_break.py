#!/usr/bin/env python3
"""Embed isph in Python through ctypes (standard library only).

Runs the 2D dam break in coupling steps of h seconds up to t_end and prints, after
each step, the corner pressure and the right-wall force: the same loop and the same
lines as examples/c_embed/main.c.

    cargo build --release -p isph-capi
    python3 examples/python_ctypes/dam_break.py --t-end 0.5 --h 0.01
"""

import argparse
import ctypes
import os
import sys
from ctypes import (
    POINTER,
    Structure,
    c_char,
    c_char_p,
    c_double,
    c_int,
    c_size_t,
    c_uint32,
    c_uint64,
    c_void_p,
)

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.normpath(os.path.join(HERE, "..", ".."))

# include/isph.h: ISPH_ABI_VERSION and the status values used here.
ISPH_ABI_VERSION = 1
ISPH_STATUS_OK = 0


class IsphStepReport(Structure):
    """struct IsphStepReport (include/isph.h), same field order and types."""

    _fields_ = [
        ("substeps", c_uint32),
        ("cg_iterations_max", c_uint32),
        ("cg_iterations", c_uint64),
        ("cg_residual", c_double),
        ("n_free_surface", c_uint32),
        ("max_speed", c_double),
    ]


class IsphBodyLoad(Structure):
    """struct IsphBodyLoad (include/isph.h): force and moment, x, y, z."""

    _fields_ = [
        ("force", c_double * 3),
        ("moment", c_double * 3),
    ]


# IsphComponent is opaque: handles are plain pointers.
IsphComponentP = c_void_p


def load_library(path):
    lib = ctypes.CDLL(path)
    # Statuses are `enum IsphStatus`, an int-sized C enum.
    sigs = {
        "isph_abi_version": (c_uint32, []),
        "isph_component_new_from_file": (c_int, [c_char_p, POINTER(IsphComponentP)]),
        "isph_component_free": (None, [IsphComponentP]),
        "isph_last_error": (c_int, [IsphComponentP, POINTER(c_char), c_size_t, POINTER(c_size_t)]),
        "isph_initialize": (c_int, [IsphComponentP]),
        "isph_probe_index": (c_int, [IsphComponentP, c_char_p, POINTER(c_size_t)]),
        "isph_body_index": (c_int, [IsphComponentP, c_char_p, POINTER(c_size_t)]),
        "isph_do_step": (c_int, [IsphComponentP, c_double, c_double, POINTER(IsphStepReport)]),
        "isph_time": (c_int, [IsphComponentP, POINTER(c_double)]),
        "isph_probe_value": (c_int, [IsphComponentP, c_size_t, POINTER(c_double)]),
        "isph_body_load": (c_int, [IsphComponentP, c_size_t, POINTER(IsphBodyLoad)]),
        "isph_terminate": (c_int, [IsphComponentP]),
    }
    for name, (restype, argtypes) in sigs.items():
        f = getattr(lib, name)
        f.restype = restype
        f.argtypes = argtypes
    return lib


def last_error(lib, h):
    """The handle's last error text ("" when there is none or no handle)."""
    if not h:
        return ""
    needed = c_size_t(0)
    lib.isph_last_error(h, None, 0, ctypes.byref(needed))  # query the size
    if needed.value == 0:
        return ""
    buf = ctypes.create_string_buffer(needed.value)
    if lib.isph_last_error(h, buf, needed.value, ctypes.byref(needed)) != ISPH_STATUS_OK:
        return ""
    return buf.value.decode("utf-8", errors="replace")


def fail(lib, h, what, status):
    msg = last_error(lib, h)
    sys.stderr.write("%s failed with status %d: %s\n" % (what, status, msg))
    lib.isph_component_free(h)
    return 1


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument(
        "--lib",
        default=os.path.join(HERE, "..", "..", "target", "release", "libisph.so"),
        help="path of libisph.so (default: ../../target/release/libisph.so from this script)",
    )
    ap.add_argument(
        "--case",
        default=os.path.join(REPO, "cases", "dam_break_2d.toml"),
        help="case file (default: cases/dam_break_2d.toml of the repository)",
    )
    ap.add_argument("--t-end", type=float, default=0.5, help="end time (s), default 0.5")
    ap.add_argument("--h", type=float, default=0.01, help="coupling step (s), default 0.01")
    args = ap.parse_args()

    lib = load_library(args.lib)
    abi = lib.isph_abi_version()
    if abi != ISPH_ABI_VERSION:
        sys.stderr.write("library ABI %u, header ABI %d\n" % (abi, ISPH_ABI_VERSION))
        return 1

    c = IsphComponentP()
    s = lib.isph_component_new_from_file(os.fsencode(args.case), ctypes.byref(c))
    if s != ISPH_STATUS_OK:
        return fail(lib, c, "create", s)  # the handle exists even on failure
    s = lib.isph_initialize(c)
    if s != ISPH_STATUS_OK:
        return fail(lib, c, "initialize", s)

    corner = c_size_t(0)
    right = c_size_t(0)
    s = lib.isph_probe_index(c, b"p_corner", ctypes.byref(corner))
    if s != ISPH_STATUS_OK:
        return fail(lib, c, "probe_index", s)
    s = lib.isph_body_index(c, b"tank.right", ctypes.byref(right))
    if s != ISPH_STATUS_OK:
        return fail(lib, c, "body_index", s)

    t = c_double(0.0)
    h = args.h
    n = int(args.t_end / h + 0.5)
    rep = IsphStepReport()
    p = c_double(0.0)
    load = IsphBodyLoad()
    for _ in range(n):
        s = lib.isph_do_step(c, t.value, h, ctypes.byref(rep))
        if s != ISPH_STATUS_OK:
            return fail(lib, c, "do_step", s)
        s = lib.isph_time(c, ctypes.byref(t))
        if s != ISPH_STATUS_OK:
            return fail(lib, c, "time", s)
        s = lib.isph_probe_value(c, corner, ctypes.byref(p))
        if s != ISPH_STATUS_OK:
            return fail(lib, c, "probe_value", s)
        s = lib.isph_body_load(c, right, ctypes.byref(load))
        if s != ISPH_STATUS_OK:
            return fail(lib, c, "body_load", s)
        print(
            "t=%.17g p_corner=%.17g fx_right=%.17g substeps=%u"
            % (t.value, p.value, load.force[0], rep.substeps),
            flush=True,
        )

    s = lib.isph_terminate(c)
    if s != ISPH_STATUS_OK:
        return fail(lib, c, "terminate", s)
    lib.isph_component_free(c)
    return 0


if __name__ == "__main__":
    sys.exit(main())
