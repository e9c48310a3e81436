#!/usr/bin/env bash
# The module dependency graph (tests/module_graph.py) of the source tree has
# no cycle, app/ is its only root, and data flows one way. Then the checker
# is shown to fail on two mutated copies of the tree: a cycle
# (dynamics including the engine) and a one-way violation (net including the
# engine), so that the check itself cannot pass vacuously.
set -euo pipefail
src=$1
here=$(cd "$(dirname "$0")" && pwd)
python3 "$here/module_graph.py" "$src"

tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
copy() {
  rm -rf "$tmp/t"; mkdir "$tmp/t"
  (cd "$src" && find . -path ./build\* -prune -o -path ./.git -prune -o \( -name '*.c' -o -name '*.h' \) -print0 |
     xargs -0 cp --parents -t "$tmp/t")
}
expect_fail() { # what, file, include, expected words
  copy
  printf '#include "%s"\n' "$3" >>"$tmp/t/$2"
  if out=$(python3 "$here/module_graph.py" "$tmp/t"); then
    echo "FAIL: the checker passed a tree with $1"; exit 1
  fi
  grep -q "$4" <<<"$out" || { echo "FAIL: $1 not named:"; echo "$out"; exit 1; }
  echo "ok: $1 refused ($(grep "module_graph: $4" <<<"$out" | head -1))"
}
expect_fail "a cycle" dynamics/dyn_state.c eng.h "cycle"
expect_fail "net reaching the engine" net/net_dr.c eng.h "net reaches engine"
