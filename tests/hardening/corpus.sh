#!/usr/bin/env bash
# The bad-input corpus (issue 14): every file in tests/hardening/corpus/ and every line of
# tests/hardening/cli.txt is a hostile or careless input that must be refused before anything runs, with
# its expected message (a corpus file's "# expect:" line; "# located: yes" also requires FILE:LINE: in
# the message). Also checks that nothing was written under the output folder, that no gnuplot or shell
# command named in a hostile name ran, and that a binary file is not echoed to the terminal.
set -uo pipefail
study="$1"; calibrate="$2"; dem="$3"; src="$4"; work="$5"
rm -rf "$work"; mkdir -p "$work/out" "$work/bad name"
here="$src/tests/hardening"
printf 'RSHRCKPT\x00\x01\x02\xff\xfe binary \x1b[31m red \x07\n' > "$work/binary.toml"
total=0; ok=0; located=0; bad=0
check() {  # name, expected fragment, must-be-located (yes/no), output file, exit code
  local name="$1" expect="$2" loc="$3" log="$4" rc="$5"
  total=$((total + 1))
  if [ "$rc" -eq 0 ] || [ "$rc" -ge 124 ]; then
    echo "NOT REFUSED (exit $rc): $name"; sed 's/^/    /' "$log" | head -5; bad=$((bad + 1)); return
  fi
  if ! grep -qF -- "$expect" "$log"; then
    echo "WRONG MESSAGE: $name: expected '$expect', got:"; sed 's/^/    /' "$log" | head -5; bad=$((bad + 1)); return
  fi
  if LC_ALL=C grep -q $'[\x01-\x08\x0b\x0c\x0e-\x1f\x7f]' "$log"; then
    echo "RAW CONTROL CHARACTERS ECHOED: $name"; bad=$((bad + 1)); return
  fi
  # located: "error: PATH:LINE: key: reason"
  if grep -qE '^error: [^ ]+:[0-9]+: ' "$log"; then
    located=$((located + 1))
  elif [ "$loc" = yes ]; then
    echo "NOT LOCATED (no FILE:LINE:): $name:"; sed 's/^/    /' "$log" | head -3; bad=$((bad + 1)); return
  fi
  ok=$((ok + 1))
}
for f in "$here"/corpus/*.toml; do
  name=$(basename "$f")
  run=$(sed -n 's/^# run: //p' "$f" | head -1)
  expect=$(sed -n 's/^# expect: //p' "$f" | head -1)
  loc=$(sed -n 's/^# located: //p' "$f" | head -1)
  log="$work/$name.log"
  case "$run" in
    study-run) timeout 60 "$study" run "$f" --dry-run --out "$work/out" > "$log" 2>&1 ;;
    study-config) timeout 60 "$study" config "$f" > "$log" 2>&1 ;;
    scene) timeout 60 "$dem" scene "$f" --out "$work/out/scene" > "$log" 2>&1 ;;
    calibrate) timeout 60 "$calibrate" --config "$f" --dry-run --out "$work/out/calibration" > "$log" 2>&1 ;;
    *) echo "corpus file $name: unknown run '$run'"; exit 1 ;;
  esac
  check "$name" "$expect" "$loc" "$log" $?
done
n=0
while IFS=$'\t' read -r expect cmd; do
  case "$expect" in ''|'#'*) continue ;; esac
  n=$((n + 1))
  cmd=${cmd//@SRC@/$src}; cmd=${cmd//@WORK@/$work}
  expect=${expect//@SRC@/$src}; expect=${expect//@WORK@/$work}
  eval "set -- $cmd"
  envs=()
  if [ "$1" = env ]; then shift; while [[ "$1" == *=* ]]; do envs+=("$1"); shift; done; fi
  tool="$1"; shift
  case "$tool" in study) exe="$study" ;; calibrate) exe="$calibrate" ;; dem) exe="$dem" ;; esac
  log="$work/cli_$n.log"
  (cd "$work" && env "${envs[@]}" timeout 60 "$exe" "$@" > "$log" 2>&1)
  check "cli.txt line $n: $cmd" "$expect" no "$log" $?
done < "$here/cli.txt"
# nothing ran: no study, case or scene folder was made; the hostile names ran nothing
made=$(find "$work/out" -mindepth 1 | head -5)
[ -z "$made" ] || { echo "FAILED: outputs were written for refused inputs: $made"; bad=$((bad + 1)); }
[ ! -e /tmp/pwned ] && [ ! -e /tmp/pwned.txt ] || { echo "FAILED: a command in a name was executed"; bad=$((bad + 1)); }
echo "bad-input corpus: $total inputs, $ok refused with the expected message, $located of them located (FILE:LINE:), $bad wrong"
[ "$bad" -eq 0 ] || exit 1
