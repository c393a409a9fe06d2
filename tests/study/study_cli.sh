#!/usr/bin/env bash
# The study driver at smoke scale (tests/study/smoke_sweep.toml: 2 cases + 1 made to fail):
#   1. a typo in an axis key fails before anything runs, naming the key and the closest valid one
#   2. a serial run records the failing case, finishes the others, exits non-zero
#   3. a rerun reports every finished case cached and runs nothing
#   4. a study killed mid-way (kill -9) and rerun gives the same summary.csv (wall_s, threads excepted)
#   5. mpirun -np 3 gives the same summary.csv metric columns, bit for bit (when MPI is built in)
set -uo pipefail
study="$1"; src="$2"; work="$3"
sweep="$src/tests/study/smoke_sweep.toml"
rm -rf "$work"; mkdir -p "$work"
cache="$work/specimens"
# Optional 4th argument: prepared specimens to copy into this test's cache first (tests/seed_cache.sh).
. "$(dirname "$0")/../seed_cache.sh"
seed_cache "${4:-}" "$cache"
fail() { echo "FAILED: $*"; exit 1; }
# drop the last two columns, wall_s and threads (they measure the machine, not the results)
strip() { sed -E 's/,[^,]*,[^,]*$//' "$1"; }

# 1. typo in an axis key
sed 's/"loading.shear_rate_deg_per_s" = \[52.8, 105.6\]/"loading.shear_rate_deg_per_sec" = [52.8, 105.6]/' "$sweep" > "$work/typo.toml"
sed -i "s#base = \"../../sweeps/smoke.toml\"#base = \"$src/sweeps/smoke.toml\"#" "$work/typo.toml"
out=$("$study" run "$work/typo.toml" --out "$work/typo" 2>&1); rc=$?
[ $rc -ne 0 ] || fail "typo accepted"
echo "$out" | grep -q "loading.shear_rate_deg_per_sec" || fail "typo key not named: $out"
echo "$out" | grep -q "did you mean 'loading.shear_rate_deg_per_s'" || fail "no suggestion: $out"
echo "$out" | grep -q "typo.toml:[0-9]" || fail "no file:line: $out"
[ ! -d "$work/typo/smoke_sweep" ] || fail "typo run created outputs"
echo "1. typo rejected: $(echo "$out" | head -1)"

# 2. serial run with a failing case
"$study" run "$sweep" --out "$work/a" --cache "$cache" --no-report --quiet > "$work/a.log" 2>&1; rc=$?
[ $rc -ne 0 ] || fail "a study with a failing case exited 0"
sa="$work/a/smoke_sweep/summary.csv"
[ "$(grep -c ',complete,' "$sa")" -eq 2 ] || fail "expected 2 complete cases: $(cat "$sa")"
grep -q '^fails-overlap-guard,failed,.*overlap' "$sa" || fail "failing case not recorded: $(cat "$sa")"
echo "2. serial: 2 complete, 1 failed (recorded with its reason)"

# 3. rerun: everything finished is cached
start=$(date +%s)
"$study" run "$sweep" --out "$work/a" --cache "$cache" --no-report > "$work/a2.log" 2>&1
grep -c ": cached" "$work/a2.log" | grep -q "^2$" || fail "rerun did not report 2 cached cases: $(cat "$work/a2.log")"
echo "3. rerun: 2 cached in $(( $(date +%s) - start )) s (the failed case is retried)"

# 4. kill -9 mid-way, rerun
"$study" run "$sweep" --out "$work/b" --cache "$cache" --no-report --quiet --jobs 1 > "$work/b.log" 2>&1 &
pid=$!
for _ in $(seq 1 1200); do
  grep -q ',complete,' "$work/b/smoke_sweep/summary.csv" 2>/dev/null && break
  sleep 0.05
done
# at once: the second case is about 1 s of shear on a fast machine (a 1-s wait let the study finish)
kill -9 $pid 2>/dev/null || fail "study finished before it could be killed"
wait $pid 2>/dev/null
"$study" run "$sweep" --out "$work/b" --cache "$cache" --no-report --quiet > "$work/b2.log" 2>&1
diff <(strip "$sa") <(strip "$work/b/smoke_sweep/summary.csv") || fail "killed+rerun summary differs"
echo "4. kill -9 + rerun: summary.csv identical (wall_s, threads excepted)"

# 5. MPI
if "$study" --help >/dev/null 2>&1 && command -v mpirun >/dev/null && ldd "$study" | grep -q libmpi; then
  OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_btl=self,vader OMPI_MCA_plm_rsh_agent=false \
    mpirun --oversubscribe -np 3 "$study" run "$sweep" --out "$work/m" --cache "$cache" --no-report --quiet \
    > "$work/m.log" 2>&1
  diff <(strip "$sa") <(strip "$work/m/smoke_sweep/summary.csv") || fail "MPI summary differs: $(tail -5 "$work/m.log")"
  grep -q "MPI: 2 worker rank" "$work/m.log" || fail "MPI run did not use 3 ranks: $(head -5 "$work/m.log")"
  echo "5. mpirun -np 3: summary.csv identical to the serial run (wall_s, threads excepted)"
else
  echo "5. skipped: study built without MPI"
fi
echo "passed"
