#!/usr/bin/env bash
# Issue 12's faults on a tape through `auvsim run`: the fault lines hold the
# actuators from their step (the CSV shows it), the same CSV bit for bit at
# every worker count, a sensor_fault line reported and not applied, bad
# fault lines are file:line errors (exit 1, no CSV written).
set -u
BIN=$1
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
fail=0
bad() { echo "FAIL: $*"; fail=1; }

cat >"$T/f.tape" <<'TAPE'
# auvsim tape 1
init u=1.5 z=10 rpm=1200
5 stern=-10
10 fault kind=stern_jam angle=8
12 stern=5 rudder=10
20 fault kind=prop_limit fraction=0.5
20 rpm=1500
30 fault kind=rudder_lost
end 40
TAPE
for w in 0 1 6; do
  "$BIN" run --tape "$T/f.tape" --workers $w --csv "$T/w$w.csv" >"$T/w$w.out" 2>&1 ||
    bad "--workers $w: exit $?: $(cat "$T/w$w.out")"
done
cmp -s "$T/w0.csv" "$T/w1.csv" || bad "the CSV differs between --workers 0 and 1"
cmp -s "$T/w0.csv" "$T/w6.csv" || bad "the CSV differs between --workers 0 and 6"
# t rudder stern rpm: the planes held at 8 deg from 10 s on (the 5 deg at
# 12 s does nothing), the rpm at half of RPM_MAX from 20 s, the rudder lost
# (back to 0) after 30 s.
row() { awk -F, -v t="$1" '$1 == t { printf "%.4f %.4f %.1f\n", $14 * 57.29577951308232, $15 * 57.29577951308232, $18 }' "$T/w0.csv"; }
[ "$(row 9.9)" = "0.0000 -10.0000 1200.0" ] || bad "t 9.9: $(row 9.9)"
[ "$(row 19.9)" = "10.0000 8.0000 1200.0" ] || bad "t 19.9: $(row 19.9)"
[ "$(row 29.9)" = "10.0000 8.0000 750.0" ] || bad "t 29.9: $(row 29.9)"
[ "$(row 40)" = "0.0000 8.0000 750.0" ] || bad "t 40: $(row 40)"

# A recorded flight's sensor_fault line (a sensor key in the window): run
# reports it with its line and applies nothing, so the CSV is the same tape's
# without it, byte for byte.
sed 's/^12 stern=5 rudder=10$/12 stern=5 rudder=10\n12 sensor_fault kind=compass_drift rate=0.5/' \
  "$T/f.tape" >"$T/s.tape"
grep -q '^12 sensor_fault kind=compass_drift rate=0.5$' "$T/s.tape" || bad "sed did not add the line"
"$BIN" run --tape "$T/s.tape" --workers 0 --csv "$T/s.csv" >"$T/s.out" 2>&1 ||
  bad "sensor_fault: exit $?: $(cat "$T/s.out")"
grep -qF "s.tape:6: note: sensor fault compass_drift at 12 s in the recorded flight" "$T/s.out" ||
  bad "sensor_fault not reported: $(cat "$T/s.out")"
cmp -s "$T/w0.csv" "$T/s.csv" || bad "a sensor_fault line changed the CSV"

# Bad fault lines: file:line, exit 1, nothing written.
check() {
  printf 'init u=1\n2 rudder=1\n%s\n' "$1" >"$T/bad.tape"
  rm -f "$T/bad.csv"
  "$BIN" run --tape "$T/bad.tape" --csv "$T/bad.csv" >"$T/bad.out" 2>&1
  rc=$?
  [ $rc -eq 1 ] || bad "'$1': exit $rc, want 1"
  grep -qF "bad.tape:3: $2" "$T/bad.out" || bad "'$1': $(cat "$T/bad.out"), want 'bad.tape:3: $2'"
  [ -e "$T/bad.csv" ] && bad "'$1': a CSV was written"
}
check "5 fault kind=stern_jam" "fault: stern_jam needs angle= (degrees)"
check "5 fault kind=sten_jam angle=3" "fault: kind='sten_jam': unknown"
check "5 fault kind=compass_drift" "fault: kind='compass_drift' is a sensor fault"
check "5 fault kind=prop_limit fraction=2" "fault: fraction=2: 0 to below 1"
check "5 fault kind=prop_lost at=5" "fault: at= is a mission's"
check "1 fault kind=prop_lost" "time 1 is before 2 on line 2"
check "5 sensor_fault kind=prop_lost" "sensor_fault: kind='prop_lost': unknown"
check "5 sensor_fault kind=depth_drift" "sensor_fault: depth_drift needs rate="
exit $fail
