#!/usr/bin/env bash
# Fixture of the fault tests: the reference run of tests/hardening/faults_sweep.toml (one specimen, two
# short shears, about 35 s on 2 cores) into WORK/ref with the specimen cache WORK/cache.
set -euo pipefail
study="$1"; src="$2"; work="$3"
rm -rf "$work"; mkdir -p "$work"
# Optional 4th argument: prepared specimens to copy into this test's cache first (tests/seed_cache.sh).
. "$(dirname "$0")/../seed_cache.sh"
seed_cache "${4:-}" "$work/cache"
"$study" run "$src/tests/hardening/faults_sweep.toml" --out "$work/ref" --cache "$work/cache" --no-report --quiet \
  --jobs 1 > "$work/ref.log" 2>&1 || { echo "reference run failed:"; tail -5 "$work/ref.log"; exit 1; }
[ "$(grep -c ',complete,' "$work/ref/faults/summary.csv")" -eq 2 ] || { echo "reference: 2 complete cases expected"; exit 1; }
echo "reference run: 2 cases complete"
