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
command -v tshark >/dev/null || { echo "FAIL: tshark is not installed (scripts/setup.sh installs it)"; exit 1; }
# Window 2 flies a mission under the autopilot (pilot --mission with --dis).
printf '# auvsim mission 1\nname dis window\nstart x=0 y=0 z=15 u=1.5\nspeed 1.5\ngoto x=200 y=0 z=20\nsurface\n' \
  >"$T/m.mission"

# The two windows, started together, each for 120 frames (2 to 3 s at this
# size), each logging the PDUs it sends and hears.
fly_pair() {
  P=$(python3 -c 'import socket; s=socket.socket(socket.AF_INET, socket.SOCK_DGRAM); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
  local g=239.255.79.$((RANDOM % 200 + 20)) k extra
  for k in 1 2; do
    extra=""
    [ $k = 2 ] && extra="--mission $T/m.mission"
    env -u DISPLAY -u WAYLAND_DISPLAY "$AUVSIM" pilot --frames 120 --size 640x360 --bay-posts 257 \
      --panels dis --dis $g:$P --dis-app $((300 + k)) --dis-marking WINDOW$k $extra \
      --dis-log "$T/p$k.pcap" --screenshot "$OUT/pilot_dis_$k.png" >"$T/p$k.out" 2>"$T/p$k.err" &
  done
  wait
}

# Each saw the other: in its last frame, or (the window that finished last)
# it saw the other arrive and then leave the exercise (its deactivation).
saw_each_other() {
  local k ok=0 drawn=0
  for k in 1 2; do
    if grep -q "^dis: 1 other entities in the last frame" "$T/p$k.out"; then drawn=$((drawn + 1))
    elif ! grep -q "^dis: 0 other .* deactivated 1," "$T/p$k.out"; then
      echo "window $k did not see the other"; ok=1
    fi
  done
  [ $drawn -ge 1 ] || { echo "neither window drew the other in its last frame"; ok=1; }
  return $ok
}

# The wall-clock seconds both windows were in the exercise: from the later
# one's first PDU to the earlier one's last (its deactivation), from their
# own logs (a pcap stamps every PDU with the time it was sent or heard).
overlap_s() {
  local k
  for k in 1 2; do
    tshark -r "$T/p$k.pcap" -d udp.port==$P,dis -Y "dis.entity_id_application == $((300 + k))" \
      -T fields -e frame.time_epoch 2>/dev/null | awk 'NR == 1 {a = $1} {b = $1} END {print a, b}'
  done | awk 'NR == 1 {s1 = $1; e1 = $2} NR == 2 {s2 = $1; e2 = $2}
    END {s = s1 > s2 ? s1 : s2; e = e1 < e2 ? e1 : e2; printf "%.2f\n", (s1 == "" || s2 == "") ? 0 : e - s}'
}

# Started together, the windows share the exercise for most of their
# frames, but a loaded host can hold one back at start-up (EGL, the bay's
# terrain, llvmpipe's shaders) until the other has nearly finished. Only
# then, when the logs show that they were not both in the exercise for 1 s,
# is the pair flown again (three tries): a pair that did overlap and did
# not see each other fails.
fail=0
for try in 1 2 3; do
  fly_pair
  saw_each_other >"$T/why" && break
  ov=$(overlap_s)
  if awk -v o="$ov" 'BEGIN {exit !(o >= 1.0)}' || [ $try = 3 ]; then
    echo "FAIL: $(tr '\n' ';' <"$T/why") (try $try; the windows' times in the exercise overlapped by $ov s)"
    cat "$T/p1.out" "$T/p1.err" "$T/p2.out" "$T/p2.err"
    fail=1
    break
  fi
  echo "try $try: the windows' times in the exercise overlapped by $ov s only (start-up skew on a loaded host): flown again"
done
grep -q '^mission "dis window": ' "$T/p2.out" || { echo "FAIL: the mission window printed no outcome"; cat "$T/p2.out" "$T/p2.err"; fail=1; }
[ $fail = 0 ] && echo "test_dis_pilot: both windows see each other ($OUT/pilot_dis_1.png)"
exit $fail
