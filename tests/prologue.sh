# SPDX-License-Identifier: MIT
# Sourced (bash) by the command-line tests: a temporary directory $T,
# removed at exit; the pass and fail counts and the checks that add to
# them; `finish NAME` prints the counts and is the script's status.

T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
pass=0
fail=0

# expect RC DESCRIPTION -- command...: runs it, checks the exit code, keeps
# stdout in $T/out and stderr in $T/err.
expect() {
  local want=$1 desc=$2
  shift 3
  "$@" >"$T/out" 2>"$T/err"
  local rc=$?
  if [ "$rc" = "$want" ]; then
    pass=$((pass + 1))
  else
    fail=$((fail + 1))
    echo "FAIL: $desc: exit $rc, wanted $want"
    sed 's/^/  stderr: /' "$T/err" | head -5
  fi
}

# grep_in FILE PATTERN DESCRIPTION: the extended regular expression in $T/FILE.
grep_in() {
  if grep -qE -- "$2" "$T/$1"; then pass=$((pass + 1)); else
    fail=$((fail + 1)); echo "FAIL: $3: /$2/ not in $1"; sed 's/^/  /' "$T/$1" | head -5
  fi
}

# ok 'SHELL CONDITION' DESCRIPTION
ok() { if eval "$1"; then pass=$((pass + 1)); else fail=$((fail + 1)); echo "FAIL: $2"; fi; }

# finish NAME: "NAME: P passed, F failed"; true when none failed.
finish() {
  echo "$1: $pass passed, $fail failed"
  [ "$fail" = 0 ]
}
