#!/usr/bin/env bash
# Everything the tests need beyond Rust, on a fresh Debian 12 machine, into the venv given as $1
# (created if missing):
# - Debian's Rust 1.96 with its std sources (builds std for Windows and aarch64), MinGW-w64
#   (links the Windows DLLs), the aarch64 cross C compiler and libc (the C test FMU, and the
#   sysroot qemu runs the aarch64 harness in), wine64 and qemu-user-static (run them), valgrind
#   (shows that no FMI call reaches thread-local storage);
# - cargo-zigbuild with zig (glibc 2.17 linking), and the Python test packages (fmpy, fmutool,
#   libcosimpy, pytest, numpy, dask, pandas, pyarrow, ...) and the study package of python/.
# With --background it returns at once and installs while the caller builds (downloads and
# unpacking need no Rust); a later call waits for it through a lock and then finds everything
# present. The log of a background run is target/install.log.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(dirname "$here")
if [ "${1:-}" = "--background" ]; then
  shift
  mkdir -p "$root/target"
  # The lock is taken before returning, so that a following call cannot overtake it; if an
  # install holds it already, that one is the background install.
  exec 9>"$root/target/install.lock"
  flock -n 9 || exit 0
  nohup "$0" --locked "$@" >"$root/target/install.log" 2>&1 &
  exit 0
fi
if [ "${1:-}" = "--locked" ]; then
  shift
else
  mkdir -p "$root/target"
  exec 9>"$root/target/install.lock"
  flock 9
fi
venv="$1"
if [ -e "$root/target/install.failed" ]; then
  # Shown, then tried again here, so that this call reports its own outcome.
  echo "the background install failed; its log:" >&2
  cat "$root/target/install.log" >&2 || true
  rm -f "$root/target/install.failed"
fi
trap 'echo failed >"$root/target/install.failed"' ERR
if [ ! -x "$venv/bin/python" ]; then
  python3 -m venv "$venv"
fi
packages=(rustc-web cargo-web rust-web-src gcc-mingw-w64-x86-64 wine64 qemu-user-static
          gcc-aarch64-linux-gnu libc6-dev-arm64-cross valgrind)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  if [ "$(id -u)" -ne 0 ]; then
    echo "missing Debian packages (install as root): ${missing[*]}" >&2
    exit 1
  fi
  echo "== installing ${missing[*]}"
  apt-get update -q >/dev/null
  DEBIAN_FRONTEND=noninteractive apt-get install -y -q "${missing[@]}" >/dev/null
fi
# Debian's rustc-web must be 1.96 or newer (bookworm-security); the rustup toolchain stays the
# default on PATH and is never shadowed.
/usr/bin/rustc -V
"$venv/bin/python" -m pip install -q --disable-pip-version-check \
  -r "$here/requirements-cross.txt" -r "$here/requirements.txt"
# The study package (python/), as a user installs it: `pip install ./python`.
"$venv/bin/python" -m pip install -q --disable-pip-version-check "$root/python"
