# Sourced by scripts/test-win64.sh and scripts/test-win64-master.sh: checks that Wine and
# mingw-w64 are installed (a missing tool is an error, never a skipped test) and prepares the
# environment the Windows test programs run in.
#
# Wine 8 lacks bcryptprimitives.dll, from which Rust's std imports ProcessPrng (real Windows 10
# and later ship it): the test-only stand-in tests/capi/bcryptprimitives.c is built here with
# mingw-w64 into $target/wine-shim and found through WINEPATH. The FMUs never include it.
# Expects $root (the checkout) and $target (its cargo target folder); sets WINEPATH, WINEDEBUG
# and the cargo runner of x86_64-pc-windows-gnu.
for t in wine x86_64-w64-mingw32-gcc; do
  command -v "$t" >/dev/null || { echo "$(basename "$0"): $t is missing (scripts/setup.sh installs it)" >&2; exit 1; }
done
shim="$target/wine-shim"
mkdir -p "$shim"
x86_64-w64-mingw32-gcc -O2 -shared -o "$shim/bcryptprimitives.dll" "$root/tests/capi/bcryptprimitives.c" -ladvapi32
export WINEPATH="Z:${shim//\//\\}"
export WINEDEBUG=-all
export CARGO_TARGET_X86_64_PC_WINDOWS_GNU_RUNNER=wine
