"""A parameter sweep with fmpy: release velocity of Thrower.fmu over 40 spring stiffnesses k.

The FMU is unzipped and its model description read once; one instance is reused for every run
(`fmu_instance=` plus `reset()`), and each run stops as soon as the load is released
(`step_finished` returning False), so the 40 throws take well under a second.
"""

import shutil
import sys
from pathlib import Path

import numpy as np
from fmpy import extract, instantiate_fmu, read_model_description, simulate_fmu

FMU = Path(__file__).resolve().parents[2] / "target" / "fmus" / "Thrower.fmu"

unzipdir = extract(str(FMU))
md = read_model_description(unzipdir)
instance = instantiate_fmu(unzipdir, md, fmi_type="CoSimulation")
released_vr = next(v.valueReference for v in md.modelVariables if v.name == "released")


def not_yet_released(time, recorder):
    """Called after every step; returning False ends the simulation."""
    return not instance.getBoolean([released_vr])[0]


def release_velocity(k):
    instance.reset()
    r = simulate_fmu(
        unzipdir,
        fmi_type="CoSimulation",
        model_description=md,
        fmu_instance=instance,
        stop_time=0.5,
        output_interval=1e-3,
        start_values={"k": k},
        output=["released", "v_release"],
        step_finished=not_yet_released,
    )
    assert r["released"][-1], f"k = {k}: no release before 0.5 s"
    return r["v_release"][-1]


ks = np.geomspace(500.0, 20000.0, 40)
v = np.array([release_velocity(k) for k in ks])
instance.freeInstance()
shutil.rmtree(unzipdir, ignore_errors=True)

i = int(np.argmax(v))
print(f"{len(ks)} throws, k from {ks[0]:.0f} to {ks[-1]:.0f} N/m")
for k, vk in zip(ks[::8], v[::8]):
    print(f"  k = {k:8.1f} N/m   v_release = {vk:.4f} m/s")
print(f"best: k = {ks[i]:.1f} N/m, v_release = {v[i]:.4f} m/s")

# The optimum is inside the range (a soft spring releases too slowly, a stiff one acts like a rigid
# rod, sqrt(2 F l / (m_l + m_m)) = 11.547 m/s at the default masses and force).
v_rigid = np.sqrt(2 * 1000.0 * 1.0 / 15.0)
ok = 0 < i < len(ks) - 1 and v[i] > v_rigid and v[-1] < v[i] and v[0] < v[i]
print("OK" if ok else "FAILED")
sys.exit(0 if ok else 1)
