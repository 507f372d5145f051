"""Every script of docs/examples runs as documented: exit code 0 and a final line "OK".

Each script checks its own results (against closed forms or bounds it computes itself) and exits
non-zero on a failed check; a script that cannot run here (harness_cli.py without a harness
binary) prints "SKIP: ..." and is reported as skipped. The scripts run with this interpreter (the
venv's python), in a fresh process each.
"""

import os
import subprocess
import sys
from pathlib import Path

import pytest
from conftest import MODEL_FMUS, ROOT, TEST_FMUS

EXAMPLES = ROOT / "docs" / "examples"
SCRIPTS = sorted(EXAMPLES.glob("*.py"))
TIMEOUT = 60  # seconds per script; each takes about one on this machine


def harness_binary():
    """The harness to use: $HARNESS, else the release build under $CARGO_TARGET_DIR or target/."""
    if os.environ.get("HARNESS"):
        return os.environ["HARNESS"]
    target = Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target"))
    return str(target / "release" / "harness")


def test_every_example_is_collected():
    names = {p.name for p in SCRIPTS}
    assert {"simulate_thrower.py", "sweep_thrower_stiffness.py", "joint_optimal_excitation.py",
            "modal_arm_decoupling.py", "plot_thrower.py", "harness_cli.py"} <= names, names


@pytest.mark.parametrize("script", SCRIPTS, ids=[p.stem for p in SCRIPTS])
def test_example_runs_and_checks(script, tmp_path):
    if not any(MODEL_FMUS.glob("*.fmu")) or not any(TEST_FMUS.glob("*.fmu")):
        pytest.fail("FMUs not built: run `cargo run --release -p harness -- package [--fixtures]` first")
    env = dict(os.environ, HARNESS=harness_binary(), MPLBACKEND="Agg")
    args = [sys.executable, str(script)]
    if script.name == "plot_thrower.py":
        args.append(str(tmp_path / "throw.png"))
    p = subprocess.run(args, cwd=tmp_path, env=env, capture_output=True, text=True, timeout=TIMEOUT)
    print(p.stdout)
    lines = p.stdout.strip().splitlines()
    assert p.returncode == 0, f"{script.name} exited with {p.returncode}\n{p.stdout}\n{p.stderr}"
    assert lines, f"{script.name} printed nothing"
    if lines[-1].startswith("SKIP"):
        pytest.skip(lines[-1])
    assert lines[-1] == "OK", f"{script.name} did not confirm its checks:\n{p.stdout}"
    assert len(lines) >= 2, f"{script.name} printed no result before OK"
