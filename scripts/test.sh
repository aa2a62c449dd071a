#!/usr/bin/env bash
# The project's test command (README.md): set-up, then every test of the workspace in release
# mode (physics tests need optimised code to stay fast).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
# Formatting first (rustfmt.toml): seconds, and a diff names the file and line to fix.
cargo fmt --all --check
# HDF5 keeps file locks in child processes (its descriptors are not close-on-exec), so tests
# that spawn the binary while others write files would collide on locks: turn locking off.
export HDF5_USE_FILE_LOCKING=FALSE
cargo test --release --workspace --locked --no-fail-fast "$@"
