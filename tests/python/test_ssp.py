"""SSP packages of the harness: what `harness package` writes into target/ssp (the papers' two
connected systems) and what `harness cosim --write-ssp` writes are valid SSP 1.0, their parameter
bindings are the TOML's, and fmpy's `simulate_ssp` runs them, off the harness by exactly what its
master does differently.

fmpy 0.3.32's SSP master (fmpy/ssp/simulation.py) runs FMI 1.0/2.0 Co-Simulation components only;
it ignores the DefaultExperiment (stop 1 s, step stop/100 unless given) and the parameter bindings
(only a `parameter_set` argument is applied: Integers and Enumerations through int(), so an item
name fails, and Booleans as `value != 0.0`, so the text "false" is true); it sets every input
connector to 0.0 before the first step, steps all components from the values read after the
previous step (Jacobi, no ordering by feed-through: a direct feed-through costs a sample of delay)
and cannot stop on announced event instants. So these tests pass stop time, step and parameters
(as numbers and Python Booleans, from the TOML) explicitly, and state the deviation that follows.
"""

import csv
import math
import os
import subprocess
import tomllib
import zipfile
from pathlib import Path

import numpy as np
import pytest
from lxml import etree

import viscoelastic_reference as ref
from conftest import ROOT, TEST_FMUS

fmpy = pytest.importorskip("fmpy")
from fmpy import read_model_description  # noqa: E402
from fmpy.ssp.simulation import simulate_ssp  # noqa: E402
from fmpy.ssp.ssd import Parameter, ParameterSet, read_ssd  # noqa: E402

SSP_DIR = ROOT / "target" / "ssp"
EXAMPLES = ROOT / "docs" / "examples"
SYSTEMS = ["joint_with_excitation", "vsa_arm"]
SCHEMA_DIR = Path(fmpy.__file__).parent / "ssp" / "schema"
NS = {
    "ssd": "http://ssp-standard.org/SSP1/SystemStructureDescription",
    "ssc": "http://ssp-standard.org/SSP1/SystemStructureCommon",
    "ssv": "http://ssp-standard.org/SSP1/SystemStructureParameterValues",
}


def harness_binary():
    if os.environ.get("HARNESS"):
        return os.environ["HARNESS"]
    target = Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target"))
    return str(target / "release" / "harness")


def harness(*args):
    p = subprocess.run([harness_binary(), *map(str, args)], capture_output=True, text=True, timeout=120)
    assert p.returncode == 0, p.stderr
    return p


def ssp_path(name):
    path = SSP_DIR / f"{name}.ssp"
    if not path.is_file():
        pytest.fail(f"{path} not written: run `cargo run --release -p harness -- package` first")
    return path


def toml_system(name):
    with open(EXAMPLES / f"{name}.toml", "rb") as f:
        return tomllib.load(f)


def harness_run(system, tmp_path, *options):
    """The harness's co-simulation of `system` as {column: array}."""
    out = tmp_path / f"{Path(system).name}.csv"
    harness("cosim", system, "--out", out, *options)
    with open(out) as f:
        rows = list(csv.reader(f))
    return {name: np.array([float(r[i]) for r in rows[1:]]) for i, name in enumerate(rows[0])}


def fmpy_parameters(system):
    """The TOML's parameters as fmpy applies them: hierarchical names, values as numbers/bools."""
    return ParameterSet(
        name="from the TOML",
        parameters=[Parameter(name=f"{f['name']}.{k}", value=v) for f in system["fmu"] for k, v in f["parameters"].items()],
    )


def schema(name):
    return etree.XMLSchema(file=str(SCHEMA_DIR / name))


def ssd_tree(ssp):
    with zipfile.ZipFile(ssp) as z:
        return etree.fromstring(z.read("SystemStructure.ssd"))


@pytest.mark.parametrize("name", SYSTEMS)
def test_the_packaged_systems_are_valid_ssp_1_0_with_fmi_2_0_fmus(name):
    ssp = ssp_path(name)
    root = ssd_tree(ssp)
    xsd = schema("SystemStructureDescription.xsd")
    assert xsd.validate(root), xsd.error_log
    system = toml_system(name)
    experiment = root.find("ssd:DefaultExperiment", NS)
    assert float(experiment.get("stopTime")) == system["experiment"]["stop"]
    # What SSP 1.0 has no place for is in the harness's annotation.
    master = experiment.find("ssd:Annotations/ssc:Annotation[@type='org.elastic-fmu.cosim']/*", NS)
    assert float(master.get("step")) == system["experiment"]["step"]
    components = root.findall("ssd:System/ssd:Elements/ssd:Component", NS)
    assert [c.get("name") for c in components] == [f["name"] for f in system["fmu"]]
    with zipfile.ZipFile(ssp) as z:
        for c, f in zip(components, system["fmu"]):
            assert c.get("source") == f"resources/{Path(f['path']).name}"
            with zipfile.ZipFile(z.open(c.get("source"))) as fmu:
                md = etree.fromstring(fmu.read("modelDescription.xml"))
            assert md.get("fmiVersion") == "2.0"


@pytest.mark.parametrize("name", SYSTEMS)
def test_the_parameter_bindings_are_the_toml_parameters(name):
    """Read by fmpy's SSD parser, compared with the TOML (Enumerations by their item names)."""
    ssp = ssp_path(name)
    ssd = read_ssd(str(ssp))
    system = toml_system(name)
    with zipfile.ZipFile(ssp) as z:
        unpacked = {c.name: c for c in ssd.system.elements}
        for f in system["fmu"]:
            component = unpacked[f["name"]]
            md = read_model_description(z.open(component.source))
            variables = {v.name: v for v in md.modelVariables}
            (binding,) = component.parameterBindings
            (parameter_set,) = binding.parameterValues
            got = {p.name: (p.type, p.value) for p in parameter_set.parameters}
            assert set(got) == set(f["parameters"])
            for k, v in f["parameters"].items():
                ty, text = got[k]
                var = variables[k]
                assert ty == var.type, k
                if ty == "Real":
                    assert float(text) == float(v), k
                elif ty == "Boolean":
                    assert text == ("true" if v else "false"), k
                elif ty == "Enumeration":
                    items = {i.name: int(i.value) for i in var.declaredType.items}
                    assert items[text] == v, k
                else:
                    assert int(text) == v, k


def test_a_converted_system_with_every_parameter_type_and_a_csv_input_is_valid(tmp_path):
    """Two Oscillators (Real, Integer, Boolean and Enumeration parameters), one fed from a CSV file
    and driving the other: converted by the harness, valid, carrying its CSV file, and it runs."""
    osc = TEST_FMUS / "Oscillator.fmu"
    if not osc.is_file():
        pytest.fail("Oscillator.fmu not built: run `cargo run --release -p harness -- package --fixtures` first")
    (tmp_path / "oscillator_input.csv").write_text((EXAMPLES / "oscillator_input.csv").read_text())
    toml = tmp_path / "two.toml"
    toml.write_text(
        f"""
[experiment]
stop = 2.0
step = 0.01
tolerance = 1e-8
[[fmu]]
name = "a"
path = "{osc}"
parameters = {{ k = 9.0, maxCrossings = 50, invertForce = true, forceMode = 1 }}
[[fmu]]
name = "b"
path = "{osc}"
[[connection]]
from = "a.x"
to = "b.F"
[[input]]
to = "a.F"
csv = "oscillator_input.csv"
interpolation = "hold"
"""
    )
    ssp = tmp_path / "two.ssp"
    harness("cosim", toml, "--write-ssp", ssp)
    root = ssd_tree(ssp)
    xsd = schema("SystemStructureDescription.xsd")
    assert xsd.validate(root), xsd.error_log
    types = {p.get("name"): etree.QName(p[0]).localname for p in root.iterfind(".//ssv:Parameter", NS)}
    assert types == {"k": "Real", "maxCrossings": "Integer", "invertForce": "Boolean", "forceMode": "Enumeration"}
    (master,) = root.iterfind(".//ssc:Annotation[@type='org.elastic-fmu.cosim']/*", NS)
    (inp,) = [e for e in master if etree.QName(e).localname == "Input"]
    assert (inp.get("component"), inp.get("connector"), inp.get("interpolation")) == ("a", "F", "hold")
    with zipfile.ZipFile(ssp) as z:
        assert z.read(inp.get("source")) == (EXAMPLES / "oscillator_input.csv").read_bytes()
        # One copy of the FMU both components use.
        assert sorted(n for n in z.namelist() if n.endswith(".fmu")) == ["resources/Oscillator.fmu"]
    from_toml, from_ssp = harness_run(toml, tmp_path), harness_run(ssp, tmp_path)
    assert from_toml.keys() == from_ssp.keys()
    for k in from_toml:
        assert np.array_equal(from_toml[k], from_ssp[k]), k


def fmpy_run(name):
    system = toml_system(name)
    e = system["experiment"]
    return simulate_ssp(str(ssp_path(name)), stop_time=e["stop"], step_size=e["step"], parameter_set=fmpy_parameters(system))


def test_fmpy_runs_the_joint_off_the_harness_by_its_held_switches_and_its_zero_start(tmp_path):
    """The joint under its bang-bang excitation (velocity source, u = theta').

    The harness's motor velocity u(t) is the exact bang-bang law: each announced switching instant
    is a communication point. fmpy's is 0 over the first step (inputs start at zero) and then
    u(t_k) held over each grid step [t_k, t_k+1), so on the step holding a switch s it keeps the old
    value from s to the grid point. The joint is linear, so fmpy - harness at every grid point is
    the response of the joint (from the paper's equations, viscoelastic_reference) to that input
    difference alone; in theta, the integral of u, it is at most h u_max (1 + 2 n_switches).
    """
    system = toml_system("joint_with_excitation")
    p = {f["name"]: f["parameters"] for f in system["fmu"]}
    j, x = p["joint"], p["excitation"]
    h, stop = system["experiment"]["step"], system["experiment"]["stop"]
    w, D, t_f, u_max = x["omega"], x["D"], x["t_f"], x["u_max"]
    assert (j["source"], x["source"]) == (ref.VELOCITY, ref.VELOCITY) and t_f == stop

    def u_harness(t):
        return float(np.ravel(ref.bang_bang(t, w, D, t_f, u_max))[0])

    n = round(stop / h)
    grid = h * np.arange(n + 1)
    switches = ref.switching_instants(w, D, t_f)
    assert len(switches) == 3 and not any(np.isclose(switches, t).any() for t in grid)
    A, b = ref.physical_system(ref.VELOCITY, M=j["M"], B=j["B"], K_J=j["K_J"], D_J=j["D_J"])
    expected = [np.zeros(4)]
    dx = np.zeros(4)
    for k in range(n):
        held = 0.0 if k == 0 else u_harness(grid[k])
        edges = [grid[k], *[s for s in switches if grid[k] < s < grid[k + 1]], grid[k + 1]]
        for a, c in zip(edges[:-1], edges[1:]):
            Phi, Gamma = ref.zoh(A, b, c - a)
            dx = Phi @ dx + Gamma * (held - u_harness(0.5 * (a + c)))
        expected.append(dx.copy())
    expected = np.array(expected)

    theirs = fmpy_run("joint_with_excitation")
    ours = harness_run(ssp_path("joint_with_excitation"), tmp_path)
    # fmpy's row k holds the values after its step from t_k: those at t_k+1.
    assert len(theirs) == n and np.allclose(theirs["time"] + h, grid[1:], atol=1e-12)
    on_grid = np.array([np.argmin(np.abs(ours["time"] - t)) for t in grid[1:]])
    assert np.allclose(ours["time"][on_grid], grid[1:], atol=1e-12)
    assert len(ours["time"]) == n + 1 + len(switches)
    for i, var in enumerate(["joint.q", "joint.dq", "joint.theta"]):
        deviation = theirs[var] - ours[var][on_grid]
        assert np.abs(deviation - expected[1:, i]).max() < 1e-12, var
    dtheta = theirs["joint.theta"] - ours["joint.theta"][on_grid]
    # That big: the first step alone leaves h u_max; no bigger than the held switches allow.
    assert math.isclose(dtheta[0], -u_harness(0.0) * h, rel_tol=1e-9)
    assert np.abs(dtheta).max() <= h * u_max * (1 + 2 * len(switches)) + 1e-12
    assert np.abs(theirs["joint.dq"] - ours["joint.dq"][on_grid]).max() > 1e-3


def test_fmpy_runs_the_vsa_arm_with_unpowered_motors_over_its_first_step(tmp_path):
    """The VSA arm under its sampled controller: fmpy's plant gets tau_m = 0 over the first step
    (inputs start at zero) where the harness's gets the controller's tau_m(0). From B theta'' +
    tau = tau_m (eq. 33), starting at rest, the motors then lag by
    d theta'(h) = -tau_m(0) h / B and d theta(h) = -tau_m(0) h^2 / (2 B), to a relative
    psi' h^2 / (2 B) from the spring reacting to that lag (psi' the spring's stiffness at the
    start deflection, eq. 34), while the links, behind the springs, move by O(h^4) only."""
    system = toml_system("vsa_arm")
    h = system["experiment"]["step"]
    md = read_model_description(str(ROOT / "target" / "fmus" / "VsaArm.fmu"))
    start = {v.name: float(v.start) for v in md.modelVariables if v.start is not None and v.type == "Real"}
    plant = {**start, **system["fmu"][0]["parameters"]}
    ours = harness_run(ssp_path("vsa_arm"), tmp_path, "--stop", 2 * h)
    theirs = simulate_ssp(str(ssp_path("vsa_arm")), stop_time=h, step_size=h, parameter_set=fmpy_parameters(system))
    assert len(theirs) == 1 and len(ours["time"]) == 3
    for i in (1, 2):
        B = plant[f"B{i}"]
        tau_m0 = ours[f"ctrl.tau_m{i}"][0]
        assert ours[f"plant.dtheta{i}"][0] == 0.0 and abs(tau_m0) > 1.0
        phi = ours[f"plant.theta{i}"][0] - ours[f"plant.q{i}"][0]
        stiffness = plant[f"K_psi{i}"] * (1 + 3 * (phi / plant["phi0"]) ** 2)
        rel = stiffness * h * h / (2 * B)
        assert rel < 1e-2
        d_dtheta = theirs[f"plant.dtheta{i}"][0] - ours[f"plant.dtheta{i}"][1]
        d_theta = theirs[f"plant.theta{i}"][0] - ours[f"plant.theta{i}"][1]
        assert abs(d_dtheta / (-tau_m0 * h / B) - 1) < rel, (i, d_dtheta)
        assert abs(d_theta / (-tau_m0 * h * h / (2 * B)) - 1) < rel, (i, d_theta)
        d_q = theirs[f"plant.q{i}"][0] - ours[f"plant.q{i}"][1]
        assert abs(d_q) < abs(d_theta) * 1e-3, (i, d_q)
