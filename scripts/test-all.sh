#!/usr/bin/env bash
# The whole test suite: set-up, packaging and its reproducibility, Rust unit and integration tests
# (the latter import the packaged FMUs through the `fmi` crate or the C ABI, and read their
# binaries), the C-ABI tests against the win64 binaries under Wine and the aarch64-linux ones under
# qemu-user, the wheel, the fmpy tests (with the wheel's and the notebooks'), and the two
# conformance checkers.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
echo "== rustfmt"
cargo fmt --all --check
echo "== package the FMUs (and check modelDescription files are current)"
cargo xtask package --check-stale
echo "== reproducibility: package the same commit from nothing into a second target folder, compare the .fmu bytes"
scripts/check-reproducible.sh
echo "== cargo test"
cargo test --workspace --release
echo "== win64 under Wine: conformance matrix, fuzz smoke run, win64 vs linux64 driven runs"
scripts/test-win64.sh
echo "== aarch64-linux under qemu-user: conformance matrix, fuzz smoke run, aarch64-linux vs linux64 driven runs"
scripts/test-aarch64.sh
echo "== clippy on every crate and target (unwrap/expect/panic/todo denied outside tests)"
cargo clippy --release --workspace --all-targets -- -D warnings
echo "== conformance: fmpy validate and fmutool -check for every FMU"
.venv/bin/python scripts/check_fmus.py
echo "== the wheel of the FMUs (target/wheels; tests/python/test_wheel.py installs it)"
cargo xtask wheel
echo "== fmpy tests (with the wheel's and the notebooks', examples/notebooks)"
.venv/bin/python -m pytest tests/python -q
