#!/usr/bin/env bash
# reports/calibration-algorithms.md: the calibration algorithms side by side on the same targets (issue #12
# item 3), at the smoke scale of the CI recovery test (sweeps/calibrate_algorithms_smoke.toml says what is
# shared): the Gaussian-process surrogate (batch 2, at most 24 evaluations, as the CI test), and NLopt's
# BOBYQA, Nelder-Mead and COBYLA (at most 40 evaluations each), every one from the same start on the same
# packings, with local sensitivity (replicates and central differences) for its standard errors. At the
# paper's scale one NLopt search would take ~10 hours on 2 cores (40 evaluations x 6 cases of the 120 degree
# sector), so the comparison is made where all of them are affordable.
#   bash scripts/calibration_algorithms.sh [--out DIR] [--jobs N]
# Measured 2026-12-24: 33 minutes with --jobs 1 beside a study on the other core (surrogate 750 s, BOBYQA
# 307 s, Nelder-Mead 574 s, COBYLA 328 s). Resumable: rerun it (every calibration is cached by its cases).
set -euo pipefail
out=runs/algorithms
jobs=()
while [ $# -gt 0 ]; do
  case "$1" in
    --out) out="$2"; shift 2;;
    --jobs) jobs=(--jobs "$2"); shift 2;;
    *) echo "usage: bash scripts/calibration_algorithms.sh [--out DIR] [--jobs N]" >&2; exit 2;;
  esac
done
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
study=build/bin/study; calibrate=build/bin/calibrate
[ -x "$study" ] && [ -x "$calibrate" ] || { echo "error: build first (cmake --preset release && cmake --build --preset release)" >&2; exit 1; }
mkdir -p "$out"
cache="$out/specimens"
echo "targets: packings A (case.seed 7, 8, 9)"
"$study" run tests/calibration/recovery_targets_seeds.toml --out "$out" --cache "$cache" --no-report --quiet "${jobs[@]}"
"$calibrate" targets --study "$out/recovery_targets_seeds" --sigma-from "$out/recovery_targets_seeds" \
  --out "$out/targets.csv" --metrics peak_q_kPa,residual_q_kPa,final_vol_strain
dirs=()
for alg in surrogate bobyqa neldermead cobyla; do
  extra=(--max-evals 40)
  [ "$alg" = surrogate ] && extra=(--max-evals 24 --batch 2)
  echo "calibration: $alg"
  t0=$(date +%s)
  "$calibrate" --config sweeps/calibrate_algorithms_smoke.toml --target "$out/targets.csv" --algorithm "$alg" \
    "${extra[@]}" --out "$out/$alg" --cache "$cache" --report-dir "$out/reports-$alg" --quiet "${jobs[@]}" \
    | grep -E '^best|simulations' || true
  echo "  $(( $(date +%s) - t0 )) s"
  dirs+=("$out/$alg")
done
# the data beside the report (without the specimen cache), then the report from it alone
data=reports/calibration-algorithms/data
rm -rf "$data"; mkdir -p "$data"
for d in "${dirs[@]}"; do cp -r "$d" "$data/"; done
cp "$out/targets.csv" "$data/"
"$calibrate" compare "$data"/surrogate "$data"/bobyqa "$data"/neldermead "$data"/cobyla \
  --out reports/calibration-algorithms.md
