#!/usr/bin/env bash
# A stress campaign as 4 shards through GNU parallel, merged: the merged
# table equals the unsharded run's byte for byte apart from the timing
# columns; a violation from a shard is reproduced alone by the command
# printed with it; broken shard files are refused (docs/campaigns.md).
# Usage: test_shards.sh AUVSIM_BINARY
set -u
A=$1
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
[ -n "${KEEP:-}" ] && trap - EXIT && echo "$T"
fail=0
say() { echo "FAIL: $*"; fail=1; }
# Pass lines: keep pass, dt, vehicle-hours and steps; drop wall s,
# vehicle-steps/s and execution (the timing columns).
untimed() { awk '/^[0-9]+ +[0-9.]+ +[0-9.]+ +[0-9]+ /{print $1, $2, $3, $4; next} {print}' "$1"; }

# A tolerance tight enough that the pool's wall contacts violate it (below the
# contact solver's 1 cm slop in concrete), so that
# there are violations to merge and reproduce; a second pass at dt 0.05.
C=(--vehicles 18 --seconds 40 --seed 11 --world pool --dt 0.05 --tolerance 0.005)
"$A" stress "${C[@]}" --out "$T/full.json" >"$T/full.txt" 2>"$T/full.err"
[ $? = 1 ] || say "unsharded run with violations did not exit 1"
grep -q '^violating vehicles' "$T/full.txt" || say "no violation listed"; 
parallel --will-cite -j2 "$A" stress "${C[@]}" --shard {}/4 --out "$T/s{}.json" '>' "$T/s{}.txt" ::: 1 2 3 4
for k in 1 2 3 4; do [ -s "$T/s$k.json" ] || say "shard $k wrote no file"; done
grep -q '^shard 2 of 4: vehicles 4 to 8$' "$T/s2.txt" || { say "shard 2's range"; head -3 "$T/s2.txt"; }
"$A" stress merge "$T"/s{3,1,4,2}.json --out "$T/merged.json" >"$T/merged.txt" 2>"$T/merge.err"
[ $? = 1 ] || say "merge of failing shards did not exit 1"
cmp -s <(untimed "$T/full.txt") <(untimed "$T/merged.txt") || {
  say "merged table differs from the unsharded one"; diff <(untimed "$T/full.txt") <(untimed "$T/merged.txt"); }
grep -q 'merged from 4 shards' "$T/merged.txt" || say "merged table does not say it was merged"

# The first violation of shard 3, reproduced alone by its command.
cmd=$(python3 -c 'import json,sys; v=json.load(open(sys.argv[1]))["violations"][0]; print(v["reproduce"])' "$T/s3.json")
line=$(python3 -c 'import json,sys; v=json.load(open(sys.argv[1]))["violations"][0]; print("pass %d vehicle %d seed %d:" % (v["pass"], v["vehicle"], v["seed"]))' "$T/s3.json")
case "$cmd" in "auvsim stress "*"--only "*) ;; *) say "reproduce command '$cmd'";; esac
"$A" ${cmd#auvsim } >"$T/alone.txt" 2>/dev/null
want=$(grep -F -A1 "  $line" "$T/merged.txt" | head -1)
got=$(grep -F "  $line" "$T/alone.txt" | head -1)
[ -n "$want" ] && [ "$want" = "$got" ] || say "vehicle alone: '$got', merged: '$want'"

# A passing campaign merges to the unsharded table too (default tolerances).
P=(--vehicles 9 --seconds 30 --seed 5 --world sea)
"$A" stress "${P[@]}" >"$T/p.txt" || say "sea campaign failed"
for k in 1 2 3; do "$A" stress "${P[@]}" --shard $k/3 --out "$T/p$k.json" >/dev/null || say "sea shard $k"; done
"$A" stress merge "$T"/p{1,2,3}.json >"$T/pm.txt" || say "merge of passing shards did not exit 0"
cmp -s <(untimed "$T/p.txt") <(untimed "$T/pm.txt") || { say "sea merged table differs"; diff <(untimed "$T/p.txt") <(untimed "$T/pm.txt"); }

# Broken shards: each a clear error (exit 1) naming the file, nothing merged.
refuse() { # expected-message files...
  local pat=$1; shift
  "$A" stress merge "$@" >"$T/r.out" 2>"$T/r.err"; local rc=$?
  [ $rc = 1 ] || say "merge $*: exit $rc, not 1"
  grep -qE "$pat" "$T/r.err" || { say "merge $*: no /$pat/"; cat "$T/r.err"; }
  [ "$(wc -l <"$T/r.err")" = 1 ] || say "merge $*: not one line"
  [ -s "$T/r.out" ] && say "merge $*: printed a table"
}
refuse 'shard 4 of 4 \(vehicles 13 to 17\) is missing from the 3 files given' "$T"/s{1,2,3}.json
refuse 's1\.json: shard 1 of 4 again' "$T"/s{1,2,3,4}.json "$T/s1.json"
refuse 'p1\.json: another campaign' "$T"/s{1,2,3}.json "$T/p1.json"
head -c 300 "$T/s2.json" >"$T/trunc.json"
refuse 'trunc\.json: not a readable JSON file' "$T/s1.json" "$T/trunc.json"
sed 's/"auvsim":"[^"]*"/"auvsim":"0.0.1"/' "$T/s2.json" >"$T/old.json"
refuse 'old\.json: written by auvsim 0\.0\.1' "$T/s1.json" "$T/old.json"
sed 's/"first_vehicle":4/"first_vehicle":5/' "$T/s2.json" >"$T/range.json"
refuse 'range\.json: shard 2 of 4 should hold vehicles 4 to 8' "$T/s1.json" "$T/range.json"
sed 's/"format":"[^"]*"/"format":"something-else"/' "$T/s2.json" >"$T/fmt.json"
refuse 'fmt\.json: format' "$T/fmt.json"
refuse 'nowhere\.json: not a readable JSON file' "$T/nowhere.json"
# Usage errors exit 2.
for bad in "--shard 0/4" "--shard 5/4" "--shard 2" "--shard 1/40" "--only 18" "--tolerance 0"; do
  "$A" stress --vehicles 18 --seconds 1 --seed 1 $bad >/dev/null 2>&1; rc=$?
  [ $rc = 2 ] || say "stress $bad: exit $rc, not 2"
done
"$A" stress merge >/dev/null 2>&1; [ $? = 2 ] || say "merge without files: not a usage error"
[ "$fail" = 0 ] && echo "shards: ok"
[ "$fail" = 0 ]
