#!/usr/bin/env bash
# Issue 12's navigation half as a user meets it through `auvsim mission`:
# noisy sensors, the tan filter and a changing current give the same CSV at
# every worker count and for the same --seed (another seed, another run);
# the issue 12 columns; GPS only at the surface; exact sensors by default;
# bad items are file:line errors with nothing written.
# Usage: test_nav.sh AUVSIM_BINARY
set -u
AUVSIM=$1
. "$(dirname "${BASH_SOURCE[0]}")/prologue.sh"
# the index of column named $2 in CSV $1; column $2 (by name) of row $3 (1-based, header included)
ci() { head -1 "$1" | tr , '\n' | grep -nx -- "$2" | cut -d: -f1; }
col() { sed -n "${3}p" "$1" | cut -d, -f"$(ci "$1" "$2")"; }

cat >"$T/tan.mission" <<'M'
name tan over the canyon head
start x=1800 y=2400 z=40 psi=45 u=1.5
current speed=0.15 toward=60
current_tide speed=0.1 toward=150 period=600
current_jet x=2500 y=3000 heading=255 width=400 speed=0.2
current_depth z=0 scale=1
current_depth z=300 scale=0.5
sensors noisy
sensor dvl dropout=0.1
navigation tan particles=100 interval=2
goto x=2100 y=2700 altitude=30
goto x=2100 y=2900 altitude=30
M
expect 0 "check the tan mission" -- "$AUVSIM" mission check "$T/tan.mission"
grep_in out "navigation tan" "check names the navigation"
expect 0 "fly it, serial" -- "$AUVSIM" mission run "$T/tan.mission" --csv "$T/t0.csv" --seed 7 --workers 0
grep_in out "navigation tan" "the summary names the navigation"
for w in 2 auto; do
  expect 0 "fly it, workers $w" -- "$AUVSIM" mission run "$T/tan.mission" --csv "$T/t$w.csv" --seed 7 --workers $w
  ok 'cmp -s "$T/t0.csv" "$T/t$w.csv"' "the same CSV with --workers $w"
done
expect 0 "another seed" -- "$AUVSIM" mission run "$T/tan.mission" --csv "$T/t8.csv" --seed 8 --workers 0
ok '! cmp -s "$T/t0.csv" "$T/t8.csv"' "another seed, other noise"
head -1 "$T/t0.csv" >"$T/hdr"
grep_in hdr "^t,x,y,z,phi,theta,psi,u,v,w,p,q,r,rudder,stern,bow_port,bow_stbd,rpm,leg,psi_ref,z_ref,u_ref,xte,nav_x,nav_y,nav_z,altitude,.*nav_sigma_x,nav_sigma_y,nav_current_n,nav_current_e,current_n,current_e,current_down,meas_depth,meas_psi,dvl_lock,dvl_u,dvl_v,dvl_w,meas_altitude,gps_x,gps_y" "the contract's columns, then the navigation columns"
# the columns: sigma positive, bottom lock over the canyon head at 30 m,
# the current changing along the way (the field), sensors noisy
ok '[ "$(col "$T/t0.csv" nav_sigma_x 100 | cut -c1)" != "-" ] && [ -n "$(col "$T/t0.csv" nav_sigma_x 100)" ]' "nav_sigma_x given"
ok '[ "$(col "$T/t0.csv" dvl_lock 1000)" = 1 ]' "dvl_lock over the floor at 30 m"
ok '[ "$(col "$T/t0.csv" current_n 2)" != "$(col "$T/t0.csv" current_n 2000)" ]' "the current changes"
ok 'awk -F, -v c="$(ci "$T/t0.csv" meas_depth)" "NR > 2 { d = \$c - \$4; if (d < 0) d = -d; if (d > m) m = d } END { exit !(m > 0.03) }" "$T/t0.csv"' "meas_depth is noisy"
ok '[ -z "$(col "$T/t0.csv" gps_x 1000)" ]' "no GPS at 30 m depth"

# Exact sensors by default: the depth gauge reads the depth.
cat >"$T/plain.mission" <<'M'
start x=0 y=0 z=10 u=1.5
goto x=150 y=0 z=12
M
expect 0 "a mission without sensor items" -- "$AUVSIM" mission run "$T/plain.mission" --world sea --csv "$T/p.csv"
# (the gauge is read at the pilot's update, which is the previous row's state)
ok 'awk -F, -v c="$(ci "$T/p.csv" meas_depth)" "NR > 2 && \$c != z { bad++ } { z = \$4 } END { exit bad > 0 }" "$T/p.csv"' "meas_depth = z: exact by default"

# GPS at the surface only: fixes while on top, none once dived.
cat >"$T/gps.mission" <<'M'
start x=0 y=0 z=0 u=1.5
sensors noisy
navigation dvl init_sigma=20
goto x=100 y=0 z=0
goto x=300 y=0 z=20
M
expect 0 "fly from the surface" -- "$AUVSIM" mission run "$T/gps.mission" --world sea --csv "$T/g.csv" --seed 3
ok '[ -n "$(col "$T/g.csv" gps_x 30)" ]' "a GPS position at the surface"
ok '[ -z "$(col "$T/g.csv" gps_x "$(wc -l <"$T/g.csv")")" ]' "none at 20 m"
ok 'awk -F, -v c="$(ci "$T/g.csv" nav_sigma_x)" "NR == 600 { exit !(\$c < 5) }" "$T/g.csv"' "the fixes shrank sigma from 20 m"

# gps_fix: up for GPS fixes in the middle of a mission, then on; the fixes
# take out what the unknown current did to the estimate.
cat >"$T/fix.mission" <<'M'
start x=0 y=0 z=20 psi=0 u=1.5
current speed=0.2 toward=90
sensors noisy
navigation dvl init_sigma=5
goto x=600 y=0 z=20
gps_fix seconds=60
goto x=1200 y=0 z=20
M
expect 0 "a gps_fix mission" -- "$AUVSIM" mission run "$T/fix.mission" --world sea --csv "$T/f.csv" --events "$T/f.ev" --seed 2
grep_in f.ev ",leg_begun,6,\"gps fix: 60 s at the surface\"" "the fix begins"
grep_in f.ev ",waypoint_reached,6,\"gps fix: [1-9][0-9]* fixes" "fixes taken"
grep_in f.ev ",waypoint_reached,7," "on to the next waypoint"
# the navigation error: large before the fix (the current unknown), small just after
ok 'awk -F, "NR > 1 && \$1 > 390 && \$1 < 396 { d = sqrt((\$24 - \$2)^2 + (\$25 - \$3)^2); if (d > a) a = d } NR > 1 && \$1 > 500 && \$1 < 505 { d = sqrt((\$24 - \$2)^2 + (\$25 - \$3)^2); if (d > b) b = d } END { exit !(a > 30 && b < 5) }" "$T/f.csv"' "the fix corrects the estimate"
printf 'start x=0\ngps_fix seconds=0\n' >"$T/bad4.mission"
expect 1 "gps_fix seconds=0" -- "$AUVSIM" mission check "$T/bad4.mission"
grep_in err "bad4.mission:2: gps_fix: seconds=0 must be positive" "file:line: message"

# Bad items: file:line, exit 1, nothing written.
printf 'start x=0\nsensor sonar white=1\ngoto x=1 y=1 z=1\n' >"$T/bad1.mission"
expect 1 "an unknown sensor" -- "$AUVSIM" mission run "$T/bad1.mission" --csv "$T/bad.csv"
grep_in err "bad1.mission:2: sensor: unknown sensor 'sonar'" "file:line: message"
ok '[ ! -e "$T/bad.csv" ]' "a bad mission leaves no CSV"
printf 'start x=0\ncurrent_depth z=10 scale=1\ncurrent_depth z=5 scale=1\ngoto x=1 y=1 z=1\n' >"$T/bad2.mission"
expect 1 "a depth profile out of order" -- "$AUVSIM" mission check "$T/bad2.mission"
grep_in err "bad2.mission:3: current_depth: z=5 m must be deeper" "file:line: message"
printf 'start x=0\nnavigation dvl particles=9\ngoto x=1 y=1 z=1\n' >"$T/bad3.mission"
expect 1 "a tan key on dvl" -- "$AUVSIM" mission check "$T/bad3.mission"
grep_in err "bad3.mission:2: navigation dvl: particles= is for tan" "file:line: message"
expect 2 "a bad --navigation" -- "$AUVSIM" mission run "$T/plain.mission" --navigation kalman
expect 0 "--navigation dvl" -- "$AUVSIM" mission check "$T/plain.mission" --navigation dvl

finish test_nav
