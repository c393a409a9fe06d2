#!/usr/bin/env bash
# Kill -9 a running `study run sweeps/smoke.toml` once it has written a shear checkpoint, rerun it, and
# compare its timeseries.csv byte for byte with an uninterrupted run.
set -euo pipefail
study="$1"; src="$2"; work="$3"
rm -rf "$work"; mkdir -p "$work"
cache="$work/specimens"
# Optional 4th argument: prepared specimens to copy into this test's cache first (tests/seed_cache.sh).
. "$(dirname "$0")/../seed_cache.sh"
seed_cache "${4:-}" "$cache"
"$study" run "$src/sweeps/smoke.toml" --out "$work/a" --cache "$cache" --quiet > /dev/null
"$study" run "$src/sweeps/smoke.toml" --out "$work/b" --cache "$cache" --quiet > /dev/null 2>&1 &
pid=$!
ckpt="$work/b/smoke/HR-200-RF/shear.ckpt"
for _ in $(seq 1 600); do
  [ -f "$ckpt" ] && break
  kill -0 "$pid" 2>/dev/null || break
  sleep 0.05
done
[ -f "$ckpt" ] || { echo "no checkpoint appeared before the run ended"; exit 1; }
sleep 0.5
kill -9 "$pid" 2>/dev/null || { echo "run finished before it could be killed"; exit 1; }
wait "$pid" 2>/dev/null || true
grep -q "status,running" "$work/b/smoke/HR-200-RF/status.csv" || { echo "killed case does not say running"; exit 1; }
[ ! -f "$work/b/smoke/HR-200-RF/metrics.csv" ] || { echo "killed case looks complete"; exit 1; }
"$study" run "$src/sweeps/smoke.toml" --out "$work/b" --cache "$cache" --quiet > "$work/resume.log" 2>&1
grep -q "resuming shear" "$work/b/smoke/HR-200-RF/log.txt" || { echo "rerun did not resume"; exit 1; }
cmp "$work/a/smoke/HR-200-RF/timeseries.csv" "$work/b/smoke/HR-200-RF/timeseries.csv"
echo "kill-and-resume: timeseries.csv identical ($(wc -l < "$work/a/smoke/HR-200-RF/timeseries.csv") lines)"
