#!/usr/bin/env bash
# The LIGGGHTS peer of `study bench` (README.md in this directory): exports the project's prepared
# specimen and cell (`study export-liggghts`), then on each rank count servos the top platen to sigma_n
# with the bottom at rest and times K steps of shear in LIGGGHTS 3.8 (in.ringshear). Prints per rank count
#   liggghts_us_per_particle_step=... ranks=... dt=... steps=... particles=... wall_s_per_percent_strain=...
# and writes OUT/ranks<N>/series.csv (gamma, sigma_n, h, tau from the bottom and the top torque) for a
# comparison of tau(gamma) with the project's timeseries.csv.
#
#   bash tests/peers/liggghts/run.sh [CASE.toml] [--set key=value]... [--steps K] [--servo-steps S]
#        [--ranks "1 2"] [--dt DT] [--skin-diameters F] [--out DIR] [--cache DIR]
# Defaults: the bench case (sweeps/paper.toml at 52.8 deg/s, HR-200-RF, 12880 balls) from the bench cache
# runs/bench/specimens (prepared there if missing: 10-15 min on 2 cores), K = the steps of gamma 0.02,
# S = 5000, ranks "1 2", dt 1e-6 s, skin 0.3 d, OUT runs/peers/liggghts. Installs the Debian package
# liggghts if missing. Needs build/bin/study (cmake --preset release && cmake --build --preset release).
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
root=$(cd "$here/../../.." && pwd)
study="${STUDY:-$root/build/bin/study}"
case_args=() steps=0 servo_steps=5000 ranks="1 2" dt=1e-6 skin_d=0.3
out="$root/runs/peers/liggghts" cache="$root/runs/bench/specimens"
while [ $# -gt 0 ]; do
  case "$1" in
    --steps) steps="$2"; shift 2 ;;
    --servo-steps) servo_steps="$2"; shift 2 ;;
    --ranks) ranks="$2"; shift 2 ;;
    --dt) dt="$2"; shift 2 ;;
    --skin-diameters) skin_d="$2"; shift 2 ;;
    --out) out="$2"; shift 2 ;;
    --cache) cache="$2"; shift 2 ;;
    --set) case_args+=(--set "$2"); shift 2 ;;
    -h|--help) sed -n '2,16p' "$0"; exit 0 ;;
    -*) echo "run.sh: unknown option $1" >&2; exit 2 ;;
    *) case_args=("$1" "${case_args[@]}"); shift ;;
  esac
done

if ! command -v liggghts > /dev/null; then
  echo "run.sh: installing the Debian package liggghts" >&2
  if [ "$(id -u)" = 0 ]; then apt-get install -y liggghts > /dev/null; else sudo apt-get install -y liggghts > /dev/null; fi
fi
command -v mpirun > /dev/null || { echo "run.sh: mpirun not found (Debian package openmpi-bin)" >&2; exit 1; }
[ -x "$study" ] || { echo "run.sh: $study not found: cmake --preset release && cmake --build --preset release" >&2; exit 1; }

spec="$out/specimen"
mkdir -p "$out"
"$study" export-liggghts "${case_args[@]}" --cache "$cache" --out "$spec" >&2

# sampling as the project's (output.sample_strain 0.001) and K from the specimen's h0 and omega
var() { sed -n "s/^variable $1 equal \([^ ]*\).*/\1/p" "$spec/specimen.in"; }
h0=$(var h0) rm=$(var r_mean) omega=$(var omega) n=$(var n_balls) d=$(var diameter)
steps_per_percent=$(awk -v h="$h0" -v r="$rm" -v w="$omega" -v dt="$dt" 'BEGIN { if (w < 0) w = -w; printf "%.6f", 0.01 * h / (r * w * dt) }')
[ "$steps" -gt 0 ] || steps=$(awk -v s="$steps_per_percent" 'BEGIN { printf "%d", 2 * s + 0.999 }')
every=$(awk -v s="$steps_per_percent" 'BEGIN { e = int(0.1 * s + 0.5); if (e < 1) e = 1; printf "%d", e }')
skin=$(awk -v f="$skin_d" -v d="$d" 'BEGIN { printf "%.6g", f * d }')

for np in $ranks; do
  dir="$out/ranks$np"
  rm -rf "$dir"; mkdir -p "$dir"
  # cut the annulus into np columns across x (equal halves of the ring for 2 ranks), never in z
  px=$np py=1
  if [ "$np" -ge 4 ] && [ $((np % 2)) = 0 ]; then px=$((np / 2)) py=2; fi
  OMP_NUM_THREADS=1 mpirun --allow-run-as-root --oversubscribe -np "$np" liggghts -in "$here/in.ringshear" \
    -log "$dir/log.liggghts" -screen "$dir/screen.txt" \
    -var spec "$spec" -var out "$dir" -var dt "$dt" -var skin "$skin" -var px "$px" -var py "$py" \
    -var servo_steps "$servo_steps" -var shear_steps "$steps" -var every "$every" -var servo_every "$every" \
    -var thermo_every 1000 > /dev/null \
    || { echo "run.sh: liggghts failed on $np rank(s); see $dir/log.liggghts" >&2; tail -5 "$dir/log.liggghts" >&2; exit 1; }
  loop=$(grep "^Loop time of" "$dir/log.liggghts" | tail -1)
  secs=$(echo "$loop" | awk '{ print $4 }')
  { echo "step,time_s,shear_strain,sigma_n_kPa,height_mm,tau_bottom_kPa,tau_top_kPa"
    # (a row at the first step of the run would carry the doubled mesh loads of LIGGGHTS' run setup)
    awk -v s0="$servo_steps" '!/^#/ && NF == 7 && $1 != s0 { $1 = $1; gsub(/ /, ","); print }' "$dir/shear_raw.txt"; } > "$dir/series.csv"
  { echo "step,time_s,sigma_n_kPa,height_mm,tau_bottom_kPa,tau_top_kPa"
    awk '!/^#/ && NF == 6 && $1 != 0 { $1 = $1; gsub(/ /, ","); print }' "$dir/servo_raw.txt"; } > "$dir/servo.csv"
  awk -v t="$secs" -v k="$steps" -v n="$n" -v np="$np" -v dt="$dt" -v spp="$steps_per_percent" 'BEGIN {
    printf "liggghts_us_per_particle_step=%.4g ranks=%d dt=%g steps=%d particles=%d wall_s_per_percent_strain=%.4g loop_s=%.4g\n",
           t / (k * n) * 1e6, np, dt, k, n, t / k * spp, t }'
  tail -1 "$dir/series.csv" | awk -F, '{ printf "  end of shear: gamma %.4f, sigma_n %.1f kPa, h %.3f mm, tau bottom %.1f kPa, top %.1f kPa\n", $3, $4, $5, $6, $7 }' >&2
done
