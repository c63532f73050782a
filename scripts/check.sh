#!/usr/bin/env bash
# Everything CI runs, in order: prerequisites (idempotent), formatting, lints,
# the purity of tandem-core, and the whole test suite. README's test command.
set -euo pipefail
cd "$(dirname "$0")/.."

# Each step prints the minutes since the start, so CI's log shows where a
# slow run spent its time.
started=$SECONDS
step() { printf '\n==> [%dm%02ds] %s\n' $(((SECONDS - started) / 60)) $(((SECONDS - started) % 60)) "$*"; }

step "prerequisites"
scripts/prerequisites.sh

step "cargo fetch (every target's crates, the wasm bundle's included)"
# The web bundle's nested wasm build (web/build.rs) then finds its crates in
# the cache instead of downloading them while the outer build runs.
cargo fetch --locked

step "cargo fmt --check"
cargo fmt --all -- --check

step "cargo clippy --workspace --all-targets -D warnings"
cargo clippy --workspace --all-targets --locked -- -D warnings

step "tandem-core stays pure (no tokio, axum, egui or serial crates)"
if cargo tree -p tandem-core --edges normal --prefix none --locked \
    | grep -E '^(tokio|axum|hyper|tower|egui|eframe|wgpu|serialport|tokio-serial|mio) ' ; then
  echo "tandem-core depends on an I/O or UI crate (DESIGN §2)" >&2
  exit 1
fi

step "tandem-core builds for wasm32 (the dashboard reuses its types)"
cargo check -p tandem-core --target wasm32-unknown-unknown --locked

step "the dashboard's wasm code is clippy-clean (web.rs, web_* only build there)"
cargo clippy -p tandem-ui --lib --target wasm32-unknown-unknown --locked -- -D warnings

step "cargo test --workspace"
cargo test --workspace --locked

step "done"
