#!/usr/bin/env bash
# The smoke fingerprint (dem/ringshear/provenance.hpp, kResultsVersion): the smoke case's result files
# (sweeps/smoke.toml, its case HR-200-RF) are pinned by their SHA-256 in tests/ringshear/fingerprint.csv
# together with the results version they were made at. The test fails
#   - when the files change but the results version did not: the code changed the numbers, so bump
#     kResultsVersion, regenerate the committed reports and update the fingerprint;
#   - when the results version changed but the fingerprint did not follow (update it);
#   - when reports/quick.md (the README's main job) was made at another results version than this code's,
#     so that a newcomer's run of the main job reproduces the committed report.
# Usage:
#   fingerprint.sh check CASE_DIR SRC     CASE_DIR: a finished smoke case (the study_run_smoke fixture)
#   fingerprint.sh update STUDY SRC       run the smoke case and rewrite tests/ringshear/fingerprint.csv
set -euo pipefail
mode="$1"
files=(timeseries.csv metrics.csv profile.csv)
version_of() { grep '^results_version,' "$1/status.csv" | cut -d, -f2; }

if [ "$mode" = update ]; then
  study="$2"; src="$3"; work=$(mktemp -d)
  trap 'rm -rf "$work"' EXIT
  "$study" run "$src/sweeps/smoke.toml" --out "$work" --quiet > /dev/null 2>&1
  case_dir="$work/smoke/HR-200-RF"
  out="$src/tests/ringshear/fingerprint.csv"
  {
    echo "# The smoke case's result files (sweeps/smoke.toml, case HR-200-RF) and the results version they"
    echo "# were made at; written by: bash tests/ringshear/fingerprint.sh update build/bin/study . (commit $(grep '^commit,' "$case_dir/status.csv" | cut -d, -f2))"
    echo "results_version,$(version_of "$case_dir")"
    for f in "${files[@]}"; do echo "$f,$(sha256sum "$case_dir/$f" | cut -d' ' -f1)"; done
  } > "$out.tmp"
  mv "$out.tmp" "$out"
  echo "wrote $out"; cat "$out"
  exit 0
fi

case_dir="$2"; src="$3"
pinned="$src/tests/ringshear/fingerprint.csv"
fix="bash tests/ringshear/fingerprint.sh update build/bin/study ."
v=$(version_of "$case_dir")
pv=$(grep '^results_version,' "$pinned" | cut -d, -f2)
[ -n "$v" ] || { echo "FAILED: $case_dir/status.csv records no results_version"; exit 1; }
if [ "$v" != "$pv" ]; then
  echo "FAILED: this code is results version $v, tests/ringshear/fingerprint.csv pins version $pv: after"
  echo "regenerating the committed reports, update the fingerprint with: $fix"
  exit 1
fi
for f in "${files[@]}"; do
  got=$(sha256sum "$case_dir/$f" | cut -d' ' -f1)
  want=$(grep "^$f," "$pinned" | cut -d, -f2)
  if [ "$got" != "$want" ]; then
    echo "FAILED: the smoke case's $f changed (sha256 $got, pinned $want at results version $pv)."
    echo "If the code was meant to change the numbers: bump kResultsVersion in dem/ringshear/provenance.hpp,"
    echo "regenerate the committed reports (reports/README.md lists each with its results version) and run"
    echo "  $fix"
    echo "If it was not, the change broke bitwise reproducibility: find out why before going on."
    exit 1
  fi
done
echo "smoke fingerprint: ${files[*]} as pinned at results version $pv"
q=$(grep -o "results versions\? [^;.)]*" "$src/reports/quick.md" | head -1 || true)
if [ "$q" != "results version $v, this code's" ]; then
  echo "FAILED: reports/quick.md (the README's main job) says '${q:-no results version}', this code is"
  echo "results version $v: regenerate it with build/bin/study run sweeps/quick.toml"
  exit 1
fi
echo "reports/quick.md: $q"
