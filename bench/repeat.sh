#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# bench/repeat.sh BENCH [ARGS...]: runs `auvsim bench BENCH ARGS...` twice,
# back to back, and sets every ratio figure of the two runs side by side (the
# "# ratio KEY ..." lines each benchmark prints beside its table), with their
# difference in per cent of the smaller, and PASS where it is at most LIMIT
# (10, issue 15 item 3) for every ratio, FAIL otherwise (exit 1). A ratio
# marked "loaded" in either run (fewer than 3 undisturbed rounds: the machine
# was busy) is compared all the same and flagged. "# figure KEY ..." lines
# (a CPU time, a build time: figures compared between runs that are not
# ratios) are compared the same way. Environment: AUVSIM (the
# binary, default build/auvsim), LIMIT (per cent), KEEP (a directory to keep
# both runs' output in), CMD (a command line run twice instead of `auvsim
# bench BENCH ARGS`, e.g. bench/api_bench.py; BENCH then only names it).
set -u
if [ $# -lt 1 ]; then
    echo "usage: bench/repeat.sh BENCH [ARGS...]   (e.g. bench/repeat.sh engine --quick)" >&2
    exit 2
fi
AUVSIM=${AUVSIM:-build/auvsim}
LIMIT=${LIMIT:-10}
if [ ! -x "$AUVSIM" ]; then
    echo "bench/repeat.sh: $AUVSIM is not an executable (set AUVSIM)" >&2
    exit 2
fi
dir=${KEEP:-$(mktemp -d /tmp/auvsim-repeat-XXXXXX)}
mkdir -p "$dir"
for run in 1 2; do
    echo "run $run: $AUVSIM bench $* (load average $(cut -d' ' -f1-3 /proc/loadavg))" >&2
    if [ -n "${CMD:-}" ]; then
        bash -c "$CMD" > "$dir/run$run.txt" 2> "$dir/run$run.err"
    else
        "$AUVSIM" bench "$@" > "$dir/run$run.txt" 2> "$dir/run$run.err"
    fi
    if [ $? -ne 0 ]; then
        echo "bench/repeat.sh: run $run failed:" >&2
        cat "$dir/run$run.err" >&2
        exit 2
    fi
done
echo "# bench/repeat.sh: auvsim bench $* twice; load average at the end $(cut -d' ' -f1-3 /proc/loadavg); output in $dir"
for run in 1 2; do
    grep -E '^# (load average at the end|[0-9]+ samples)' "$dir/run$run.txt" | sed "s/^# /# run $run: /"
    grep -E '^ +[0-9]+ samples' "$dir/run$run.txt" |
        awk -v r="$run" '{ s += $1; a += $3; d += $(NF-2) } END { if (NR) printf "# run %s: %d samples, %d measured again, %d kept disturbed\n", r, s, a, d }'
done
awk -v limit="$LIMIT" '
    FNR == 1 { run++ }
    /^# (ratio|figure) / {
        key = $3
        if (!(key in seen)) { seen[key] = 1; order[++n] = key }
        val[run, key] = $4; spread[run, key] = $5; clean[run, key] = $8
        loaded[run, key] = ($9 == "loaded")
    }
    END {
        printf "%-40s %10s %8s %7s %10s %8s %7s %8s %s\n", "ratio", "run 1", "spread", "clean",
               "run 2", "spread", "clean", "diff %", "verdict"
        fail = 0; compared = 0
        for (i = 1; i <= n; i++) {
            k = order[i]
            if (!((1, k) in val) || !((2, k) in val)) {
                printf "%-40s missing in run %d\n", k, (1, k) in val ? 2 : 1; fail++; continue
            }
            a = val[1, k]; b = val[2, k]; lo = a < b ? a : b
            d = lo > 0 ? 100 * (a > b ? a - b : b - a) / lo : (a == b ? 0 : 1e9)
            v = d <= limit ? "PASS" : "FAIL"
            if (v == "FAIL") fail++
            compared++
            note = (loaded[1, k] || loaded[2, k]) ? " (loaded)" : ""
            printf "%-40s %10.4f %8s %7s %10.4f %8s %7s %8.1f %s%s\n", k, a, spread[1, k], clean[1, k],
                   b, spread[2, k], clean[2, k], d, v, note
        }
        if (compared == 0) { print "no ratio lines found: FAIL"; exit 1 }
        printf "%d ratios, %d within %s %%, %d not: %s\n", compared, compared - fail, limit, fail,
               fail ? "FAIL" : "PASS"
        exit fail ? 1 : 0
    }' "$dir/run1.txt" "$dir/run2.txt"
