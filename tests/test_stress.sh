#!/usr/bin/env bash
# A short `auvsim stress` per world: exit 0 (no violation), the table's
# lines, and the same table (all but the timing columns) from the same seed.
# Usage: test_stress.sh AUVSIM_BINARY
set -u
AUVSIM=$1
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
fail=0
for w in pool sea bay; do
  for run in 1 2; do
    "$AUVSIM" stress --vehicles 16 --seconds 60 --seed 11 --world $w >"$T/$w.$run" 2>"$T/$w.err"
    rc=$?
    if [ "$rc" != 0 ]; then echo "FAIL: stress --world $w exit $rc"; cat "$T/$w.$run" "$T/$w.err"; fail=1; fi
  done
  for pat in '^vehicle-hours simulated: 0\.267$' '^contacts by material:' '^below the floor ' \
             '^energy growth ' '^result: PASS' '^state digest: '; do
    grep -qE "$pat" "$T/$w.1" || { echo "FAIL: $w: /$pat/ missing"; cat "$T/$w.1"; fail=1; }
  done
  # Timing columns (wall s, throughput, execution) may differ; nothing else.
  for run in 1 2; do awk '/^pass /{next} /^[0-9]+ +[0-9.]+ /{print $1, $2, $3, $4; next} {print}' \
    "$T/$w.$run" >"$T/$w.$run.det"; done
  cmp -s "$T/$w.1.det" "$T/$w.2.det" || { echo "FAIL: $w: same seed, different table"; diff "$T/$w.1.det" "$T/$w.2.det"; fail=1; }
done
# A different seed gives a different run.
"$AUVSIM" stress --vehicles 16 --seconds 60 --seed 12 --world pool >"$T/other" 2>/dev/null
if [ "$(grep digest "$T/other")" = "$(grep digest "$T/pool.1")" ]; then echo "FAIL: seeds 11 and 12 gave the same run"; fail=1; fi
# The bay blow-up's regression as a tape (docs/constraints.md, "Astern"):
# backing, then full ahead with full dive planes; bounded worlds survive it.
TAPE=$(dirname "$0")/constraints/astern_full_ahead.tape
"$AUVSIM" run --tape "$TAPE" --world sea --dt 0.1 --csv "$T/astern.csv" --quiet 2>"$T/astern.err" || { echo "FAIL: astern tape blew up in --world sea"; cat "$T/astern.err"; fail=1; }
# Autonomous vehicles (--missions): each flies its own seeded missions; no
# violation, the same digest at any worker count.
for wk in 0 2; do
  "$AUVSIM" stress --vehicles 12 --seconds 300 --seed 5 --world sea --missions --workers $wk >"$T/mis.$wk" 2>&1 || { echo "FAIL: --missions --workers $wk"; tail -3 "$T/mis.$wk"; fail=1; }
done
[ "$(grep digest "$T/mis.0")" = "$(grep digest "$T/mis.2")" ] || { echo "FAIL: --missions: digest differs between --workers 0 and 2"; fail=1; }
grep -q "flying seeded missions" "$T/mis.0" || { echo "FAIL: --missions not said in the table"; fail=1; }
# Usage errors exit 2.
"$AUVSIM" stress --vehicles 0 --seconds 1 --seed 1 >/dev/null 2>&1; [ $? = 2 ] || { echo "FAIL: --vehicles 0 not a usage error"; fail=1; }
"$AUVSIM" stress --vehicles 1 --seconds 1 --seed 1 --world nowhere >/dev/null 2>&1; [ $? = 2 ] || { echo "FAIL: unknown world not a usage error"; fail=1; }
"$AUVSIM" stress --vehicles 1 --seconds 1 --seed 1 --world pool --dt 0.5 >/dev/null 2>&1; [ $? = 2 ] || { echo "FAIL: --dt 0.5 not refused"; fail=1; }
[ "$fail" = 0 ] && echo "stress_short: ok"
[ "$fail" = 0 ]
