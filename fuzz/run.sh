#!/usr/bin/env bash
# Runs auvsim's libFuzzer harnesses (fuzz/README.md). Builds them first
# (clang, -DAUVSIM_FUZZ=ON) into $AUVSIM_FUZZ_BUILD (default build-fuzz).
#   bash fuzz/run.sh -runs=2000              # CI: a fixed number of inputs each
#   bash fuzz/run.sh -max_total_time=3600 tape   # a one-hour campaign of one harness
# Options starting with '-' go to every harness; other arguments name the
# harnesses (default: all). New inputs go to $B/fuzz-work/NAME (the committed
# corpus fuzz/corpus/NAME is read, never written); crashes, leaks and
# timeouts to $B/fuzz-artifacts/. Exits 1 when any harness found something.
set -uo pipefail
cd "$(dirname "$0")/.."
B=${AUVSIM_FUZZ_BUILD:-build-fuzz}
opts=()
names=()
for a in "$@"; do
  case "$a" in -*) opts+=("$a") ;; *) names+=("$a") ;; esac
done
((${#names[@]})) || names=(vehfile tape text_grid esri raw mission dis)
if [ ! -f "$B/CMakeCache.txt" ]; then
  CC=clang cmake -S . -B "$B" -DAUVSIM_FUZZ=ON -DAUVSIM_TESTS=OFF -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    ${AUVSIM_CMAKE_ARGS:-} >/dev/null || exit 1
fi
cmake --build "$B" --target auvsim_fuzzers -j"$(nproc)" >/dev/null || {
  cmake --build "$B" --target auvsim_fuzzers -j1 2>&1 | grep -E "error|warning" | head -20; exit 1; }
mkdir -p "$B/fuzz-artifacts"
status=0
for n in "${names[@]}"; do
  h="$B/fuzz/fuzz_$n"
  [ -x "$h" ] || { echo "fuzz: no harness '$n'"; status=1; continue; }
  work="$B/fuzz-work/$n"
  mkdir -p "$work"
  dict=()
  [ -f "fuzz/dict/$n.dict" ] && dict=(-dict="fuzz/dict/$n.dict")
  start=$(date +%s)
  ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1} UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1} \
    "$h" -seed=1 -timeout=10 -rss_limit_mb=2048 "${dict[@]}" \
    -artifact_prefix="$B/fuzz-artifacts/$n-" "${opts[@]}" "$work" "fuzz/corpus/$n" \
    >"$B/fuzz-artifacts/$n.log" 2>&1
  rc=$?
  line=$(grep -E '^(#[0-9]+ +DONE|Done [0-9]+ runs)' "$B/fuzz-artifacts/$n.log" | tail -1)
  echo "fuzz $n: exit $rc in $(( $(date +%s) - start )) s: ${line:-see $B/fuzz-artifacts/$n.log}"
  if [ "$rc" != 0 ]; then
    status=1
    grep -E "ERROR|SUMMARY|invariant|Test unit written|==[0-9]+==" "$B/fuzz-artifacts/$n.log" | head -20
  fi
done
exit $status
