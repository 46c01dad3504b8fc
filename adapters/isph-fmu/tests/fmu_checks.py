"""Checks of the isph FMU through FMPy's FMI 3.0 API, run by tests/fmpy.rs.

    python fmu_checks.py FMU rollback
    python fmu_checks.py FMU discard CASE_FILE
    python fmu_checks.py FMU instances
    python fmu_checks.py FMU errors

Prints one JSON line with what it measured; exits non-zero on a failed check.
"""

import json
import sys

from fmpy import extract, read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi3 import FMU3Slave

fmu_path, check = sys.argv[1], sys.argv[2]
md = read_model_description(fmu_path)
unzipped = extract(fmu_path)
vr = {v.name: v.valueReference for v in md.modelVariables}
outputs = [v.valueReference for v in md.modelVariables if v.causality == "output"]


def new(name, d0=0.04, alpha=None, case_file=None):
    f = FMU3Slave(
        guid=md.guid,
        unzipDirectory=unzipped,
        modelIdentifier=md.coSimulation.modelIdentifier,
        instanceName=name,
    )
    f.instantiate()
    f.setFloat64([vr["d0"]], [d0])
    if alpha is not None:
        f.setFloat64([vr["alpha"]], [alpha])
    if case_file is not None:
        f.setString([vr["case_file"]], [case_file])
    f.enterInitializationMode(startTime=0.0)
    f.exitInitializationMode()
    return f


def step(f, n, h=0.01):
    for _ in range(n):
        t = f.getFloat64([vr["time"]])[0]
        f.doStep(currentCommunicationPoint=t, communicationStepSize=h)


if check == "rollback":
    f = new("rollback")
    step(f, 5)
    t5 = f.getFloat64([vr["time"]])[0]
    state = f.getFMUState()
    blob = f.serializeFMUState(state)
    step(f, 1)
    a = f.getFloat64(outputs)
    f.setFMUState(state)
    assert f.getFloat64([vr["time"]])[0] == t5, "time rolled back"
    step(f, 1)
    b = f.getFloat64(outputs)
    state2 = f.deserializeFMUState(blob)
    f.setFMUState(state2)
    step(f, 1)
    c = f.getFloat64(outputs)
    f.freeFMUState(state)
    f.freeFMUState(state2)
    f.terminate()
    f.freeInstance()
    ok = a == b == c
    print(json.dumps({"check": "rollback", "equal": ok, "state_bytes": len(blob), "p_corner": a[outputs.index(vr["probe.p_corner"])]}))
    sys.exit(0 if ok else 1)

elif check == "discard":
    f = new("discard", case_file=sys.argv[3])
    t0 = f.getFloat64([vr["time"]])[0]
    status = None
    try:
        f.doStep(currentCommunicationPoint=t0, communicationStepSize=0.01)
    except FMICallException as e:
        status = e.status
    t1 = f.getFloat64([vr["time"]])[0]
    f.freeInstance()
    ok = status == 2 and t1 == t0
    print(json.dumps({"check": "discard", "status": status, "time_after": t1}))
    sys.exit(0 if ok else 1)

elif check == "instances":
    # Two instances stepped in turn give what each gives alone; another alpha differs.
    a, b = new("a"), new("b", alpha=0.1)
    for _ in range(5):
        step(a, 1)
        step(b, 1)
    va, vb = a.getFloat64(outputs), b.getFloat64(outputs)
    c = new("c")
    step(c, 5)
    vc = c.getFloat64(outputs)
    for f in (a, b, c):
        f.terminate()
        f.freeInstance()
    ok = va == vc and va != vb
    print(json.dumps({"check": "instances", "same_as_alone": va == vc, "alpha_differs": va != vb}))
    sys.exit(0 if ok else 1)

elif check == "errors":
    # Misuse is an Error with a message, and leaves the instance usable.
    f = new("errors")
    statuses = {}
    try:
        f.setFloat64([vr["d0"]], [0.02])  # fixed parameter after initialization
    except FMICallException as e:
        statuses["fixed_parameter"] = e.status
    end = f.getFloat64([vr["end_time"]])[0]
    try:
        f.doStep(currentCommunicationPoint=0.0, communicationStepSize=end + 1.0)
    except FMICallException as e:
        statuses["past_end_time"] = e.status
    try:
        f.setFloat64([vr["probe.p_corner"]], [1.0])  # an output
    except FMICallException as e:
        statuses["set_output"] = e.status
    step(f, 1)  # still usable
    t = f.getFloat64([vr["time"]])[0]
    f.terminate()
    f.freeInstance()
    ok = statuses == {"fixed_parameter": 3, "past_end_time": 3, "set_output": 3} and abs(t - 0.01) < 1e-12
    print(json.dumps({"check": "errors", "statuses": statuses, "time_after": t}))
    sys.exit(0 if ok else 1)

else:
    sys.exit(f"unknown check {check}")
