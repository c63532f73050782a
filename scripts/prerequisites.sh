#!/usr/bin/env bash
# Installs what scripts/check.sh needs on a fresh Debian machine with
# rustup, and nothing when it is already there. Runs as root (CI, the lab
# machines) or through sudo. The build itself needs only a C compiler and
# linker (gcc) beside rustup: no system development package and no
# pkg-config (check.sh makes sure). python3-dev below is for
# tandem-python's plain cargo build, which links libpython; the rest is
# for the tests.
set -euo pipefail

need_apt=()
command -v python3 >/dev/null || need_apt+=(python3)
# `python3 -m venv` needs ensurepip, which Debian ships apart.
python3 -c 'import venv, ensurepip' >/dev/null 2>&1 || need_apt+=(python3-venv)
# Some crates compile C, and rustc links with cc.
command -v cc >/dev/null || need_apt+=(gcc)
# The Foxglove e2e test runs the protocol's reference client in Node.js.
command -v node >/dev/null || need_apt+=(nodejs)
command -v npm >/dev/null || need_apt+=(npm)
# The DDS tests run in a network namespace of their own (multicast on
# its loopback): unshare (util-linux) and ip (iproute2).
command -v unshare >/dev/null || need_apt+=(util-linux)
command -v ip >/dev/null || need_apt+=(iproute2)
# A plain cargo build of tandem-python (python/, the Python package's
# crate: its lint and test build) links libpython, as pyo3 does outside
# maturin; the headers and the library come with python3-dev.
dpkg-query -W -f='${Status}' python3-dev 2>/dev/null | grep -q "ok installed" || need_apt+=(python3-dev)
# The dashboard's tests: headless Chromium (browser test), Xvfb with
# software Vulkan/GL (lavapipe, llvmpipe) for the native window and the
# snapshot renderer, ImageMagick's `import` for the X screenshot.
for pkg in chromium xvfb xauth mesa-vulkan-drivers libgl1-mesa-dri libegl1 \
    libegl-mesa0 libxkbcommon-x11-0 libvulkan1 imagemagick; do
  dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q "ok installed" || need_apt+=("$pkg")
done

if [ ${#need_apt[@]} -gt 0 ]; then
  sudo=""
  [ "$(id -u)" -eq 0 ] || sudo="sudo"
  echo "installing: ${need_apt[*]}"
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq "${need_apt[@]}"
fi

# The project's Python: a venv at target/pyenv with
# scripts/python-requirements.txt (the official `mcap` reader, pandas) for
# the e2e tests that read recordings and examples/trial_to_pandas.py, and
# maturin, numpy and pytest to build and test the package in python/
# (scripts/check.sh installs it there), Optuna, Ray and matplotlib for
# examples/tune.py and tandem.cluster.
# Kept while it imports and was made from the current requirements (a copy
# of them in the venv says which); made again otherwise.
root="$(cd "$(dirname "$0")/.." && pwd)"
pyenv="$root/target/pyenv"
requirements="$root/scripts/python-requirements.txt"
if ! { cmp -s "$requirements" "$pyenv/requirements.txt" &&
  "$pyenv/bin/python" -c 'import mcap.reader, pandas, numpy, pytest, maturin, optuna, ray, matplotlib, unitree_legged_sdk.robot_interface, cyclonedds.domain, importlib.metadata as m; m.version("unitree-sdk2")' >/dev/null 2>&1; }; then
  echo "making the Python venv $pyenv"
  mkdir -p "$root/target"
  python3 -m venv "$pyenv"
  "$pyenv/bin/python" -m pip install --quiet --disable-pip-version-check -r "$requirements"
  # Unitree's Go2 SDK as published pins cyclonedds==0.10.2, an sdist that
  # needs a C CycloneDDS: take its code alone, on the wheel above
  # Its __init__ also imports a `b2` package it does not ship; the tests
  # register an empty one before importing it (tests/dds/unitree.py).
  "$pyenv/bin/python" -m pip install --quiet --disable-pip-version-check --no-deps unitree-sdk2==1.0.1
  cp "$requirements" "$pyenv/requirements.txt"
fi

# The Foxglove WebSocket protocol's reference client (@foxglove/ws-protocol)
# with ws and ajv, pinned by tests/foxglove/package-lock.json; installed
# again when the lock changed (a copy of it in node_modules says which).
fox="$root/tests/foxglove"
if ! cmp -s "$fox/package-lock.json" "$fox/node_modules/.tandem-lock.json"; then
  echo "installing the Foxglove reference client in $fox"
  (cd "$fox" && npm ci --no-audit --no-fund --silent)
  cp "$fox/package-lock.json" "$fox/node_modules/.tandem-lock.json"
fi

# The toolchain (and its components) named in rust-toolchain.toml.
rustup show active-toolchain >/dev/null 2>&1 || rustup toolchain install
# rustup adds the toml's targets only when it installs the toolchain itself;
# where 1.95.0 was already there the wasm target may be missing. A no-op
# when it is installed.
rustup target add wasm32-unknown-unknown
