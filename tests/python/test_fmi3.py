"""The FMI 3.0 FMUs (target/fmus/fmi3, target/test-fmus/fmi3): validators, the binary's symbols,
Co-Simulation with early return and event mode, Model Exchange with CVode, and the directional and
adjoint derivatives, against the independent references of this directory.

The FMI 3.0 FMUs are packaged from the same declarations and the same shared objects as the FMI
2.0 ones (`harness package`), so the references and tolerances are those of the FMI 2.0 tests.
"""

import re
import subprocess
import sys
import zipfile
from pathlib import Path

import numpy as np
import pytest
from conftest import MODEL_FMUS, TEST_FMUS, extract, header_functions
from fmpy import extract as unzip_fmu
from fmpy import read_model_description, simulate_fmu
from fmpy.fmi3 import FMU3Model
from fmpy.validation import validate_fmu

import thrower_reference as thr
import viscoelastic_reference as vis

FMI3_DIRS = [MODEL_FMUS / "fmi3", TEST_FMUS / "fmi3"]
PLATFORM = "x86_64-linux"
T_TOL = 1e-11  # s, event instants returned by early return
# CVode, Model Exchange. At 1e-10 CVode's own global error reaches ~5e-8 of the joint's velocity
# (undamped, velocity source), bit for bit the same with the FMI 2.0 FMU; at 1e-12 it is ~1e-9.
RTOL = 1e-12
REL = 1e-8


def fmi3_fmus():
    return sorted(p for d in FMI3_DIRS for p in d.glob("*.fmu"))


def fmi3_path(name):
    for p in fmi3_fmus():
        if p.stem == name:
            return str(p)
    pytest.fail(f"FMI 3.0 {name}.fmu not built: run `cargo run --release -p harness -- package` "
                f"(and `package --fixtures`) first")


def pytest_generate_tests(metafunc):
    if "fmi3_fmu" in metafunc.fixturenames:
        fmus = fmi3_fmus()
        metafunc.parametrize("fmi3_fmu", [str(p) for p in fmus], ids=[p.stem for p in fmus])


# --- every FMI 3.0 FMU: packaging, validators, symbols --------------------------------------------


def test_every_fmi2_fmu_has_an_fmi3_twin():
    fmi2 = {p.stem for d in (MODEL_FMUS, TEST_FMUS) for p in d.glob("*.fmu")}
    fmi3 = {p.stem for p in fmi3_fmus()}
    assert fmi2, "no FMUs built"
    assert fmi2 == fmi3, f"only FMI 2.0: {sorted(fmi2 - fmi3)}; only FMI 3.0: {sorted(fmi3 - fmi2)}"


def test_fmpy_validate(fmi3_fmu):
    problems = validate_fmu(fmi3_fmu)
    assert problems == [], "\n".join(problems)


def test_fmutool_check(fmi3_fmu):
    exe = Path(sys.executable).parent / "fmutool"
    r = subprocess.run([str(exe), "-input", fmi3_fmu, "-check"], capture_output=True, text=True)
    out = r.stdout + r.stderr
    assert r.returncode == 0, out
    bad = [line for line in out.splitlines() if "ERROR" in line or "WARNING" in line]
    assert not bad, out


def test_package_layout_and_token(fmi3_fmu, tmp_path):
    md = read_model_description(fmi3_fmu)
    assert md.fmiVersion == "3.0"
    assert md.modelExchange is not None and md.coSimulation is not None
    assert md.coSimulation.modelIdentifier == md.modelExchange.modelIdentifier == md.modelName
    d = extract(fmi3_fmu, tmp_path)
    assert (d / "binaries" / PLATFORM / f"{md.modelName}.so").is_file()
    assert (d / "documentation" / "index.html").is_file()
    html = (d / "documentation" / "index.html").read_text()
    assert f"binaries/{PLATFORM}/" in html and "binaries/linux64/" not in html
    # The same declarations: the FMI 2.0 twin's guid is this FMU's instantiation token.
    twin = Path(fmi3_fmu).parent.parent / Path(fmi3_fmu).name
    assert read_model_description(str(twin)).guid == md.guid
    cs = md.coSimulation
    assert cs.hasEventMode and cs.mightReturnEarlyFromDoStep and cs.providesIntermediateUpdate


def test_exports_every_fmi3_function(fmi3_fmu, tmp_path):
    md = read_model_description(fmi3_fmu)
    so = extract(fmi3_fmu, tmp_path) / "binaries" / PLATFORM / f"{md.modelName}.so"
    out = subprocess.run(["nm", "-D", "--defined-only", str(so)], capture_output=True, text=True,
                         check=True)
    defined = {line.split()[-1] for line in out.stdout.splitlines()
               if line.split() and line.split()[-2] == "T"}
    fmi3 = header_functions(3)
    assert fmi3 <= defined, f"missing: {sorted(fmi3 - defined)}"
    # The same binary serves the FMI 2.0 FMU: nothing else is exported.
    extra = defined - fmi3 - header_functions(2)
    assert not extra, f"extra symbols: {sorted(extra)}"


def test_function_list_matches_the_header():
    """fmi_common::fmi3::FUNCTIONS (the exporter's and importer's list) is the header's list:
    the concatenation of the per-interface lists, every name once."""
    src = (Path(__file__).resolve().parents[2] / "fmi_common" / "src" / "fmi3.rs").read_text()
    parts = src[src.index("pub const COMMON_FUNCTIONS"):src.index("pub const FUNCTIONS")]
    ours = re.findall(r'"(fmi3\w+)"', parts)
    whole = src[src.index("pub const FUNCTIONS"):]
    joined = re.findall(r"&(\w+_FUNCTIONS)", whole[:whole.index("]);")])
    assert joined == ["COMMON_FUNCTIONS", "MODEL_EXCHANGE_FUNCTIONS", "CO_SIMULATION_FUNCTIONS",
                      "SCHEDULED_EXECUTION_FUNCTIONS"]
    assert set(ours) == header_functions(3) and len(ours) == len(set(ours))


# --- Co-Simulation: early return at located events -------------------------------------------------

THROWS = {
    "undamped": dict(k=3000.0, B=0.0),
    "damped_late_release": dict(k=3000.0, B=50.0),
    "damped_immediate": dict(k=3000.0, B=400.0),
    "overdamped": dict(k=100.0, B=50.0),
}
THROWER_OUT = ["x_l", "v_l", "x_m", "v_m", "released", "t_release", "v_release", "t_stroke"]


def thrower_cs(p, **kw):
    return simulate_fmu(fmi3_path("Thrower"), fmi_type="CoSimulation", stop_time=0.3,
                        output_interval=1e-2, start_values=p.fmu_start_values(),
                        output=THROWER_OUT, **kw)


@pytest.mark.parametrize("event_mode", [False, True], ids=["step-mode", "event-mode"])
@pytest.mark.parametrize("case", THROWS)
def test_thrower_returns_early_at_the_stroke_end_and_the_release(case, event_mode):
    p = thr.Params(**THROWS[case])
    th = thr.throw(p, 0.3)
    r = thrower_cs(p, early_return_allowed=True, use_event_mode=event_mode)
    t = r["time"]
    # The release and the stroke end are communication points, exactly.
    for name, instant in [("release", th.t_release), ("stroke end", th.t_stroke)]:
        assert np.min(np.abs(t - instant)) < T_TOL, f"{name} at {instant} not returned: {t}"
    assert abs(r["t_release"][-1] - th.t_release) < T_TOL
    assert abs(r["v_release"][-1] - th.v_release) < 1e-9 * abs(th.v_release)
    # At the instant returned for the release, the load is already free.
    at = int(np.argmin(np.abs(t - th.t_release)))
    assert r["released"][at] and not np.any(r["released"][t < th.t_release - 1e-9])
    # Off the events, the samples follow the closed form.
    expected = th.at(t)
    away = np.ones(t.shape, dtype=bool)
    for s in th.segments:
        away &= np.abs(t - s.t0) > 1e-9
    for n in ["x_l", "v_l", "x_m", "v_m"]:
        scale = max(1.0, float(np.nanmax(np.abs(expected[n][away]))))
        err = float(np.nanmax(np.abs(r[n][away] - expected[n][away])))
        assert err < 1e-9 * scale, f"{n}: {err:.2e}"


def test_thrower_without_early_return_stays_on_the_grid():
    p = thr.Params(**THROWS["damped_late_release"])
    th = thr.throw(p, 0.3)
    r = thrower_cs(p, early_return_allowed=False)
    assert np.allclose(np.diff(r["time"]), 1e-2, rtol=0, atol=1e-12)
    # The event is still located inside the step.
    assert abs(r["t_release"][-1] - th.t_release) < T_TOL


@pytest.mark.parametrize("event_mode", [False, True], ids=["step-mode", "event-mode"])
@pytest.mark.parametrize("D", [0.0, 0.4, 1.0, 2.0])
def test_optimal_excitation_returns_at_each_switching_instant(D, event_mode):
    w, t_f = 10.0, 1.0
    r = simulate_fmu(fmi3_path("OptimalExcitation"), fmi_type="CoSimulation", stop_time=t_f,
                     output_interval=0.03, start_values={"omega": w, "D": D, "t_f": t_f},
                     output=["u"],
                     early_return_allowed=True, use_event_mode=event_mode)
    instants = vis.switching_instants(w, D, t_f)
    assert len(instants) >= 1
    t, u = r["time"], r["u"]
    for s in instants:
        at = np.flatnonzero(np.abs(t - s) < 1e-12)
        assert len(at) >= 1, (s, t[np.abs(t - s) < 0.05])
        # The switch has happened at the returned instant: u there is the value that follows.
        before = u[np.flatnonzero(t < s - 1e-9)[-1]]
        assert u[at[-1]] == -before != 0


# --- Model Exchange through CVode ------------------------------------------------------------------


def me(name, stop, **kw):
    kw.setdefault("relative_tolerance", RTOL)
    return simulate_fmu(fmi3_path(name), fmi_type="ModelExchange", solver="CVode",
                        stop_time=stop, **kw)


def rel_err(got, want):
    scale = max(1.0, float(np.max(np.abs(want))))
    return float(np.max(np.abs(got - want))) / scale


@pytest.mark.parametrize("D", [0.0, 0.4, 1.0, 2.0])
@pytest.mark.parametrize("source", [vis.VELOCITY, vis.ACCELERATION, vis.TORQUE])
def test_joint_model_exchange_matches_the_closed_form(source, D):
    D_J = vis.damping_coefficient(D)
    sig = np.array([(0.0, 0.7), (2.0, 0.7)], dtype=[("time", np.float64), ("u", np.float64)])
    r = me("ViscoElasticJoint", 1.0, output_interval=1e-2, input=sig,
           start_values={"D_J": D_J, "source": source}, output=["q", "dq", "theta"])
    cf = vis.constant_input_from_rest(source, r["time"], 0.7, D_J=D_J)
    for n in ["q", "dq", "theta"]:
        assert rel_err(r[n], cf[n]) < REL, n


@pytest.mark.parametrize("name", ["ViscoElasticJoint", "Thrower", "Oscillator"])
def test_model_exchange_is_bitwise_the_fmi2_result(name):
    """Same declarations, same shared object, same integrator: FMI 3.0 ME gives FMI 2.0's numbers."""
    twin = str(Path(fmi3_path(name)).parent.parent / f"{name}.fmu")
    if read_model_description(twin).modelExchange is None:
        pytest.skip(f"{twin} has no Model Exchange (packaged before it existed)")
    kw = dict(fmi_type="ModelExchange", solver="CVode", relative_tolerance=1e-10, stop_time=0.3,
              output_interval=1e-3)
    a = simulate_fmu(fmi3_path(name), **kw)
    b = simulate_fmu(twin, **kw)
    assert a.dtype.names == b.dtype.names
    for n in a.dtype.names:
        assert np.array_equal(a[n], b[n]), n


def oscillator_exact(t, m=1.0, c=0.4, k=16.0, x0=1.0):
    wn = np.sqrt(k / m)
    zeta = c / (2.0 * np.sqrt(k * m))
    wd = wn * np.sqrt(1.0 - zeta * zeta)
    x = np.exp(-zeta * wn * t) * (np.cos(wd * t) + zeta * wn / wd * np.sin(wd * t)) * x0
    crossings = (np.pi - np.arctan(wd / (zeta * wn))) / wd + np.arange(20) * np.pi / wd
    return x, crossings


def test_oscillator_model_exchange_matches_the_closed_form_and_its_crossings():
    r = me("Oscillator", 3.0, output_interval=1e-2,
           output=["x", "crossings", "t_last_crossing"])
    x, crossings = oscillator_exact(r["time"])
    assert rel_err(r["x"], x) < REL
    inside = crossings[crossings < 3.0]
    assert r["crossings"][-1] == len(inside)
    assert abs(r["t_last_crossing"][-1] - inside[-1]) < 1e-8


@pytest.mark.parametrize("case", THROWS)
def test_thrower_model_exchange_events(case):
    p = thr.Params(**THROWS[case])
    th = thr.throw(p, 0.3)
    r = me("Thrower", 0.3, output_interval=1e-3, start_values=p.fmu_start_values(),
           output=["t_stroke", "t_release", "v_release", "released"])
    assert abs(r["t_stroke"][-1] - th.t_stroke) < 1e-8
    assert abs(r["t_release"][-1] - th.t_release) < 1e-8
    assert abs(r["v_release"][-1] - th.v_release) < REL * abs(th.v_release)
    assert r["released"][-1]


# --- directional and adjoint derivatives -----------------------------------------------------------

RANDOM_STATES = {
    "Thrower": lambda r: [0.01 + 0.02 * r.random(), 0.5 + r.random(), 0.03 + 0.02 * r.random(),
                          1.0 + r.random()],
    "ViscoElasticJoint": lambda r: list(r.normal(0.0, 0.5, 4)),
    "Oscillator": lambda r: list(r.normal(0.0, 1.0, 2)),
}


def me_instance(name):
    path = fmi3_path(name)
    md = read_model_description(path)
    fmu = FMU3Model(guid=md.guid, unzipDirectory=unzip_fmu(path),
                    modelIdentifier=md.modelExchange.modelIdentifier, instanceName="jac")
    fmu.instantiate()
    fmu.enterInitializationMode(tolerance=1e-10, startTime=0.0)
    fmu.exitInitializationMode()
    fmu.updateDiscreteStates()
    fmu.enterContinuousTimeMode()
    return md, fmu


@pytest.mark.parametrize("name", RANDOM_STATES)
def test_adjoint_is_the_transpose_and_both_match_finite_differences(name):
    import ctypes

    md, fmu = me_instance(name)
    try:
        states = [d.variable.derivative.valueReference for d in md.derivatives]
        ders = [d.variable.valueReference for d in md.derivatives]
        n = len(states)
        rng = np.random.default_rng(7)
        for _ in range(5):
            x0 = np.array(RANDOM_STATES[name](rng), dtype=float)
            arr = (ctypes.c_double * n)(*x0)
            fmu.setContinuousStates(arr, n)
            J = np.array([fmu.getDirectionalDerivative(ders, states, list(np.eye(n)[j]))
                          for j in range(n)]).T
            Ja = np.array([fmu.getAdjointDerivative(ders, states, list(np.eye(n)[i]),
                                                    nSensitivity=n) for i in range(n)])
            assert np.array_equal(J, Ja), (J, Ja)
            # Central differences of fmi3GetContinuousStateDerivatives.
            F = np.zeros((n, n))
            for j in range(n):
                h = 1e-6 * max(1.0, abs(x0[j]))
                cols = []
                for sgn in (1, -1):
                    xp = x0.copy()
                    xp[j] += sgn * h
                    fmu.setContinuousStates((ctypes.c_double * n)(*xp), n)
                    dx = (ctypes.c_double * n)()
                    fmu.getContinuousStateDerivatives(dx, n)
                    cols.append(np.array(dx[:]))
                F[:, j] = (cols[0] - cols[1]) / (2 * h)
            fmu.setContinuousStates(arr, n)
            scale = max(1.0, float(np.max(np.abs(J))))
            assert np.max(np.abs(F - J)) < 1e-6 * scale, (name, F, J)
    finally:
        fmu.terminate()
        fmu.freeInstance()


def test_fmu_state_serialization_round_trip():
    path = fmi3_path("Oscillator")
    md = read_model_description(path)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    from fmpy.fmi3 import FMU3Slave

    unzip = unzip_fmu(path)

    def slave():
        s = FMU3Slave(guid=md.guid, unzipDirectory=unzip, modelIdentifier=md.modelName,
                      instanceName="s")
        s.instantiate()
        return s

    a = slave()
    a.enterInitializationMode(startTime=0.0)
    a.exitInitializationMode()
    a.doStep(0.0, 0.3)
    blob = a.serializeFMUState(a.getFMUState())
    a.doStep(0.3, 0.4)
    want = a.getFloat64([vr["x"]])[0]
    b = slave()
    b.setFMUState(b.deserializeFMUState(blob))
    b.doStep(0.3, 0.4)
    assert b.getFloat64([vr["x"]])[0] == want
    for s in (a, b):
        s.terminate()
        s.freeInstance()


def test_zip_entries_are_what_fmi3_expects(fmi3_fmu):
    with zipfile.ZipFile(fmi3_fmu) as z:
        names = set(z.namelist())
    assert "modelDescription.xml" in names
    assert not any(n.startswith("binaries/linux64") for n in names)
