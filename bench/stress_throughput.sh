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
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
echo "# stress throughput: auvsim stress $ARGS --world W, $ROUNDS rounds interleaved"
echo "# test: $A${B:+; baseline: $B}"
echo "# load before: $(uptime)"
for r in $(seq "$ROUNDS"); do
  for w in $WORLDS; do
    for side in test base; do
      bin=$A; [ "$side" = base ] && bin=$B
      [ -z "$bin" ] && continue
      "$bin" stress $ARGS --world "$w" >"$T/out" 2>/dev/null
      rc=$?
      rate=$(awk '$1 == "1" && NF >= 6 {print $6; exit}' "$T/out")
      digest=$(awk '/^state digest:/ {print $3}' "$T/out")
      echo "$w $side $r ${rate:-0} ${digest:-none} $rc" >>"$T/samples"
    done
  done
done
echo "# load after: $(uptime)"
printf "%-8s %-9s %16s %22s %18s %s\n" world binary "vehicle-steps/s" "spread (min..max)" "digest" "exit"
for w in $WORLDS; do
  for side in test base; do
    grep -q "^$w $side " "$T/samples" || continue
    awk -v w="$w" -v s="$side" '$1 == w && $2 == s {print $4}' "$T/samples" | sort -n >"$T/v"
    n=$(wc -l <"$T/v")
    med=$(awk -v n="$n" '{a[NR]=$1} END {print (n % 2) ? a[(n+1)/2] : (a[n/2] + a[n/2+1]) / 2}' "$T/v")
    lo=$(head -1 "$T/v"); hi=$(tail -1 "$T/v")
    dig=$(awk -v w="$w" -v s="$side" '$1 == w && $2 == s {print $5}' "$T/samples" | sort -u | tr '\n' ' ')
    ex=$(awk -v w="$w" -v s="$side" '$1 == w && $2 == s {print $6}' "$T/samples" | sort -u | tr '\n' ' ')
    printf "%-8s %-9s %16.0f %10.0f..%-10.0f %18s %s\n" "$w" "$side" "$med" "$lo" "$hi" "$dig" "$ex"
  done
  if [ -n "$B" ]; then
    paste <(awk -v w="$w" '$1 == w && $2 == "test" {print $4}' "$T/samples") \
          <(awk -v w="$w" '$1 == w && $2 == "base" {print $4}' "$T/samples") |
      awk '$2 > 0 {print $1 / $2}' | sort -n >"$T/r"
    n=$(wc -l <"$T/r")
    med=$(awk -v n="$n" '{a[NR]=$1} END {print (n % 2) ? a[(n+1)/2] : (a[n/2] + a[n/2+1]) / 2}' "$T/r")
    printf "%-8s %-9s %15.2fx %10.2f..%-10.2f (per-round ratio test/baseline)\n" "$w" ratio \
      "$med" "$(head -1 "$T/r")" "$(tail -1 "$T/r")"
  fi
done
