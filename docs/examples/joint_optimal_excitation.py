"""ViscoElasticJoint driven by a bang-bang motor velocity built in numpy (no OptimalExcitation FMU).

Undamped joint (D = 0), omega = sqrt(K_J/M) = 10 rad/s, final time t_f = 1 s, velocity source
|theta'| <= 1 rad/s. The optimal control (Table II of the paper) switches at t_k = t_f - k pi/omega
and ends on +1. The speed gain epsilon = q'(t_f)/theta'_max then has the closed form
integral_0^{omega t_f} |sin x| dx (eq. 40 for D = 0), about 6.16.
"""

import math
import sys
from pathlib import Path

import numpy as np
from fmpy import simulate_fmu

FMU = Path(__file__).resolve().parents[2] / "target" / "fmus" / "ViscoElasticJoint.fmu"
omega, t_f = 10.0, 1.0

# Switching instants in (0, t_f), ascending; the control is +1 on the last interval and alternates
# backwards.
switches = np.sort(t_f - np.pi / omega * np.arange(1, int(omega * t_f / np.pi) + 1))
levels = [(-1.0) ** (len(switches) - j) for j in range(len(switches) + 1)]
print("switching instants:", ", ".join(f"{t:.6f}" for t in switches), "s")

# The input signal: a structured array with "time" and one field per input. A time point given
# twice is a step; fmpy puts a communication point on it (the FMU can vary its step size) and
# interpolates linearly in between (here: constant).
rows = [(0.0, levels[0])]
for t, before, after in zip(switches, levels, levels[1:]):
    rows += [(t, before), (t, after)]
rows.append((t_f, levels[-1]))
signal = np.array(rows, dtype=[("time", np.float64), ("u", np.float64)])

result = simulate_fmu(
    str(FMU),
    fmi_type="CoSimulation",
    stop_time=t_f,
    output_interval=1e-2,
    relative_tolerance=1e-10,
    start_values={"M": 1.0, "K_J": omega**2, "D_J": 0.0, "source": 1, "dtheta_max": 1.0},
    input=signal,
    output=["dq", "dtheta", "epsilon"],
)

eps = result["epsilon"][-1]
n = math.floor(omega * t_f / math.pi)
eps_closed = 2 * n + 1 - math.cos(omega * t_f - n * math.pi)
print(f"epsilon(t_f) from the FMU = {eps:.9f}, closed form = {eps_closed:.9f}, error {abs(eps - eps_closed):.1e}")
ok = abs(eps - eps_closed) < 1e-8 and abs(result["time"][-1] - t_f) < 1e-12
# The motor velocity follows the input: |theta'| = 1 everywhere.
ok = ok and np.allclose(np.abs(result["dtheta"]), 1.0, rtol=0, atol=1e-12)
print("OK" if ok else "FAILED")
sys.exit(0 if ok else 1)
