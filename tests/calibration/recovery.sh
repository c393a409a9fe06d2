#!/usr/bin/env bash
# Synthetic recovery at smoke scale (issue #5), the whole calibrate pipeline on real simulations:
#   1. targets made by the project at known friction (mu = 0.5, mu_r = 0.25; tests/calibration/
#      recovery_base.toml): peak q, residual q and final volumetric strain of an SP and an RF case;
#   2. a malformed targets file fails with its line number before anything runs;
#   3. calibration from a distant start (mu = 0.3, mu_r = 0.05), killed with kill -9 after a few
#      evaluations and rerun: the rerun recomputes none of the finished evaluations;
#   4. the recovered mu and mu_r lie within the tolerances below of the truth;
#   5. the same calibration with local sensitivity reuses every optimiser evaluation and adds the noise,
#      central differences and covariance at the optimum, and writes the report with every section;
#   6. Morris screening (2 trajectories) through the same runner;
#   7. MPI: the first evaluations over 3 ranks give the same J;
#   8. across packings: targets from packings A, the surrogate fit on packings B (step 8 below).
# packing = specimen (each parameter set shears the same prepared specimens) keeps an evaluation to one
# 5 s shear per case; with the same packing as the targets the objective is exactly 0 at the truth.
#
# PART (5th argument): "same-packing" runs steps 1-7, "across-packings" step 8, "all" (the default, what
# ctest runs) both, in that order, sharing WORK and its specimen cache.
set -uo pipefail
study="$1"; calibrate="$2"; src="$3"; work="$4"; part="${5:-all}"
case "$part" in all|same-packing|across-packings) ;; *) echo "unknown part '$part' (all, same-packing, across-packings)"; exit 2;; esac
rm -rf "$work"; mkdir -p "$work"
cache="$work/specimens"
fail() { echo "FAILED: $*"; exit 1; }
# tolerances on the recovered parameters; see tests/calibration/README.md for how they were chosen
tol_mu=0.05; tol_mur=0.05

common=(--base "$src/tests/calibration/recovery_base.toml"
        --free contact.ball_ball.mu=0.2:1.0:0.3 --free contact.ball_ball.mu_r=0:0.7:0.05
        --packing specimen --report-dir "$work/reports" --cache "$cache" --quiet)
# steps 1-7 exercise the NLopt path (BOBYQA: one evaluation at a time, so a kill lands between two);
# step 8 the surrogate, the default
nlopt=(--algorithm bobyqa)

if [ "$part" != across-packings ]; then
# 1. targets at the truth
"$study" run "$src/tests/calibration/recovery_targets.toml" --out "$work" --cache "$cache" --no-report --quiet \
  > "$work/targets.log" 2>&1 || fail "target study: $(tail -5 "$work/targets.log")"
"$calibrate" targets --study "$work/recovery_targets" --out "$work/targets.csv" \
  --metrics peak_q_kPa,residual_q_kPa,final_vol_strain > /dev/null || fail "calibrate targets"
[ "$(grep -c ',HR\|^200' "$work/targets.csv")" -eq 6 ] || fail "expected 6 target rows: $(cat "$work/targets.csv")"
echo "1. targets: $(grep -c '^200' "$work/targets.csv") rows"

args=(--target "$work/targets.csv" --out "$work/cal" --max-evals 30 "${common[@]}" "${nlopt[@]}")

# 2. malformed targets: line number and reason, nothing run
{ head -5 "$work/targets.csv"; echo "200.0,52.8,RF,peak_q_kPa,abc,2,x"; } > "$work/bad.csv"
out=$("$calibrate" --target "$work/bad.csv" --out "$work/bad" "${common[@]}" 2>&1); rc=$?
[ $rc -ne 0 ] || fail "malformed targets accepted"
echo "$out" | grep -q "bad.csv:6: value: 'abc' is not a finite number" || fail "no line/reason: $out"
[ ! -d "$work/bad" ] || fail "a malformed targets file created outputs"
echo "2. malformed targets rejected: $out"

# 3. kill -9 after 4 evaluations, rerun
"$calibrate" "${args[@]}" --sensitivity none > "$work/run1.log" 2>&1 &
pid=$!
for _ in $(seq 1 600); do
  [ -f "$work/cal/evaluations.csv" ] && [ "$(wc -l < "$work/cal/evaluations.csv")" -ge 5 ] && break
  kill -0 $pid 2>/dev/null || break
  sleep 0.2
done
kill -9 $pid 2>/dev/null; wait $pid 2>/dev/null
killed=$(( $(wc -l < "$work/cal/evaluations.csv") - 1 ))
[ "$killed" -ge 4 ] || fail "expected >= 4 evaluations before the kill, got $killed"
cp "$work/cal/evaluations.csv" "$work/killed.csv"
"$calibrate" "${args[@]}" --sensitivity none > "$work/run2.log" 2>&1 || fail "rerun: $(tail -5 "$work/run2.log")"
# the evaluations finished before the kill: same parameters and J, and no simulation run for them
for k in $(seq 2 $(( killed + 1 ))); do
  a=$(sed -n "${k}p" "$work/killed.csv" | cut -d, -f1-6); b=$(sed -n "${k}p" "$work/cal/evaluations.csv" | cut -d, -f1-6)
  [ "$a" = "$b" ] || fail "evaluation $((k - 1)) differs after the rerun: '$a' vs '$b'"
  sims=$(sed -n "${k}p" "$work/cal/evaluations.csv" | cut -d, -f8)
  [ "$sims" = "0" ] || fail "evaluation $((k - 1)) was recomputed ($sims simulations)"
done
echo "3. killed after $killed evaluations; the rerun recomputed none of them"

# 4. recovered parameters
best=$(grep '^contact.ball_ball.mu,' "$work/cal/parameters.csv" | cut -d, -f3)
bestr=$(grep '^contact.ball_ball.mu_r,' "$work/cal/parameters.csv" | cut -d, -f3)
evals=$(( $(wc -l < "$work/cal/evaluations.csv") - 1 ))
J=$(grep '^J_best,' "$work/cal/result.csv" | cut -d, -f2)
echo "4. recovered mu = $best (true 0.5), mu_r = $bestr (true 0.25), J = $J after $evals evaluations"
awk -v a="$best" -v t="$tol_mu" 'BEGIN { exit !(a - 0.5 <= t && 0.5 - a <= t) }' || fail "mu = $best not within $tol_mu of 0.5"
awk -v a="$bestr" -v t="$tol_mur" 'BEGIN { exit !(a - 0.25 <= t && 0.25 - a <= t) }' || fail "mu_r = $bestr not within $tol_mur of 0.25"

# 5. local sensitivity on top: optimiser evaluations all cached; and the check (--check-set): the best
#    point simulated again with a setting that does not change the physics (checkpoints every 0.002 of
#    gamma instead of 0.005), so its cases run anew (another config) and must give J_check = J_best bit for bit
"$calibrate" "${args[@]}" --sensitivity local --replicates 2 --check-set output.checkpoint_strain=0.002 \
  > "$work/run3.log" 2>&1 || fail "sensitivity: $(tail -5 "$work/run3.log")"
jb=$(grep '^J_best,' "$work/cal/result.csv" | cut -d, -f2); jc=$(grep '^J_check,' "$work/cal/result.csv" | cut -d, -f2)
check_sims=$(awk -F, '$2 == "check" { print $8 }' "$work/cal/evaluations.csv")
[ -n "$jc" ] && [ "$jc" = "$jb" ] || fail "the check gave J = '$jc', the best point J = $jb (expected the same bits)"
[ "${check_sims:-0}" -gt 0 ] || fail "the check ran no simulation ('$check_sims'): it was not simulated anew"
grep -q '^check,output.checkpoint_strain=0.002' "$work/cal/calibration.csv" || fail "calibration.csv lacks the check setting"
grep -q "\*\*Check:\*\* the best point simulated once more with \`output.checkpoint_strain=0.002\`" \
  "$work/reports/calibration-targets.md" || fail "the report lacks the check"
echo "5. check: J = $jc at the best point again with output.checkpoint_strain=0.002 ($check_sims simulations), J_best = $jb"
# the evaluations of the optimisation before are all found in the cache (a restart from a better
# central-difference point may add new ones after them)
ran=$(awk -F, -v n="$evals" 'NR > 1 && NR <= n + 1 { s += $8 } END { print s + 0 }' "$work/cal/evaluations.csv")
[ "$ran" = "0" ] || fail "the sensitivity run recomputed $ran simulations of the first $evals evaluations"
best=$(grep '^contact.ball_ball.mu,' "$work/cal/parameters.csv" | cut -d, -f3)
bestr=$(grep '^contact.ball_ball.mu_r,' "$work/cal/parameters.csv" | cut -d, -f3)
echo "   after the sensitivity run ($(grep '^restarts,' "$work/cal/result.csv" | cut -d, -f2) restart(s)): mu = $best, mu_r = $bestr, J = $(grep '^J_best,' "$work/cal/result.csv" | cut -d, -f2)"
awk -v a="$best" -v t="$tol_mu" 'BEGIN { exit !(a - 0.5 <= t && 0.5 - a <= t) }' || fail "mu = $best not within $tol_mu of 0.5"
awk -v a="$bestr" -v t="$tol_mur" 'BEGIN { exit !(a - 0.25 <= t && 0.25 - a <= t) }' || fail "mu_r = $bestr not within $tol_mur of 0.25"
se=$(grep '^contact.ball_ball.mu,' "$work/cal/parameters.csv" | cut -d, -f4)
[ -n "$se" ] || fail "no standard error for mu"
report="$work/reports/calibration-targets.md"
for h in "Objective" "Parameters" "Fit" "Sensitivity" "Correlation" "Morris" "Warnings" "Provenance"; do
  grep -qi "^#.*$h" "$report" || fail "report lacks a '$h' section"
done
echo "5. sensitivity: mu +- $se; report $report has every section"

# 6. Morris screening on request (2 trajectories of 3 points)
"$calibrate" "${args[@]}" --sensitivity morris --replicates 2 --morris-trajectories 2 > "$work/run4.log" 2>&1 \
  || fail "morris: $(tail -5 "$work/run4.log")"
rows=$(grep -c '^J,' "$work/cal/morris.csv")
[ "$rows" = "2" ] || fail "morris.csv lacks the J rows: $(cat "$work/cal/morris.csv")"
ms=$(grep '^J,mu,' "$work/cal/morris.csv" | cut -d, -f4)
awk -v m="$ms" 'BEGIN { exit !(m > 0) }' || fail "mu* of J for mu is not positive: $ms"
grep -q "^#.*Morris" "$work/reports/calibration-targets.md" || fail "report lacks the Morris section"
echo "6. Morris: mu*(J, mu) = $ms over $(awk -F, '$2 == "morris"' "$work/cal/evaluations.csv" | wc -l) points"

# 7. MPI: the first evaluations over 3 ranks (2 workers) give the same J bit for bit
if command -v mpirun >/dev/null && ldd "$calibrate" | grep -q libmpi; then
  OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_btl=self,vader OMPI_MCA_plm_rsh_agent=false \
    mpirun --oversubscribe -np 3 "$calibrate" --target "$work/targets.csv" --out "$work/mpi" "${common[@]}" "${nlopt[@]}" \
    --max-evals 2 --sensitivity none --threads 1 > "$work/mpi.log" 2>&1 || fail "MPI calibration: $(tail -5 "$work/mpi.log")"
  diff <(head -4 "$work/cal/evaluations.csv" | cut -d, -f1-6) <(head -4 "$work/mpi/evaluations.csv" | cut -d, -f1-6) \
    || fail "MPI evaluations differ"
  echo "7. mpirun -np 3: the first 3 evaluations identical to the threaded run"
else
  echo "7. skipped: calibrate built without MPI"
fi
fi  # same-packing

if [ "$part" != same-packing ]; then
# 8. across packings (issue #12 item 5): targets from packings A (case.seed 7, 8, 9: the mean, sigma the
#    measured seed-to-seed sd), fit on packings B (every evaluation the mean of case.seed 99 and 100; the
#    noise replicates 101..104), from the distant start, with the surrogate: J is not 0 at the truth, and
#    the test passes when the truth lies within 2 reported standard errors and each standard error is
#    below 15 % of its range. Measured when written: mu 0.484 +- 0.076, mu_r 0.221 +- 0.049 (truth 0.5,
#    0.25), 76 simulations (tests/calibration/README.md).
"$study" run "$src/tests/calibration/recovery_targets_seeds.toml" --out "$work" --cache "$cache" --no-report \
  --quiet > "$work/targets_seeds.log" 2>&1 || fail "target study on seeds 7-9: $(tail -5 "$work/targets_seeds.log")"
"$calibrate" targets --study "$work/recovery_targets_seeds" --sigma-from "$work/recovery_targets_seeds" \
  --out "$work/targets_seeds.csv" --metrics peak_q_kPa,residual_q_kPa,final_vol_strain > /dev/null \
  || fail "calibrate targets --sigma-from"
"$calibrate" --target "$work/targets_seeds.csv" --out "$work/calB" "${common[@]}" --set case.seed=99 --packings 2 \
  --algorithm surrogate --batch 2 --max-evals 24 --sensitivity local --replicates 3 > "$work/calB.log" 2>&1 \
  || fail "calibration on packings B: $(tail -5 "$work/calB.log")"
row() { grep "^contact.ball_ball.$1," "$work/calB/parameters.csv"; }
for spec in "mu 0.5 0.8" "mu_r 0.25 0.7"; do
  set -- $spec
  v=$(row "$1" | cut -d, -f3); se=$(row "$1" | cut -d, -f4)
  echo "8. packings B: $1 = $v +- $se (truth $2, range $3)"
  awk -v v="$v" -v s="$se" -v t="$2" 'BEGIN { exit !(s > 0 && (v - t) <= 2 * s && (t - v) <= 2 * s) }' \
    || fail "$1 = $v +- $se: the truth $2 is not within 2 standard errors"
  awk -v s="$se" -v r="$3" 'BEGIN { exit !(s < 0.15 * r) }' || fail "$1: standard error $se above 15 % of the range $r"
done
echo "   $(grep -c . "$work/calB/evaluations.csv") evaluation rows, $(grep '^simulations,' "$work/calB/result.csv" | cut -d, -f2) simulations"
# 9. the space mapping end to end (--check-correct), on the same calibration (every search case cached) with a
#    check that changes no physics: the bias it measures must be exactly 0 for every target, the shifted
#    targets the targets, and the mapped optimum is simulated under the check settings
"$calibrate" --target "$work/targets_seeds.csv" --out "$work/calB" "${common[@]}" --set case.seed=99 --packings 2 \
  --algorithm surrogate --batch 2 --max-evals 24 --sensitivity local --replicates 3 \
  --check-set output.checkpoint_strain=0.002 --check-correct > "$work/calB2.log" 2>&1 \
  || fail "space mapping: $(tail -5 "$work/calB2.log")"
head -1 "$work/calB/fit.csv" | grep -q ',bias,bias_sd,mapped_target,mapped_sigma,simulated_mapped' || fail "fit.csv lacks the mapping columns"
nonzero=$(awk -F, 'NR == 1 { for (k = 1; k <= NF; ++k) if ($k == "bias") c = k } NR > 1 && $c != "0" { n++ } END { print n + 0 }' "$work/calB/fit.csv")
[ "$nonzero" = "0" ] || fail "a check without physics changes measured a bias on $nonzero targets: $(cat "$work/calB/fit.csv")"
jm=$(grep '^J_mapped,' "$work/calB/result.csv" | cut -d, -f2)
awk -v j="$jm" 'BEGIN { exit !(j + 0 == j && j >= 0) }' || fail "no J at the mapped optimum: '$jm'"
[ "$(awk -F, '$2 == "mapped"' "$work/calB/evaluations.csv" | wc -l)" = "1" ] || fail "expected one mapped evaluation"
grep -q "^key,name,value,std_error,truth,lo,hi,start,search_value" "$work/calB/parameters.csv" || fail "parameters.csv lacks search_value"
grep -q "\*\*Space mapping\*\*" "$work/reports/calibration-targets_seeds.md" || fail "the report lacks the space mapping"
echo "9. space mapping with a no-op check: bias 0 on every target, J at the mapped optimum $jm; $(sed -n 2,3p "$work/calB/parameters.csv" | cut -d, -f2,3,9 | tr '\n' ' ')"
fi  # across-packings
echo "passed"
