"""Every built FMU: the standard validators, the binary's symbols, the packaging."""

import subprocess
import sys
from pathlib import Path

import pytest
from conftest import all_fmus, extract, model_fmus
from fmpy import read_model_description
from fmpy.validation import validate_fmu


def test_fmus_were_built():
    assert all_fmus(), "no FMUs in target/fmus or target/test-fmus"


def test_fmpy_validate(any_fmu):
    problems = validate_fmu(any_fmu)
    assert problems == [], "\n".join(problems)


def test_fmutool_check(any_fmu):
    exe = Path(sys.executable).parent / "fmutool"
    r = subprocess.run([str(exe), "-input", any_fmu, "-check"], capture_output=True, text=True)
    out = r.stdout + r.stderr
    assert r.returncode == 0, out
    bad = [l for l in out.splitlines() if "ERROR" in l or "WARNING" in l]
    assert not bad, out


def test_exports_exactly_the_fmi_functions(any_fmu, fmi2_header_functions, fmi3_header_functions,
                                           tmp_path):
    """Every function of fmi2Functions.h (Model Exchange and Co-Simulation) and, since the same
    binary serves the FMI 3.0 FMU, of fmi3Functions.h; nothing else."""
    md = read_model_description(any_fmu)
    so = extract(any_fmu, tmp_path) / "binaries" / "linux64" / (md.coSimulation.modelIdentifier + ".so")
    assert so.is_file(), f"{so.name} missing: the binary must be named after the modelIdentifier"
    out = subprocess.run(["nm", "-D", "--defined-only", str(so)], capture_output=True, text=True, check=True)
    defined = {l.split()[-1] for l in out.stdout.splitlines() if l.split() and l.split()[-2] == "T"}
    expected = fmi2_header_functions | fmi3_header_functions
    assert defined == expected, (
        f"missing: {sorted(expected - defined)}; extra: {sorted(defined - expected)}"
    )


def test_package_layout(any_fmu, tmp_path):
    d = extract(any_fmu, tmp_path)
    assert (d / "modelDescription.xml").is_file()
    assert (d / "documentation" / "index.html").is_file()
    md = read_model_description(any_fmu)
    assert md.guid.startswith("{") and md.guid.endswith("}")
    assert md.coSimulation is not None
    assert md.coSimulation.modelIdentifier == md.modelName


def test_binaries_are_stripped(any_fmu, tmp_path):
    md = read_model_description(any_fmu)
    so = extract(any_fmu, tmp_path) / "binaries" / "linux64" / (md.coSimulation.modelIdentifier + ".so")
    out = subprocess.run(["file", str(so)], capture_output=True, text=True)
    if out.returncode != 0:
        pytest.skip("`file` is not installed")
    assert "not stripped" not in out.stdout, out.stdout


def test_models_are_packaged_apart_from_test_fmus():
    names = {p.stem for p in model_fmus()}
    assert "Oscillator" not in names, "test FMUs belong in target/test-fmus"
