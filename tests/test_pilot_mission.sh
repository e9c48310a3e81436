#!/bin/sh
# auvsim pilot --mission as a user meets it (docs/pilot.md, "Missions in
# the window"): a bad mission file is a file:line: error (exit 1), a
# missing one exit 1, --mission with --tape exit 2, and a small mission
# flown headless (EGL, no display) to its end prints the outcome that
# `mission run` prints for the same mission, world and vehicle.
# Usage: test_pilot_mission.sh AUVSIM_BINARY
set -u
AUVSIM=$1
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
fail=0
check() { # want_rc desc cmd...
  c_rc=$1 c_desc=$2
  shift 2
  "$@" >"$T/out" 2>"$T/err"
  rc=$?
  if [ "$rc" != "$c_rc" ]; then
    echo "FAIL: $c_desc: exit $rc, wanted $c_rc"
    sed 's/^/  /' "$T/err" | head -5
    fail=1
  fi
}
P="env -u DISPLAY -u WAYLAND_DISPLAY $AUVSIM pilot --size 200x150 --effects none --mode serial"
printf '# auvsim mission 1\nstart x=0 y=0 z=10\nspeed 1.5\nhover x=3\n' >"$T/bad.mission"
check 1 "bad mission" $P --frames 1 --mission "$T/bad.mission"
grep -q "bad.mission:4: " "$T/err" || { echo "FAIL: no file:line: in: $(cat "$T/err")"; fail=1; }
check 1 "missing mission" $P --frames 1 --mission "$T/none.mission"
printf '# auvsim tape 1\ninit z=5\nend 1\n' >"$T/t.tape"
check 2 "--mission with --tape" $P --frames 1 --mission "$T/bad.mission" --tape "$T/t.tape"
check 2 "--time-scale 0" $P --frames 1 --time-scale 0
cat >"$T/m.mission" <<'M'
# auvsim mission 1
name cli test
start x=0 y=0 z=8 psi=0 u=1.5
speed 1.5
radius 6
goto x=25 y=0 z=10
surface
M
check 0 "mission run" "$AUVSIM" mission run "$T/m.mission" --world sea
want=$(sed -n 's/.*completed at t = \([0-9.]*\) s.*/\1/p' "$T/out")
wpos=$(sed -n 's/^final position \([-0-9.]* [-0-9.]*\) m, depth \([0-9.]*\) m.*/\1 \2/p' "$T/out")
# 40 s of mission at x1000: done well within the frames drawn.
check 0 "pilot --mission" $P --world sea --mission "$T/m.mission" --time-scale 1000 --frames 100 \
  --panels mission
got=$(sed -n 's/.*completed at t = \([0-9.]*\) s.*/\1/p' "$T/out")
gpos=$(sed -n 's/.*final position \([-0-9.]* [-0-9.]*\) m, depth \([0-9.]*\) m.*/\1 \2/p' "$T/out")
if [ -z "$want" ] || [ "$want" != "$got" ] || [ "$wpos" != "$gpos" ]; then
  echo "FAIL: pilot --mission ended '$got' at '$gpos', mission run '$want' at '$wpos'"
  cat "$T/out"
  fail=1
fi
check 2 "--mission with --start" $P --frames 1 --mission "$T/m.mission" --start 10,10
# An abort (max_time) is exit 4, as for mission run, with the reason.
sed 's/^radius 6$/radius 6\nlimits max_time=3/' "$T/m.mission" >"$T/abort.mission"
check 4 "aborted mission" $P --world sea --mission "$T/abort.mission" --time-scale 1000 --frames 100 \
  --panels none
grep -q 'ABORTED' "$T/out" || { echo "FAIL: no ABORTED in: $(cat "$T/out")"; fail=1; }
[ $fail = 0 ] && echo "pilot --mission: all checks passed"
exit $fail
