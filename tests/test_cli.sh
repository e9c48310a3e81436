#!/usr/bin/env bash
# The command line as a user meets it: exit codes and messages of
# shared/docs/interfaces.md. Usage: test_cli.sh AUVSIM_BINARY SOURCE_DIR
set -u
AUVSIM=$1
SRC=$2
. "$(dirname "${BASH_SOURCE[0]}")/prologue.sh"

expect 0 "auvsim --help" -- "$AUVSIM" --help
grep_in out "run " "help lists run"
grep_in out "pilot" "help lists pilot"
expect 2 "no subcommand" -- "$AUVSIM"
expect 2 "unknown subcommand" -- "$AUVSIM" nosuch
grep_in err "unknown subcommand 'nosuch'" "unknown subcommand message"
for sub in pilot run demo bench stress terrain vehicle; do
  expect 0 "auvsim $sub --help" -- "$AUVSIM" $sub --help
done
expect 2 "unknown flag" -- "$AUVSIM" run --nosuch
grep_in err "unknown option '--nosuch'" "unknown flag message"

# pilot with no display: message, exit 3.
expect 3 "pilot without a display" -- env -u DISPLAY -u WAYLAND_DISPLAY "$AUVSIM" pilot
grep_in err "no display" "pilot says there is no display"
# Usage errors before anything opens (issue 19 items 8 and 9, issue 22).
expect 2 "pilot --frames 0" -- env -u DISPLAY "$AUVSIM" pilot --frames 0
grep_in err "at least 1 frame" "pilot --frames 0 says why"
expect 2 "pilot --world bogus" -- env -u DISPLAY "$AUVSIM" pilot --world bogus --frames 1
grep_in err "unknown world 'bogus' \(open, sea, pool, bay, terrain:FILE" "pilot names the worlds"
expect 2 "pilot --world tiles:" -- env -u DISPLAY "$AUVSIM" pilot --world tiles: --frames 1
expect 2 "pilot --world bogus, no display" -- env -u DISPLAY -u WAYLAND_DISPLAY "$AUVSIM" pilot --world bogus
expect 1 "pilot --world terrain:missing" -- env -u DISPLAY "$AUVSIM" pilot --world terrain:/nonexistent.asc --frames 1
expect 2 "pilot --mode bogus" -- env -u DISPLAY "$AUVSIM" pilot --mode bogus --frames 1
grep_in err "serial, equations, fleet" "pilot --mode names the modes"
expect 2 "pilot --mode equations --workers 0" -- env -u DISPLAY "$AUVSIM" pilot --mode equations --workers 0 --frames 1
expect 2 "pilot --ui-scale 9" -- env -u DISPLAY "$AUVSIM" pilot --ui-scale 9 --frames 1
# --verbose reports the engine on exit: six equation workers by default.
expect 0 "pilot --verbose" -- env -u DISPLAY -u WAYLAND_DISPLAY "$AUVSIM" pilot --frames 3 --bay-posts 257 --verbose
grep_in err "Mode +equations: dynamics \+ 6 workers" "pilot --verbose: six equation workers"
grep_in err "Barrier rounds +[1-9][.][0-9]+ a step" "pilot --verbose: barrier rounds"
grep_in err "Late steps" "pilot --verbose: late steps"
expect 0 "pilot --mode serial --verbose" -- env -u DISPLAY -u WAYLAND_DISPLAY "$AUVSIM" pilot --frames 3 --bay-posts 257 --mode serial --verbose
grep_in err "Mode +serial: the dynamics thread alone" "pilot --mode serial"

# run: the interfaces.md example tape, default vehicle, CSV.
cat >"$T/ex.tape" <<'TAPE'
# auvsim tape 1
init u=1.5 z=10 rpm=1193.662
5.0 rudder=15
5.0 stern=10 bow_port=-2 bow_stbd=-2
15.0 stern=0
end 30.0
TAPE
expect 0 "run the example tape" -- "$AUVSIM" run --tape "$T/ex.tape" --csv "$T/ex.csv"
grep_in out "final pose" "run prints the final pose"
grep_in out "real-time factor" "run prints the real-time factor"
head -1 "$T/ex.csv" >"$T/hdr"
grep_in hdr "^t,x,y,z,phi,theta,psi,u,v,w,p,q,r,rudder,stern,bow_port,bow_stbd,rpm$" "CSV header"
rows=$(($(wc -l <"$T/ex.csv") - 1))
if [ "$rows" = 301 ]; then pass=$((pass + 1)); else fail=$((fail + 1)); echo "FAIL: CSV rows $rows, wanted 301 (0..30 s every 0.1 s)"; fi
tail -1 "$T/ex.csv" | cut -d, -f1 >"$T/last"
grep_in last "^30$" "last CSV row at t = 30"
expect 0 "run with the vehicle file given" -- "$AUVSIM" run --vehicle "$SRC/vehicles/nps_auv2.h" --tape "$T/ex.tape" --csv "$T/ex2.csv"
if cmp -s "$T/ex.csv" "$T/ex2.csv"; then pass=$((pass + 1)); else fail=$((fail + 1)); echo "FAIL: built-in and file vehicle differ"; fi
for integ in euler modified-euler rk4; do
  expect 0 "run --integrator $integ" -- "$AUVSIM" run --tape "$T/ex.tape" --integrator $integ --dt 0.1 --quiet
done
expect 2 "bad integrator" -- "$AUVSIM" run --tape "$T/ex.tape" --integrator nosuch
expect 2 "csv-every not a multiple of dt" -- "$AUVSIM" run --tape "$T/ex.tape" --dt 0.03 --csv-every 0.1
expect 2 "run without --tape" -- "$AUVSIM" run

# A bad tape: file:line: message, exit 1, and no CSV left behind.
printf 'init u=1.5\n3.0 rudder=abc\n' >"$T/bad.tape"
expect 1 "bad tape" -- "$AUVSIM" run --tape "$T/bad.tape" --csv "$T/bad.csv"
grep_in err "bad.tape:2:" "bad tape message names file and line"
if [ ! -e "$T/bad.csv" ] && ! ls "$T"/bad.csv.tmp.* >/dev/null 2>&1; then pass=$((pass + 1)); else
  fail=$((fail + 1)); echo "FAIL: a failed run left a CSV behind"; fi
expect 1 "missing tape" -- "$AUVSIM" run --tape "$T/none.tape"

# stress is built (issue 8): a tiny run passes and prints its table.
expect 0 "stress runs" -- "$AUVSIM" stress --vehicles 2 --seconds 5 --seed 1
grep_in out "^result: PASS" "stress prints its result"

# demo runs and prints telemetry.
expect 0 "demo" -- "$AUVSIM" demo --seconds 60 --every 20
grep_in out "mission (complete|stopped)" "demo flies its mission"
# the whole mission: its last row's fin angles once printed "-0.00"
expect 0 "demo, whole mission" -- "$AUVSIM" demo --every 600
ok '! grep -E "(^| )-0\.0+( |$)" "$T/out" >/dev/null' "demo telemetry prints no negative zero"
grep_in out "mission complete" "demo completes its mission"

# bench dynamics --quick prints its table.
expect 0 "bench dynamics --quick" -- "$AUVSIM" bench dynamics --quick --csv "$T/bd.csv"
grep_in out "rk4" "bench dynamics table"
grep_in bd.csv "^table,integrator" "bench dynamics CSV header"
grep_in out "^# ratio dynamics/rk4/x_force [0-9.]+ [0-9.]+% " "bench dynamics ratio line for bench/repeat.sh"
grep_in out "^# figure dynamics/rk4/cpu_us [0-9.]+ " "bench dynamics figure line for bench/repeat.sh"
# bench worlds --quick: a step's cost per world, as ratios to the sea's.
expect 0 "bench worlds --quick" -- "$AUVSIM" bench worlds --quick --csv "$T/bw.csv"
grep_in out "^bay, 76 m above the floor" "bench worlds table"
grep_in bw.csv "^world,us_per_step,steps_per_s,ratio_to_sea" "bench worlds CSV header"


# --- vehicle ---
# auvsim vehicle check / save / set (docs/vehicle-files.md). Counts into the
# same pass/fail totals and closes with its own summary and status.
V="$SRC/vehicles/nps_auv2.h"
expect 0 "vehicle check the default vehicle" -- "$AUVSIM" vehicle check "$V"
grep_in out "^name: NPS AUV II$" "vehicle check prints the name"
grep_in out "^mass: 5443\.425 kg" "vehicle check prints the mass"
grep_in out "^stations: 11 " "vehicle check prints the station count"
grep_in out "6023\.301 +0\.000 +0\.000 +0\.000 +332\.049 +0\.000$" "vehicle check prints the mass matrix"
grep_in out "^condition number" "vehicle check prints the condition number"
grep_in out "^defaulted: none$" "the default vehicle defaults nothing"
expect 0 "vehicle save round trip" -- "$AUVSIM" vehicle save "$V" "$T/rt.h"
if cmp -s "$V" "$T/rt.h"; then pass=$((pass + 1)); else fail=$((fail + 1)); echo "FAIL: vehicle save is not byte for byte"; fi
expect 0 "vehicle set" -- "$AUVSIM" vehicle set "$V" Xpp=0.008 T_FIN=0.2 --out "$T/ed.h"
grep_in ed.h "^#define Xpp 0\.008 +/\* angular-angular \*/$" "vehicle set rewrites the value in place"
grep_in ed.h "^#define T_FIN 0\.2 " "vehicle set rewrites a second value"
expect 0 "vehicle check the edited file" -- "$AUVSIM" vehicle check "$T/ed.h"
expect 2 "vehicle set with an unknown name" -- "$AUVSIM" vehicle set "$V" Xpq=1 --out "$T/x.h"
grep_in err "unknown name 'Xpq' \(did you mean 'Xpp'\?\)" "vehicle set suggests a name"
expect 1 "vehicle set to an unphysical value" -- "$AUVSIM" vehicle set "$V" W=-1 --out "$T/x.h"
expect 2 "vehicle set without --out" -- "$AUVSIM" vehicle set "$V" Xpp=1
for sub in check save set; do
  expect 0 "auvsim vehicle $sub --help" -- "$AUVSIM" vehicle $sub --help
done
expect 2 "vehicle without a subcommand" -- "$AUVSIM" vehicle
expect 2 "vehicle unknown subcommand" -- "$AUVSIM" vehicle frob
grep_in err "unknown subcommand 'frob'" "vehicle names the unknown subcommand"
expect 2 "vehicle check unknown flag" -- "$AUVSIM" vehicle check --nosuch "$V"
expect 2 "vehicle check without a file" -- "$AUVSIM" vehicle check
expect 1 "vehicle check a missing file" -- "$AUVSIM" vehicle check "$T/none.h"
grep_in err "none\.h: cannot open" "missing vehicle file message"
# Malformed files: file:line: message on stderr, exit 1.
vbad() { # vbad NAME 'file text' 'expected stderr regex'
  printf '%b' "$2" >"$T/$1.h"
  expect 1 "vehicle check $1" -- "$AUVSIM" vehicle check "$T/$1.h"
  grep_in err "$3" "vehicle check $1 message"
}
sed 's/^#define Xpp .*/#define Xpq 7.0e-3/' "$V" >"$T/unknown.h"
expect 1 "vehicle check unknown name" -- "$AUVSIM" vehicle check "$T/unknown.h"
grep_in err "unknown\.h:66: unknown name 'Xpq' \(did you mean 'Xpp'\?\)" "unknown name message"
sed 's/^#define Ix 2038/#define Ix -2038/' "$V" >"$T/inertia.h"
expect 1 "vehicle check inertia" -- "$AUVSIM" vehicle check "$T/inertia.h"
grep_in err "inertia\.h:31: the inertia matrix .* is not positive definite" "inertia message"
sed 's/^#define W 53400 /#define W -53400 /' "$V" >"$T/negmass.h"
expect 1 "vehicle check negative mass" -- "$AUVSIM" vehicle check "$T/negmass.h"
grep_in err "negmass\.h:22: W \(weight\) must be positive" "negative mass message"
grep -v '^#define rho\|^#define L ' "$V" >"$T/missing.h"
expect 1 "vehicle check missing names" -- "$AUVSIM" vehicle check "$T/missing.h"
grep_in err "missing\.h: missing required names: L, rho$" "missing names message"
vbad dup '#define L 5.3\n#define L 5\n' "dup\.h:2: duplicate definition of 'L' \(first defined on line 1\)"
vbad nan '#define L nan\n' "nan\.h:1: L: 'nan' is not a finite number"
vbad notnum '#define L 5.3m\n' "notnum\.h:1: L: '5\.3m' is not a number"
vbad comment '#define L 5.3\n/* open\n' "comment\.h:2: unterminated comment"
vbad notdef '#define L 5.3\nL = 5;\n' "notdef\.h:2: expected a '#define NAME VALUE' line"
vbad list '#define L { 1, 2 }\n' "list\.h:1: 'L' needs a number, not a list"
sed 's/^#define STATION_H { 0.53, /#define STATION_H { /' "$V" >"$T/unequal.h"
expect 1 "vehicle check unequal stations" -- "$AUVSIM" vehicle check "$T/unequal.h"
grep_in err "unequal\.h:45: STATION_H has 10 values but STATION_X has 11" "unequal station lists message"
sed 's/^#define STATION_X { -2.65, -2.12,/#define STATION_X { -2.12, -2.65,/' "$V" >"$T/unsorted.h"
expect 1 "vehicle check unsorted stations" -- "$AUVSIM" vehicle check "$T/unsorted.h"
grep_in err "unsorted\.h:43: STATION_X must increase strictly" "unsorted stations message"
expect 1 "vehicle save a bad file" -- "$AUVSIM" vehicle save "$T/dup.h" "$T/dup-out.h"
if [ ! -e "$T/dup-out.h" ]; then pass=$((pass + 1)); else fail=$((fail + 1)); echo "FAIL: a failed save wrote its output"; fi
expect 1 "vehicle save into a missing directory" -- "$AUVSIM" vehicle save "$V" "$T/no/such/dir/v.h"
grep_in err "no/such/dir/v\.h: cannot save" "failed save names the path"

# --- terrain ---
# auvsim terrain info / mesh (docs/terrain.md): a text grid, a corrupt one,
# a VTRA mesh of the built-in bay written as OBJ, a bad horizon.
cat >"$T/g.grid" <<'GRID'
auvsim-grid 1
cols 4
rows 3
dx 50
dy 25
data
-10 -11 -12 -13
-20 -21 -22 -23
-30 -31 -32 5
GRID
expect 0 "terrain info a text grid" -- "$AUVSIM" terrain info "$T/g.grid"
grep_in out "^format: text$" "terrain info prints the format"
grep_in out "^grid: 4 x 3 posts" "terrain info prints the size"
grep_in out "^spacing: 50\.000 m east x 25\.000 m north$" "terrain info prints the spacing"
grep_in out "^z range: elevation -32\.00 \.\. 5\.00 m" "terrain info prints the z range"
grep_in out "^land: 1 posts" "terrain info counts the land posts"
grep_in out "^rows: stored north first, flipped" "terrain info says the rows were flipped"
printf 'auvsim-grid 1\ncols 4\nrows 3\ndx 50\ndy 50\ndata\n1 2 3 4\n5 x 7 8\n' >"$T/bad.grid"
expect 1 "terrain info a corrupt grid" -- "$AUVSIM" terrain info "$T/bad.grid"
grep_in err "bad\.grid:8: bad number 'x'$" "corrupt grid message names file and line"
printf 'auvsim-grid 1\ncols 4\nrows 3\ndx 50\ndy 50\ndata\n1 2 3 4\n' >"$T/short.grid"
expect 1 "terrain info a truncated grid" -- "$AUVSIM" terrain info "$T/short.grid"
grep_in err "short\.grid:[0-9]+: truncated" "truncated grid message names file and line"
expect 1 "terrain info a missing file" -- "$AUVSIM" terrain info "$T/none.grid"
grep_in err "none\.grid: " "missing grid message names the file"
expect 0 "terrain mesh of the bay as OBJ" -- "$AUVSIM" terrain mesh --terrain bay --horizon 512 --levels 5 --at 0,0 --obj "$T/m.obj"
grep_in out "^vertices: 16384$" "terrain mesh prints the vertex count"
grep_in out "^formula: r0\^2 \(3L\+1\) = 16384 \(exact\)$" "terrain mesh prints the formula"
grep_in out "^triangles: [0-9]+$" "terrain mesh prints the triangle count"
ntri=$(sed -n 's/^triangles: //p' "$T/out")
nv=$(grep -c '^v ' "$T/m.obj")
if [ "$nv" = 16384 ]; then pass=$((pass + 1)); else fail=$((fail + 1)); echo "FAIL: OBJ has $nv v lines, wanted 16384"; fi
# faces: three 1-based indices each, all within the vertex list, one per triangle
if awk -v nv="$nv" -v nt="$ntri" '
  /^f / { nf++; if (NF != 4) bad++; for (i = 2; i <= 4; i++) if ($i !~ /^[0-9]+$/ || $i < 1 || $i > nv) bad++;
          if ($2 == 1 || $3 == 1 || $4 == 1) one++ }
  END { exit !(nf == nt && nf > 0 && bad == 0 && one > 0) }' "$T/m.obj"; then
  pass=$((pass + 1)); else fail=$((fail + 1)); echo "FAIL: OBJ faces are not $ntri triangles of 1-based indices"; fi
expect 2 "terrain mesh with a horizon that is not a power of two" -- "$AUVSIM" terrain mesh --terrain bay --horizon 500 --levels 5 --at 0,0
grep_in err "powers of two" "bad horizon message"
expect 2 "terrain mesh without --at" -- "$AUVSIM" terrain mesh --terrain bay --horizon 512 --levels 5
# terrain mesh over a paged mosaic (two ESRI ASCII files side by side): only
# the region around the observer is made from the cells (docs/terrain.md)
mkdir -p "$T/tiles"
for k in 0 1; do
  awk -v k=$k 'BEGIN { printf "ncols 40\nnrows 40\nxllcorner %d\nyllcorner 0\ncellsize 10\n", 400 * k;
    for (r = 0; r < 40; r++) { for (c = 0; c < 40; c++) printf "%d ", -100 - (40 * k + c) % 17 - r % 5; printf "\n" } }' >"$T/tiles/t$k.asc"
done
if "$AUVSIM" terrain info "tiles:$T/tiles" >/dev/null 2>"$T/gdal.err" || ! grep -q "needs GDAL" "$T/gdal.err"; then
  expect 0 "terrain mesh of a paged mosaic" -- "$AUVSIM" terrain mesh --terrain "tiles:$T/tiles" --horizon 16 --levels 2 --at 0,100 --obj "$T/tm.obj"
  grep_in out "^region: [0-9]+ x 40 posts of the mosaic from post row 0 col [1-9][0-9]*, made from its cells" "terrain mesh of tiles:DIR reads a region"
  grep_in out "^vertices: 448$" "terrain mesh of tiles:DIR: the whole mesh"
  expect 1 "terrain mesh of a missing mosaic" -- "$AUVSIM" terrain mesh --terrain "tiles:$T/nosuch" --horizon 16 --levels 2 --at 0,0
  grep_in err "tiles:.*nosuch: not a readable directory" "a missing mosaic's message"
fi
expect 2 "terrain unknown subcommand" -- "$AUVSIM" terrain frob

# --- constraints ---
# auvsim run --world (docs/constraints.md): every world runs; a vehicle
# driven at the pool's north wall stays inside it, and its contact is in
# the event log; steps beyond what the contacts allow are refused.
cat >"$T/wall.tape" <<'TAPE'
# auvsim tape 1
init x=10 z=1.2 u=1.8 rpm=1500
end 20
TAPE
for w in sea pool bay; do
  expect 0 "run --world $w" -- "$AUVSIM" run --tape "$T/wall.tape" --world $w --dt 0.05 --csv "$T/w_$w.csv" --events "$T/ev_$w.csv"
done
grep_in out "contacts \(" "run summary counts contacts"
# a paged world's look-ahead and misses (docs/terrain.md, "Look-ahead in batch runs")
expect 0 "run --world bay --verbose" -- "$AUVSIM" run --tape "$T/wall.tape" --world bay --dt 0.05 --csv "$T/w_bay_v.csv" --verbose
grep_in err "bay: terrain pager: [0-9]+ cells loaded \([0-9]+ queued ahead of the vehicle, 0 failed\).*[0-9]+ floor reads found their cell absent" "run --verbose: the pager's counts"
cmp -s "$T/w_bay.csv" "$T/w_bay_v.csv"
if [ $? = 0 ]; then pass=$((pass + 1)); else fail=$((fail + 1)); echo "FAIL: run --world bay: --verbose changed the CSV"; fi
grep_in out "^clipped commands: 0" "run summary counts clipped commands"
head -1 "$T/ev_pool.csv" >"$T/evh"
grep_in evh "^t,vehicle,x,y,z,normal_speed,material,feature,depth,force$" "event log header"
grep_in ev_pool.csv ",concrete,north wall," "pool wall contact logged"
awk -F, 'NR > 1 && ($2 > 18.288 + 2.65 + 0.25) { bad = 1 } END { exit bad }' "$T/w_pool.csv"
if [ $? = 0 ]; then pass=$((pass + 1)); else fail=$((fail + 1)); echo "FAIL: the vehicle left the pool"; fi
expect 2 "run --world pool --dt 0.5 refused" -- "$AUVSIM" run --tape "$T/wall.tape" --world pool --dt 0.5
grep_in err "need dt <= 0.1 s" "dt limit message"
expect 2 "run --world nowhere" -- "$AUVSIM" run --tape "$T/wall.tape" --world nowhere
expect 1 "run --world terrain:missing" -- "$AUVSIM" run --tape "$T/wall.tape" --world terrain:"$T/none.asc"
printf '# auvsim tape 1\ninit z=5 u=1 rpm=800\n1.0 rudder=30 rpm=2000\nend 3\n' >"$T/clip.tape"
expect 0 "run a clipping tape" -- "$AUVSIM" run --tape "$T/clip.tape" --world sea
grep_in out "^clipped commands: 2" "clipped commands counted"

# --- frames ---
# auvsim bench frames --quick (issue 7): headless frame-rate table of the
# thesis's Fig 4.6 on a few cells, a CSV with the fixed leading columns and
# a PNG plot beside it.
MESA_SHADER_CACHE_DISABLE=true expect 0 "bench frames --quick" -- "$AUVSIM" bench frames --quick --csv "$T/bf.csv"
grep_in out "1990 SGI" "bench frames table beside the 1990 figures"
grep_in out "^plot: " "bench frames says where the plot is"
grep_in out "^# ratio frames/256/5/ceiling_fraction [0-9.]+ " "bench frames ceiling fraction line for bench/repeat.sh"
head -1 "$T/bf.csv" >"$T/bfh"
grep_in bfh "^horizon,levels,max_res,culling,vertices,triangles,fps" "bench frames CSV header"
grep_in bf.csv "^256,5,1,0,4096," "bench frames H 256 L 5 has the formula's 4096 vertices"
if [ -s "$T/bf.png" ] && [ "$(head -c 8 "$T/bf.png" | od -An -tx1 | tr -d ' \n')" = "89504e470d0a1a0a" ]; then
  pass=$((pass + 1)); else fail=$((fail + 1)); echo "FAIL: bench frames plot $T/bf.png is not a PNG"; fi
expect 2 "bench frames --size bad" -- "$AUVSIM" bench frames --quick --size 12by7

finish cli
