"""ViscoElasticJoint and OptimalExcitation through fmpy, against independent numpy/scipy references
(viscoelastic_reference.py: the paper's closed forms, scipy's matrix exponential, quadrature)."""

import numpy as np
import pytest
from conftest import fmu_path
from fmi2_host import Host
from fmpy import simulate_fmu
from fmpy.fmi1 import FMICallException
from scipy.integrate import quad

import viscoelastic_reference as ref

SOURCES = {"velocity": ref.VELOCITY, "acceleration": ref.ACCELERATION, "torque": ref.TORQUE}
DAMPING = [0.0, 0.4, 1.0, 2.0]
STEPS = [1e-3, 1e-2, 0.1]
W, T_F, ALPHA = 10.0, 1.0, 3.0
M, B, K_J = 1.0, 1.0 / 3.0, 100.0
TOL = 1e-10


@pytest.fixture(scope="module")
def joint():
    return Host(fmu_path("ViscoElasticJoint"), instance_name="joint")


@pytest.fixture(scope="module")
def excitation():
    return Host(fmu_path("OptimalExcitation"), instance_name="excitation")


def assert_close(got, want, what, tol=TOL):
    """|got - want| <= tol * max(1, max |want|) over the whole trajectory."""
    got, want = np.asarray(got, dtype=float), np.asarray(want, dtype=float)
    scale = max(1.0, float(np.max(np.abs(want))))
    err = float(np.max(np.abs(got - want)))
    assert err <= tol * scale, f"{what}: max error {err:.3e} (scale {scale:.3e})"


# ---------------------------------------------------------------------------------------------
# The references themselves agree with each other (so a disagreement below is the FMU's).


@pytest.mark.parametrize("D", DAMPING)
@pytest.mark.parametrize("source", SOURCES.values(), ids=SOURCES.keys())
def test_reference_zoh_equals_closed_form(source, D):
    t = np.arange(1, 201) * 0.01
    D_J = ref.damping_coefficient(D)
    cf = ref.constant_input_from_rest(source, t, 0.7, D_J=D_J)
    pw = ref.piecewise_constant_response(source, np.zeros(4), [0.7] * 200, 0.01, D_J=D_J)
    for k in ref.OUTPUTS:
        assert_close(pw[k], cf[k], k, tol=1e-12)


@pytest.mark.parametrize("D", DAMPING)
def test_reference_switching_function_equals_costates(D):
    t = np.linspace(0.0, T_F, 101)
    sigma = ref.sigma_velocity(t, W, D, T_F)
    assert_close(sigma, ref.costate_sigma_velocity(t, W, D, T_F), "sigma", tol=1e-12)
    # The switching instants are the sign changes of sigma* on a fine grid, and only those.
    fine = np.linspace(0.0, T_F, 200001)[:-1]  # sigma*(t_f) = 0
    s = ref.sigma_velocity(fine, W, D, T_F)
    changes = fine[1:][np.sign(s[1:]) != np.sign(s[:-1])]
    inst = ref.switching_instants(W, D, T_F)
    assert len(changes) == len(inst)
    assert np.max(np.abs(changes - inst), initial=0.0) <= 1e-5


# ---------------------------------------------------------------------------------------------
# 1. ViscoElasticJoint against the closed-form and the exact ZOH response.


@pytest.mark.parametrize("h", STEPS)
@pytest.mark.parametrize("D", DAMPING)
@pytest.mark.parametrize("source", SOURCES.values(), ids=SOURCES.keys())
def test_joint_constant_input_from_rest_matches_closed_form(source, D, h):
    """fmpy's own master (simulate_fmu), input held at 0.7 (rad/s, rad/s^2 or N m)."""
    D_J = ref.damping_coefficient(D)
    sig = np.array([(0.0, 0.7), (2.0, 0.7)], dtype=[("time", np.float64), ("u", np.float64)])
    r = simulate_fmu(
        fmu_path("ViscoElasticJoint"),
        fmi_type="CoSimulation",
        stop_time=1.0,
        step_size=h,
        output_interval=h,
        start_values={"D_J": D_J, "source": source},
        input=sig,
        output=list(ref.OUTPUTS) + ["epsilon"],
    )
    t = r["time"]
    assert len(t) == round(1.0 / h) + 1
    assert np.allclose(np.diff(t), h, rtol=0, atol=1e-12)
    cf = ref.constant_input_from_rest(source, t, 0.7, D_J=D_J)
    for k in ref.OUTPUTS:
        if source == ref.VELOCITY and k in ("dtheta", "tau_J"):
            # theta' = u jumps at t = 0: compare from the first step on (at t = 0 the input is
            # the one set before initialisation).
            assert_close(r[k][1:], cf[k][1:], k)
        else:
            assert_close(r[k], cf[k], k)
    assert_close(r["epsilon"], r["dq"] / 1.0, "epsilon", tol=1e-15)


def inputs_for(source, n, h):
    """A piecewise-constant input with steps at every communication point, smooth and jumping parts."""
    t = np.arange(n) * h
    amp = {ref.VELOCITY: 1.0, ref.ACCELERATION: 20.0, ref.TORQUE: 5.0}[source]
    return amp * (0.3 + np.sin(7.3 * t) + 0.5 * np.sign(np.sin(23.0 * t + 0.4)))


@pytest.mark.parametrize("h", STEPS)
@pytest.mark.parametrize("D", DAMPING)
@pytest.mark.parametrize("source", SOURCES.values(), ids=SOURCES.keys())
def test_joint_piecewise_constant_input_from_a_moving_state(joint, source, D, h):
    """Our own master: setReal(u) between steps; outputs against exp([[A, b], [0, 0]] h)."""
    D_J = ref.damping_coefficient(D)
    x0 = {"q0": 0.1, "dq0": -0.3, "theta0": 0.25, "dtheta0": 0.5}
    if source == ref.VELOCITY:
        x0["dtheta0"] = 0.0  # unused: theta' is the input
    n = round(2.0 / h)
    us = inputs_for(source, n, h)
    s = joint.initialized({"D_J": D_J, "source": source, "dtheta_max": 2.0, **x0})
    vr_u = joint.vr["u"]
    vr_out = [joint.vr[k] for k in ref.OUTPUTS]
    vr_eps = joint.vr["epsilon"]
    got = np.empty((n, len(vr_out)))
    eps = np.empty(n)
    t = 0.0
    for k in range(n):
        s.setReal([vr_u], [us[k]])
        s.doStep(t, h)
        t = (k + 1) * h
        got[k] = s.getReal(vr_out)
        eps[k] = s.getReal([vr_eps])[0]
    s.terminate()
    s.freeInstance()
    want = ref.piecewise_constant_response(source, [x0[k] for k in ("q0", "dq0", "theta0", "dtheta0")], us, h,
                                           D_J=D_J)
    for i, k in enumerate(ref.OUTPUTS):
        assert_close(got[:, i], want[k], k)
    assert_close(eps, got[:, 1] / 2.0, "epsilon = dq/dtheta_max", tol=1e-15)


# ---------------------------------------------------------------------------------------------
# 2. OptimalExcitation driving the joint through a Python master loop.


def excitation_params(D, source=ref.VELOCITY, u_max=1.0):
    return {"omega": W, "D": D, "alpha": ALPHA, "t_f": T_F, "u_max": u_max, "source": source}


def joint_params(D, source=ref.VELOCITY):
    return {"M": M, "B": B, "K_J": K_J, "D_J": ref.damping_coefficient(D), "source": source}


def cosimulate(joint, excitation, D, grid_step, use_switch_times, source=ref.VELOCITY, u_max=1.0):
    """OptimalExcitation.u -> ViscoElasticJoint.u from rest to t_f.

    Communication points: the grid k * grid_step, plus (if use_switch_times) every instant the
    controller announces in nextSwitchTime. Returns (epsilon(t_f), dq(t_f), communication times).
    """
    c = excitation.initialized(excitation_params(D, source, u_max))
    j = joint.initialized(joint_params(D, source))
    t, k, times = 0.0, 0, [0.0]
    while t < T_F:
        joint.set(j, "u", excitation.get(c, "u"))
        while (k + 1) * grid_step <= t + 1e-12:
            k += 1
        nxt = min((k + 1) * grid_step, T_F)
        if use_switch_times:
            ns = excitation.get(c, "nextSwitchTime")
            assert ns > t, f"nextSwitchTime {ns} not after {t}"
            nxt = min(nxt, ns)
        if T_F - nxt < 1e-12:
            nxt = T_F
        c.doStep(t, nxt - t)
        j.doStep(t, nxt - t)
        t = nxt
        times.append(t)
    eps, dq = joint.get(j, "epsilon"), joint.get(j, "dq")
    for s in (c, j):
        s.terminate()
        s.freeInstance()
    return eps, dq, np.array(times)


TABLE_V_ROW_1 = {0.0: 6.16, 0.4: 1.94, 1.0: 1.27, 2.0: 1.10}


@pytest.mark.parametrize("grid_step", [0.1, 0.01, 0.001])
@pytest.mark.parametrize("D", DAMPING)
def test_cosimulated_speed_gain_equals_eq_40(joint, excitation, D, grid_step):
    eps, dq, times = cosimulate(joint, excitation, D, grid_step, use_switch_times=True)
    want = ref.speed_gain(W, D, T_F)
    assert abs(eps - want) <= 1e-9 * want, f"epsilon {eps!r} vs eq. 40 {want!r}"
    assert abs(dq - eps) <= 1e-15 * want  # dtheta_max = 1 = u_max
    # Every switching instant was a communication point.
    for ts in ref.switching_instants(W, D, T_F):
        assert np.min(np.abs(times - ts)) <= 1e-12, f"switch at {ts} not a communication point"


@pytest.mark.parametrize("D", DAMPING)
def test_table_v_row_1(joint, excitation, D):
    eps, _, _ = cosimulate(joint, excitation, D, 0.01, use_switch_times=True)
    if D == 2.0:
        # At t_f = 1 s eq. 40 gives 1.090; the printed 1.10 is the t_f -> infinity limit.
        assert round(eps, 2) == 1.09
        assert round(ref.speed_gain(W, D, 20.0), 2) == TABLE_V_ROW_1[D]
        assert abs(ref.speed_gain(W, D, 20.0) - ref.speed_gain(W, D, 40.0)) < 1e-12
    else:
        assert round(eps, 2) == TABLE_V_ROW_1[D]


@pytest.mark.parametrize("D", DAMPING)
def test_announced_switching_points_matter(joint, excitation, D):
    """A plain fixed-step master samples u only on its grid and misses the switches."""
    want = ref.speed_gain(W, D, T_F)
    # 0.01 s puts a grid point on D = 1's only switch, t_f - 2/omega = 0.8 s; 0.03 s misses it.
    step = 0.03 if D == 1.0 else 0.01
    grid = np.arange(0.0, T_F + step / 2, step)
    assert all(np.min(np.abs(grid - ts)) > 1e-6 for ts in ref.switching_instants(W, D, T_F))
    exact, _, _ = cosimulate(joint, excitation, D, step, use_switch_times=True)
    fixed, _, _ = cosimulate(joint, excitation, D, step, use_switch_times=False)
    assert abs(fixed - want) > 1e3 * max(abs(exact - want), 1e-15), (fixed, exact, want)
    assert fixed < want  # not the optimum


@pytest.mark.parametrize("D", DAMPING)
@pytest.mark.parametrize("source", [ref.ACCELERATION, ref.TORQUE], ids=["acceleration", "torque"])
def test_maximum_acceleration_and_torque_give_eq_39(joint, excitation, source, D):
    """u = u_max throughout: q'(t_f) = -u1_max integral lambda3*(t) dt from rest (eq. 39), with
    u1 = tau_m/B for the torque source, whose u and u_max are in N m."""
    u1_max = 20.0
    u_max = u1_max * B if source == ref.TORQUE else u1_max
    if source == ref.TORQUE:
        lam3 = lambda t: ref.lambda3_torque(t, W, D, T_F, ALPHA)  # noqa: E731
    else:
        lam3 = lambda t: ref.lambda3_acceleration(t, W, D, T_F)  # noqa: E731
    integral, _ = quad(lam3, 0.0, T_F, epsabs=1e-13, epsrel=1e-13, limit=200)
    want = -u1_max * integral
    # The same number from the physical closed form under the constant input.
    cf = ref.constant_input_from_rest(source, np.array([T_F]), u_max, D_J=ref.damping_coefficient(D))
    assert abs(cf["dq"][0] - want) <= 1e-10 * abs(want)
    _, dq, _ = cosimulate(joint, excitation, D, 0.01, use_switch_times=True, source=source, u_max=u_max)
    assert abs(dq - want) <= 1e-10 * abs(want), (dq, want)


# ---------------------------------------------------------------------------------------------
# 3. OptimalExcitation's switching instants, control and switching function.


def sample_excitation(excitation, D, times, source=ref.VELOCITY, u_max=1.0):
    c = excitation.initialized(excitation_params(D, source, u_max))
    names = ["u", "sigma", "nextSwitchTime"]
    vrs = [excitation.vr[k] for k in names]
    rows = [c.getReal(vrs)]
    for a, b in zip(times[:-1], times[1:]):
        c.doStep(a, b - a)
        rows.append(c.getReal(vrs))
    c.terminate()
    c.freeInstance()
    rows = np.array(rows)
    return {k: rows[:, i] for i, k in enumerate(names)}


@pytest.mark.parametrize("D", DAMPING)
def test_switching_instants_against_table_ii(excitation, D):
    inst = ref.switching_instants(W, D, T_F)
    # Table II as printed, per regime.
    if D == 0.0:
        assert np.allclose(inst, T_F - np.pi / W * np.array([3, 2, 1]), rtol=0, atol=1e-15)
    elif D == 1.0:
        assert np.allclose(inst, [T_F - 2.0 / W], rtol=0, atol=1e-15)
    elif D == 0.4:
        assert len(inst) == 3 and np.allclose(np.diff(inst), np.pi / (W * np.sqrt(1 - D * D)), atol=1e-14)
    else:
        assert len(inst) == 1
    # The controller's announcements, walking from announcement to announcement.
    c = excitation.initialized(excitation_params(D))
    t, announced = 0.0, []
    while t < T_F:
        ns = excitation.get(c, "nextSwitchTime")
        assert ns > t
        announced.append(ns)
        c.doStep(t, ns - t)
        t = ns
    c.terminate()
    c.freeInstance()
    assert announced[-1] == T_F
    got = np.array(announced[:-1])
    assert len(got) == len(inst), (got, inst)
    assert np.max(np.abs(got - inst), initial=0.0) <= 1e-12, (got, inst)


@pytest.mark.parametrize("D", DAMPING)
def test_control_and_sigma_along_the_horizon(excitation, D):
    inst = ref.switching_instants(W, D, T_F)
    # A grid that avoids the switching instants themselves, and the instants (where u takes the
    # value of the interval that follows).
    grid = np.linspace(0.0, T_F, 401) + 1e-4
    grid[0] = 0.0
    grid[-1] = T_F
    times = np.unique(np.concatenate((grid, inst)))
    r = sample_excitation(excitation, D, times, u_max=2.5)
    sigma = ref.sigma_velocity(times, W, D, T_F)
    assert_close(r["sigma"], sigma, "sigma", tol=1e-12 * max(1.0, W * W))
    off = np.array([np.min(np.abs(inst - t), initial=1.0) > 1e-9 for t in times])
    assert np.all(r["u"][off] == ref.bang_bang(times[off], W, D, T_F, 2.5))
    for ts in inst:
        i = int(np.argmin(np.abs(times - ts)))
        after = ref.bang_bang(ts + 1e-7, W, D, T_F, 2.5)
        assert r["u"][i] == after, f"u at the switch {ts} is not the value that follows"
    # Ends on u_max, alternating backwards.
    assert r["u"][-2] == 2.5
    nexts = np.array([inst[inst > t + 1e-12].min(initial=T_F) for t in times[:-1]])
    assert np.max(np.abs(r["nextSwitchTime"][:-1] - nexts)) <= 1e-12


@pytest.mark.parametrize("D", DAMPING)
@pytest.mark.parametrize("source", [ref.ACCELERATION, ref.TORQUE], ids=["acceleration", "torque"])
def test_maximum_control_and_table_iii(excitation, source, D):
    times = np.linspace(0.0, T_F, 101)
    r = sample_excitation(excitation, D, times, source=source, u_max=4.0)
    assert np.all(r["u"] == 4.0)
    assert np.all(r["nextSwitchTime"][:-1] == T_F)
    if source == ref.TORQUE:
        lam3 = ref.lambda3_torque(times, W, D, T_F, ALPHA)
    else:
        lam3 = ref.lambda3_acceleration(times, W, D, T_F)
    assert np.all(lam3 <= 1e-15)
    assert_close(r["sigma"], lam3, "sigma", tol=1e-12)


# ---------------------------------------------------------------------------------------------
# 4. Bad parameters. fmpy's native logger proxy has a single slot (the Host created last receives
# every message), so these tests create their own Host right before the calls they check.


def rejected_at_exit_initialization(name, params):
    host = Host(fmu_path(name))
    s = host.instantiate()
    s.setupExperiment(startTime=0.0)
    for k, v in params.items():
        host.set(s, k, v)
    s.enterInitializationMode()
    with pytest.raises(FMICallException):
        s.exitInitializationMode()
    s.freeInstance()
    return host.last()


@pytest.mark.parametrize(
    "name,value",
    [("M", 0.0), ("M", -1.0), ("B", 0.0), ("K_J", -1.0), ("K_J", 0.0), ("D_J", -0.5), ("dtheta_max", 0.0)],
)
def test_joint_rejects_bad_parameters_at_exit_initialization(name, value):
    msg = rejected_at_exit_initialization("ViscoElasticJoint", {name: value})
    assert "fmi2ExitInitializationMode" in msg and name in msg, msg


@pytest.mark.parametrize(
    "name,value", [("omega", 0.0), ("D", -0.1), ("alpha", -1.0), ("t_f", 0.0), ("u_max", -1.0)]
)
def test_excitation_rejects_bad_parameters_at_exit_initialization(name, value):
    msg = rejected_at_exit_initialization("OptimalExcitation", {name: value})
    assert "fmi2ExitInitializationMode" in msg and name in msg, msg


def test_joint_rejects_unknown_source_and_non_finite_values():
    host = Host(fmu_path("ViscoElasticJoint"))
    s = host.instantiate()
    s.setupExperiment(startTime=0.0)
    with pytest.raises(FMICallException):
        host.set(s, "source", 4)
    assert "source" in host.last()
    s.reset()  # an error leaves the instance in the error state
    with pytest.raises(FMICallException):
        host.set(s, "q0", float("nan"))
    assert "q0" in host.last()
    s.freeInstance()
