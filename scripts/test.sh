#!/usr/bin/env bash
# The project's test command (README.md): set-up, then every test of the workspace in release
# mode (physics tests need optimised code to stay fast).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
# Formatting first (rustfmt.toml): seconds, and a diff names the file and line to fix. A
# toolchain without rustfmt gets it from rustup if it can; otherwise the check is skipped
# (said on stderr) rather than failing the tests.
if cargo fmt --version >/dev/null 2>&1 || rustup component add rustfmt >/dev/null 2>&1; then
  cargo fmt --all --check
else
  echo "test: rustfmt is not installed and rustup could not add it; formatting not checked" >&2
fi
# HDF5 keeps file locks in child processes (its descriptors are not close-on-exec), so tests
# that spawn the binary while others write files would collide on locks: turn locking off.
export HDF5_USE_FILE_LOCKING=FALSE
cargo test --release --workspace --locked --no-fail-fast "$@"
