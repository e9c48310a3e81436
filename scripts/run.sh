#!/usr/bin/env bash
# The main job: set up, build, and pilot the vehicle over the built-in bay.
# With no display auvsim pilot says so (exit 3) and this runs the headless
# demo instead, so the command always gives a running simulator.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
set +e
./build/auvsim pilot "$@"
rc=$?
set -e
case $rc in
  0) exit 0 ;;
  3) echo "auvsim: running the headless demo instead (auvsim demo)" >&2
     exec ./build/auvsim demo ;;
  *) exit $rc ;;
esac
