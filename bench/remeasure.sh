#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# bench/remeasure.sh [--quick]: every bench table of bench/README.md measured
# twice back to back through bench/repeat.sh (issue 15 item 3), and one
# summary line per table: PASS when every ratio and figure of the two runs
# agrees within LIMIT per cent (10 unless the part says otherwise), FAIL
# otherwise, with the ratios outside it named. Meant for an idle machine and
# a Release build:
#
#     cmake -S . -B build-rel -DCMAKE_BUILD_TYPE=Release && cmake --build build-rel
#     AUVSIM=build-rel/auvsim bench/remeasure.sh            # about 30 minutes idle
#     AUVSIM=build-rel/auvsim bench/remeasure.sh --quick    # about 5 minutes idle
#
# Environment: AUVSIM (the binary; its directory must also hold
# auvsim-api-bench and python/ for the api part, which is skipped
# otherwise), OUT (where every run's output is kept; default a new
# /tmp/auvsim-remeasure-* directory), ONLY (a space-separated list of parts to
# run, e.g. ONLY="engine frames").
#
# The summary is a Markdown table (stdout), ready to paste into
# bench/README.md; progress goes to stderr. Exit 1 when any part failed.
set -u
cd "$(dirname "$0")/.." || exit 2
quick=0
if [ "${1:-}" = "--quick" ]; then
    quick=1
elif [ $# -gt 0 ]; then
    echo "usage: bench/remeasure.sh [--quick]   (AUVSIM=build-rel/auvsim)" >&2
    exit 2
fi
AUVSIM=${AUVSIM:-build/auvsim}
if [ ! -x "$AUVSIM" ]; then
    echo "bench/remeasure.sh: $AUVSIM is not an executable (set AUVSIM to a Release build's auvsim)" >&2
    exit 2
fi
export AUVSIM
build=$(cd "$(dirname "$AUVSIM")" && pwd)
OUT=${OUT:-$(mktemp -d /tmp/auvsim-remeasure-XXXXXX)}
mkdir -p "$OUT"
export MESA_SHADER_CACHE_DISABLE=${MESA_SHADER_CACHE_DISABLE:-true}
q=""
[ "$quick" = 1 ] && q="--quick"
# The diagonal of the thesis's Fig 4.6 (H = 16 x 2^(L-1)): what --quick
# measures of `bench frames` (its own --quick is one round of 8 frames, too
# few to repeat), with the full number of rounds and frames.
diag="16/1,32/2,64/3,128/4,256/5,512/6,1024/7"

# part NAME LIMIT TIME COMMAND...: one table, run twice by bench/repeat.sh
# (TIME: what it took idle, for the reader). The command's words after the
# bench name are repeat.sh's.
fails=0
part() {
    local name=$1 limit=$2 est=$3
    shift 3
    if [ -n "${ONLY:-}" ] && ! [[ " $ONLY " == *" $name "* ]]; then
        return
    fi
    echo "[$(date -u +%H:%M:%S)] $name: $* (both runs, estimated for an idle machine: $est)" >&2
    local t0=$SECONDS
    KEEP="$OUT/$name" LIMIT=$limit bench/repeat.sh "$@" > "$OUT/$name.txt" 2> "$OUT/$name.err"
    local rc=$? took=$((SECONDS - t0))
    local last verdict detail
    last=$(tail -n 1 "$OUT/$name.txt")
    if [ $rc -eq 2 ]; then
        verdict=ERROR
        detail="a run failed: $(grep -v '^run ' "$OUT/$name.err" | head -n 1)"
    elif grep -q '^no ratio lines found' "$OUT/$name.txt"; then
        verdict=FAIL
        detail="no ratio lines in its output"
    else
        verdict=$(awk '{ print $NF }' <<< "$last")
        # "20 ratios, 18 within 10 %, 2 not: FAIL" -> "18 of 20 within 10 %"
        detail=$(awk '{ sub(/,$/, "", $2); printf "%s of %s within %s %%", $3, $1, $5 }' <<< "$last")
        local out
        out=$(awk '$9 == "FAIL" && $2 != "ratios," { printf "%s%s %s / %s (%s %%)", n++ ? "; " : "", $1, $2, $5, $8 }
                   / missing in run / { printf "%s%s missing", n++ ? "; " : "", $1 }' \
            "$OUT/$name.txt" | cut -c1-600)
        [ -n "$out" ] && detail="$detail; outside: $out"
        local loaded
        loaded=$(grep -c '(loaded)' "$OUT/$name.txt")
        [ "$loaded" -gt 0 ] && detail="$detail; $loaded marked loaded"
    fi
    [ "$verdict" = PASS ] || fails=$((fails + 1))
    local shown="bench/repeat.sh $*"
    [ -n "${CMD:-}" ] && shown="$CMD"
    [ -n "${AUVSIM_FRAMES_CELLS:-}" ] && shown="AUVSIM_FRAMES_CELLS=$AUVSIM_FRAMES_CELLS $shown"
    printf '| %s | `%s` | %s | %s | %dm%02ds |\n' "$name" "$shown" "$verdict" "$detail" \
        $((took / 60)) $((took % 60))
}

echo "# bench/remeasure.sh $q: every bench table twice (bench/repeat.sh), $(date -u '+%Y-%m-%d %H:%M UTC')"
echo "# binary: $AUVSIM; machine: $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //'), $(nproc) cores; load average at the start $(cut -d' ' -f1-3 /proc/loadavg); output in $OUT"
echo
echo "| table | command | verdict | ratios and figures of the two runs | time (both runs) |"
echo "|---|---|---|---|---:|"
start=$SECONDS
# Times are those of an idle 2-core EPYC VM (full / --quick); on a busy one
# they grow 2-5x.
if [ "$quick" = 1 ]; then
    part dynamics 10 "5 s" dynamics --quick
    part engine 10 "1.5 min" engine --quick
    part worlds 10 "15 s" worlds --quick
    part gnc 10 "10 s" gnc --quick
    part sonar 10 "10 s" sonar --quick
    part nav 10 "30 s" nav --quick
    part terrain 10 "20 s" terrain --quick
    part paging 10 "30 s" paging --quick
    AUVSIM_FRAMES_CELLS=$diag part frames 10 "3 min" frames --plot "$OUT/frames.png"
else
    part dynamics 10 "25 s" dynamics
    part engine 10 "5 min" engine
    part worlds 10 "1.5 min" worlds
    part gnc 10 "1 min" gnc
    part sonar 10 "1 min" sonar
    part nav 10 "3 min" nav
    part terrain 10 "1.5 min" terrain
    part paging 10 "1 min" paging
    part frames 10 "11 min" frames --plot "$OUT/frames.png"
fi
if [ -x "$build/auvsim-api-bench" ] && [ -d "$build/python" ]; then
    steps=50000
    [ "$quick" = 1 ] && steps=10000
    CMD="PYTHONPATH=$build/python python3 bench/api_bench.py --build $build --steps $steps --repeats 15" \
        part api 10 "1 min" api
else
    echo "| api | \`bench/api_bench.py\` | SKIPPED | $build has no auvsim-api-bench or python/ (build the auvsim_api_bench target) | |"
fi
took=$((SECONDS - start))
echo
echo "# $fails part(s) not PASS; total $((took / 60)) min $((took % 60)) s; load average at the end $(cut -d' ' -f1-3 /proc/loadavg)"
[ "$fails" -eq 0 ]
