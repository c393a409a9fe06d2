#!/usr/bin/env bash
# `study bench` and `study export-liggghts` on the smoke case (functional, not a timing test):
#   1. study bench sweeps/smoke.toml --steps 200 --repeats 1 prepares the specimen into OUT/specimens (or
#      reuses the one copied there from study_run_smoke's cache, the 4th argument) and prints one line whose fields parse and are positive (timings are not compared with anything)
#   2. a second bench reuses the cached specimen and runs the same 200 steps (steps=200)
#   3. study export-liggghts writes specimen.data with every ball, the four STL meshes (inner cylinder
#      vertices at r = 15 mm, outer at 30 mm, every bottom-mesh vertex between the platen and the
#      flange tops) and specimen.in with Table 1
set -uo pipefail
study="$1"; src="$2"; work="$3"
rm -rf "$work"; mkdir -p "$work"
# Optional 4th argument: prepared specimens to copy into this test's cache first (tests/seed_cache.sh).
. "$(dirname "$0")/../seed_cache.sh"
seed_cache "${4:-}" "$work/specimens"
fail() { echo "FAILED: $*"; exit 1; }
field() { echo "$1" | tr ' ' '\n' | sed -n "s/^$2=//p"; }
positive() { awk -v x="$1" 'BEGIN { exit !(x + 0 > 0) }'; }

# 1. bench with preparation
line=$("$study" bench "$src/sweeps/smoke.toml" --steps 200 --repeats 1 --out "$work" 2> "$work/bench1.log" | tail -1)
echo "1. $line"
for k in us_per_particle_step threads dt steps wall_s_per_percent_strain particles contact_forces gather_integrate; do
  v=$(field "$line" "$k")
  [ -n "$v" ] || fail "field $k missing: $line"
  positive "$v" || fail "field $k not positive: $v"
done
[ "$(field "$line" steps)" = 200 ] || fail "steps != 200: $line"
[ "$(field "$line" particles)" = 1000 ] || fail "particles != 1000: $line"
for k in neighbours walls move_walls servo measurements io other; do
  v=$(field "$line" "$k")
  awk -v x="$v" 'BEGIN { exit !(x != "" && x + 0 >= 0) }' || fail "field $k missing or negative: $line"
done
[ "$(field "$line" status)" = ok ] || fail "status: $line"
ls "$work"/specimens/*.specimen.ckpt > /dev/null || fail "no cached specimen in $work/specimens"

# 2. cached
line=$("$study" bench "$src/sweeps/smoke.toml" --steps 200 --out "$work" 2> "$work/bench2.log" | tail -1)
grep -q "specimen reused" "$work/bench2.log" || fail "specimen not reused: $(cat "$work/bench2.log")"
[ "$(field "$line" steps)" = 200 ] || fail "cached run: $line"
echo "2. cached: $line"

# 3. export for LIGGGHTS
"$study" export-liggghts "$src/sweeps/smoke.toml" --cache "$work/specimens" --out "$work/lig" || fail "export"
n=$(awk '/^Atoms/ { a = 1; next } /^Velocities/ { a = 0 } a && NF == 7' "$work/lig/specimen.data" | wc -l)
[ "$n" = 1000 ] || fail "specimen.data has $n atom lines"
nv=$(awk '/^Velocities/ { a = 1; next } a && NF == 7' "$work/lig/specimen.data" | wc -l)
[ "$nv" = 1000 ] || fail "specimen.data has $nv velocity lines"
radius_range() { awk '/vertex/ { r = sqrt($2 * $2 + $3 * $3); if (min == "" || r < min) min = r; if (r > max) max = r }
                      END { printf "%.9f %.9f\n", min, max }' "$1"; }
[ "$(radius_range "$work/lig/inner.stl")" = "0.015000000 0.015000000" ] || fail "inner.stl: $(radius_range "$work/lig/inner.stl")"
[ "$(radius_range "$work/lig/outer.stl")" = "0.030000000 0.030000000" ] || fail "outer.stl: $(radius_range "$work/lig/outer.stl")"
zr=$(awk '/vertex/ { if (min == "" || $4 < min) min = $4; if ($4 > max) max = $4 } END { printf "%.9f %.9f\n", min, max }' "$work/lig/bottom.stl")
[ "$zr" = "0.000000000 0.003000000" ] || fail "bottom.stl z range: $zr"
for k in kn_bb kt_bb mu_bb mur_bb gamman_bb kn_bw kt_bw F_target h0 omega; do
  grep -q "^variable $k equal" "$work/lig/specimen.in" || fail "specimen.in lacks $k"
done
grep -q "^variable kn_bb equal 63000 " "$work/lig/specimen.in" || fail "kn_bb: $(grep kn_bb "$work/lig/specimen.in")"
echo "3. export: $(ls "$work/lig" | tr '\n' ' ')"
echo "bench and export OK"
