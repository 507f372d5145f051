"""ModalLimitCycleController under fmpy with a communication step of ten sampling periods.

The controller samples every `period` = 1 ms; a host stepping at 10 ms (fmpy's, fmuCheck's or a
Simulink fixed-step solver) is accepted, the ten samples of a step seeing the inputs held. With
inputs held over the run, the 10 ms run must give the 1 ms run's outputs at the common instants,
and the modal outputs must be the independent reference's (`arm_reference`: the modal coordinates
(6), their rates and the energy (24) from numpy).
"""

import numpy as np
import pytest
from conftest import fmu_path
from fmpy import simulate_fmu

import arm_reference as ref

Q, DQ = (0.4, 0.9), (0.3, -0.2)
INPUTS = {"q1": Q[0], "q2": Q[1], "dq1": DQ[0], "dq2": DQ[1], "theta1": 0.45, "theta2": 0.85,
          "tau1": 1.0, "tau2": 0.5}
OUTPUTS = ["tau_m1", "tau_m2", "tau_d1", "tau_d2", "e_tau1", "e_tau2", "z1", "z2", "dz1", "dz2", "H"]


def run(step, stop=0.1, **extra):
    return simulate_fmu(fmu_path("ModalLimitCycleController"), fmi_type="CoSimulation",
                        stop_time=stop, step_size=step, output_interval=step,
                        start_values={**INPUTS, **extra}, output=OUTPUTS)


def test_ten_periods_per_step_give_the_one_period_run():
    coarse, fine = run(1e-2), run(1e-3)
    assert len(coarse) == 11 and len(fine) == 101
    fine_at = fine[::10]
    assert np.allclose(fine_at["time"], coarse["time"], rtol=0, atol=1e-12)
    for n in OUTPUTS:
        assert np.isfinite(coarse[n]).all(), n
        assert np.array_equal(coarse[n], fine_at[n]), n
    assert np.abs(coarse["tau_m1"]).max() > 0.1


def test_the_modal_outputs_are_the_reference_formulas():
    r = run(1e-2)
    p = ref.ArmSetup()
    z, dz, lam, _ = ref.state_outputs(p, Q, DQ)
    for i in range(2):
        assert r[f"z{i + 1}"][-1] == pytest.approx(z[i], rel=1e-10, abs=1e-12)
        assert r[f"dz{i + 1}"][-1] == pytest.approx(dz[i], rel=1e-10, abs=1e-12)
    assert r["H"][-1] == pytest.approx(ref.energy(p, z, dz, lam), rel=1e-10)
    # e_tau = tau - tau_d, from the inputs.
    assert r["e_tau1"][-1] == pytest.approx(INPUTS["tau1"] - r["tau_d1"][-1], rel=1e-12, abs=1e-12)


def test_a_step_of_two_and_a_half_periods_is_refused():
    from fmpy.fmi1 import FMICallException

    messages = []

    def logger(env, name, status, category, message):
        messages.append(message.decode() if isinstance(message, bytes) else message)

    with pytest.raises(FMICallException, match="fmi2DoStep failed with status 3"):
        simulate_fmu(fmu_path("ModalLimitCycleController"), fmi_type="CoSimulation",
                     stop_time=0.01, step_size=2.5e-3, output_interval=2.5e-3,
                     start_values=INPUTS, logger=logger)
    assert any("differs from the sampling period 0.001 s" in m for m in messages), messages
