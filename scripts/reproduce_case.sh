#!/bin/bash
# Reruns committed cases from scratch with this checkout's build and compares their results byte for byte.
#
#   bash scripts/reproduce_case.sh reports/rate_sweep/data/HR-200 [CASE_DIR ...]
#
# CASE_DIR is a case folder of a report's data (its config.toml is the resolved configuration the case ran
# with). Each case is run by `build/bin/study run CASE_DIR/config.toml` into a fresh temporary output root
# with a fresh specimen cache (so the deposit and the preparation are redone too), then its timeseries.csv,
# metrics.csv and profile.csv are compared with the committed ones; one line per case:
#   CASE_DIR (commit C): timeseries=same metrics=same profile=same prep_wall_s=.. shear_wall_s=..
# Exit status 1 if any file differs or a run fails. Options: --threads N (default 2). Run it on an
# otherwise idle machine: it is one CPU-bound job per case, one after another.
set -u
threads=2
cases=()
while [ $# -gt 0 ]; do
  case "$1" in
    --threads) threads="$2"; shift 2 ;;
    -h|--help) sed -n '2,12p' "$0"; exit 0 ;;
    *) cases+=("$1"); shift ;;
  esac
done
if [ ${#cases[@]} -eq 0 ]; then
  echo "usage: bash scripts/reproduce_case.sh CASE_DIR [CASE_DIR ...] [--threads N]" >&2
  exit 2
fi
root=$(cd "$(dirname "$0")/.." && pwd)
study="$root/build/bin/study"
[ -x "$study" ] || { echo "error: $study not built (cmake --preset release && cmake --build --preset release)" >&2; exit 2; }
status=0
for r in "${cases[@]}"; do
  r=${r%/}
  if [ ! -f "$r/config.toml" ]; then
    echo "$r: no config.toml there (give a case folder of a report's data, e.g. reports/rate_sweep/data/HR-200)" >&2
    status=1
    continue
  fi
  out=$(mktemp -d)
  if ! "$study" run "$r/config.toml" --out "$out" --threads "$threads" --quiet > "$out.log" 2>&1; then
    echo "$r: the run failed (log: $out.log)"
    status=1
    continue
  fi
  d=$(ls -d "$out"/*/*/ | head -1)
  res=""
  for f in timeseries metrics profile; do
    if cmp -s "$d/$f.csv" "$r/$f.csv"; then res="$res $f=same"; else res="$res $f=DIFF"; status=1; fi
  done
  commit=$(grep '^commit,' "$r/status.csv" 2>/dev/null | cut -d, -f2)
  prep=$(grep '^prep_wall_s,' "$d/status.csv" | cut -d, -f2)
  shear=$(grep '^shear_wall_s,' "$d/status.csv" | cut -d, -f2)
  echo "$r (commit ${commit:-?}):$res prep_wall_s=$prep shear_wall_s=$shear"
  rm -rf "$out" "$out.log"
done
exit $status
