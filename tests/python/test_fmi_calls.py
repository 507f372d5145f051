"""FMI 2.0 calls on the test model through fmpy's low-level API: the state machine, bad
arguments, panics, several instances, FMU states across processes, random call sequences."""

import ctypes
import json
import random
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from conftest import fmu_path, model_fmus
from fmi2_host import Host
from fmpy.fmi2 import fmi2Error, fmi2OK
from fmpy.fmi1 import FMICallException

HERE = Path(__file__).parent


@pytest.fixture()
def host():
    return Host(fmu_path("Oscillator"))


def status_of(f, *args):
    try:
        f(*args)
        return fmi2OK
    except FMICallException as e:
        return int(str(e).split("status ")[1].split()[0])


def test_instantiate_refuses_foreign_guid_and_unknown_types(host):
    with pytest.raises(Exception):
        host.instantiate(guid="{00000000-0000-0000-0000-000000000000}")
    assert "does not match" in host.last()
    s = host.slave()
    comp = s.fmi2Instantiate(b"bad", 7, host.md.guid.encode(), b"", ctypes.byref(host.callbacks), 0, 0)
    assert comp is None
    assert "neither fmi2ModelExchange (0) nor fmi2CoSimulation (1)" in host.last()
    # A Model Exchange instance refuses Co-Simulation calls, and the other way round.
    me = s.fmi2Instantiate(b"me", 0, host.md.guid.encode(), b"", ctypes.byref(host.callbacks), 0, 0)
    assert me is not None
    s.component = me
    s.enterInitializationMode()
    s.exitInitializationMode()
    assert status_of(s.doStep, 0.0, 0.1) == fmi2Error
    assert "not allowed in state event mode" in host.last()
    s.freeInstance()
    cs = host.instantiate()
    set_time = cs.dll.fmi2SetTime
    set_time.argtypes, set_time.restype = [ctypes.c_void_p, ctypes.c_double], ctypes.c_int
    assert set_time(cs.component, 0.5) == fmi2Error
    assert "created for Co-Simulation" in host.last()
    # NULL callbacks: NULL, and no crash.
    assert s.fmi2Instantiate(b"x", 1, host.md.guid.encode(), b"", None, 0, 0) is None


def test_calls_out_of_order_fail_and_log(host):
    s = host.instantiate()
    assert status_of(s.doStep, 0.0, 0.1) == fmi2Error
    assert "not allowed in state instantiated" in host.last()
    # After an error only reading values, restoring a state, reset and free are allowed
    # (FMI 2.0 section 2.1.3: the simulation cannot be continued with this instance).
    assert status_of(s.enterInitializationMode) == fmi2Error
    assert "an earlier call failed" in host.last()
    s.reset()
    assert status_of(s.exitInitializationMode) == fmi2Error
    s.reset()
    s.enterInitializationMode()
    s.exitInitializationMode()
    s.doStep(0.0, 0.1)
    s.terminate()
    assert status_of(s.doStep, 0.1, 0.1) == fmi2Error
    s.reset()
    s.freeInstance()


def test_bad_arguments_are_errors_and_change_nothing(host):
    s = host.initialized()
    vx, vF = host.vr["x"], host.vr["F"]
    # Each error leaves the instance in the error state; restoring the state saved before
    # leads on (FMI 2.0 section 2.1.3), with nothing of the refused call applied.
    saved = s.getFMUstate()

    def refused(f, *args, says=None):
        assert status_of(f, *args) == fmi2Error
        if says is not None:
            assert says in host.last(), host.last()
        assert status_of(s.doStep, 0.0, 0.1) == fmi2Error
        assert "an earlier call failed" in host.last()
        s.setFMUstate(saved)

    refused(s.setReal, [vF], [float("nan")], says="not finite")
    refused(s.setReal, [vF, 12345], [1.0, 1.0], says="unknown value reference 12345")
    refused(s.setReal, [host.vr["k"]], [2.0], says="fixed")
    refused(s.setInteger, [vx], [1])
    # NULL arrays with a non-zero count.
    refused(s.fmi2SetReal, s.component, None, 2, None, says="NULL")
    refused(s.fmi2GetReal, s.component, None, 1, None)
    # (NULL, 0) is legal.
    assert status_of(s.fmi2GetReal, s.component, None, 0, None) == fmi2OK
    for h in [0.0, -1.0, float("nan")]:
        refused(s.doStep, 0.0, h)
    refused(s.doStep, 0.25, 0.1, says="differs from the FMU's time")
    s.doStep(0.0, 0.1)  # usable again
    assert s.getReal([host.vr["F"]])[0] == 0.0
    s.terminate()
    s.freeInstance()


def test_invalid_parameter_names_itself(host):
    s = host.instantiate()
    host.set(s, "m", -2.0)
    s.enterInitializationMode()
    assert status_of(s.exitInitializationMode) == fmi2Error
    assert "m = -2" in host.last()
    s.reset()
    s.enterInitializationMode()
    s.exitInitializationMode()
    s.freeInstance()


def test_panic_in_model_is_an_error_and_the_host_lives(host):
    s = host.initialized({"panicAt": 0.2})
    s.doStep(0.0, 0.1)
    s.doStep(0.1, 0.1)
    assert status_of(s.doStep, 0.2, 0.1) == fmi2Error
    assert "panic" in host.last() and "panicAt" in host.last()
    assert status_of(s.doStep, 0.2, 0.1) == fmi2Error, "error state until reset"
    s.reset()
    s.enterInitializationMode()
    s.exitInitializationMode()
    s.doStep(0.0, 0.1)
    s.freeInstance()


def test_two_instances_interleaved(host):
    a = host.initialized({"k": 4.0}, name="a")
    b = host.initialized({"k": 25.0}, name="b")
    for n in range(100):
        a.doStep(n * 0.01, 0.01)
        b.doStep(n * 0.01, 0.01)
    xa, xb = a.getReal([host.vr["x"]])[0], b.getReal([host.vr["x"]])[0]

    def ref(k, t=1.0):
        w, z = np.sqrt(k), 0.4 / (2 * np.sqrt(k))
        wd = w * np.sqrt(1 - z * z)
        return np.exp(-z * w * t) * (np.cos(wd * t) + z * w / wd * np.sin(wd * t))

    assert abs(xa - ref(4.0)) < 1e-12 and abs(xb - ref(25.0)) < 1e-12
    a.freeInstance()
    b.freeInstance()


def test_debug_logging_categories(host):
    s = host.instantiate(logging_on=False)
    s.setDebugLogging(True, ["logEvents"])
    s.enterInitializationMode()
    s.exitInitializationMode()
    host.messages.clear()
    s.doStep(0.0, 2.0)
    cats = {m[2] for m in host.messages}
    assert cats == {"logEvents"}, host.messages
    with pytest.raises(FMICallException):
        s.setDebugLogging(True, ["logBogus"])
    s.freeInstance()


def test_fmu_state_get_set_and_bit_errors(host):
    s = host.initialized()
    s.doStep(0.0, 0.5)
    st = s.getFMUstate()
    s.doStep(0.5, 0.5)
    x1 = s.getReal([host.vr["x"]])[0]
    s.setFMUstate(st)
    s.doStep(0.5, 0.5)
    assert s.getReal([host.vr["x"]])[0] == x1
    data = s.serializeFMUstate(st)
    bad = bytearray(data)
    bad[len(bad) // 2] ^= 0x10
    with pytest.raises(FMICallException):
        s.deSerializeFMUstate(bytes(bad))
    assert "corrupt" in host.last()
    with pytest.raises(FMICallException):
        s.deSerializeFMUstate(bytes(data[:-5]))
    s.freeFMUstate(st)
    s.freeInstance()


CHILD = r"""
import json, sys
sys.path.insert(0, sys.argv[1])
from fmi2_host import Host
h = Host(sys.argv[2])
s = h.initialized()
st = s.deSerializeFMUstate(bytes.fromhex(sys.stdin.read()))
s.setFMUstate(st)
out = []
for n in range(30):
    s.doStep(0.7 + n * 0.01, 0.01)
    out.append(s.getReal([h.vr['x'], h.vr['v']]))
print(json.dumps([[v.hex() for v in r] for r in out]))
"""


def test_serialized_state_continues_bit_identically_in_another_process(host):
    s = host.initialized()
    for n in range(70):
        s.doStep(n * 0.01, 0.01)
    st = s.getFMUstate()
    data = s.serializeFMUstate(st)
    here = []
    for n in range(30):
        s.doStep(0.7 + n * 0.01, 0.01)
        here.append([v.hex() for v in s.getReal([host.vr["x"], host.vr["v"]])])
    r = subprocess.run([sys.executable, "-c", CHILD, str(HERE), fmu_path("Oscillator")],
                       input=bytes(data).hex(), capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    there = json.loads(r.stdout.strip().splitlines()[-1])
    assert there == here


# Random call sequences against the FMI 2.0 Co-Simulation state machine.
ALLOWED = {
    "setupExperiment": {"instantiated"},
    "enterInitializationMode": {"instantiated"},
    "exitInitializationMode": {"initializationMode"},
    "doStep": {"stepComplete"},
    "terminate": {"stepComplete"},
    "reset": {"instantiated", "initializationMode", "stepComplete", "terminated", "error"},
    "getReal": {"initializationMode", "stepComplete", "terminated", "error"},
    "setInput": {"instantiated", "initializationMode", "stepComplete"},
    "setParameter": {"instantiated", "initializationMode"},
    "getFMUstate": {"instantiated", "initializationMode", "stepComplete", "terminated", "error"},
}
NEXT = {
    "enterInitializationMode": "initializationMode",
    "exitInitializationMode": "stepComplete",
    "terminate": "terminated",
    "reset": "instantiated",
}


@pytest.mark.parametrize("seed", range(12))
def test_random_call_sequences_follow_the_state_machine(host, seed):
    rng = random.Random(seed)
    s = host.instantiate(name=f"r{seed}")
    state, t, saved = "instantiated", 0.0, []
    values = [0.0, 1.0, -3.5, 16.0, float("nan"), float("inf"), 0.5]
    for _ in range(150):
        op = rng.choice(list(ALLOWED) + ["setState"])
        if op == "setupExperiment":
            st = status_of(s.setupExperiment, rng.choice([None, 1e-8]), 0.0)
        elif op == "doStep":
            h = rng.choice([0.01, 0.1, 0.0, -0.1])
            tt = t if rng.random() < 0.8 else t + 1.0
            st = status_of(s.doStep, tt, h)
            if st == fmi2OK:
                t = tt + h
        elif op == "getReal":
            st = status_of(s.getReal, [rng.choice([host.vr["x"], host.vr["a"], 999])])
        elif op == "setInput":
            st = status_of(s.setReal, [host.vr["F"]], [rng.choice(values)])
        elif op == "setParameter":
            st = status_of(s.setReal, [host.vr["k"]], [rng.choice(values)])
        elif op == "getFMUstate":
            try:
                saved.append((s.getFMUstate(), state, t))
                st = fmi2OK
            except FMICallException as e:
                st = int(str(e).split("status ")[1].split()[0])
        elif op == "setState":
            if not saved:
                continue
            fs, sstate, st_t = rng.choice(saved)
            st = status_of(s.setFMUstate, fs)
            if st == fmi2OK:
                state, t = sstate, st_t
            continue
        else:
            st = status_of(getattr(s, op))
        assert st in (fmi2OK, fmi2Error), (op, st)
        if state not in ALLOWED[op]:
            assert st == fmi2Error, f"{op} in {state} returned {st}"
        if st == fmi2Error:
            # Any error leads to the error state (FMI 2.0 section 2.1.3).
            state = "error"
            continue
        state = NEXT.get(op, state)
        if op in ("reset", "enterInitializationMode"):
            t = 0.0
    s.freeInstance()


@pytest.mark.parametrize("fmu", [str(p) for p in model_fmus()], ids=[p.stem for p in model_fmus()])
def test_every_model_continues_bit_identically_in_a_fresh_instance(fmu):
    """A state serialized mid-run, restored into a new instance, continues exactly as the
    original does: everything that influences results is in the state."""
    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Slave

    md = read_model_description(fmu)
    unzipped = extract(fmu)
    de = md.defaultExperiment
    h = float(de.stepSize) if de is not None and de.stepSize else 1e-3
    reals = [v.valueReference for v in md.modelVariables
             if v.causality == "output" and v.type == "Real"]

    def instance():
        s = FMU2Slave(guid=md.guid, unzipDirectory=unzipped,
                      modelIdentifier=md.coSimulation.modelIdentifier, instanceName="s")
        s.instantiate()
        s.setupExperiment(startTime=0.0)
        s.enterInitializationMode()
        s.exitInitializationMode()
        return s

    def steps(s, first, n):
        out = []
        for k in range(first, first + n):
            s.doStep(k * h, h)
            out.append([v.hex() for v in s.getReal(reals)])
        return out

    original = instance()
    steps(original, 0, 50)
    data = original.serializeFMUstate(original.getFMUstate())
    expected = steps(original, 50, 50)
    fresh = instance()
    fresh.setFMUstate(fresh.deSerializeFMUstate(data))
    assert steps(fresh, 50, 50) == expected
    original.freeInstance()
    fresh.freeInstance()
