#!/usr/bin/env bash
# Bad input as fuzzing found it (issue 18, tests/fuzz-cases/README.md), and
# the rest of the issue's list that needs no file: every case exits 1 with
# one line on stderr naming the file (and line), within bounded memory,
# leaving nothing behind; long lines read; failed writes leave no file.
# Usage: test_fuzz_cases.sh AUVSIM_BINARY SOURCE_DIR
set -u
AUVSIM=$(realpath "$1")
SRC=$2
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
pass=0
fail=0
ok() { pass=$((pass + 1)); }
bad() { fail=$((fail + 1)); echo "FAIL: $*"; }

# A 1 GiB address-space limit bounds the memory of every case, where the
# build allows one (sanitizer builds reserve terabytes of shadow memory).
MEMLIMIT=""
if (ulimit -v 1048576 && "$AUVSIM" --help) >/dev/null 2>&1; then MEMLIMIT=1048576; fi
# run_case RC PATTERN DIR -- command...: in DIR (a copy of the cases), with
# a hang guard of 60 s (not a timing test: the cases finish in well under a
# second in a Release build), wants exit RC, one stderr line matching
# PATTERN, and DIR's listing unchanged afterwards.
run_case() {
  local want=$1 pat=$2 dir=$3
  shift 4
  local before after rc
  before=$(ls -A "$dir")
  (cd "$dir" && if [ -n "$MEMLIMIT" ]; then ulimit -v $MEMLIMIT; fi
   exec timeout 60 "$@") >"$T/out" 2>"$T/err"
  rc=$?
  after=$(ls -A "$dir")
  local what="$*"
  [ "$rc" = "$want" ] && ok || { bad "$what: exit $rc, wanted $want"; sed 's/^/  /' "$T/err" | head -5; }
  if [ "$want" != 0 ]; then
    [ "$(wc -l <"$T/err")" = 1 ] && ok || { bad "$what: stderr is not one line"; sed 's/^/  /' "$T/err" | head -5; }
    grep -qE -- "$pat" "$T/err" && ok || { bad "$what: /$pat/ not on stderr"; sed 's/^/  /' "$T/err" | head -3; }
  fi
  [ "$before" = "$after" ] && ok || bad "$what: left files behind: $(diff <(echo "$before") <(echo "$after") | tr '\n' ' ')"
}

C="$T/cases"
cp -r "$SRC/tests/fuzz-cases" "$C"
rm -f "$C/README.md"

# --- the cases of shared/fuzz-cases ---
run_case 1 '^esri_ncols_wrap\.asc:1: ncols 4294967298: must be a whole number' "$C" -- "$AUVSIM" terrain info esri_ncols_wrap.asc
run_case 1 '^esri_key_trailing\.asc:4: yllcorner: characters after the number' "$C" -- "$AUVSIM" terrain info esri_key_trailing.asc
run_case 1 '^void_fill_2000\.tif: only 1 of 4000000 posts hold data' "$C" -- "$AUVSIM" terrain info void_fill_2000.tif
run_case 1 '^sparse_20000\.tif: declares 20000 x 20000 posts' "$C" -- "$AUVSIM" terrain info sparse_20000.tif
run_case 1 '^tape_end_1e17\.tape:2: end 1e17 s is beyond the longest tape' "$C" -- "$AUVSIM" run --tape tape_end_1e17.tape
run_case 1 '^tape_u_1e300\.tape:1: u=1e300 is beyond' "$C" -- "$AUVSIM" run --tape tape_u_1e300.tape
run_case 1 '^text_geo_nan\.grid:4: geographic needs .* finite' "$C" -- "$AUVSIM" terrain info text_geo_nan.grid
run_case 1 '^text_geo_lat100\.grid:4: geographic: latitude 100' "$C" -- "$AUVSIM" terrain info text_geo_lat100.grid
run_case 1 '^raw_inf\.f32\.hdr:3: geographic needs .* finite' "$C" -- "$AUVSIM" terrain info raw_inf.f32
run_case 1 '^gdal_cellsize_inf\.asc:5: cellsize: not a finite number' "$C" -- "$AUVSIM" terrain info gdal_cellsize_inf.asc
run_case 1 '^esri_builtin_cellsize_1e308\.asc:5: georeference: ' "$C" -- "$AUVSIM" terrain info esri_builtin_cellsize_1e308.asc
# --- found by the fuzzers of fuzz/ (tests/fuzz-cases/README.md) ---
run_case 1 '^fuzz_text_grid_depth_1e35\.grid: the post at row 0 from the south, column 1 from the west is 141000 m: beyond the 100000 m' "$C" -- "$AUVSIM" terrain info fuzz_text_grid_depth_1e35.grid
run_case 1 '^fuzz_esri_depth_inf\.asc: the post at row 0 from the south, column 1 from the west is 5\.88889e\+37 m: beyond' "$C" -- "$AUVSIM" terrain info fuzz_esri_depth_inf.asc
run_case 1 '^fuzz_mission_ctl\.mission:1: \\x03: the mission must begin with a start line' "$C" -- "$AUVSIM" mission check fuzz_mission_ctl.mission
run_case 1 "^fuzz_mission_nav_ctl\\.mission:2: navigation: 'tr\\\\x08u': use dead-reckoning" "$C" -- "$AUVSIM" mission check fuzz_mission_nav_ctl.mission
run_case 1 "^fuzz_mission_fault_ctl\\.mission:2: fault: kind='stern\\\\x08jam': unknown" "$C" -- "$AUVSIM" mission check fuzz_mission_fault_ctl.mission
# Each case with run --world terrain:F refused the same way (it used to fly
# as if there were no floor).
printf 'init z=5 u=1\nend 1\n' >"$T/short.tape"
for f in text_geo_nan.grid text_geo_lat100.grid raw_inf.f32 gdal_cellsize_inf.asc esri_builtin_cellsize_1e308.asc; do
  run_case 1 "${f//./\\.}" "$C" -- "$AUVSIM" run --tape "$T/short.tape" --world "terrain:$f"
done

# --- bounds without a file from the list ---
printf 'init u=1\nend 1e6\n' >"$C/long.tape"
run_case 1 '^long\.tape: the tape.s 1e\+06 s at --dt 0\.0001 s is 1e\+10 steps: more than a run takes' "$C" -- "$AUVSIM" run --tape long.tape --dt 0.0001
run_case 2 '^auvsim run: --duration 1e\+300: must be from 0 to 1e\+07 s' "$C" -- "$AUVSIM" run --tape long.tape --duration 1e300
rm -f "$C/long.tape"
printf 'init u=1\n1e300 rudder=1\n' >"$C/t.tape"
run_case 1 '^t\.tape:2: time 1e300 s is beyond the longest tape' "$C" -- "$AUVSIM" run --tape t.tape
printf 'auvsim-grid 1\ncols 200001\nrows 2\ndx 1\ndy 1\ndata\n' >"$C/t.grid"
run_case 1 '^t\.grid:2: cols must be a whole number from 2 to 200000' "$C" -- "$AUVSIM" terrain info t.grid
printf 'auvsim-grid 1\ncols 20000\nrows 20000\ndx 1\ndy 1\ndata\n1 2\n' >"$C/t.grid"
run_case 1 '^t\.grid:6: 20000 x 20000 posts cannot be in a file of [0-9]+ bytes' "$C" -- "$AUVSIM" terrain info t.grid
printf 'auvsim-grid 1\ncols 2\nrows 2\ndx 1e300\ndy 1\ndata\n1 2\n3 4\n' >"$C/t.grid"
run_case 1 '^t\.grid:6: dx 1e\+300 m, dy 1 m: the post spacing must be from 1 mm to 1000 km' "$C" -- "$AUVSIM" terrain info t.grid
printf 'ncols 2.5\nnrows 2\nxllcorner 0\nyllcorner 0\ncellsize 30\n1 2\n3 4\n' >"$C/t.asc"
run_case 1 '^t\.asc:1: ncols 2\.5: must be a whole number' "$C" -- "$AUVSIM" terrain info t.asc
rm -f "$C/t.tape" "$C/t.grid" "$C/t.asc"

# Control bytes from the file are escaped: the message stays one line.
printf 'init u=1 \x1a\r\nend 5\n' >"$C/ctl.tape"
run_case 1 "^ctl\\.tape:1: expected key=value, found '\\\\x1a'" "$C" -- "$AUVSIM" run --tape ctl.tape
printf 'init u=1\n5 rud\rder=1\n' >"$C/ctl.tape"
run_case 1 "^ctl\\.tape:2: unknown key 'rud\\\\rder'" "$C" -- "$AUVSIM" run --tape ctl.tape
rm -f "$C/ctl.tape"

# --- lines of any length: a valid grid 20000 columns wide (a line of 40 kB
# in the text grid, the ESRI grid and the .hdr's comment) ---
awk 'BEGIN { printf "auvsim-grid 1\n#"; for (i = 0; i < 7000; i++) printf "0123456789";
  printf "\ncols 20000\nrows 2\ndx 10\ndy 10\ndata\n";
  for (r = 0; r < 2; r++) { for (c = 0; c < 20000; c++) printf "%s-%d", c ? " " : "", 100 + (c % 7); printf "\n" } }' >"$T/wide.grid"
expect_wide() {
  "$AUVSIM" terrain info "$1" >"$T/out" 2>"$T/err" && grep -q "grid: 20000 x 2 posts" "$T/out" && ok ||
    { bad "wide grid $1 not read"; head -3 "$T/err"; }
}
expect_wide "$T/wide.grid"
awk 'BEGIN { printf "ncols 20000\nnrows 2\nxllcorner 0\nyllcorner 0\ncellsize 10\n";
  for (r = 0; r < 2; r++) { for (c = 0; c < 20000; c++) printf "%s-%d", c ? " " : "", 100 + (c % 7); printf "\n" } }' >"$T/wide.asc"
expect_wide "$T/wide.asc"
awk 'BEGIN { for (i = 0; i < 40000; i++) printf "%c%c%c%c", 0, 0, 200, 194 }' >"$T/wide.f32"
awk 'BEGIN { printf "#"; for (i = 0; i < 7000; i++) printf "0123456789";
  printf "\ncols 20000\nrows 2\ndx 10\ndy 10\n" }' >"$T/wide.f32.hdr"
expect_wide "$T/wide.f32"

# A mission: a 70 kB comment line and a 40 kB name line read (the name kept
# to its first 127 characters); a control byte in a word is escaped.
awk 'BEGIN { printf "# auvsim mission 1\n#"; for (i = 0; i < 7000; i++) printf "0123456789";
  printf "\nname "; for (i = 0; i < 4000; i++) printf "abcdefghij";
  printf "\nstart z=5 u=1.5\ngoto x=100 y=0 z=5\n" }' >"$T/wide.mission"
"$AUVSIM" mission check "$T/wide.mission" >"$T/out" 2>"$T/err" && grep -q '"abcdefghij.*": 1 flown items' "$T/out" && ok ||
  { bad "long mission lines not read"; head -3 "$T/err"; }
printf '# auvsim mission 1\nstart z=5 u=1.5\ngoto x=100 y=0 z=5 spe\033ed=2\n' >"$C/ctl.mission"
run_case 1 "^ctl\\.mission:3: goto: unknown key 'spe\\\\x1bed'" "$C" -- "$AUVSIM" mission check ctl.mission
rm -f "$C/ctl.mission"

# --- outputs through a temporary file: a write that fails (a file size
# limit, as a full disk) leaves the old file as it was and nothing else ---
W="$T/w"
mkdir -p "$W"
awk 'BEGIN { printf "auvsim-grid 1\ncols 257\nrows 257\ndx 20\ndy 20\ndata\n";
  for (r = 0; r < 257; r++) { for (c = 0; c < 257; c++) printf "%s%d", c ? " " : "", -50 - (r + c) % 13; printf "\n" } }' >"$T/mesh.grid"
printf 'init z=20 u=1.5 rpm=1000\n1 rudder=10\nend 60\n' >"$T/csv.tape"
for out in csv obj; do
  echo old >"$W/out.$out"
  if [ $out = csv ]; then cmd=("$AUVSIM" run --tape "$T/csv.tape" --csv "$W/out.csv" --csv-every 0.01)
  else cmd=("$AUVSIM" terrain mesh --terrain "$T/mesh.grid" --horizon 128 --levels 3 --at 0,0 --obj "$W/out.obj"); fi
  # SIGXFSZ ignored: the write fails with EFBIG, as on a full disk.
  (trap '' XFSZ; ulimit -f 16; exec "${cmd[@]}") >"$T/out" 2>"$T/err"
  rc=$?
  [ "$rc" = 1 ] && ok || { bad "$out write beyond ulimit -f: exit $rc, wanted 1"; head -3 "$T/err"; }
  grep -q "out\.$out" "$T/err" && ok || { bad "$out write failure does not name the file"; head -3 "$T/err"; }
  [ "$(cat "$W/out.$out")" = old ] && ok || bad "$out: the old file was overwritten by a failed write"
  [ "$(ls -A "$W")" = "out.$out" ] && ok || bad "$out: left behind: $(ls -A "$W" | tr '\n' ' ')"
  rm -f "$W/out.$out"
  # and without the limit, the file is written whole, with nothing beside it
  "${cmd[@]}" >"$T/out" 2>"$T/err" && [ "$(ls -A "$W")" = "out.$out" ] && [ "$(wc -l <"$W/out.$out")" -gt 100 ] &&
    ok || { bad "$out not written"; head -3 "$T/err"; }
  rm -f "$W/out.$out"
done

echo "fuzz-cases: $pass passed, $fail failed"
[ "$fail" = 0 ]
