"""A second, independent importer: DNV's libcosim (libcosimpy) loads and co-simulates every FMU."""

import numpy as np
import pytest
from conftest import fmu_path
from fmpy import read_model_description

libcosim = pytest.importorskip("libcosimpy")
from libcosimpy.CosimExecution import CosimExecution  # noqa: E402
from libcosimpy.CosimObserver import CosimObserver  # noqa: E402
from libcosimpy.CosimSlave import CosimLocalSlave  # noqa: E402

NS = 1_000_000_000


def run(path, stop, step, initial=None):
    md = read_model_description(path)
    ex = CosimExecution.from_step_size(step_size=int(step * NS))
    slave = CosimLocalSlave(fmu_path=str(path), instance_name="s")
    idx = ex.add_local_slave(local_slave=slave)
    vr = {v.name: v for v in md.modelVariables}
    for name, value in (initial or {}).items():
        ex.real_initial_value(slave_index=idx, variable_reference=vr[name].valueReference, value=value)
    obs = CosimObserver.create_last_value()
    ex.add_observer(observer=obs)
    assert ex.simulate_until(target_time=int(stop * NS)), "libcosim simulation failed"
    return obs, idx, vr


def test_oscillator_matches_closed_form():
    obs, idx, vr = run(fmu_path("Oscillator"), 1.0, 0.01, {"k": 9.0})
    x = obs.last_real_values(slave_index=idx, variable_references=[vr["x"].valueReference])[0]
    w, z = 3.0, 0.4 / 6.0
    wd = w * np.sqrt(1 - z * z)
    ref = np.exp(-z * w) * (np.cos(wd) + z * w / wd * np.sin(wd))
    assert abs(x - ref) < 1e-12


def test_every_model_fmu_cosimulates(any_fmu):
    md = read_model_description(any_fmu)
    de = md.defaultExperiment
    step = de.stepSize if de and de.stepSize else 1e-3
    stop = min(float(de.stopTime) if de and de.stopTime else 1.0, 200 * float(step))
    obs, idx, vr = run(any_fmu, stop, float(step))
    outs = [v.valueReference for v in md.modelVariables if v.causality == "output" and v.type == "Real"]
    values = obs.last_real_values(slave_index=idx, variable_references=outs)
    assert all(np.isfinite(values))
