#!/usr/bin/env bash
# What `harness package --all-platforms` and `harness check-platforms` need on a fresh Debian 12
# machine: Debian's Rust 1.96 with its std sources (builds std for Windows and aarch64),
# MinGW-w64 (links the Windows DLLs), the aarch64 cross C compiler and libc (the C test FMU,
# and the sysroot qemu runs the aarch64 harness in), wine64 and qemu-user-static (run them),
# and cargo-zigbuild with zig (glibc 2.17 linking) into the venv given as $1.
set -euo pipefail
venv="$1"
packages=(rustc-web cargo-web rust-web-src gcc-mingw-w64-x86-64 wine64 qemu-user-static
          gcc-aarch64-linux-gnu libc6-dev-arm64-cross)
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
"$venv/bin/python" -m pip install -q --disable-pip-version-check -r "$(dirname "$0")/requirements-cross.txt"
