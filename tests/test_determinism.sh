#!/usr/bin/env bash
# The same tape gives byte-identical CSV whatever the worker count, pinning
# and time scale (issue 4). Usage: test_determinism.sh AUVSIM_BINARY
set -u
AUVSIM=$1
. "$(dirname "${BASH_SOURCE[0]}")/prologue.sh"
cat >"$T/m.tape" <<'TAPE'
# auvsim tape 1
init u=1.5 z=20 rpm=1193.662
2.0 rudder=15
4.0 stern=10 bow=-3
7.5 rudder=-15 rpm=1400
9.0 stern=-5
end 12.0
TAPE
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
# A mission under the autopilot (the pilot runs inside the fleet step):
# the same CSV at any worker count.
cat >"$T/m.mission" <<'MISSION'
# auvsim mission 1
start x=0 y=0 z=10 u=1.5
current speed=0.3 toward=60
goto x=150 y=40 z=18
loiter seconds=30
surface
MISSION
"$AUVSIM" mission run "$T/m.mission" --world sea --csv "$T/mref.csv" --workers 0 --quiet || { echo "FAIL: mission reference run"; exit 1; }
for w in 1 2 6 auto; do
  if "$AUVSIM" mission run "$T/m.mission" --world sea --csv "$T/mw$w.csv" --workers $w --quiet && cmp -s "$T/mref.csv" "$T/mw$w.csv"; then
    pass=$((pass + 1))
  else
    fail=$((fail + 1)); echo "FAIL: mission --workers $w differs from --workers 0"
  fi
done
finish determinism
