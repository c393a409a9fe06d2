#!/usr/bin/env bash
# A full disk (issue 14, item 3), on a small tmpfs: needs root (CI runs as root) and exits 77 (ctest:
# "Skipped", with the reason printed) otherwise. On the reference run of reference.sh (cache WORK/cache):
#   1. out on a 256 KiB tmpfs: case "ckpt" cannot write its 700 KB shear checkpoint and fails with
#      "No space left on device"; case "nockpt" (no checkpoint) completes; the process does not abort and
#      exits 1;
#   2. with space (the tmpfs remounted larger) the rerun finishes the failed case, caches the other, and
#      both timeseries equal the reference's bit for bit;
#   3. a specimen cache on a completely full tmpfs: reported once, nothing prepared.
# The mount is removed on exit, whatever happens.
set -uo pipefail
study="$1"; src="$2"; work="$3"
sweep="$src/tests/hardening/faults_sweep.toml"
ref="$work/ref/faults"
skip() { echo "SKIPPED: $*"; exit 77; }
fail() { echo "FAILED: $*"; exit 1; }
[ "$(id -u)" -eq 0 ] || skip "the disk-full test mounts a tmpfs and needs root (CI runs as root)"
[ -f "$ref/summary.csv" ] || fail "no reference run (the fixture hardening_reference_run)"
t="$work/diskfull"; mnt="$t/mnt"
mountpoint -q "$mnt" 2>/dev/null && umount "$mnt"
rm -rf "$t"; mkdir -p "$mnt"
mount -t tmpfs -o size=256k tmpfs "$mnt" 2>"$t/mount.err" || skip "cannot mount a tmpfs here: $(cat "$t/mount.err")"
trap 'cd /; umount "$mnt" 2>/dev/null || umount -l "$mnt"' EXIT

# 1. full disk during the shear
"$study" run "$sweep" --out "$mnt/out" --cache "$work/cache" --no-report --jobs 1 > "$t/full.log" 2>&1; rc=$?
[ $rc -eq 1 ] || fail "exit $rc on a full disk (1 expected; 134 = abort): $(tail -5 "$t/full.log")"
grep -q "terminate called" "$t/full.log" && fail "the process aborted: $(tail -5 "$t/full.log")"
grep -q "case 1/2 ckpt: failed (.*No space left on device" "$t/full.log" || fail "no clear failure for ckpt: $(grep ckpt "$t/full.log" | tail -3)"
grep -q "case 2/2 nockpt: complete" "$t/full.log" || fail "the other case did not complete: $(tail -5 "$t/full.log")"
grep -q "^study faults: 2 case(s): 1 complete (0 cached), 1 failed" "$t/full.log" || fail "summary line: $(tail -2 "$t/full.log")"
echo "1. full disk: ckpt failed ($(grep -o 'No space left on device' "$t/full.log" | head -1)), nockpt complete, exit 1"

# 2. with space
mount -o remount,size=16m "$mnt" || fail "cannot grow the tmpfs"
"$study" run "$sweep" --out "$mnt/out" --cache "$work/cache" --no-report --jobs 1 > "$t/space.log" 2>&1 || fail "rerun with space: $(tail -5 "$t/space.log")"
grep -q "case 2/2 nockpt: cached\|nockpt: cached" "$t/space.log" || fail "the finished case was not cached: $(head -5 "$t/space.log")"
for k in ckpt nockpt; do cmp "$ref/$k/timeseries.csv" "$mnt/out/faults/$k/timeseries.csv" || fail "$k differs from the reference"; done
echo "2. rerun with space: ckpt finished, nockpt cached, both timeseries identical to the reference"

# 3. a cache on a full disk
dd if=/dev/zero of="$mnt/filler" bs=64k status=none 2>/dev/null
"$study" run "$sweep" --out "$t/out3" --cache "$mnt/cache" --no-report --jobs 1 > "$t/cache.log" 2>&1; rc=$?
[ $rc -eq 1 ] || fail "full cache: exit $rc"
[ "$(grep -c '^error: the specimen cache cannot be written' "$t/cache.log")" -eq 1 ] || fail "not reported once: $(cat "$t/cache.log")"
grep -q "cloud:\|deposit:" "$t/cache.log" && fail "something was prepared"
echo "3. full cache disk: reported once, nothing prepared, exit 1"
echo "passed"
