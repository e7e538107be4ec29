#!/usr/bin/env bash
# Compare signals.csv and metrics.json of every run in BEFORE with the same run in AFTER, byte for byte.
# Usage: benchmarks/compare_runs.sh BEFORE AFTER   (folders written by run_shipped.sh)
set -u
ok=0; bad=0
for d in "$1"/*/; do
  n=$(basename "$d")
  for f in signals.csv metrics.json; do
    if cmp -s "$d/$f" "$2/$n/$f"; then ok=$((ok+1)); else bad=$((bad+1)); echo "DIFF $n/$f"; fi
  done
done
echo "identical: $ok, different: $bad"
