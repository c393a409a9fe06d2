#!/usr/bin/env bash
# Faults fail cleanly and results cannot be silently corrupted (issue 14, items 3, 4 and 6), on the
# reference run made by reference.sh (WORK/ref, cache WORK/cache):
#   1. edited metrics.csv, emptied timeseries.csv, a garbage shear.ckpt and stale *.tmp.<pid> files: the
#      rerun warns about each, recomputes both cases and ends with the reference's timeseries, bit for bit;
#   2. a second process on the same study folder exits at once (code 3) naming the holder's pid;
#   3. a cached specimen with flipped bytes is moved aside with a warning and prepared again: same results;
#   4. a specimen cache that cannot be written is reported once, nothing is prepared, every case fails;
#   5. a calibration whose evaluations all fail exits non-zero with a warning and reports no best point.
set -uo pipefail
study="$1"; calibrate="$2"; src="$3"; work="$4"
sweep="$src/tests/hardening/faults_sweep.toml"
ref="$work/ref/faults"
fail() { echo "FAILED: $*"; exit 1; }
[ -f "$ref/summary.csv" ] || fail "no reference run (the fixture hardening_reference_run)"
t="$work/faults"; rm -rf "$t"; mkdir -p "$t"

# 1. corrupt results, a garbage checkpoint, stale temporaries; 2. a second process meanwhile
cp -a "$work/ref" "$t/c"
c="$t/c/faults"
sed -i '2s/^\([0-9]\)/9\1/' "$c/ckpt/metrics.csv"              # an edited value
: > "$c/nockpt/timeseries.csv"                                 # emptied
printf 'RSHRCKPT\001\000\000\000garbage' > "$c/ckpt/shear.ckpt"  # a damaged checkpoint
dead=4194301; while kill -0 $dead 2>/dev/null; do dead=$((dead - 1)); done
echo junk > "$c/summary.csv.tmp.$dead"; echo junk > "$c/ckpt/status.csv.tmp.$dead"
"$study" run "$sweep" --out "$t/c" --cache "$work/cache" --no-report --jobs 1 > "$t/c.log" 2>&1 &
pid=$!
for _ in $(seq 1 200); do grep -q "pid $pid " "$c/.lock" 2>/dev/null && break; sleep 0.05; done
"$study" run "$sweep" --out "$t/c" --cache "$work/cache" --no-report > "$t/second.log" 2>&1; rc=$?
wait $pid; rc1=$?
[ $rc -eq 3 ] || fail "second process on the folder: exit $rc, expected 3: $(cat "$t/second.log")"
grep -q "is in use by another process (pid $pid on host" "$t/second.log" || fail "holder not named: $(cat "$t/second.log")"
echo "2. second process: exit 3, '$(head -c 120 "$t/second.log")...'"
[ $rc1 -eq 0 ] || fail "rerun of the corrupted study: exit $rc1: $(tail -5 "$t/c.log")"
grep -q "warning: case ckpt: metrics.csv does not match its checksum" "$t/c.log" || fail "edited metrics.csv not detected"
grep -q "warning: case nockpt: timeseries.csv does not match its checksum" "$t/c.log" || fail "emptied timeseries.csv not detected"
grep -q "warning: shear checkpoint .*shear.ckpt does not load" "$t/c.log" || fail "garbage shear.ckpt not reported"
[ -f "$c/ckpt/shear.ckpt.corrupt" ] || fail "garbage shear.ckpt not moved aside"
grep -q "preparation:" "$c/ckpt/status.csv" && fail "the checkpoint problem is reported as a preparation failure"
[ "$(grep -c 'left by an interrupted write' "$t/c.log")" -eq 2 ] || fail "stale temporaries not removed: $(ls "$c" "$c/ckpt")"
[ ! -e "$c/summary.csv.tmp.$dead" ] && [ ! -e "$c/ckpt/status.csv.tmp.$dead" ] || fail "stale temporaries left"
for k in ckpt nockpt; do cmp "$ref/$k/timeseries.csv" "$c/$k/timeseries.csv" || fail "$k: recomputed timeseries differs"; done
cmp "$ref/ckpt/metrics.csv" "$c/ckpt/metrics.csv" || fail "recomputed metrics differ"
echo "1. edited metrics, emptied timeseries, garbage checkpoint, 2 stale temporaries: warned, recomputed, identical"

# 3. a damaged cached specimen
cp -a "$work/cache" "$t/cache2"
spec=$(ls "$t"/cache2/*.specimen.ckpt)
printf '\x55\x55\x55\x55' | dd of="$spec" bs=1 seek=5000 conv=notrunc status=none
"$study" run "$sweep" --out "$t/d" --cache "$t/cache2" --no-report --jobs 1 > "$t/d.log" 2>&1 || fail "run with a damaged specimen: $(tail -5 "$t/d.log")"
grep -q "warning: cached specimen .* does not load (checkpoint .*checksum mismatch" "$t/d.log" || fail "damaged specimen not reported: $(grep -i specimen "$t/d.log" | head -3)"
[ -f "$spec.corrupt" ] || fail "damaged specimen not moved aside"
for k in ckpt nockpt; do cmp "$ref/$k/timeseries.csv" "$t/d/faults/$k/timeseries.csv" || fail "$k: differs after re-preparation"; done
echo "3. damaged specimen: moved aside, prepared again, identical results"

# 4. a specimen cache that cannot be written (a path below a file)
"$study" run "$sweep" --out "$t/e" --cache /dev/null/cache --no-report --jobs 1 > "$t/e.log" 2>&1; rc=$?
[ $rc -eq 1 ] || fail "unwritable cache: exit $rc"
[ "$(grep -c '^error: the specimen cache cannot be written' "$t/e.log")" -eq 1 ] || fail "the cache problem is not reported exactly once: $(cat "$t/e.log")"
grep -q "deposit:\|cloud:" "$t/e.log" && fail "something was prepared for an unwritable cache"
[ "$(grep -c ',failed,' "$t/e/faults/summary.csv")" -eq 2 ] || fail "both cases should be failed: $(cat "$t/e/faults/summary.csv")"
echo "4. unwritable cache: reported once, nothing prepared, 2 cases failed, exit 1"

# 5. a calibration whose every evaluation fails (the overlap guard stops every case at once)
printf 'normal_stress_kPa,shear_rate_deg_per_s,specimen,metric,value,sigma,source\n200,52.8,RF,peak_q_kPa,100,5,test\n' > "$t/targets.csv"
"$calibrate" --target "$t/targets.csv" --base "$src/sweeps/smoke.toml" --set numerics.max_overlap_ratio=0.001 \
  --set loading.shear_strain_max=0.02 --set output.residual_strain_window=0.01 --set output.profile_strains=[0.01] --free contact.ball_ball.mu=0.3:0.9 \
  --algorithm bobyqa --max-evals 2 --sensitivity none --out "$t/cal" --cache "$work/cache" --report-dir "$t/rep" --jobs 1 \
  > "$t/cal.log" 2>&1; rc=$?
[ $rc -ne 0 ] || fail "a calibration with no successful evaluation exited 0: $(tail -5 "$t/cal.log")"
grep -q "warning: every evaluation failed" "$t/cal.log" || fail "no warning: $(tail -5 "$t/cal.log")"
grep -q "^best" "$t/cal.log" && fail "a best point was reported: $(grep '^best' "$t/cal.log")"
echo "5. calibration with every evaluation failed: exit $rc, '$(grep -m1 'warning: every' "$t/cal.log" | head -c 100)...'"
echo "passed"
