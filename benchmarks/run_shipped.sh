#!/usr/bin/env bash
# Run every shipped scenario with the given lpmsm into OUT/<name> (for bit-identity checks of a refactor).
# Usage: benchmarks/run_shipped.sh LPMSM OUT [SCENARIO_DIR]   (default scenarios/ of this checkout)
set -u
lpmsm=$1; out=$2; dir=${3:-$(dirname "$0")/../scenarios}
mkdir -p "$out"
for f in "$dir"/*.yaml; do
  n=$(basename "$f" .yaml)
  "$lpmsm" run "$f" --out "$out/$n" --quiet > "$out/$n.log" 2>&1 || echo "FAIL $n"
done
