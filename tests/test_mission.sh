#!/usr/bin/env bash
# auvsim mission run | check as a user meets them (docs/interfaces.md,
# section Missions): exit codes, file:line errors, the CSV columns and the
# event log, an abort into rising terrain (exit 4), altitude legs over the
# bay, and the same CSV at every worker count.
# Usage: test_mission.sh AUVSIM_BINARY
set -u
AUVSIM=$1
. "$(dirname "${BASH_SOURCE[0]}")/prologue.sh"

cat >"$T/ex.mission" <<'M'
# auvsim mission 1
name canyon head survey
start x=0 y=0 z=20 psi=45 u=1.5
current speed=0.3 toward=90
speed 1.5
radius 10
limits min_altitude=5 max_depth=300 max_time=3600
goto x=500 y=300 z=30
goto x=900 y=-200 altitude=15 speed=1.8 time=900
survey x=1000 y=0 length=400 width=200 spacing=50 heading=0 altitude=20
loiter seconds=60
surface
M
expect 0 "check the interfaces.md example" -- "$AUVSIM" mission check "$T/ex.mission"
grep_in out "ok: \"canyon head survey\"" "check says ok with the name"
expect 0 "check the example for the bay" -- "$AUVSIM" mission check "$T/ex.mission" --world bay
grep_in out "ok: \"canyon head survey\"" "check says ok with the name"
expect 1 "the example's altitude legs in a world without a floor" -- "$AUVSIM" mission check "$T/ex.mission" --world sea
grep_in err "ex.mission:9: an altitude leg needs a world with a floor" "no floor: file:line"
printf 'start x=0\ngoto x=1 y=2\n' >"$T/bad.mission"
expect 1 "malformed goto" -- "$AUVSIM" mission check "$T/bad.mission"
grep_in err "bad.mission:2: goto: z= \\(depth\\) or altitude= .* is required" "file:line: message"
expect 1 "malformed goto (run)" -- "$AUVSIM" mission run "$T/bad.mission" --csv "$T/bad.csv"
ok '[ ! -e "$T/bad.csv" ]' "a bad mission leaves no CSV"
expect 1 "missing file" -- "$AUVSIM" mission run "$T/nosuch.mission"
expect 2 "no mission file" -- "$AUVSIM" mission run
expect 2 "unknown flag" -- "$AUVSIM" mission run "$T/ex.mission" --bogus
expect 2 "unknown verb" -- "$AUVSIM" mission fly "$T/ex.mission"
expect 2 "bad --autopilot" -- "$AUVSIM" mission run "$T/ex.mission" --autopilot lqr
expect 0 "mission --help" -- "$AUVSIM" mission run --help

# A short mission in the sea: columns, events, completion.
cat >"$T/short.mission" <<'M'
# auvsim mission 1
name short
start x=0 y=0 z=10 u=1.5
current speed=0.3 toward=90 known=1
goto x=200 y=0 z=15
goto x=200 y=150 z=15
surface
M
expect 0 "fly a short mission" -- "$AUVSIM" mission run "$T/short.mission" --world sea --csv "$T/s0.csv" --events "$T/s0.ev" --workers 0
head -1 "$T/s0.csv" >"$T/hdr"
grep_in hdr "^t,x,y,z,phi,theta,psi,u,v,w,p,q,r,rudder,stern,bow_port,bow_stbd,rpm,leg,psi_ref,z_ref,u_ref,xte,nav_x,nav_y,nav_z,altitude(,|$)" "CSV columns"
head -1 "$T/s0.ev" >"$T/ehdr"
grep_in ehdr "^t,kind,leg,detail$" "event columns"
cp "$T/s0.ev" "$T/ev"
grep_in ev "^0,leg_begun,5," "first leg begins at t=0 with its line"
grep_in ev ",waypoint_reached,5," "waypoint 1 reached"
grep_in ev ",waypoint_reached,6," "waypoint 2 reached"
grep_in ev ",done,7,\"mission complete: surfaced\"" "done"
ok '[ "$(sed -n 2p "$T/s0.csv" | cut -d, -f19)" = 0 ]' "leg 0 before the first"
ok '[ -z "$(sed -n 2p "$T/s0.csv" | cut -d, -f27)" ]' "altitude empty where there is no floor"
for w in 1 2 auto; do
  expect 0 "workers $w" -- "$AUVSIM" mission run "$T/short.mission" --world sea --csv "$T/s$w.csv" --workers $w
  ok 'cmp -s "$T/s0.csv" "$T/s$w.csv"' "the same CSV with --workers $w"
done

# Into rising terrain at a fixed depth in the bay: the limit trips, the
# vehicle surfaces, exit 4, the CSV complete.
cat >"$T/rise.mission" <<'M'
# auvsim mission 1
start x=0 y=1500 z=60 psi=90 u=1.5
limits min_altitude=5
goto x=0 y=6000 z=60
surface
M
expect 4 "a goto into rising terrain aborts" -- "$AUVSIM" mission run "$T/rise.mission" --world bay --csv "$T/r.csv" --events "$T/r.ev"
grep_in err "aborted: min_altitude 5 m" "the reason on stderr"
cp "$T/r.ev" "$T/rev"
grep_in rev ",limit_tripped,4,\"min_altitude" "limit tripped event"
grep_in rev ",abort,4," "abort event"
grep_in rev ",surfaced,4," "surfaced"
ok 'tail -1 "$T/r.csv" | awk -F, "{exit !(\$4 < 1.5)}"' "the CSV ends at the surface"
ok 'awk -F, "NR>1 && \$27 != \"\" && \$27 < 4 {bad=1} END {exit bad}" "$T/r.csv"' "it pulled up before the floor"

# Altitude legs over the bay never go below min_altitude.
cat >"$T/alt.mission" <<'M'
# auvsim mission 1
start x=900 y=-1900 z=80 psi=-45 u=1.5
navigation truth
limits min_altitude=5
goto x=1200 y=-2200 altitude=10
goto x=1500 y=-1800 altitude=10
M
expect 0 "altitude legs in the bay" -- "$AUVSIM" mission run "$T/alt.mission" --world bay --csv "$T/a.csv"
ok 'awk -F, "NR>1 && (\$27 == \"\" || \$27 < 5) {bad=1} END {exit bad}" "$T/a.csv"' "never below min_altitude"
ok 'awk -F, "NR>1 && \$1 > 400 {s += \$27; n++} END {m = s / n; exit !(n > 0 && m > 8 && m < 14)}" "$T/a.csv"' "held near 10 m above the floor"

finish mission
