#!/usr/bin/env bash
# Everything CI runs, in order: prerequisites (idempotent), formatting, the
# purity of tandem-core, lints, and the whole test suite. README's test command.
set -euo pipefail
cd "$(dirname "$0")/.."

# Each step prints the minutes since the start, so CI's log shows where a
# slow run spent its time.
started=$SECONDS
step() { printf '\n==> [%dm%02ds] %s\n' $(((SECONDS - started) / 60)) $(((SECONDS - started) % 60)) "$*"; }

step "prerequisites"
scripts/prerequisites.sh

# No system development package in the build: every cargo step below (and
# the nested wasm build and maturin's, which inherit the environment) runs
# with PKG_CONFIG set to a stand-in that refuses, so a crate whose build
# script needs a system library's .pc file (libudev-sys, say) fails here
# rather than on a fresh machine. The workspace build covers the default
# binary: its crates are a subset of the workspace's. Crates that only ask
# pkg-config and carry on without it (x11-dl's library path) still build.
PKG_CONFIG="$PWD/scripts/no-pkg-config"
export PKG_CONFIG

step "cargo fetch (every target's crates, the wasm bundle's included)"
# The web bundle's nested wasm build (web/build.rs) then finds its crates in
# the cache instead of downloading them while the outer build runs.
cargo fetch --locked

step "cargo fmt --check"
cargo fmt --all -- --check

# Clippy as the compiler of the workspace's crates (scripts/clippy-rustc):
# the one build of every target lints it with -D warnings, as `cargo clippy
# --workspace --all-targets -- -D warnings` would, and leaves the test
# binaries built. web/build.rs's nested wasm32 build of tandem-ui (and so of
# tandem-core, which it links) runs under the same wrapper
# (TANDEM_WEB_CLIPPY), so the wasm-only code (ui/src/api/web*.rs) is linted
# and tandem-core is proven to build for wasm32.
RUSTC_WORKSPACE_WRAPPER="$PWD/scripts/clippy-rustc"
TANDEM_WEB_CLIPPY="$RUSTC_WORKSPACE_WRAPPER"
export RUSTC_WORKSPACE_WRAPPER TANDEM_WEB_CLIPPY

step "tandem-core stays pure (no tokio, axum, egui or serial crates)"
if cargo tree -p tandem-core --edges normal --prefix none --locked \
    | grep -E '^(tokio|axum|hyper|tower|egui|eframe|wgpu|serialport|tokio-serial|mio) ' ; then
  echo "tandem-core depends on an I/O or UI crate (DESIGN §2)" >&2
  exit 1
fi

# The layers (ARCHITECTURE.md): core names no other Tandem crate, no
# import circle among server/src's or ui/src's top-level modules, and the
# server's doors (REST, Foxglove) reach the loop only through the operator
# layer, none importing another.
step "layers: core pure, no import circles, every door through the operator layer"
python3 scripts/layers.py

# Code and docs speak of the product, not of its history: users have no
# tickets to look up, so no "issue N" (or "issue #N") in the tree.
step "no ticket numbers in code, tests, docs or user-facing text"
if git grep -n -I -i -E '(^|[^a-z])issues?[ _#]?#?[0-9]+' -- . ':!Cargo.lock' ':!scripts/check.sh'; then
  echo "say what the code does and why, not which issue asked for it" >&2
  exit 1
fi

step "build every target, native and wasm32, linted by clippy -D warnings"
cargo test --workspace --all-targets --locked --no-run

step "cargo test --workspace"
cargo test --workspace --locked

# The Python package (python/, docs/python.md) built and installed into the
# project's venv, then its tests against the binary built above. maturin
# builds tandem-python into this target/ with the dev profile the steps
# above used (and the same compiler wrapper), so only pyo3, rebuilt as an
# extension module, and the crate itself compile: seconds, not a release
# build of the core's dependencies (minutes). A user's `pip install
# ./python` builds release. The suite includes the populations
# (test_population.py, the CLI's table bit for bit) and the Ray path
# (test_cluster.py: one local Ray of 2 CPUs for its three tests, the tiny
# tuning run of examples/tune.py among them; Ray's start-up is most of it).
step "pip install ./python (target/pyenv), pytest python/tests"
MATURIN_PEP517_ARGS="--profile dev" CARGO_TARGET_DIR="$PWD/target" \
  PATH="$PWD/target/pyenv/bin:$PATH" \
  target/pyenv/bin/python -m pip install --quiet --disable-pip-version-check \
  --no-build-isolation --no-deps --force-reinstall ./python
TANDEM_BIN="$PWD/target/debug/tandem" \
  target/pyenv/bin/python -m pytest python/tests -q -p no:cacheprovider

step "done"
