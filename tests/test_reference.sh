#!/usr/bin/env bash
# auvsim run against the independent Python model (tests/reference/) on
# every manoeuvre tape: positions must agree within 2 cm.
# Usage: test_reference.sh AUVSIM_BINARY SOURCE_DIR
set -u
AUVSIM=$1
SRC=$2
if ! command -v python3 >/dev/null; then
  echo "reference: python3 not found: skipped"; exit 0
fi
. "$(dirname "${BASH_SOURCE[0]}")/prologue.sh"
for tape in "$SRC"/tests/reference/tapes/*.tape; do
  name=$(basename "$tape" .tape)
  python3 "$SRC/tests/reference/npsauv_ref.py" --tape "$tape" --csv "$T/$name.ref.csv" >/dev/null &&
    "$AUVSIM" run --tape "$tape" --csv "$T/$name.csv" --quiet &&
    python3 "$SRC/tests/reference/compare.py" "$T/$name.ref.csv" "$T/$name.csv" --tol-pos 0.02 \
      >"$T/$name.cmp" 2>&1
  if [ $? = 0 ]; then pass=$((pass + 1)); else
    fail=$((fail + 1)); echo "FAIL: $name"; cat "$T/$name.cmp" 2>/dev/null | head -20
  fi
done
finish reference && [ "$pass" -gt 0 ]
