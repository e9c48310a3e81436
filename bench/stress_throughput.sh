#!/usr/bin/env bash
# Stress-test throughput (vehicle-steps/s) per world, measured interleaved:
# round by round, every world with the binary under test and, when given, a
# baseline binary (A B A B ...), so that the machine's drift cancels in the
# ratios. Prints the median throughput with its spread per world and binary,
# the median ratio test/baseline with its spread, the load (uptime) before
# and after, and the digests (which must agree wherever the change only
# skips work that produced no force).
#
# Usage: bench/stress_throughput.sh AUVSIM [BASELINE_AUVSIM]
#   ROUNDS (default 3), WORLDS (default "sea bay pool"), STRESS_ARGS
#   (default "--vehicles 200 --seconds 600 --seed 3", issue 21's command).
set -u
A=${1:?usage: stress_throughput.sh AUVSIM [BASELINE_AUVSIM]}
B=${2:-}
ROUNDS=${ROUNDS:-3}
WORLDS=${WORLDS:-"sea bay pool"}
ARGS=${STRESS_ARGS:-"--vehicles 200 --seconds 600 --seed 3"}
. "$(dirname "${BASH_SOURCE[0]}")/interleave.sh"
echo "# stress throughput: auvsim stress $ARGS --world W, $ROUNDS rounds interleaved"
echo "# test: $A${B:+; baseline: $B}"
load before
# one run of BIN in world W: its throughput, digest and exit status
stress_world() {
  local bin=$1 side=$2 r=$3 w=$4 rc rate digest
  "$bin" stress $ARGS --world "$w" >"$T/out" 2>/dev/null
  rc=$?
  rate=$(awk '$1 == "1" && NF >= 6 {print $6; exit}' "$T/out")
  digest=$(awk '/^state digest:/ {print $3}' "$T/out")
  echo "$w $side $r ${rate:-0} ${digest:-none} $rc" >>"$T/samples"
}
# shellcheck disable=SC2086 # WORLDS is a list of names
interleave "$ROUNDS" "$A" "$B" stress_world $WORLDS
load after
printf "%-8s %-9s %16s %22s %18s %s\n" world binary "vehicle-steps/s" "spread (min..max)" "digest" "exit"
for w in $WORLDS; do
  for side in test base; do
    grep -q "^$w $side " "$T/samples" || continue
    samples "$w" "$side" | sort -g >"$T/v"
    med=$(median <"$T/v")
    lo=$(head -1 "$T/v"); hi=$(tail -1 "$T/v")
    dig=$(samples "$w" "$side" 5 | sort -u | tr '\n' ' ')
    ex=$(samples "$w" "$side" 6 | sort -u | tr '\n' ' ')
    printf "%-8s %-9s %16.0f %10.0f..%-10.0f %18s %s\n" "$w" "$side" "$med" "$lo" "$hi" "$dig" "$ex"
  done
  if [ -n "$B" ]; then
    round_ratios "$w" test base >"$T/r"
    med=$(median <"$T/r")
    printf "%-8s %-9s %15.2fx %10.2f..%-10.2f (per-round ratio test/baseline)\n" "$w" ratio \
      "$med" "$(head -1 "$T/r")" "$(tail -1 "$T/r")"
  fi
done
