#!/usr/bin/env bash
# The C-ABI tests against the aarch64-linux binaries of the packaged FMI 3.0 FMUs
# (target/fmu/fmi3/<id>.fmu, binaries/aarch64-linux/<id>.so; FMI 2.0 defines no aarch64 Linux
# platform, the binaries export the FMI 2.0 functions too), under qemu-user:
# tests/conformance_matrix.rs (the call-order matrix), tests/me_conformance.rs (Model Exchange),
# tests/fmi3_me.rs (FMI 3.0 Model Exchange), tests/fuzz_c_api.rs (its short run: 20,000 calls per FMU,
# or HILL_FUZZ_CALLS) and tests/platform_runs.rs (the aarch64-linux runs compared bit for bit with
# the linux64 ones, which the Linux `cargo test --test platform_runs` writes first), built for
# aarch64-unknown-linux-gnu as the `capi_tests` crate (tests/capi/Cargo.toml), as
# scripts/test-win64.sh does for win64 under Wine.
#
# The test programs are linked by Debian's aarch64-linux-gnu-gcc against Debian's aarch64 glibc
# (libc6-arm64-cross, in /usr/aarch64-linux-gnu), with which qemu-aarch64 runs them (-L); the
# FMU binaries they dlopen need only glibc 2.17 (tests/binaries.rs).
set -euo pipefail
cd "$(dirname "$0")/.."
sysroot=/usr/aarch64-linux-gnu
qemu="$(command -v qemu-aarch64 || command -v qemu-aarch64-static || true)"
[ -n "$qemu" ] || { echo "test-aarch64: qemu-aarch64 is missing (Debian package qemu-user; scripts/setup.sh installs it)" >&2; exit 1; }
command -v aarch64-linux-gnu-gcc >/dev/null || { echo "test-aarch64: aarch64-linux-gnu-gcc is missing (Debian package gcc-aarch64-linux-gnu; scripts/setup.sh installs it)" >&2; exit 1; }
[ -e "$sysroot/lib/ld-linux-aarch64.so.1" ] || { echo "test-aarch64: $sysroot/lib/ld-linux-aarch64.so.1 is missing (Debian package libc6-arm64-cross; scripts/setup.sh installs it)" >&2; exit 1; }
[ -d "$(rustc --print sysroot)/lib/rustlib/aarch64-unknown-linux-gnu/lib" ] || { echo "test-aarch64: the Rust standard library for aarch64-unknown-linux-gnu is missing (rustup target add aarch64-unknown-linux-gnu; scripts/setup.sh adds it)" >&2; exit 1; }
export CARGO_TARGET_AARCH64_UNKNOWN_LINUX_GNU_LINKER=aarch64-linux-gnu-gcc
export CARGO_TARGET_AARCH64_UNKNOWN_LINUX_GNU_RUNNER="$qemu -L $sysroot"
# qemu translates every instruction: the fuzz run's hang watchdog (60 s natively, per call) gets
# the margin valgrind gets.
export HILL_FUZZ_WATCHDOG="${HILL_FUZZ_WATCHDOG:-900}"
# The linux64 reference traces of the platform comparison.
cargo test --release --quiet --test platform_runs
arm=(--release -p capi_tests --features aarch64 --target aarch64-unknown-linux-gnu)
cargo clippy "${arm[@]}" --all-targets --quiet -- -D warnings
cargo test "${arm[@]}" --test conformance_matrix --test fuzz_c_api --test me_conformance --test fmi3_me
# With the report of which outputs differ from linux64 and by how much.
cargo test "${arm[@]}" --test platform_runs -- --nocapture
