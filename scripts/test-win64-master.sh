#!/usr/bin/env bash
# The master on Windows: `hill` built once for x86_64-pc-windows-gnu (release; bindgen of the
# `fmi-sys` crate reads the mingw-w64 C headers, .cargo/config.toml) runs under Wine against the
# win64 (FMI 2.0) and x86_64-windows (FMI 3.0) DLLs of the packaged FMUs in target/fmu, and the
# CSVs of `hill run` must be byte-identical to those of the Linux master (target/release/hill)
# for, with FMI 2.0 and with FMI 3.0:
#   experiments/e5_muscles.json        E5 with the muscle pair, all nine cases (PID | ramp is
#                                      e5_muscles_6.csv),
#   experiments/ce_clamp_release.json  the contractile element's quick release,
#   experiments/rig_quick_release.json the motor_disc_rig's quick release.
# Needs the three-platform `cargo xtask package` (the win64 DLLs). A missing tool, FMU or DLL is
# an error, never a skipped test. Called by scripts/test-win64.sh; runs alone as well.
set -euo pipefail
cd "$(dirname "$0")/.."
root="$(pwd)"
target="${CARGO_TARGET_DIR:-$root/target}"
source scripts/wine-env.sh
me="$(basename "$0")"
[ -f /usr/x86_64-w64-mingw32/include/stdlib.h ] || {
  echo "$me: the mingw-w64 C headers are missing (Debian's mingw-w64-x86-64-dev; scripts/setup.sh installs it)" >&2
  exit 1
}
# bindgen of fmi-sys runs libclang for the Windows target; without a clang binary it does not find
# clang's own headers (mm_malloc.h, which mingw-w64's malloc.h includes): give their folder
# (Debian's libclang-common-*-dev, installed with libclang-dev).
clang_inc="$(ls -d /usr/lib/llvm-*/lib/clang/*/include 2>/dev/null | sort -V | tail -1)"
[ -n "$clang_inc" ] && [ -f "$clang_inc/mm_malloc.h" ] || {
  echo "$me: clang's builtin headers (mm_malloc.h) are missing (Debian's libclang-dev; scripts/setup.sh installs it)" >&2
  exit 1
}
export BINDGEN_EXTRA_CLANG_ARGS_x86_64_pc_windows_gnu="-isystem $clang_inc"
files=(e5_muscles ce_clamp_release rig_quick_release)
fmus=(contractile_element delay_pid motor_disc_rig muscle pendulum)
for id in "${fmus[@]}"; do
  for fmu in "target/fmu/$id.fmu:binaries/win64/$id.dll" "target/fmu/fmi3/$id.fmu:binaries/x86_64-windows/$id.dll"; do
    python3 - "${fmu%%:*}" "${fmu#*:}" <<'PY' || { echo "$me: package the FMUs for all three platforms first: cargo xtask package" >&2; exit 1; }
import sys, zipfile
path, dll = sys.argv[1], sys.argv[2]
try:
    names = zipfile.ZipFile(path).namelist()
except OSError as e:
    sys.exit(f"{path}: {e}")
if dll not in names:
    sys.exit(f"{path} has no {dll}")
PY
  done
done
cargo build --release --quiet --bin hill
cargo build --release --quiet --bin hill --target x86_64-pc-windows-gnu
linux="$target/release/hill"
windows="$target/x86_64-pc-windows-gnu/release/hill.exe"
out="$target/win64-master"
rm -rf "$out"
for fmi in 2 3; do
  for f in "${files[@]}"; do
    "$linux" --fmu-dir target/fmu --fmi "$fmi" run "experiments/$f.json" --out "$out/linux/fmi$fmi" >/dev/null
    wine "$windows" --fmu-dir target/fmu --fmi "$fmi" run "experiments/$f.json" --out "$out/win64/fmi$fmi" >/dev/null
  done
done
# The same files on both sides (nine E5 cases and the two quick releases per FMI version), each
# byte for byte.
n=$(find "$out/linux" -name '*.csv' | wc -l)
[ "$n" -eq 22 ] || { echo "$me: the Linux master wrote $n CSV files, not 22" >&2; exit 1; }
for fmi in 2 3; do
  [ -f "$out/win64/fmi$fmi/e5_muscles_6.csv" ] || { echo "$me: no PID | ramp CSV of the Windows master (FMI $fmi.0)" >&2; exit 1; }
done
if ! diff -r "$out/linux" "$out/win64" >/dev/null; then
  echo "$me: the Windows master's CSVs differ from the Linux master's:" >&2
  diff -rq "$out/linux" "$out/win64" >&2 || true
  exit 1
fi
echo "$me: $n CSV files of the Windows master (under Wine) byte-identical to the Linux master's"
