"""The compatibility information of `harness package --compat` (target/compat), checked with fmpy.

Every folder `fmus/<2.0|3.0>/<cs|me>/<platform>/elastic-fmu/<version>/<Model>/` must hold what the
FMI Cross-Check rules ask for, and fmpy, simulating the folder's FMU with its `_in.csv` and
`_ref.opt`, must reproduce its `_ref.csv` (made by the harness, not by fmpy) at the reference's
times, within a comparison tolerance relative to each signal's range (max - min):
- Co-Simulation, 1e-9: fmpy drives the same binary through the same communication points with the
  same inputs, so only rounding may differ (measured: at most 5e-12, the controller).
- Model Exchange, 1e-5: fmpy's CVode at the options' RelTol (1e-8 to 1e-10) against the FMU's own
  solution at the same tolerance; over these runs CVode's global error reaches some hundred times
  its local tolerance (measured: at most 9e-7, the two arms).
These are comparison tolerances, separate from RelTol, which only sets the solvers.
The FMI 2.0 tree also passes fmpy's own validation of a vendor repository (`validate_vendor_repo`,
which passes over FMI 3.0, checked here by the same comparisons), and every folder passes fmpy's
epsilon-band checks of a cross-check result, also when simulated the way fmpy's cross-check tool
does it (its own communication step and tolerance).
"""

import filecmp
from pathlib import Path

import fmpy
import numpy as np
import pytest
from conftest import ROOT, model_fmus
from fmpy import read_model_description, simulate_fmu
from fmpy.cross_check import validate_result
from fmpy.cross_check.validate_vendor_repo import validate_repo
from fmpy.util import read_csv, read_ref_opt_file

COMPAT = ROOT / "target" / "compat"
TOOL = "elastic-fmu"
TOLERANCE = {"cs": 1e-9, "me": 1e-5}
NATIVE = "linux64"
# fmpy's cross-check module imports a deprecated SciPy namespace.
pytestmark = pytest.mark.filterwarnings("ignore::DeprecationWarning")


def folders(platform=None):
    """Every model folder of the tree, as (fmi version, interface, platform, path)."""
    out = []
    for d in sorted(COMPAT.glob(f"fmus/*/*/*/{TOOL}/*/*")):
        version, interface, plat = d.parts[-6], d.parts[-5], d.parts[-4]
        if platform is None or plat == platform:
            out.append((version, interface, plat, d))
    return out


def native_folders():
    found = folders(NATIVE)
    if not found:
        pytest.fail(f"no compatibility information in {COMPAT}: run "
                    "`cargo run --release -p harness -- package --compat` first")
    return found


def folder_id(f):
    return "/".join([f[0], f[1], f[3].name])


def read_cross_check_csv(path):
    """The header's quoted names and the data, checked against the rules' CSV dialect."""
    text = path.read_text()
    lines = text.splitlines()
    names = lines[0].split(",")
    assert all(n.startswith('"') and n.endswith('"') and len(n) > 2 for n in names), lines[0]
    assert names[0] == '"time"', lines[0]
    for line in lines[1:]:
        assert '"' not in line and "#" not in line, line
        assert len(line.split(",")) == len(names), line
    return [n.strip('"') for n in names[1:]], read_csv(path)


def test_every_model_has_every_interface_and_version():
    models = {p.stem for p in model_fmus()}
    assert len(models) == 6, models
    have = {(v, i, d.name) for v, i, _, d in native_folders()}
    want = {(v, i, m) for v in ["2.0", "3.0"] for i in ["cs", "me"] for m in models}
    assert have == want


def test_other_platforms_carry_the_same_files():
    # Whatever platforms the FMUs have binaries for (all three after `package --all-platforms`),
    # each folder holds the native one's FMU and reference, and the FMU has that platform's binary.
    import zipfile

    native = {(v, i, d.name): d for v, i, _, d in native_folders()}
    for v, i, plat, d in folders():
        twin = native[(v, i, d.name)]
        assert sorted(p.name for p in d.iterdir()) == sorted(p.name for p in twin.iterdir())
        for f in d.iterdir():
            if f.name != "README.md":
                assert filecmp.cmp(f, twin / f.name, shallow=False), f
        binary_dirs = {"2.0": {"linux64": "linux64", "win64": "win64", "aarch64-linux": "aarch64-linux"},
                       "3.0": {"linux64": "x86_64-linux", "win64": "x86_64-windows",
                               "aarch64-linux": "aarch64-linux"}}[v]
        with zipfile.ZipFile(d / f"{d.name}.fmu") as z:
            assert any(n.startswith(f"binaries/{binary_dirs[plat]}/") for n in z.namelist()), d


@pytest.mark.parametrize("folder", native_folders(), ids=folder_id)
def test_folder_follows_the_rules(folder):
    version, interface, _, d = folder
    m = d.name
    for f in d.iterdir():
        limit = 10e6 if f.suffix == ".fmu" else 1e6
        assert f.stat().st_size <= limit, f
    md = read_model_description(str(d / f"{m}.fmu"), validate=True)
    assert md.fmiVersion == version
    assert (md.coSimulation if interface == "cs" else md.modelExchange) is not None
    opt = read_ref_opt_file(d / f"{m}_ref.opt")
    names, ref = read_cross_check_csv(d / f"{m}_ref.csv")
    outputs = [v.name for v in md.modelVariables if v.causality == "output"]
    assert 0 < len(names) <= 10 and set(names) <= set(outputs), names
    assert ref["time"][0] == opt["StartTime"] and np.isclose(ref["time"][-1], opt["StopTime"])
    assert np.all(np.diff(ref["time"]) > 0)
    inputs = [v.name for v in md.modelVariables if v.causality == "input"]
    if inputs:
        in_names, table = read_cross_check_csv(d / f"{m}_in.csv")
        assert sorted(in_names) == sorted(inputs)
        assert np.all(np.diff(table["time"]) >= 0)
        # An excitation: every input changes.
        for n in in_names:
            assert np.ptp(table[n]) > 0, n
    else:
        assert not (d / f"{m}_in.csv").exists()
    readme = (d / "README.md").read_text()
    tol = np.format_float_scientific(TOLERANCE[interface], trim="-", exp_digits=1)
    assert f"| FMPy | {fmpy.__version__} |" in readme
    assert f"within {tol} of each signal's range" in readme


def simulate_folder(interface, d):
    m = d.name
    opt = read_ref_opt_file(d / f"{m}_ref.opt")
    ref = read_csv(d / f"{m}_ref.csv")
    inp = d / f"{m}_in.csv"
    names = list(ref.dtype.names[1:])
    kw = dict(start_time=opt["StartTime"], stop_time=opt["StopTime"],
              relative_tolerance=opt["RelTol"], input=read_csv(inp) if inp.exists() else None,
              output=names)
    if interface == "cs":
        result = simulate_fmu(str(d / f"{m}.fmu"), fmi_type="CoSimulation",
                              output_interval=opt["StepSize"], **kw)
    else:
        result = simulate_fmu(str(d / f"{m}.fmu"), fmi_type="ModelExchange", solver="CVode",
                              output_interval=opt["OutputIntervalLength"], **kw)
    return opt, ref, result


def deviations(ref, result):
    """Each reference variable's largest deviation of `result` at the reference's times (both
    grids are multiples of the step), relative to the variable's range in the reference."""
    t = result["time"]
    rows = np.searchsorted(t, ref["time"] - 1e-9, side="left")
    assert np.all(rows < len(t)) and np.allclose(t[rows], ref["time"], rtol=0, atol=1e-9)
    out = {}
    for name in ref.dtype.names[1:]:
        scale = max(float(np.ptp(ref[name])), 1e-12)
        out[name] = float(np.max(np.abs(result[name][rows] - ref[name]))) / scale
    return out


@pytest.mark.parametrize("folder", native_folders(), ids=folder_id)
def test_fmpy_reproduces_the_reference(folder):
    _, interface, _, d = folder
    opt, ref, result = simulate_folder(interface, d)
    worst = deviations(ref, result)
    assert max(worst.values()) <= TOLERANCE[interface], worst
    # fmpy's own judgement of a cross-check result: the result inside the reference's band.
    assert validate_result(result, ref, opt["StartTime"], opt["StopTime"]) is None


@pytest.mark.parametrize("folder", native_folders(), ids=folder_id)
def test_fmpy_cross_check_procedure_passes(folder):
    # As `python -m fmpy.cross_check --simulate` runs a folder: only StepSize and StopTime from
    # the options, fmpy's own choices for the rest (its communication step, the FMU's default
    # tolerance), then fmpy's band check with no sample outside (the tool passes up to 10 %).
    # Here with the folder's interface; the tool itself simulates Co-Simulation when it can.
    from fmpy.util import validate_result as outliers

    _, interface, _, d = folder
    m = d.name
    opt = read_ref_opt_file(d / f"{m}_ref.opt")
    ref = read_csv(d / f"{m}_ref.csv")
    inp = d / f"{m}_in.csv"
    result = simulate_fmu(str(d / f"{m}.fmu"), validate=False, step_size=opt["StepSize"],
                          stop_time=opt["StopTime"], input=read_csv(inp) if inp.exists() else None,
                          output=list(ref.dtype.names[1:]),
                          fmi_type="CoSimulation" if interface == "cs" else "ModelExchange")
    assert outliers(result, ref, stop_time=opt["StopTime"]) == 0


def test_a_wrong_reference_is_caught(tmp_path):
    # The comparison can fail: the joint's reference with one value of q off by 1e-6 of q's range.
    d = next(f[3] for f in native_folders() if f[1] == "cs" and f[3].name == "ViscoElasticJoint")
    _, ref, result = simulate_folder("cs", d)
    assert max(deviations(ref, result).values()) <= TOLERANCE["cs"]
    wrong = ref.copy()
    wrong["q"][100] += 1e-6 * np.ptp(ref["q"])
    worst = deviations(wrong, result)
    assert worst["q"] > TOLERANCE["cs"] and worst["dq"] <= TOLERANCE["cs"]


def test_fmpy_validates_the_fmi2_tree():
    native_folders()
    fmu_count, result_count, problems = validate_repo(str(COMPAT))
    assert problems == []
    assert result_count == 0
    # It counts every folder, FMI 3.0 and platforms it does not know included.
    assert fmu_count == len(folders())


def test_fmpy_validation_finds_a_broken_folder(tmp_path):
    # The validation can fail: a copy of one FMI 2.0 folder without RelTol in its options.
    import shutil

    v, i, plat, d = next(f for f in native_folders() if f[0] == "2.0")
    copy = tmp_path / "fmus" / v / i / plat / TOOL / d.parts[-2] / d.name
    shutil.copytree(d, copy)
    opt = copy / f"{d.name}_ref.opt"
    opt.write_text("".join(l for l in opt.read_text().splitlines(True) if not l.startswith("RelTol")))
    _, _, problems = validate_repo(str(tmp_path))
    assert len(problems) == 1 and "RelTol" in problems[0], problems
