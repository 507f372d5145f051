#!/usr/bin/env bash
# Every test of the project, from a fresh clone: builds and packages the FMUs, runs the Rust tests,
# then validates and simulates every FMU from Python (fmpy, fmutool, libcosimpy) in a venv made here.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"

echo "== packaging the FMUs (target/fmus) and the test FMUs (target/test-fmus)"
cargo run --release -q -p harness -- package
cargo run --release -q -p harness -- package --fixtures

echo "== verification against the closed forms (the main job)"
cargo run --release -q -p harness -- verify --no-package

echo "== Rust tests"
cargo test --workspace --release

echo "== Python tests (fmpy, fmutool, libcosimpy)"
venv="${ELASTIC_FMU_VENV:-$root/.venv}"
if [ ! -x "$venv/bin/python" ]; then
  python3 -m venv "$venv"
fi
"$venv/bin/python" -m pip install -q --disable-pip-version-check -r tests/requirements.txt
PATH="$venv/bin:$PATH" "$venv/bin/python" -m pytest tests/python -q -p no:cacheprovider
