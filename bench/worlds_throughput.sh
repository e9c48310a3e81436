#!/usr/bin/env bash
# Issue 21's world table (one vehicle, rk4, dt 0.01 s, 200,000 steps a
# world: open, sea, pool, bay far above the floor and cruising near it),
# two binaries measured interleaved: round by round `auvsim bench worlds` of
# the binary under test, then of the baseline (A B A B ...), so that the
# machine's drift cancels in the ratios. Prints per world the median us/step
# and steps/s of each binary with the spread (least..most over the rounds),
# its cost relative to the sea's (the median over the runs of bench worlds'
# own interleaved "x sea", which the machine's drift does not move), and the
# median per-round ratio baseline/test (the speed-up) with its spread; the
# load (uptime) before and after.
#
# Usage: bench/worlds_throughput.sh AUVSIM BASELINE_AUVSIM   (ROUNDS, default 3)
set -u
A=${1:?usage: worlds_throughput.sh AUVSIM BASELINE_AUVSIM}
B=${2:?usage: worlds_throughput.sh AUVSIM BASELINE_AUVSIM}
ROUNDS=${ROUNDS:-3}
. "$(dirname "${BASH_SOURCE[0]}")/interleave.sh"
echo "# worlds: auvsim bench worlds, test and baseline interleaved, $ROUNDS rounds (each run 7 rounds of 200,000 steps a world)"
echo "# test: $A; baseline: $B"
load before
# one run of BIN: a sample line per world (its us/step and "x sea")
bench_worlds() {
  local bin=$1 side=$2 r=$3
  "$bin" bench worlds --csv "$T/w.csv" >/dev/null 2>&1 || { echo "$bin bench worlds failed"; return 1; }
  # world,us_per_step,... ; the world names are quoted and have commas.
  awk -F'"' -v s="$side" -v r="$r" 'NR > 1 {split($3, f, ","); gsub(/ /, "_", $2); print $2, s, r, f[2], f[4]}' \
    "$T/w.csv" >>"$T/samples"
}
interleave "$ROUNDS" "$A" "$B" bench_worlds || exit 1
load after
printf "%-30s %-6s %10s %18s %12s %8s\n" world binary "us/step" "spread (min..max)" "steps/s" "x sea"
for w in $(awk '{print $1}' "$T/samples" | awk '!seen[$0]++'); do
  for side in test base; do
    samples "$w" "$side" | sort -g >"$T/v"
    med=$(median <"$T/v")
    xs=$(samples "$w" "$side" 5 | median)
    printf "%-30s %-6s %10.3f %8.3f..%-8.3f %12.0f %7.2fx\n" "$w" "$side" "$med" "$(head -1 "$T/v")" \
      "$(tail -1 "$T/v")" "$(awk -v m="$med" 'BEGIN {print 1e6 / m}')" "$xs"
  done
  round_ratios "$w" base test >"$T/r"
  med=$(median <"$T/r")
  printf "%-30s %-6s %9.2fx %8.2f..%-8.2f (per-round speed-up, baseline us / test us)\n" "$w" ratio \
    "$med" "$(head -1 "$T/r")" "$(tail -1 "$T/r")"
done
