"""The exporter's test model through fmpy, against its closed form written here in numpy."""

import numpy as np
import pytest
from conftest import fmu_path
from fmpy import simulate_fmu


def oscillator(t, m=1.0, c=0.4, k=16.0, x0=1.0, v0=0.0, F=0.0):
    """m x'' + c x' + k x = F, underdamped, from (x0, v0)."""
    w = np.sqrt(k / m)
    z = c / (2 * np.sqrt(k * m))
    wd = w * np.sqrt(1 - z * z)
    xs = F / k
    a = x0 - xs
    b = (v0 + z * w * a) / wd
    e = np.exp(-z * w * t)
    x = xs + e * (a * np.cos(wd * t) + b * np.sin(wd * t))
    v = e * ((b * wd - z * w * a) * np.cos(wd * t) - (a * wd + z * w * b) * np.sin(wd * t))
    return x, v


@pytest.fixture(scope="module")
def path():
    return fmu_path("Oscillator")


@pytest.mark.parametrize("step", [1e-3, 1e-2, 0.1])
def test_cosimulation_matches_closed_form_at_every_step(path, step):
    r = simulate_fmu(path, fmi_type="CoSimulation", stop_time=3.0, output_interval=step,
                     start_values={"k": 9.0, "x0": 0.5, "v0": 1.0}, output=["x", "v"])
    x, v = oscillator(r["time"], k=9.0, x0=0.5, v0=1.0)
    assert np.max(np.abs(r["x"] - x)) < 1e-11
    assert np.max(np.abs(r["v"] - v)) < 1e-11


def test_constant_input_force(path):
    sig = np.array([(0.0, 2.0), (5.0, 2.0)], dtype=[("time", np.float64), ("F", np.float64)])
    r = simulate_fmu(path, fmi_type="CoSimulation", stop_time=2.0, output_interval=0.01,
                     input=sig, output=["x", "F_applied"])
    x, _ = oscillator(r["time"], F=2.0)
    assert np.max(np.abs(r["x"] - x)) < 1e-11
    assert np.all(r["F_applied"] == 2.0)


def test_zero_crossings_are_located_inside_the_step(path):
    # x = e^{-zwt}(cos wd t + zw/wd sin wd t) crosses zero where tan(wd t) = -wd/(zw).
    w, z = 4.0, 0.4 / 8.0
    wd = w * np.sqrt(1 - z * z)
    first = (np.pi - np.arctan(wd / (z * w))) / wd
    crossings = first + np.arange(20) * np.pi / wd
    for step in [0.5, 0.05]:
        r = simulate_fmu(path, fmi_type="CoSimulation", stop_time=4.0, output_interval=step,
                         output=["crossings", "t_last_crossing"])
        n_expected = int(np.sum(crossings <= 4.0))
        assert r["crossings"][-1] == n_expected
        assert abs(r["t_last_crossing"][-1] - crossings[n_expected - 1]) < 1e-12
