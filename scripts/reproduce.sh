#!/usr/bin/env bash
# The main job: build and package the FMUs, run E6, the stability maps (60 s per point:
# measured: 17.6 min on 2 free cores for the 24,897 points; resumable: a rerun
# only computes missing points) and their linear stability chart
# (`hill e6-theory`), then reproduce the paper's experiments E1-E5 into results/ (report.md last,
# with the E6 agreement counts), then draw the E6 maps. HILL_SKIP_E6=1 runs E1-E5 only.
set -euo pipefail
cd "$(dirname "$0")/.."
out="${1:-results}"
scripts/setup.sh
cargo xtask package --check-stale
cargo build --release --quiet
if [ "${HILL_SKIP_E6:-0}" != "1" ]; then
  .venv/bin/python scripts/e6.py run --master rust --results "$out/e6"
  target/release/hill e6-theory --results "$out/e6" >/dev/null
fi
target/release/hill reproduce --out "$out"
if [ "${HILL_SKIP_E6:-0}" != "1" ]; then
  .venv/bin/python scripts/e6.py maps --results "$out/e6"
fi
