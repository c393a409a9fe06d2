#!/usr/bin/env bash
# Makes reports/benchmarks.md and reports/benchmarks.csv (issue 9 item 3) in one sitting, back to back on
# one machine and the same prepared specimen (sweeps/paper.toml at 52.8 deg/s, HR-200-RF, 12880 balls,
# cached in runs/bench/specimens):
#   1. build/bin/study bench --compare-with 2 --repeats R   (1 and 2 threads alternately, fastest of R)
#   2. build/bin/study bench --threads 1 --repeats R        (the per-stage split on 1 thread)
#   3. bash tests/peers/liggghts/run.sh                     (LIGGGHTS 3.8 on 1 and 2 MPI ranks)
#   4. the preparation of the specimen from scratch on 2 threads, timed (a fresh cache; skip: --no-prep)
#   5. beside one CPU-bound competitor of equal priority (sha256sum /dev/zero, one core): the project on
#      2 threads (adaptive thread count, the default), on 2 threads with --fixed-threads, and on 1 thread
# Run it on an idle machine (the load average before and after goes into the report).
#   bash scripts/benchmarks.sh [--repeats R] [--steps K] [--case CASE.toml] [--out-dir reports] [--no-prep]
# (--case: another case for both codes, e.g. sweeps/smoke.toml to try the script; --steps K: K steps in
# each code, else each code's steps of gamma 0.02)
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$root"
repeats=3 steps_args=() case_args=() out_dir=reports prep=1
while [ $# -gt 0 ]; do
  case "$1" in
    --repeats) repeats="$2"; shift 2 ;;
    --steps) steps_args=(--steps "$2"); shift 2 ;;
    --out-dir) out_dir="$2"; shift 2 ;;
    --case) case_args=("$2"); shift 2 ;;
    --no-prep) prep=0; shift ;;
    *) echo "benchmarks.sh: unknown argument $1" >&2; exit 2 ;;
  esac
done
study=build/bin/study
[ -x "$study" ] || { echo "benchmarks.sh: build first (cmake --preset release && cmake --build --preset release)" >&2; exit 1; }
mkdir -p "$out_dir"

started=$(date -u +%Y-%m-%dT%H:%M:%SZ)
load_before=$(cut -d' ' -f1-3 /proc/loadavg)
cpu=$(lscpu | sed -n 's/^Model name: *//p' | head -1)
cores=$(nproc)
commit=$(git rev-parse --short HEAD)$(git diff --quiet HEAD -- dem study || echo "+dirty")

both=$("$study" bench "${case_args[@]}" --compare-with 2 --repeats "$repeats" "${steps_args[@]}" | tail -1)
one=$("$study" bench "${case_args[@]}" --threads 1 --repeats "$repeats" "${steps_args[@]}" | tail -1)
lig=$(bash tests/peers/liggghts/run.sh "${case_args[@]}" "${steps_args[@]}" | grep '^liggghts_')
lig_version=$(dpkg-query -W -f='${Version}' liggghts 2> /dev/null || echo "?")

# 4. the preparation from scratch on 2 threads (deposit, equilibration, servo, equilibration at sigma_n),
#    in a fresh cache, with one shear step; its wall time and the phases' own summary lines
prep_s="" prep_lines=""
if [ "$prep" = 1 ]; then
  prep_dir=$(mktemp -d)
  t0=$(date +%s.%N)
  "$study" bench "${case_args[@]}" --out "$prep_dir" --threads 2 --steps 1 > "$prep_dir/log.txt" 2>&1
  prep_s=$(awk -v a="$t0" -v b="$(date +%s.%N)" 'BEGIN { printf "%.0f", b - a }')
  prep_lines=$(grep -E '^(cloud|deposit: [0-9.]+ s simulated|top platen on the surface|equilibrated|specimen ready)' "$prep_dir/log.txt" || true)
  rm -rf "$prep_dir"
fi

# 5. a busy machine: one other CPU-bound process at the same priority for the three runs
sha256sum /dev/zero > /dev/null &
competitor=$!
trap 'kill $competitor 2> /dev/null || true' EXIT
busy_adaptive=$("$study" bench "${case_args[@]}" --threads 2 --repeats "$repeats" "${steps_args[@]}" | tail -1)
busy_fixed=$("$study" bench "${case_args[@]}" --threads 2 --fixed-threads --repeats "$repeats" "${steps_args[@]}" | tail -1)
busy_one=$("$study" bench "${case_args[@]}" --threads 1 --repeats "$repeats" "${steps_args[@]}" | tail -1)
kill $competitor 2> /dev/null || true
wait $competitor 2> /dev/null || true
trap - EXIT

finished=$(date -u +%Y-%m-%dT%H:%M:%SZ)
load_after=$(cut -d' ' -f1-3 /proc/loadavg)

field() { echo "$1" | tr ' ' '\n' | sed -n "s/^$2=//p" | head -1; }
lig1=$(echo "$lig" | grep ' ranks=1 ' || true)
lig2=$(echo "$lig" | grep ' ranks=2 ' || true)
stages="neighbours contact_forces walls gather_integrate move_walls servo measurements io other"

# --- CSV: one row per code and parallel width
csv="$out_dir/benchmarks.csv"
{
  echo "code,parallel,width,us_per_particle_step,dt_s,steps,wall_s_per_percent_strain,$(echo $stages | tr ' ' ',')"
  row() {  # $1 code, $2 parallel, $3 width, $4 line
    local l="$4" s out="" k
    for k in $stages; do s=$(field "$l" "$k"); out="$out,${s}"; done
    echo "$1,$2,$3,$(field "$l" us_per_particle_step),$(field "$l" dt),$(field "$l" steps),$(field "$l" wall_s_per_percent_strain)$out"
  }
  row ringshear threads 1 "$one"
  row ringshear threads 2 "$both"
  row ringshear_busy_adaptive threads 2 "$busy_adaptive"
  row ringshear_busy_fixed threads 2 "$busy_fixed"
  row ringshear_busy threads 1 "$busy_one"
  ligrow() {
    [ -n "$2" ] || return 0
    echo "liggghts,mpi_ranks,$1,$(field "$2" liggghts_us_per_particle_step),$(field "$2" dt),$(field "$2" steps),$(field "$2" wall_s_per_percent_strain)$(for k in $stages; do printf ','; done)"
  }
  ligrow 1 "$lig1"
  ligrow 2 "$lig2"
} > "$csv"

# --- Markdown
ratio() { awk -v a="$1" -v b="$2" 'BEGIN { if (a == "" || b == "" || b + 0 == 0) print "–"; else printf "%.2f", a / b }'; }
p1=$(field "$one" us_per_particle_step) p2=$(field "$both" us_per_particle_step)
p1c=$(field "$both" us_1_thread) speedup=$(field "$both" speedup)
l1=$(field "$lig1" liggghts_us_per_particle_step) l2=$(field "$lig2" liggghts_us_per_particle_step)
w1=$(field "$one" wall_s_per_percent_strain) w2=$(field "$both" wall_s_per_percent_strain)
lw1=$(field "$lig1" wall_s_per_percent_strain) lw2=$(field "$lig2" wall_s_per_percent_strain)
# rate_sweep.toml: 4 high-rate cases to its gamma_max and 4 low-rate ones (10x the steps), one at a time
gmax=$(sed -n 's/^"loading.shear_strain_max" *= *//p' sweeps/rate_sweep.toml | head -1)
sweep_h() { awk -v w="$1" -v g="$gmax" 'BEGIN { if (w == "") print "–"; else printf "%.1f", (4 + 40) * 100 * g * w / 3600 }'; }
md="$out_dir/benchmarks.md"
{
  echo "# Benchmarks: the ring-shear phase, this project against LIGGGHTS"
  echo
  echo "Made by \`bash scripts/benchmarks.sh --repeats $repeats\`, $started – $finished (UTC), commit $commit,"
  echo "on $cpu ($cores cores); load average before $load_before, after $load_after. LIGGGHTS $lig_version"
  echo "(Debian package). The same prepared specimen in both codes: $(field "$both" case)"
  echo "($(field "$both" particles) balls, h0 $(field "$both" h0_mm) mm), exported to LIGGGHTS by \`study export-liggghts\`"
  echo "(tests/peers/liggghts/README.md has the deck and the parameter mapping). Each code at its own"
  echo "timestep; the project's runs include its servo, sampling and checkpoints as \`study run\` does them."
  echo
  echo "| code | width | µs / particle-step | Δt [s] | steps | wall s per 1 % of γ | rate_sweep shear phase [h] |"
  echo "|---|---|---|---|---|---|---|"
  echo "| ringshear | 1 thread | $p1 | $(field "$one" dt) | $(field "$one" steps) | $w1 | $(sweep_h "$w1") |"
  echo "| ringshear | 2 threads | $p2 | $(field "$both" dt) | $(field "$both" steps) | $w2 | $(sweep_h "$w2") |"
  echo "| LIGGGHTS | 1 rank | ${l1:-–} | $(field "$lig1" dt) | $(field "$lig1" steps) | ${lw1:-–} | $(sweep_h "$lw1") |"
  echo "| LIGGGHTS | 2 ranks | ${l2:-–} | $(field "$lig2" dt) | $(field "$lig2" steps) | ${lw2:-–} | $(sweep_h "$lw2") |"
  echo
  echo "Ratios: LIGGGHTS / ringshear per particle-step $(ratio "$l1" "$p1") on 1 core, $(ratio "$l2" "$p2") on 2;"
  echo "per unit of strain $(ratio "$lw1" "$w1") on 1 core, $(ratio "$lw2" "$w2") on 2. From 1 to 2: ringshear"
  echo "$speedup× (1 and 2 threads alternately, fastest of $repeats; 1 thread there $p1c µs), LIGGGHTS $(ratio "$l1" "$l2")×."
  echo "rate_sweep: the 8 cases of sweeps/rate_sweep.toml sheared to γ = $gmax one after another at this specimen's"
  echo "h0 (preparation excluded)."
  echo
  if [ -n "$prep_s" ]; then
    echo "Preparation of the specimen from scratch on 2 threads (\`study bench --threads 2 --steps 1\` in a fresh"
    echo "cache: the cloud, deposit, equilibration, servo to σ_n and equilibration at σ_n, as \`study run\` prepares"
    echo "it): **$prep_s s** wall (issue 9's target for the paper specimen: 180 s). Its summary lines:"
    echo
    echo '```'
    echo "$prep_lines"
    echo '```'
    echo
  fi
  echo "Busy machine: the same runs beside one CPU-bound process of equal priority (\`sha256sum /dev/zero\`,"
  echo "one core). The adaptive thread count (dem/thread_governor.hpp) is the default; the target is that"
  echo "2 threads are never slower than 1 thread would be alone ($p1 µs above)."
  echo
  echo "| run | µs / particle-step | steps on 1 thread | vs 1 thread alone |"
  echo "|---|---|---|---|"
  busy_row() {
    echo "| $1 | $(field "$2" us_per_particle_step) | $(field "$2" steps_on_1_thread) of $(field "$2" steps) | $(ratio "$(field "$2" us_per_particle_step)" "$p1") |"
  }
  busy_row "2 threads, adaptive (default)" "$busy_adaptive"
  busy_row "2 threads, --fixed-threads" "$busy_fixed"
  busy_row "1 thread" "$busy_one"
  echo
  echo "Per-stage split of the project's shear phase (µs per particle-step):"
  echo
  echo "| stage | 1 thread | 2 threads |"
  echo "|---|---|---|"
  for k in $stages; do echo "| $k | $(field "$one" "$k") | $(field "$both" "$k") |"; done
  echo
  # the share of the shear phase outside the step itself (issue 9's target: at most 5 %)
  share() {  # $1 a bench line: (servo + measurements + io) / us_per_particle_step in per cent
    awk -v s="$(field "$1" servo)" -v m="$(field "$1" measurements)" -v i="$(field "$1" io)" \
      -v t="$(field "$1" us_per_particle_step)" 'BEGIN { printf "%.1f", 100 * (s + m + i) / t }'
  }
  echo "Servo + measurements + I/O: $(share "$one") % of the shear phase on 1 thread, $(share "$both") % on 2 (issue 9's target: at most 5 %)."
  echo
  echo "Raw lines:"
  echo
  echo '```'
  echo "$both"
  echo "$one"
  echo "$lig"
  echo "$busy_adaptive"
  echo "$busy_fixed"
  echo "$busy_one"
  echo '```'
} > "$md"
echo "wrote $md and $csv"
