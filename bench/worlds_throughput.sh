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
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
echo "# worlds: auvsim bench worlds, test and baseline interleaved, $ROUNDS rounds (each run 7 rounds of 200,000 steps a world)"
echo "# test: $A; baseline: $B"
echo "# load before: $(uptime)"
for r in $(seq "$ROUNDS"); do
  for side in test base; do
    bin=$A; [ "$side" = base ] && bin=$B
    "$bin" bench worlds --csv "$T/w.csv" >/dev/null 2>&1 || { echo "$bin bench worlds failed"; exit 1; }
    # world,us_per_step,... ; the world names are quoted and have commas.
    awk -F'"' -v s="$side" -v r="$r" 'NR > 1 {split($3, f, ","); gsub(/ /, "_", $2); print $2, s, r, f[2], f[4]}' \
      "$T/w.csv" >>"$T/samples"
  done
done
echo "# load after: $(uptime)"
printf "%-30s %-6s %10s %18s %12s %8s\n" world binary "us/step" "spread (min..max)" "steps/s" "x sea"
for w in $(awk '{print $1}' "$T/samples" | awk '!seen[$0]++'); do
  for side in test base; do
    awk -v w="$w" -v s="$side" '$1 == w && $2 == s {print $4}' "$T/samples" | sort -g >"$T/v"
    n=$(wc -l <"$T/v")
    med=$(awk -v n="$n" '{a[NR]=$1} END {print (n % 2) ? a[(n+1)/2] : (a[n/2] + a[n/2+1]) / 2}' "$T/v")
    xs=$(awk -v w="$w" -v s="$side" '$1 == w && $2 == s {print $5}' "$T/samples" | sort -g |
      awk '{a[NR]=$1} END {print (NR % 2) ? a[(NR+1)/2] : (a[NR/2] + a[NR/2+1]) / 2}')
    printf "%-30s %-6s %10.3f %8.3f..%-8.3f %12.0f %7.2fx\n" "$w" "$side" "$med" "$(head -1 "$T/v")" \
      "$(tail -1 "$T/v")" "$(awk -v m="$med" 'BEGIN {print 1e6 / m}')" "$xs"
  done
  paste <(awk -v w="$w" '$1 == w && $2 == "test" {print $4}' "$T/samples") \
        <(awk -v w="$w" '$1 == w && $2 == "base" {print $4}' "$T/samples") |
    awk '$1 > 0 {print $2 / $1}' | sort -g >"$T/r"
  n=$(wc -l <"$T/r")
  med=$(awk -v n="$n" '{a[NR]=$1} END {print (n % 2) ? a[(n+1)/2] : (a[n/2] + a[n/2+1]) / 2}' "$T/r")
  printf "%-30s %-6s %9.2fx %8.2f..%-8.2f (per-round speed-up, baseline us / test us)\n" "$w" ratio \
    "$med" "$(head -1 "$T/r")" "$(tail -1 "$T/r")"
done
