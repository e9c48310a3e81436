#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Two auvsim piloting windows (headless EGL, the window's code path) in one
# DIS exercise on the loopback see each other: each draws and lists the
# other's vehicle. A screenshot of one is kept for looking at.
# Usage: test_dis_pilot.sh AUVSIM_BINARY OUT_DIR
set -u
AUVSIM=$1
OUT=$2
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
P=$(python3 -c 'import socket; s=socket.socket(socket.AF_INET, socket.SOCK_DGRAM); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
G=239.255.79.$((RANDOM % 200 + 20))
fail=0
# Window 2 flies a mission under the autopilot (pilot --mission with --dis).
printf '# auvsim mission 1\nname dis window\nstart x=0 y=0 z=15 u=1.5\nspeed 1.5\ngoto x=200 y=0 z=20\nsurface\n' \
  >"$T/m.mission"
# 120 frames: long enough (2 to 3 s at this size) that the two windows
# overlap whatever their start-up skew (40 frames took 0.8 s once the pilot
# drew faster, and the windows sometimes missed each other)
for k in 1 2; do
  extra=""
  [ $k = 2 ] && extra="--mission $T/m.mission"
  env -u DISPLAY -u WAYLAND_DISPLAY "$AUVSIM" pilot --frames 120 --size 640x360 --bay-posts 257 \
    --panels dis --dis $G:$P --dis-app $((300 + k)) --dis-marking WINDOW$k $extra \
    --screenshot "$OUT/pilot_dis_$k.png" >"$T/p$k.out" 2>"$T/p$k.err" &
done
wait
# Each saw the other: in its last frame, or (the window that finished last)
# it saw the other arrive and then leave the exercise (its deactivation).
drawn=0
# 120 frames: long enough (2 to 3 s at this size) that the two windows
# overlap whatever their start-up skew (40 frames took 0.8 s once the pilot
# drew faster, and the windows sometimes missed each other)
for k in 1 2; do
  if grep -q "^dis: 1 other entities in the last frame" "$T/p$k.out"; then drawn=$((drawn + 1))
  elif ! grep -q "^dis: 0 other .* deactivated 1," "$T/p$k.out"; then
    echo "FAIL: window $k did not see the other"; cat "$T/p$k.out" "$T/p$k.err"; fail=1
  fi
done
grep -q '^mission "dis window": ' "$T/p2.out" || { echo "FAIL: the mission window printed no outcome"; cat "$T/p2.out" "$T/p2.err"; fail=1; }
[ $drawn -ge 1 ] || { echo "FAIL: neither window drew the other in its last frame"; fail=1; }
[ $fail = 0 ] && echo "test_dis_pilot: both windows see each other ($OUT/pilot_dis_1.png)"
exit $fail
