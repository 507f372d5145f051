"""Simulate one throw of Thrower.fmu with fmpy and print the release time and velocity.

Run from anywhere: `python docs/examples/simulate_thrower.py` (needs `harness package` first).
The checks use energy bounds only, not the model's own closed forms.
"""

import math
import sys
from pathlib import Path

from fmpy import simulate_fmu

FMU = Path(__file__).resolve().parents[2] / "target" / "fmus" / "Thrower.fmu"

# Start values: any parameter of `harness info Thrower.fmu` (or the HTML page inside the FMU).
params = {"m_m": 5.0, "m_l": 10.0, "k": 2693.0, "B": 0.0, "F_max": 1000.0, "l_motor": 1.0}

result = simulate_fmu(
    str(FMU),
    fmi_type="CoSimulation",
    stop_time=0.5,
    output_interval=1e-3,  # the communication step; events are located inside each step
    start_values=params,
    output=["x_l", "v_l", "released", "t_release", "v_release", "v_m_max"],
)

# `result` is a numpy structured array: one field per recorded variable, plus "time".
released = bool(result["released"][-1])
t_rel, v_rel = result["t_release"][-1], result["v_release"][-1]
print(f"released: {released}, t_release = {t_rel:.6f} s, v_release = {v_rel:.4f} m/s")
print(f"peak motor velocity {result['v_m_max'][-1]:.4f} m/s")

# Independent bounds: a rigid rod gives v = sqrt(2 F l / (m_l + m_m)); the motor's work F l can at
# most all end up in the load, v <= sqrt(2 F l / m_l).
F, l, m_l, m_m = params["F_max"], params["l_motor"], params["m_l"], params["m_m"]
v_rigid = math.sqrt(2 * F * l / (m_l + m_m))
v_energy = math.sqrt(2 * F * l / m_l)
print(f"rigid connection {v_rigid:.4f} m/s < v_release < energy bound {v_energy:.4f} m/s")
ok = released and v_rigid < v_rel < v_energy and 0.0 < t_rel < 0.5
# After release the load flies at constant velocity: v_l must stay at v_release.
after = result["time"] > t_rel + 1e-3
ok = ok and after.any() and abs(result["v_l"][after] - v_rel).max() < 1e-9
print("OK" if ok else "FAILED")
sys.exit(0 if ok else 1)
