"""ModalArm: a step on the modal input of mode 1 moves only mode 1 when the coupling is cancelled.

From rest at q = q_d = 0 a constant uz1 = 100 (an input held from t = 0; fmpy's `input=` could
shape it in time) excites mode 1. With `compensateGamma` (eq. 15 with the gamma term) the modal
coordinate z2 stays at zero to the integrator's precision; without it mode 2 is excited too.
"""

import sys
from pathlib import Path

import numpy as np
from fmpy import simulate_fmu

FMU = Path(__file__).resolve().parents[2] / "target" / "fmus" / "ModalArm.fmu"


def max_abs_z(compensate):
    r = simulate_fmu(
        str(FMU),
        fmi_type="CoSimulation",
        stop_time=3.0,
        output_interval=1e-2,
        relative_tolerance=1e-10,  # fmpy passes it to fmi2SetupExperiment for co-simulation
        start_values={"uz1": 100.0, "compensateGamma": compensate},
        output=["z1", "z2", "q1", "q2"],
    )
    return np.abs(r["z1"]).max(), np.abs(r["z2"]).max()


z1_on, z2_on = max_abs_z(True)
z1_off, z2_off = max_abs_z(False)
print(f"compensateGamma = true : max |z1| = {z1_on:.4f}, max |z2| = {z2_on:.3e}")
print(f"compensateGamma = false: max |z1| = {z1_off:.4f}, max |z2| = {z2_off:.3e}")
ok = z1_on > 1.0 and z2_on < 1e-8 and z2_off > 1e-2
print("OK" if ok else "FAILED")
sys.exit(0 if ok else 1)
