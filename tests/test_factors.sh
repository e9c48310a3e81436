#!/usr/bin/env bash
# Issue 12 from the command line: the example missions (an obstacle on the
# legs: detours, every waypoint, no contact; stern planes jammed: abort,
# exit 4, the fault as the reason), the same CSV and events at every worker
# count, bad mission items as file:line errors (exit 1, nothing written).
set -u
BIN=$1
SRC=$2
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
fail=0
bad() { echo "FAIL: $*"; fail=1; }
EX=$SRC/examples/missions

# An obstacle on the leg: detour, every waypoint, no contact; the same bits at any --workers.
for w in 0 2; do
  "$BIN" mission run "$EX/obstacle_detour.mission" --world sea --dt 0.05 --workers $w \
    --csv "$T/d$w.csv" --events "$T/d$w.ev" --seed 5 >"$T/d$w.out" 2>&1
  rc=$?
  [ $rc -eq 0 ] || bad "obstacle_detour --workers $w: exit $rc: $(cat "$T/d$w.out")"
done
cmp -s "$T/d0.csv" "$T/d2.csv" || bad "obstacle_detour CSV differs between --workers 0 and 2"
cmp -s "$T/d0.ev" "$T/d2.ev" || bad "obstacle_detour events differ between --workers 0 and 2"
[ "$(grep -c ',waypoint_reached,' "$T/d0.ev")" -eq 3 ] || bad "obstacle_detour: not 3 waypoints"
[ "$(grep -c ',replan,.*detour:' "$T/d0.ev")" -ge 3 ] || bad "obstacle_detour: fewer than 3 detours"
grep -q ',collision,' "$T/d0.ev" && bad "obstacle_detour: a collision"
grep -q 'obstacles 3: 0 contacts' "$T/d0.out" || bad "obstacle_detour summary: $(cat "$T/d0.out")"
head -1 "$T/d0.csv" | grep -q ',altitude,sonar_range,sonar_bearing,faults,replans$' ||
  bad "CSV header: $(head -1 "$T/d0.csv")"
# The seed moves the sonar's noise: another seed, another CSV.
"$BIN" mission run "$EX/obstacle_detour.mission" --world sea --dt 0.05 --csv "$T/s9.csv" \
  --seed 9 --quiet >/dev/null 2>&1
cmp -s "$T/d0.csv" "$T/s9.csv" && bad "--seed 9 gave the same CSV as --seed 5"

# Stern planes jammed nose up on a dive: exit 4, the fault on stderr, surfaced.
"$BIN" mission run "$EX/stern_jam_abort.mission" --world sea --dt 0.05 --events "$T/j.ev" \
  --csv "$T/j.csv" >"$T/j.out" 2>"$T/j.err"
rc=$?
[ $rc -eq 4 ] || bad "stern_jam_abort: exit $rc, want 4"
grep -q 'aborted: fault: with the stern planes held' "$T/j.err" || bad "stern_jam_abort stderr: $(cat "$T/j.err")"
grep -q ',fault,.*stern_jam' "$T/j.ev" || bad "stern_jam_abort: no fault event"
grep -q ',replan,.*emergency plan: surface' "$T/j.ev" || bad "stern_jam_abort: no replan event"
grep -q ',surfaced,' "$T/j.ev" || bad "stern_jam_abort: not surfaced"
tail -1 "$T/j.csv" | awk -F, '{ if ($30 != 1) exit 1 }' || bad "stern_jam_abort: faults column not 1"

# Bad items: file:line, exit 1, no CSV written.
printf 'name b\nstart z=10 u=1.5\nfault kind=stern_jam at=10 angle=5 colour=red\ngoto x=100 y=0 z=10\n' >"$T/b.mission"
"$BIN" mission run "$T/b.mission" --world sea --csv "$T/b.csv" >"$T/b.out" 2>&1
rc=$?
[ $rc -eq 1 ] || bad "bad fault item: exit $rc, want 1"
grep -q "b.mission:3: fault: unknown key 'colour'" "$T/b.out" || bad "bad fault message: $(cat "$T/b.out")"
[ -e "$T/b.csv" ] && bad "a CSV was written for a bad mission"
printf 'name b\nstart z=10 u=1.5\nobstacle shape=sphere x=50 y=0 z=10 radius=0.2\ngoto x=100 y=0 z=10\n' >"$T/c.mission"
"$BIN" mission check "$T/c.mission" >"$T/c.out" 2>&1
rc=$?
[ $rc -eq 1 ] || bad "small obstacle: exit $rc, want 1"
grep -q "c.mission:3: obstacle: radius 0.2 m: at least 0.25 m" "$T/c.out" || bad "small obstacle message: $(cat "$T/c.out")"

# An obstacle file: its obstacles join the mission's; a line that is not one is file:line.
printf 'start z=20 u=1.5\nnavigation truth\ngoto x=600 y=0 z=20\n' >"$T/p.mission"
"$BIN" mission run "$T/p.mission" --world sea --dt 0.05 --obstacles "$EX/obstacles.txt" \
  --events "$T/p.ev" >"$T/p.out" 2>&1 || bad "--obstacles: exit $?: $(cat "$T/p.out")"
grep -q 'obstacles 2: 0 contacts' "$T/p.out" || bad "--obstacles summary: $(cat "$T/p.out")"
grep -q ',replan,.*detour' "$T/p.ev" || bad "--obstacles: no detour round the mine"
printf 'obstacle shape=sphere x=1 y=1 z=5 radius=1\ngoto x=1\n' >"$T/bad.obs"
"$BIN" mission run "$T/p.mission" --world sea --obstacles "$T/bad.obs" >"$T/o.out" 2>&1
rc=$?
[ $rc -eq 1 ] || bad "bad obstacle file: exit $rc"
grep -q "bad.obs:2: 'goto': an obstacle file has only obstacle lines" "$T/o.out" || bad "bad obstacle file: $(cat "$T/o.out")"

[ $fail -eq 0 ] && echo "factors_cli: all passed"
exit $fail
