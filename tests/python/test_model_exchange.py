"""Every model as FMI 2.0 Model Exchange through fmpy's CVode, against the independent references.

CVode runs at relative_tolerance = 1e-12 (fmpy sets the absolute tolerance to the same times each
state's nominal value; at 1e-10 CVode's own global error reaches 5e-8 on the joint); trajectories must agree to about 1e-8 of each signal's magnitude and
event times to 1e-8 s. The Jacobians of fmi2GetDirectionalDerivative are checked against central
differences of fmi2GetDerivatives at random states, through the C ABI.
"""

import ctypes

import numpy as np
import pytest
from conftest import fmu_path
from fmpy import extract, read_model_description, simulate_fmu
from fmpy.fmi2 import FMU2Model

import arm_reference as arm
import thrower_reference as thr
import viscoelastic_reference as vis

RTOL = 1e-12
REL = 1e-8
T_TOL = 1e-8
STATEFUL = ["Thrower", "ViscoElasticJoint", "ModalArm", "VsaArm", "Oscillator"]


def me(name, stop, **kw):
    kw.setdefault("relative_tolerance", RTOL)
    return simulate_fmu(fmu_path(name), fmi_type="ModelExchange", solver="CVode",
                        stop_time=stop, **kw)


def rel_err(got, want):
    ok = np.isfinite(want)
    scale = max(1e-300, float(np.max(np.abs(want[ok]))))
    return float(np.max(np.abs(got[ok] - want[ok]))) / max(1.0, scale) if scale < 1.0 else \
        float(np.max(np.abs(got[ok] - want[ok]))) / scale


def test_every_fmu_declares_model_exchange():
    for name in STATEFUL + ["OptimalExcitation", "ModalLimitCycleController"]:
        md = read_model_description(fmu_path(name))
        assert md.modelExchange is not None, name
        assert md.coSimulation is not None, name
        states = [v for v in md.modelVariables if v.derivative is not None]
        assert len(md.derivatives) == len(states)
        for der in md.derivatives:
            assert der.variable.derivative.causality in ("output", "local")
        if name in STATEFUL:
            assert md.modelExchange.providesDirectionalDerivative, name


# --- the thrower: contact release, stroke end, velocity limit as state events -------------------

THROWS = {
    "undamped": dict(k=3000.0, B=0.0),
    "damped_late_release": dict(k=3000.0, B=50.0),
    "damped_immediate": dict(k=3000.0, B=400.0),
    "overdamped": dict(k=100.0, B=50.0),
}


@pytest.mark.parametrize("case", THROWS)
def test_thrower_events_and_trajectory(case):
    p = thr.Params(**THROWS[case])
    th = thr.throw(p, 0.3)
    r = me("Thrower", 0.3, output_interval=1e-3, start_values=p.fmu_start_values(),
           output=["x_l", "v_l", "x_m", "v_m", "t_stroke", "t_release", "v_release", "released"])
    assert abs(r["t_stroke"][-1] - th.t_stroke) < T_TOL
    assert abs(r["t_release"][-1] - th.t_release) < T_TOL
    assert abs(r["v_release"][-1] - th.v_release) < REL * abs(th.v_release)
    assert r["released"][-1]
    expected = th.at(r["time"])
    away = np.ones(r["time"].shape, dtype=bool)
    for s in th.segments:
        away &= np.abs(r["time"] - s.t0) > 1e-6
    for n in ["x_l", "v_l", "x_m", "v_m"]:
        e = rel_err(r[n][away], expected[n][away])
        assert e < REL, f"{n}: {e:.2e}"


def test_thrower_velocity_limit_is_a_state_event():
    p = thr.Params(k=3000.0, B=0.0, v_max=5.0, velocityLimit=1)
    r = me("Thrower", 0.3, output_interval=1e-3, start_values=p.fmu_start_values(),
           output=["v_m", "t_release", "phase"])
    # The motor velocity never exceeds the limit by more than the tolerance.
    assert np.max(r["v_m"]) <= p.v_max * (1 + 1e-8)
    assert np.any(r["phase"] == thr.SLIDING)


# --- the visco-elastic joint: constant input from rest, each motor source ------------------------


@pytest.mark.parametrize("D", [0.0, 0.4, 1.0, 2.0])
@pytest.mark.parametrize("source", [vis.VELOCITY, vis.ACCELERATION, vis.TORQUE])
def test_joint_matches_the_closed_form(source, D):
    D_J = vis.damping_coefficient(D)
    sig = np.array([(0.0, 0.7), (2.0, 0.7)], dtype=[("time", np.float64), ("u", np.float64)])
    r = me("ViscoElasticJoint", 1.0, output_interval=1e-2, input=sig,
           start_values={"D_J": D_J, "source": source}, output=["q", "dq", "theta"])
    cf = vis.constant_input_from_rest(source, r["time"], 0.7, D_J=D_J)
    for n in ["q", "dq", "theta"]:
        assert rel_err(r[n], cf[n]) < REL, n


def test_optimal_excitation_switches_at_time_events():
    """OptimalExcitation has no states: its switching instants are time events (nextEventTime)."""
    w, D, t_f = 10.0, 0.4, 1.0
    r = me("OptimalExcitation", t_f, output_interval=0.05,
           start_values={"omega": w, "D": D, "t_f": t_f}, output=["u"], record_events=True)
    instants = vis.switching_instants(w, D, t_f)
    assert len(instants) >= 1
    t, u = r["time"], r["u"]
    for s in instants:
        # fmpy integrates to each announced nextEventTime: the instant is in the result, with
        # the new value (u is a function of time), and the sample before it has the old one.
        at = np.flatnonzero(np.abs(t - s) < 1e-12)
        assert len(at) >= 1, (s, t[np.abs(t - s) < 1e-3])
        before = np.flatnonzero(t < s - 1e-9)[-1]
        assert u[at[0]] == -u[before] != 0


# --- the arm: ModalArm against the scipy reference, VsaArm against energy conservation ----------


def test_modal_arm_decoupled_step():
    sv = dict(uz1=100.0)
    r = me("ModalArm", 2.0, output_interval=1e-2, start_values=sv,
           output=["q1", "q2", "dq1", "dq2", "z2"])
    setup = arm.ArmSetup(uz=(100.0, 0.0))
    sol = arm.simulate(setup, (0.0, 0.0), (0.0, 0.0), 2.0, t_eval=r["time"])
    for i, n in enumerate(["q1", "q2", "dq1", "dq2"]):
        assert rel_err(r[n], sol.y[i]) < REL, n
    assert np.max(np.abs(r["z2"])) < 1e-7


def vsa_energy(r, g, k_psi=(20.0, 10.0), b=(0.1, 0.1), phi0=0.2):
    p = arm.ArmSetup(g=g)
    e = []
    for i in range(len(r)):
        q = (r["q1"][i], r["q2"][i])
        dq = np.array([r["dq1"][i], r["dq2"][i]])
        M = np.array(arm.mass_matrix(p, *q), dtype=float)
        kin = 0.5 * dq @ M @ dq + 0.5 * (b[0] * r["dtheta1"][i] ** 2 + b[1] * r["dtheta2"][i] ** 2)
        spring = 0.0
        for j, k in enumerate(k_psi):
            phi = r[f"theta{j + 1}"][i] - q[j]
            spring += k * (phi ** 2 / 2 + phi ** 4 / (4 * phi0 ** 2))
        e.append(kin + spring + arm.potential(p, *q))
    return np.array(e)


@pytest.mark.parametrize("g", [0.0, 9.81])
def test_vsa_arm_conserves_energy_without_motor_torque(g):
    names = ["q1", "q2", "dq1", "dq2", "theta1", "theta2", "dtheta1", "dtheta2"]
    r = me("VsaArm", 2.0, output_interval=1e-2, output=names,
           start_values={"g": g, "equilibriumStart": False, "q1_start": 0.3, "q2_start": -0.2,
                         "dq1_start": 1.0, "theta1_start": 0.4, "theta2_start": 0.1})
    e = vsa_energy(r, g)
    assert np.ptp(e) < 1e-7 * max(1.0, np.max(np.abs(e)))
    assert np.ptp(r["q1"]) > 0.1  # it does move


def test_controller_is_a_static_function_in_model_exchange():
    """No states, no events: the motor torques follow the inputs at once, as in co-simulation."""
    md = read_model_description(fmu_path("ModalLimitCycleController"))
    inputs = [v.name for v in md.modelVariables if v.causality == "input"]
    rng = np.random.default_rng(3)
    values = {n: float(v) for n, v in zip(inputs, rng.normal(0.0, 0.2, len(inputs)))}
    out = ["tau_m1", "tau_m2"]
    a = me("ModalLimitCycleController", 0.01, output_interval=0.005, start_values=values,
           output=out)
    b = simulate_fmu(fmu_path("ModalLimitCycleController"), fmi_type="CoSimulation",
                     stop_time=0.01, step_size=1e-3, output_interval=1e-3, start_values=values,
                     output=out)
    for n in out:
        assert np.isfinite(a[n][0]) and a[n][0] == b[n][0], n


# --- Jacobians against finite differences ---------------------------------------------------------


def _me_instance(name):
    path = fmu_path(name)
    md = read_model_description(path)
    fmu = FMU2Model(guid=md.guid, unzipDirectory=extract(path),
                    modelIdentifier=md.modelExchange.modelIdentifier, instanceName="jac")
    fmu.instantiate()
    fmu.setupExperiment(tolerance=1e-10, startTime=0.0)
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    fmu.newDiscreteStates()
    fmu.enterContinuousTimeMode()
    return md, fmu


RANDOM_STATES = {
    "Thrower": lambda r: [0.01 + 0.02 * r.random(), 0.5 + r.random(), 0.03 + 0.02 * r.random(),
                          1.0 + r.random()],
    "ViscoElasticJoint": lambda r: list(r.normal(0.0, 0.5, 4)),
    "ModalArm": lambda r: list(r.normal(0.0, 0.6, 4)),
    "VsaArm": lambda r: list(r.normal(0.0, 0.3, 8)),
    "Oscillator": lambda r: list(r.normal(0.0, 1.0, 2)),
}


@pytest.mark.parametrize("name", STATEFUL)
def test_directional_derivative_is_the_jacobian(name):
    md, fmu = _me_instance(name)
    try:
        states = [d.variable.derivative.valueReference for d in md.derivatives]
        ders = [d.variable.valueReference for d in md.derivatives]
        inputs = [v.valueReference for v in md.modelVariables
                  if v.causality == "input" and v.type == "Real"]
        knowns = states + inputs
        n = len(states)
        rng = np.random.default_rng(7)
        for _ in range(5):
            x = RANDOM_STATES[name](rng)
            u = list(rng.uniform(0.2, 0.8, len(inputs)))
            def f(xx, uu):
                fmu.setContinuousStates((ctypes.c_double * n)(*xx), n)
                if inputs:
                    fmu.setReal(inputs, list(uu))
                dx = (ctypes.c_double * n)()
                fmu.getDerivatives(dx, n)
                return np.array(dx)

            base = np.array(x + u)
            for j, known in enumerate(knowns):
                f(x, u)
                col = np.array(fmu.getDirectionalDerivative(ders, [known], [1.0]))
                h = 1e-6 * max(1.0, abs(base[j]))
                hi, lo = base.copy(), base.copy()
                hi[j] += h
                lo[j] -= h
                fd = (f(hi[:n], hi[n:]) - f(lo[:n], lo[n:])) / (2 * h)
                scale = max(1.0, float(np.max(np.abs(fd))))
                assert np.max(np.abs(col - fd)) < 1e-6 * scale, (name, known, col, fd)
            f(x, u)
    finally:
        fmu.terminate()
        fmu.freeInstance()
