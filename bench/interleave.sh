# SPDX-License-Identifier: MIT
# Sourced (bash) by the interleaved throughput scripts (worlds_throughput.sh,
# stress_throughput.sh): a temporary directory $T, removed at exit, holding
# $T/samples, one line a run: KEY SIDE ROUND VALUE [more columns]; and the
# statistics both print from it.

T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT

# load WHEN: "# load WHEN: <uptime>", the machine's load beside the figures.
load() { echo "# load $1: $(uptime)"; }

# median: the median of the numbers on stdin, one a line.
median() {
  sort -g | awk '{a[NR]=$1} END {print (NR % 2) ? a[(NR+1)/2] : (a[NR/2] + a[NR/2+1]) / 2}'
}

# samples KEY SIDE [COLUMN]: that column (default 4, the value) of KEY's
# runs by SIDE, in round order.
samples() {
  awk -v k="$1" -v s="$2" -v c="${3:-4}" '$1 == k && $2 == s {print $c}' "$T/samples"
}

# round_ratios KEY NUM DEN: round by round NUM's value / DEN's, sorted (the
# rounds where DEN's is not positive left out): both sides of a ratio
# measured minutes, not hours, apart, so that the machine's drift cancels.
round_ratios() {
  paste <(samples "$1" "$2") <(samples "$1" "$3") | awk '$2 > 0 {print $1 / $2}' | sort -g
}

# interleave ROUNDS A B RUN [KEY...]: round by round and, within a round,
# KEY by KEY (once, with KEY empty, when none is named), `RUN BIN SIDE ROUND
# KEY` with the binary under test (A, side "test") and then the baseline
# (B, side "base"; left out when B is empty): A B A B ..., so that the
# machine's drift cancels in the ratios. Stops at the first RUN that fails.
interleave() {
  local rounds=$1 a=$2 b=$3 run=$4
  shift 4
  local keys=("$@")
  [ ${#keys[@]} = 0 ] && keys=("")
  local r key
  for r in $(seq "$rounds"); do
    for key in "${keys[@]}"; do
      "$run" "$a" test "$r" "$key" || return 1
      if [ -n "$b" ]; then "$run" "$b" base "$r" "$key" || return 1; fi
    done
  done
}
