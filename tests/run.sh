#!/usr/bin/env bash
# Every test of the project, from a fresh clone: installs the cross-build tools and the Python
# packages (while the harness builds), builds and packages the FMUs for every platform, runs the
# Rust tests, proves each platform's binaries on their platform (wine, qemu), then validates and
# simulates every FMU from Python (fmpy, fmutool, libcosimpy) in a venv made here.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"

venv="${ELASTIC_FMU_VENV:-$root/.venv}"
# Every temporary file of the tests (unpacked FMUs, scratch folders, fmpy's extractions) goes
# under target/tmp, emptied here, so that runs on a shared machine do not fill its /tmp.
export TMPDIR="$root/target/tmp"
rm -rf "$TMPDIR"
mkdir -p "$TMPDIR"
# Each step with the time it starts and the disk space left, so that a slow step or a full disk
# shows in the log.
step() { echo "== $(date +%T) [$(df -Ph "$root" | awk 'NR == 2 { print $4 }') free] $*"; }
step "installing the cross-build tools and the Python packages (log: target/install.log)"
./tests/install.sh --background "$venv"
step "building the harness"
cargo build --release -q -p harness
# Waits for the background install, then checks that everything is there.
./tests/install.sh "$venv"
# cargo-zigbuild and zig from the venv; the rustup toolchain stays first for cargo and rustc.
export PATH="$PATH:$venv/bin"
export PYTHON="$venv/bin/python"

step "packaging the FMUs for every platform (target/fmus) and the test FMUs (target/test-fmus)"
cargo run --release -q -p harness -- package --all-platforms
cargo run --release -q -p harness -- package --fixtures --all-platforms
step "compatibility information of every FMU (target/compat, checked by test_compat.py)"
# Repackages the same FMUs (the builds are fresh) and adds the harness's reference runs.
cargo run --release -q -p harness -- package --compat --all-platforms

step "verification against the closed forms (the main job)"
cargo run --release -q -p harness -- verify --no-package

step "Rust tests"
ELASTIC_FMU_ALL_PLATFORMS=1 cargo test --workspace --release

step "every platform's binaries on their platform (native, wine, qemu)"
cargo run --release -q -p harness -- check-platforms

step "fuzzing: random FMI 2.0/3.0 call sequences judged against the standard's state tables"
# Fixed seed; a finding prints the command that replays it (a longer run: --sequences, --seed).
cargo run --release -q -p harness -- fuzz --sequences 10000 --seed 1

step "Python tests (fmpy, fmutool, libcosimpy)"
# pytest's own temporary folders under target/ as well (emptied at each run).
PATH="$venv/bin:$PATH" "$venv/bin/python" -m pytest tests/python -q -p no:cacheprovider -n 2 \
  --basetemp "$root/target/pytest"
