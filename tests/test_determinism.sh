#!/usr/bin/env bash
# The same tape gives byte-identical CSV whatever the worker count, pinning
# and time scale (issue 4). Usage: test_determinism.sh AUVSIM_BINARY
set -u
AUVSIM=$1
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
cat >"$T/m.tape" <<'TAPE'
# auvsim tape 1
init u=1.5 z=20 rpm=1193.662
2.0 rudder=15
4.0 stern=10 bow=-3
7.5 rudder=-15 rpm=1400
9.0 stern=-5
end 12.0
TAPE
pass=0
fail=0
"$AUVSIM" run --tape "$T/m.tape" --csv "$T/ref.csv" --workers 0 --quiet || { echo "FAIL: reference run"; exit 1; }
check() {
  local name=$1
  shift
  if "$AUVSIM" run --tape "$T/m.tape" --csv "$T/$name.csv" --quiet "$@" && cmp -s "$T/ref.csv" "$T/$name.csv"; then
    pass=$((pass + 1))
  else
    fail=$((fail + 1)); echo "FAIL: $* differs from --workers 0"
  fi
}
for w in 1 2 3 6 12 auto; do
  check "w$w" --workers $w
  check "w${w}p" --workers $w --pin
done
check "rt20" --workers 6 --time-scale 20
check "rt60" --workers 0 --time-scale 60 --pin
echo "determinism: $pass passed, $fail failed"
[ "$fail" = 0 ]
