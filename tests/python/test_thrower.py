"""The Thrower FMU through fmpy, against the numpy reference of `thrower_reference.py`.

The reference is derived from the paper's corrected equations (Vejdani & Hurst, eq. 5-25 with the
errata in `docs/models/thrower.md`), not from the model's code. Positions, velocities, compression
and contact force must agree to 1e-9 of each signal's magnitude at communication steps of 1e-4,
1e-3 and 1e-2 s; event times and velocities must not depend on the step.
"""

import re

import numpy as np
import pytest
from conftest import fmu_path
from fmi2_host import Host
from fmpy import extract, read_model_description, simulate_fmu
from fmpy.fmi1 import FMICallException
from scipy.integrate import solve_ivp

import thrower_reference as ref
from thrower_reference import PUSH, RELEASED, SLIDING, STOPPED, Params

SIGNALS = ["x_l", "v_l", "x_m", "v_m", "delta", "F_c"]
EVENT_OUTPUTS = ["phase", "released", "t_release", "v_release", "t_stroke", "v_at_stroke",
                 "delta_max"]
STEPS = [1e-4, 1e-3, 1e-2]
REL = 1e-9  # relative to the signal's magnitude
T_TOL = 1e-11  # s, event times

# (k, B) in every damping regime of the push phase (m_r = 10/3 kg for the default masses)
DAMPING = {
    "undamped": dict(k=3000.0, B=0.0),  # zeta = 0
    "underdamped": dict(k=3000.0, B=50.0),  # zeta = 0.25
    "critical": dict(k=1080.0, B=120.0),  # zeta = 120/(2 sqrt(1080 * 10/3)) = 1 exactly
    "overdamped": dict(k=100.0, B=50.0),  # zeta = 1.37
}


@pytest.fixture(scope="module")
def fmu():
    path = fmu_path("Thrower")
    return extract(path), read_model_description(path), path


def simulate(fmu, p, step, stop, outputs=SIGNALS + EVENT_OUTPUTS, throttle=None):
    unzip, md, _ = fmu
    inp = None
    if throttle is not None:
        inp = np.array([(0.0, throttle), (stop + 1.0, throttle)],
                       dtype=[("time", np.float64), ("throttle", np.float64)])
    return simulate_fmu(unzip, model_description=md, fmi_type="CoSimulation", stop_time=stop,
                        output_interval=step, start_values=p.fmu_start_values(), input=inp,
                        output=outputs)


def rel_err(actual, expected):
    """max |actual - expected| over the samples where the reference is defined, relative to the
    reference's magnitude there."""
    ok = np.isfinite(expected)
    scale = np.max(np.abs(expected[ok]))
    return np.max(np.abs(actual[ok] - expected[ok])) / scale if scale > 0 else np.max(
        np.abs(actual[ok]))


def away_from(t, events, gap=1e-9):
    """Samples not within `gap` of an event (where the phase is a matter of rounding)."""
    m = np.ones(t.shape, dtype=bool)
    for e in events:
        if np.isfinite(e):
            m &= np.abs(t - e) > gap
    return m


def assert_trajectory(r, th, signals=SIGNALS, mask=None):
    expected = th.at(r["time"])
    mask = np.ones(r["time"].shape, dtype=bool) if mask is None else mask
    for n in signals:
        e = rel_err(r[n][mask], expected[n][mask])
        assert e < REL, f"{n}: relative error {e:.2e}"
    events = [s.t0 for s in th.segments]
    m = mask & away_from(r["time"], events)
    assert np.array_equal(r["phase"][m], expected["phase"][m])
    assert np.array_equal(r["released"][m], expected["phase"][m] == RELEASED)


# --- the reference itself ------------------------------------------------------------------------


@pytest.mark.parametrize("case", DAMPING)
def test_reference_modal_form_matches_the_equations_of_motion(case):
    """The modal closed form against a tight ODE solution of m_l x_l'' = F_c, m_m x_m'' = F - F_c,
    and (underdamped) against eq. 20-23 as printed with the corrected w_e."""
    p = Params(**DAMPING[case])

    def rhs(_, y):
        fc = p.k * (y[2] - y[0]) + p.B * (y[3] - y[1])
        return [y[1], fc / p.m_l, y[3], (p.F - fc) / p.m_m]

    t = np.linspace(0.0, 0.15, 61)
    sol = solve_ivp(rhs, (0.0, 0.15), [0.0] * 4, t_eval=t, method="DOP853", rtol=1e-12,
                    atol=1e-14)
    closed = ref.push_from_rest(p, t)
    for i, n in enumerate(["x_l", "v_l", "x_m", "v_m"]):
        assert rel_err(sol.y[i], closed[n]) < 1e-10, n
    if p.zeta < 1:
        printed = ref.paper_eq_20_23(p, t)
        for n in printed:
            assert rel_err(printed[n], closed[n]) < 1e-13, n
    # the critical case is exactly critical (the basis switches form there)
    assert (p.zeta == 1.0) == (case == "critical")


# --- 1. push phase from rest ---------------------------------------------------------------------


@pytest.mark.parametrize("step", STEPS)
@pytest.mark.parametrize("case", DAMPING)
def test_push_phase_matches_the_modal_closed_form(fmu, case, step):
    p = Params(**DAMPING[case])
    t_f = ref.stroke_time(p)
    stop = 0.05 if step == 1e-4 else 0.3
    r = simulate(fmu, p, step, stop)
    push = r["time"] < t_f - 1e-9
    assert np.count_nonzero(push) >= 10
    closed = ref.push_from_rest(p, r["time"][push])
    for n in SIGNALS:
        e = rel_err(r[n][push], closed[n])
        assert e < REL, f"{n}: relative error {e:.2e}"
    assert np.all(r["phase"][push] == PUSH)
    assert not np.any(r["released"][push])


# --- 2. stroke end and release -------------------------------------------------------------------

THROWS = {
    "undamped": dict(k=3000.0, B=0.0),  # the spring pushes the load on after the stroke end
    "damped_late_release": dict(k=3000.0, B=50.0),  # F_c > 0 just after the stop, released later
    "damped_immediate": dict(k=3000.0, B=400.0),  # F_c <= 0 as soon as the motor stops
    "overdamped": dict(k=100.0, B=50.0),
}


@pytest.fixture(scope="module")
def throw_runs(fmu):
    """Each case at each step, with the closed-form throw (computed once)."""
    runs = {}
    for case, kw in THROWS.items():
        p = Params(**kw)
        th = ref.throw(p, 0.3)
        runs[case] = (p, th, {s: simulate(fmu, p, s, 0.3) for s in STEPS})
    return runs


@pytest.mark.parametrize("step", STEPS)
@pytest.mark.parametrize("case", THROWS)
def test_stroke_end_and_release_match_bisection_on_the_closed_forms(throw_runs, case, step):
    p, th, runs = throw_runs[case]
    r = runs[step]
    # eq. 25 solved for t_f, eq. 20 there
    t_f = ref.stroke_time(p)
    assert abs(th.t_stroke - t_f) < 1e-15
    v_f = ref.push_from_rest(p, t_f)["v_l"]
    assert abs(r["t_stroke"][-1] - t_f) < T_TOL
    assert abs(r["v_at_stroke"][-1] - v_f) < REL * abs(v_f)
    assert abs(r["t_release"][-1] - th.t_release) < T_TOL
    assert abs(r["v_release"][-1] - th.v_release) < REL * abs(th.v_release)
    assert r["released"][-1]
    # outputs stay 0 until their event
    before = r["time"] < th.t_stroke - 1e-9
    assert np.all(r["t_stroke"][before] == 0) and np.all(r["v_at_stroke"][before] == 0)
    before = r["time"] < th.t_release - 1e-9
    assert np.all(r["t_release"][before] == 0) and np.all(r["v_release"][before] == 0)
    assert_trajectory(r, th)
    kinds = [s.kind for s in th.segments]
    assert kinds == [PUSH, STOPPED, RELEASED]
    if case in ("damped_immediate", "overdamped"):
        assert th.t_release == th.t_stroke
        assert r["t_release"][-1] == r["t_stroke"][-1]
    else:
        assert th.t_release > th.t_stroke + 1e-3


@pytest.mark.parametrize("case", THROWS)
def test_event_results_do_not_depend_on_the_step(throw_runs, case):
    _, th, runs = throw_runs[case]
    for n in ["t_stroke", "v_at_stroke", "t_release", "v_release", "delta_max"]:
        vals = np.array([runs[s][n][-1] for s in STEPS])
        assert np.ptp(vals) <= 1e-12 * max(1.0, np.max(np.abs(vals))), (n, vals)


# --- 3. undamped touches are not releases --------------------------------------------------------


def test_undamped_touches_of_zero_force_are_not_releases(fmu):
    # w_e = sqrt(9000) = 94.9 rad/s: eight touches (t = 2 pi n/w_e) before the 0.547 s stroke
    p = Params(k=30000.0, B=0.0, l_motor=10.0)
    th = ref.throw(p, 0.6)
    touches = 2 * np.pi * np.arange(1, 20) / p.w_e
    touches = touches[touches < th.t_stroke]
    assert len(touches) >= 5
    assert [s.kind for s in th.segments][:2] == [PUSH, STOPPED]

    for step in STEPS:
        r = simulate(fmu, p, step, 0.6)
        assert_trajectory(r, th)
        push = r["time"] < th.t_stroke - 1e-9
        assert np.all(r["phase"][push] == PUSH) and not np.any(r["released"][push])
        assert abs(r["t_stroke"][-1] - th.t_stroke) < T_TOL
        assert r["t_release"][-1] > r["t_stroke"][-1]

    # communication points exactly at the touches (where F_c may round to just below zero) and
    # just after them
    host = Host(fmu[2])
    s = host.instantiate(logging_on=True)
    try:
        s.setupExperiment(startTime=0.0)
        for name, v in p.fmu_start_values().items():
            host.set(s, name, v)
        s.enterInitializationMode()
        s.exitInitializationMode()
        f_peak = 2 * p.k * p.F / (p.m_m * p.w_e**2)
        t = 0.0
        for tn in touches:
            for target in (tn, tn + 1e-4):
                s.doStep(t, target - t)
                t = target
                assert host.get(s, "phase") == PUSH and not host.get(s, "released")
                fc = host.get(s, "F_c")
                expected = ref.push_from_rest(p, t)["F_c"]
                assert abs(fc - expected) < REL * f_peak, (t, fc, expected)
            assert expected > 0
        # on to the stroke end and the release: the only phase changes logged under logEvents
        s.doStep(t, 0.6 - t)
        assert host.get(s, "released")
        events = [float(m.group(1)) for _, _, cat, msg in host.messages
                  if cat == "logEvents" and (m := re.search(r"t = ([-+0-9.eE]+) s", msg))]
        assert len(events) == 2, host.messages
        assert abs(events[0] - th.t_stroke) < 1e-9 and abs(events[1] - th.t_release) < 1e-9
    finally:
        s.terminate()
        s.freeInstance()


# --- 4. scenario B: sliding at v_max -------------------------------------------------------------

SLIDING_CASES = {
    "undamped": dict(k=3000.0, B=0.0),  # released while sliding
    "damped": dict(k=3000.0, B=50.0),
    "stroke_first": dict(k=1000.0, B=0.0),  # sliding, then the stroke end, then release
}


@pytest.mark.parametrize("case", SLIDING_CASES)
def test_sliding_release_matches_the_literal_on_off_rule(fmu, case):
    p = Params(velocityLimit=1, v_max=5.0, **SLIDING_CASES[case])
    th = ref.throw(p, 0.6)
    kinds = [s.kind for s in th.segments]
    assert kinds[:2] == [PUSH, SLIDING]
    assert (STOPPED in kinds) == (case == "stroke_first")
    results = []
    for step in STEPS:
        r = simulate(fmu, p, step, 0.6)
        assert_trajectory(r, th)
        assert abs(r["t_release"][-1] - th.t_release) < T_TOL
        assert abs(r["v_release"][-1] - th.v_release) < REL * th.v_release
        results.append(r["v_release"][-1])
    v_fmu = results[0]
    assert np.ptp(results) < 1e-12 * v_fmu

    # brute force: the motor pushes with F while v_m < v_max, else not at all
    errors = {}
    for h in (1e-5, 1e-6):
        t_rel, v_rel, _ = ref.brute_force_on_off(p, h, 0.6)
        errors[h] = v_rel - v_fmu
        # within the chattering's own scale: the motor velocity ripple F/m_m * h
        assert abs(errors[h]) < p.F / p.m_m * h, (h, errors[h])
        assert abs(t_rel - th.t_release) < 5 * h
    ratio = errors[1e-5] / errors[1e-6]
    assert 5 < ratio < 20, ratio  # first-order convergence to the FMU's value
    richardson = (10 * (v_fmu + errors[1e-6]) - (v_fmu + errors[1e-5])) / 9
    assert abs(richardson - v_fmu) < abs(errors[1e-6]) / 3


@pytest.mark.parametrize("step", [1e-3, 1e-2])
@pytest.mark.parametrize("kw", [dict(k=3000.0, B=0.0), dict(k=3000.0, B=50.0),
                                dict(k=20000.0, B=0.0, velocityLimit=1),
                                dict(k=20000.0, B=50.0, velocityLimit=1)],
                         ids=["A-undamped", "A-damped", "B-undamped", "B-damped"])
def test_delta_max_is_the_corrected_eq_19_peak(fmu, kw, step):
    p = Params(**kw)
    peak, t_peak = ref.peak_compression(p)
    th = ref.throw(p, 0.3)
    t_push_end = th.segments[1].t0  # the velocity limit or the stroke end
    assert t_peak < t_push_end - 0.01  # the peak is reached under push
    if p.velocityLimit:
        assert th.segments[1].kind == SLIDING
    r = simulate(fmu, p, step, 0.3)
    t = r["time"]
    after = (t > t_peak + 1e-9) & (t < t_push_end - 1e-9)
    assert np.count_nonzero(after) >= 1
    assert np.all(np.abs(r["delta_max"][after] - peak) < REL * peak)
    before = t < t_peak - 1e-9  # delta rises monotonically up to the first peak
    closed = ref.push_from_rest(p, t[before])["delta"]
    assert np.all(np.abs(r["delta_max"][before] - closed) < REL * peak)


# --- 5. throttle ---------------------------------------------------------------------------------


@pytest.mark.parametrize("step", [1e-3, 1e-2])
@pytest.mark.parametrize("throttle,effective", [(0.5, 0.5), (1.7, 1.0), (-0.3, 0.0)])
def test_throttle_scales_the_force_and_is_clipped(fmu, throttle, effective, step):
    p = Params(k=3000.0, B=50.0)
    r = simulate(fmu, p, step, 0.3, throttle=throttle)
    if effective == 0.0:
        for n in SIGNALS:
            assert np.all(r[n] == 0.0), n
        assert np.all(r["phase"] == PUSH) and not np.any(r["released"])
        return
    th = ref.throw(p.with_(throttle=effective), 0.3)
    assert_trajectory(r, th)
    assert abs(r["t_release"][-1] - th.t_release) < T_TOL
    assert abs(r["v_release"][-1] - th.v_release) < REL * th.v_release
    # the half-force push is the closed form with F = 0.5 F_max
    push = r["time"] < th.t_stroke - 1e-9
    closed = ref.push_from_rest(p, r["time"][push], F=effective * p.F_max)
    for n in SIGNALS:
        assert rel_err(r[n][push], closed[n]) < REL, n


# --- 6. parameter validation ---------------------------------------------------------------------


@pytest.mark.parametrize("name,value", [("m_m", 0.0), ("k", -1.0)])
def test_invalid_parameters_fail_initialization_with_a_named_message(fmu, name, value):
    host = Host(fmu[2])
    s = host.instantiate(logging_on=False)
    try:
        s.setupExperiment(startTime=0.0)
        host.set(s, name, value)
        s.enterInitializationMode()
        with pytest.raises(FMICallException):
            s.exitInitializationMode()
        errors = [msg for _, status, _, msg in host.messages if status >= 3]
        assert any(re.search(rf"\b{name}\b", m) for m in errors), host.messages
    finally:
        s.freeInstance()


def test_valid_parameters_initialize(fmu):
    host = Host(fmu[2])
    s = host.initialized(params=Params(k=100.0, B=50.0).fmu_start_values())
    try:
        assert host.get(s, "phase") == PUSH
        assert not [m for m in host.messages if m[1] >= 3]
    finally:
        s.terminate()
        s.freeInstance()
