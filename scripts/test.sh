#!/usr/bin/env bash
# The whole test suite: set up, build, run every test with ctest.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
cd "${AUVSIM_BUILD_DIR:-build}"
ctest --output-on-failure -j"$(nproc)" "$@"
