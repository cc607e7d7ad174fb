#!/usr/bin/env bash
# The C-ABI tests against the win64 binaries of the packaged FMUs (target/fmu), under Wine:
# tests/conformance_matrix.rs, tests/me_conformance.rs (Model Exchange), tests/fmi3_me.rs (FMI 3.0 Model
# Exchange, the binaries/x86_64-windows DLLs of target/fmu/fmi3), tests/fmi3_api.rs (FMI 3.0 co-simulation, the same
# DLLs), tests/fuzz_c_api.rs (its short run: 20,000 calls per FMU, or
# HILL_FUZZ_CALLS) and tests/platform_runs.rs (the win64 runs compared with the linux64 ones, which the Linux
# `cargo test --test platform_runs` writes first), built for x86_64-pc-windows-gnu as the
# `capi_tests` crate (tests/capi/Cargo.toml); then the `hill` master built for Windows against the
# same DLLs, its CSVs compared with the Linux master's (scripts/test-win64-master.sh).
#
# The Wine environment (and the check that wine and mingw-w64 are installed): scripts/wine-env.sh.
set -euo pipefail
cd "$(dirname "$0")/.."
root="$(pwd)"
target="${CARGO_TARGET_DIR:-$root/target}"
source scripts/wine-env.sh
# The linux64 reference traces of the platform comparison.
cargo test --release --quiet --test platform_runs
win=(--release -p capi_tests --features win64 --target x86_64-pc-windows-gnu)
# The Windows-only code of the tests (cfg(windows)), which the Linux clippy run does not see.
cargo clippy "${win[@]}" --all-targets --quiet -- -D warnings
cargo test "${win[@]}" --test conformance_matrix --test fuzz_c_api --test me_conformance --test fmi3_me --test fmi3_api --test directional_derivatives
# With the report of which outputs differ from linux64 and by how much.
cargo test "${win[@]}" --test platform_runs -- --nocapture
# The master built for Windows: its CSVs byte for byte against the Linux master's.
scripts/test-win64-master.sh
