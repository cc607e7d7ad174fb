#!/usr/bin/env bash
# Packaging is reproducible: `cargo xtask package` of the same commit, built from nothing in a
# second target folder, gives .fmu files (FMI 2.0 and target/fmu/fmi3) byte-identical to those it writes to target/fmu (packaged
# here first, a quick no-op build after test-all.sh's packaging step). All three platforms'
# binaries are rebuilt, so this also checks that no build path, link time or random linker
# output gets into them. About 2.5 CPU-minutes.
set -euo pipefail
cd "$(dirname "$0")/.."
root="$(pwd)"
second="$root/target/reproducible"
log="$root/target/reproducible.log"
package() { "$@" cargo xtask package --check-stale >/dev/null 2>"$log" || { cat "$log" >&2; exit 1; }; }
package env
rm -rf "$second"
package env CARGO_TARGET_DIR="$second"
status=0
for f in target/fmu/*.fmu target/fmu/fmi3/*.fmu; do
  rel="${f#target/fmu/}"
  if cmp -s "$f" "$second/fmu/$rel"; then
    echo "reproducible: $rel"
  else
    echo "NOT reproducible: $f differs from $second/fmu/$rel" >&2
    status=1
  fi
done
[ "$status" -eq 0 ] && rm -rf "$second" "$log"
exit "$status"
