"""ModalArm (Lakatos et al., Sec. V.A) against the independent numpy/scipy reference `arm_reference`.

The FMU runs through fmpy at tolerance 1e-10 (fmpy hands `relative_tolerance` to
fmi2SetupExperiment for co-simulation); the reference is scipy's DOP853 at rtol = atol = 1e-12.
"""

import math

import numpy as np
import pytest
import scipy.linalg
from conftest import fmu_path
from fmpy import simulate_fmu

import arm_reference as ref

TOL = 1e-10
DT = 1e-2
STATE = ["q1", "q2", "dq1", "dq2"]
MODAL = ["z1", "z2", "dz1", "dz2", "lambda1", "lambda2", "H"]
OUTPUTS = STATE + MODAL + ["tau1", "tau2", "uz1_total", "uz2_total"]
Q_D = (math.pi / 6, math.pi / 3)  # the limit-cycle configuration of models.md
LIMIT_CYCLE = dict(limitCycle=True, mode=1, xi1=0.0, xi2=1.0, H_d=0.08, k_V=1.5, q1_des=Q_D[0], q2_des=Q_D[1])
PUSH = {"below": 0.05, "above": 0.6}  # q1_start - q1_des: H(0) = 0.002 and 0.28 against H_d = 0.08
T_STEP, T_LC = 5.0, 12.0


def run_fmu(stop, tolerance=TOL, **start_values):
    return simulate_fmu(
        fmu_path("ModalArm"),
        fmi_type="CoSimulation",
        stop_time=stop,
        output_interval=DT,
        relative_tolerance=tolerance,
        start_values=start_values,
        output=OUTPUTS,
    )


def run_reference(setup, q0, dq0, times):
    sol = ref.simulate(setup, q0, dq0, float(times[-1]), t_eval=times)
    z, dz, lam, H = ref.trajectory_outputs(setup, sol.t, sol.y)
    out = {n: sol.y[i] for i, n in enumerate(STATE)}
    out.update(z1=z[:, 0], z2=z[:, 1], dz1=dz[:, 0], dz2=dz[:, 1], lambda1=lam[:, 0], lambda2=lam[:, 1], H=H)
    return out, sol


def relative_errors(fmu, reference, names):
    """max |FMU - reference| over the run, relative to the signal's peak (at least 1)."""
    return {n: np.max(np.abs(fmu[n] - reference[n])) / max(1.0, np.max(np.abs(reference[n]))) for n in names}


def setup_of(start_values):
    """The reference's parameters for a set of FMU start values (ArmSetup has the FMU's names)."""
    kw = {k: v for k, v in start_values.items() if k in ref.ArmSetup.__dataclass_fields__}
    return ref.ArmSetup(uz=(start_values.get("uz1", 0.0), start_values.get("uz2", 0.0)), **kw)


@pytest.fixture(scope="module")
def step_runs():
    """Fig. 3: step uz1 = 100 from rest at q = q_d = 0, with and without the gamma compensation."""
    runs = {}
    for comp in (True, False):
        sv = dict(uz1=100.0, compensateGamma=comp)
        fmu = run_fmu(T_STEP, **sv)
        runs[comp] = (sv, fmu, run_reference(setup_of(sv), (0.0, 0.0), (0.0, 0.0), fmu["time"])[0])
    return runs


@pytest.fixture(scope="module")
def limit_cycle_runs():
    """The energy controller on mode 1 at q_d = (pi/6, pi/3), pushed off the equilibrium in q1."""
    runs = {}
    for side, push in PUSH.items():
        sv = dict(LIMIT_CYCLE, q1_start=Q_D[0] + push, q2_start=Q_D[1])
        fmu = run_fmu(T_LC, **sv)
        reference, sol = run_reference(setup_of(sv), (Q_D[0] + push, Q_D[1]), (0.0, 0.0), fmu["time"])
        runs[side] = (sv, fmu, reference, sol)
    return runs


def test_decoupled_step_matches_reference(step_runs):
    sv, fmu, reference = step_runs[True]
    assert fmu["time"][-1] == pytest.approx(T_STEP)
    err = relative_errors(fmu, reference, STATE + MODAL)
    assert max(err.values()) < 1e-8, err
    # only mode 1 moves: z2 stays at the integrator's precision (reference: round-off)
    assert np.max(np.abs(fmu["z1"])) > 5.0
    assert np.max(np.abs(fmu["z2"])) < 1e-8
    assert np.max(np.abs(fmu["dz2"])) < 1e-8
    assert np.max(np.abs(reference["z2"])) < 1e-10


def test_tolerance_reaches_the_integrator(step_runs):
    sv, fine, reference = step_runs[True]
    coarse = run_fmu(T_STEP, tolerance=1e-6, **sv)
    e_fine = np.max(np.abs(fine["q1"] - reference["q1"]))
    e_coarse = np.max(np.abs(coarse["q1"] - reference["q1"]))
    assert e_coarse > 10 * e_fine, (e_coarse, e_fine)


def test_uncompensated_step_excites_mode_2_as_the_reference(step_runs):
    sv, fmu, reference = step_runs[False]
    err = relative_errors(fmu, reference, STATE + MODAL)
    assert max(err.values()) < 1e-8, err
    peak = np.max(np.abs(fmu["z2"]))
    assert 0.1 < peak < 2.0, peak
    assert np.max(np.abs(reference["z2"])) == pytest.approx(peak, rel=1e-8)


@pytest.mark.parametrize("side", ["below", "above"])
def test_energy_converges_to_H_d_as_the_reference(limit_cycle_runs, side):
    sv, fmu, reference, _ = limit_cycle_runs[side]
    H_d = sv["H_d"]
    err = relative_errors(fmu, reference, STATE + MODAL)
    assert max(err.values()) < 1e-8, err
    H = fmu["H"]
    # eq. 27 keeps H - H_d of one sign, so H approaches H_d monotonically from its side
    if side == "below":
        assert H[0] < 0.1 * H_d and np.all(H < H_d)
        assert np.all(np.diff(H) > -1e-12)
    else:
        assert H[0] > 3 * H_d and np.all(H > H_d)
        assert np.all(np.diff(H) < 1e-12)
    last_second = H[fmu["time"] >= T_LC - 1.0]
    assert np.max(np.abs(last_second / H_d - 1)) < 1e-4
    # the excited mode's input is eq. 26 (no external uz1 here), evaluated at the FMU's own states
    setup = setup_of(sv)
    for row in fmu[::25]:
        z, dz, lam, dlam = ref.state_outputs(setup, [row["q1"], row["q2"]], [row["dq1"], row["dq2"]])
        uz = ref.modal_input(setup, z, dz, lam, dlam)
        assert row["uz1_total"] == pytest.approx(uz[0], rel=1e-9, abs=1e-12)
        assert row["uz2_total"] == 0.0


@pytest.mark.parametrize("side", ["below", "above"])
def test_eq27_holds_on_the_reference(limit_cycle_runs, side):
    """H' = -k_V (H - H_d) z1'^2, with H' by fourth-order central differences of the dense output."""
    sv, _, _, sol = limit_cycle_runs[side]
    setup = setup_of(sv)

    def H_and_dz1(t):
        y = sol.sol(t)
        z, dz, lam, _ = ref.state_outputs(setup, y[:2], y[2:])
        return ref.energy(setup, z, dz, lam), dz[0]

    h = 1e-3
    worst, scale = 0.0, 0.0
    for t in np.linspace(0.5, T_LC - 0.5, 111):
        Hm2, Hm1, Hp1, Hp2 = (H_and_dz1(t + k * h)[0] for k in (-2, -1, 1, 2))
        dH = (Hm2 - 8 * Hm1 + 8 * Hp1 - Hp2) / (12 * h)
        H, dz1 = H_and_dz1(t)
        rhs = -setup.k_V * (H - setup.H_d) * dz1**2
        worst, scale = max(worst, abs(dH - rhs)), max(scale, abs(rhs))
    assert scale > 1e-3
    assert worst < 1e-9, (worst, scale)


@pytest.mark.parametrize("side", ["below", "above"])
def test_eq27_holds_on_the_fmu_outputs(limit_cycle_runs, side):
    """H(t+2h) - H(t) against Simpson's rule of -k_V (H - H_d) z1'^2 on the FMU's output grid."""
    sv, fmu, _, _ = limit_cycle_runs[side]
    f = -sv["k_V"] * (fmu["H"] - sv["H_d"]) * fmu["dz1"] ** 2
    dH = fmu["H"][2:] - fmu["H"][:-2]
    simpson = DT / 3 * (f[:-2] + 4 * f[1:-1] + f[2:])
    scale = np.max(np.abs(dH))
    assert scale > 1e-4
    # Simpson's truncation error at h = 1e-2 is about 1e-6 of the increments here
    assert np.max(np.abs(dH - simpson)) < 1e-5 * scale, (np.max(np.abs(dH - simpson)), scale)


def test_energy_control_on_mode_2():
    """The same controller on the stiff mode (H_d = 0.035 as in the paper's second-mode experiment)."""
    push = 0.1
    sv = dict(LIMIT_CYCLE, mode=2, xi1=1.0, xi2=0.0, H_d=0.035, q1_start=Q_D[0], q2_start=Q_D[1] + push)
    fmu = run_fmu(3.0, **sv)
    reference, _ = run_reference(setup_of(sv), (Q_D[0], Q_D[1] + push), (0.0, 0.0), fmu["time"])
    err = relative_errors(fmu, reference, STATE + MODAL)
    assert max(err.values()) < 1e-8, err
    H = fmu["H"]
    assert H[0] < 0.1 * sv["H_d"] and np.all(H < sv["H_d"])
    assert abs(H[-1] / sv["H_d"] - 1) < 1e-4
    # mode 1 gets only its (zero) external input; the energy input goes to mode 2
    assert np.all(fmu["uz1_total"] == 0.0) and np.max(np.abs(fmu["uz2_total"])) > 1.0


def sampled_states(step_runs, limit_cycle_runs, every=20):
    for sv, fmu, _ in step_runs.values():
        for row in fmu[::every]:
            yield setup_of(sv), row
    for sv, fmu, _, _ in limit_cycle_runs.values():
        for row in fmu[::every]:
            yield setup_of(sv), row


def test_modal_basis_properties_and_pointwise_outputs(step_runs, limit_cycle_runs):
    n = 0
    for setup, row in sampled_states(step_runs, limit_cycle_runs):
        q = np.array([row["q1"], row["q2"]])
        dq = np.array([row["dq1"], row["dq2"]])
        M = ref.M_np(setup, q)
        Kd = np.diag([setup.K1, setup.K2])
        lam, W = ref.modal_np(setup, q)
        # the reference's own basis: eq. 12, 13, ascending, the documented sign rule
        assert np.max(np.abs(W.T @ M @ W - np.eye(2))) < 1e-12
        assert np.max(np.abs(W.T @ Kd @ W - np.diag(lam))) < 1e-12 * lam[1]
        assert lam[0] < lam[1] and W[0, 0] > 0 and W[1, 1] > 0
        ev, vec = scipy.linalg.eigh(Kd, M)
        assert np.allclose(ev, lam, rtol=1e-12, atol=0)
        assert np.allclose(np.abs(vec), np.abs(W), rtol=0, atol=1e-12)
        # the FMU's outputs at its own state: eigenvalues, eq. 6, eq. 8, eq. 24, eq. 1 with (2)
        assert np.allclose([row["lambda1"], row["lambda2"]], lam, rtol=1e-12, atol=0)
        z, dz, _, _ = ref.state_outputs(setup, q, dq)
        assert np.allclose([row["z1"], row["z2"]], z, rtol=0, atol=1e-12)
        assert np.allclose([row["dz1"], row["dz2"]], dz, rtol=0, atol=1e-12)
        assert row["H"] == pytest.approx(ref.energy(setup, z, dz, lam), rel=1e-12, abs=1e-15)
        tau = ref.joint_torque(setup, q, dq, ref.acceleration(setup, q, dq))
        assert np.allclose([row["tau1"], row["tau2"]], tau, rtol=1e-10, atol=1e-10)
        n += 1
    assert n > 100
