"""Shared fixtures: where the built FMUs are, and small helpers around fmpy."""

import os
import zipfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
MODEL_FMUS = ROOT / "target" / "fmus"
TEST_FMUS = ROOT / "target" / "test-fmus"


def model_fmus():
    return sorted(MODEL_FMUS.glob("*.fmu"))


def all_fmus():
    return model_fmus() + sorted(TEST_FMUS.glob("*.fmu"))


def fmu_path(name):
    for p in all_fmus():
        if p.stem == name:
            return str(p)
    pytest.fail(f"{name}.fmu not built: run `cargo run --release -p harness -- package` first")


def pytest_generate_tests(metafunc):
    if "any_fmu" in metafunc.fixturenames:
        fmus = all_fmus()
        metafunc.parametrize("any_fmu", [str(p) for p in fmus], ids=[p.stem for p in fmus])


def header_functions(version):
    """The function names of fmi{version}Functions.h as shipped with fmpy (not our own list)."""
    import re

    import fmpy

    header = Path(fmpy.__file__).parent / "c-code" / f"fmi{version}Functions.h"
    names = re.findall(rf"#define\s+(fmi{version}\w+)\s+fmi{version}FullName\(", header.read_text())
    assert len(names) > 40, names
    return set(names)


@pytest.fixture(scope="session")
def fmi2_header_functions():
    return header_functions(2)


@pytest.fixture(scope="session")
def fmi3_header_functions():
    return header_functions(3)


def extract(fmu, dest):
    with zipfile.ZipFile(fmu) as z:
        z.extractall(dest)
    return Path(dest)
