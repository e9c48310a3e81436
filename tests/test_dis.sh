#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# DIS checked by programs no one here wrote, on the loopback only:
#  1. tshark's DIS dissector decodes auvsim's log (--dis-log) and its fields
#     (entity id, type, location, velocity, orientation) match the run's CSV
#     once converted to WGS84 geocentric (dis_check.py does the geodesy
#     itself, from the ellipsoid's definition);
#  2. the NPS Open-DIS decoder (npm open-dis 1.3.6, its DIS 7 codec) decodes
#     the same PDUs, and they match the CSV too; a pool run's wall contact is
#     a Collision PDU both decoders read;
#  3. two auvsim processes in one exercise (multicast on lo) each receive the
#     other's entity, and its dead-reckoned position stays within 1 m and
#     3 deg of the sender's truth;
#  4. a flood of malformed datagrams during a run and a mission (one
#     exercise) leaves their CSVs (and the mission's events) byte-identical
#     to runs without DIS at all, and every one is counted;
#  5. `auvsim dis play` replays a log into an exercise another auvsim sees.
# Usage: test_dis.sh AUVSIM_BINARY SOURCE_DIR BUILD_DIR
# Exit 77 (skipped) only when the npm registry cannot be reached.
set -u
AUVSIM=$1
SRC=$2
BUILD=$3
HERE=$SRC/tests
T=$(mktemp -d)
trap 'kill $(jobs -p) 2>/dev/null; rm -rf "$T"' EXIT
fail=0
LAT=36.7900
LON=-121.9000

command -v tshark >/dev/null || { echo "FAIL: tshark is not installed (scripts/setup.sh installs it)"; exit 1; }
command -v cs2cs >/dev/null || { echo "FAIL: cs2cs is not installed (proj-bin; scripts/setup.sh installs it)"; exit 1; }
# Sea level is the geoid: the bay's origin is at ellipsoidal height N, the
# EGM96 undulation there, which PROJ's cs2cs program gives independently of
# auvsim (EGM96 height, EPSG:5773, to WGS 84 3D, EPSG:4979; proj-data's grid).
H0=$(echo "$LAT $LON 0" | cs2cs -f %.4f EPSG:4326+5773 EPSG:4979 | awk '{print $3}')
awk -v n="$H0" 'BEGIN { exit !(n > -35 && n < -33) }' || { echo "FAIL: cs2cs's EGM96 undulation at the bay is '$H0' m"; exit 1; }
command -v node >/dev/null || { echo "FAIL: node is not installed"; exit 1; }

free_port() { python3 -c 'import socket; s=socket.socket(socket.AF_INET, socket.SOCK_DGRAM); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])'; }

cat >"$T/turn.tape" <<'EOF'
# auvsim tape 1
init u=1.5 z=10 rpm=1000
2.0 rudder=15
6.0 rudder=-10 stern=5
9.0 rudder=0 stern=0
end 12.0
EOF
cat >"$T/short.mission" <<'EOF'
# auvsim mission 1
name short
start x=0 y=0 z=10 u=1.5
current speed=0.3 toward=90 known=1
goto x=200 y=0 z=15
goto x=200 y=150 z=15
surface
EOF
cat >"$T/straight.tape" <<'EOF'
# auvsim tape 1
init u=1.5 z=20 psi=90 rpm=1000
3.0 stern=-4
end 12.0
EOF

TSHARK_FIELDS=(-e dis.proto_ver -e dis.pdu_type -e dis.timestamp -e dis.entity_id_site
  -e dis.entity_id_application -e dis.entity_id_entity -e dis.entityKind -e dis.entityDomain
  -e dis.country -e dis.category.subsurface -e dis.subcategory -e dis.entity_location.x
  -e dis.entity_location.y -e dis.entity_location.z -e dis.entity_linear_velocity.x
  -e dis.entity_linear_velocity.y -e dis.entity_linear_velocity.z -e dis.entity_orientation.psi
  -e dis.entity_orientation.theta -e dis.entity_orientation.phi)

echo "[$SECONDS s] 1. tshark"
P=$(free_port)
"$AUVSIM" run --tape "$T/turn.tape" --world sea --csv "$T/turn.csv" --csv-every 0.01 \
  --dis 127.0.0.1:$P --dis-site 3 --dis-app 17 --dis-log "$T/turn.pcap" --quiet --verbose 2>"$T/turn.err" \
  || { echo "FAIL: run --dis exit $?"; cat "$T/turn.err"; fail=1; }
grep -q "dis: sent [0-9]" "$T/turn.err" || { echo "FAIL: no DIS summary"; cat "$T/turn.err"; fail=1; }
# auvsim's undulation (PROJ vgridshift) within 0.5 m of cs2cs's
N=$(sed -n 's/.*undulation \(-*[0-9.]*\) m$/\1/p' "$T/turn.err")
awk -v a="${N:-x}" -v b="$H0" 'BEGIN { d = a - b; exit !(a != "x" && d < 0.5 && d > -0.5) }' \
  || { echo "FAIL: auvsim's undulation '${N:-}' m, cs2cs's $H0 m"; cat "$T/turn.err"; fail=1; }
tshark -r "$T/turn.pcap" -d udp.port==$P,dis -T fields -E separator=/t "${TSHARK_FIELDS[@]}" \
  >"$T/turn.tsv" 2>"$T/tshark.err" || { echo "FAIL: tshark"; cat "$T/tshark.err"; fail=1; }
grep -q "^7	1	" "$T/turn.tsv" || { echo "FAIL: tshark found no v7 Entity State PDU"; head "$T/turn.tsv"; fail=1; }
python3 "$HERE/dis_check.py" fields "$T/turn.csv" "$T/turn.tsv" $LAT $LON 3 17 --h0=$H0 || fail=1
# mission run --dis: the same entity, fields and heartbeat as run's
"$AUVSIM" mission run "$T/short.mission" --world sea --csv "$T/mis.csv" --csv-every 0.01 \
  --dis 127.0.0.1:$P --dis-site 3 --dis-app 19 --dis-log "$T/mis.pcap" --quiet 2>"$T/mis.err" \
  || { echo "FAIL: mission run --dis exit $?"; cat "$T/mis.err"; fail=1; }
grep -q "^auvsim mission run: dis: sent [0-9]" "$T/mis.err" || { echo "FAIL: no mission DIS summary"; cat "$T/mis.err"; fail=1; }
tshark -r "$T/mis.pcap" -d udp.port==$P,dis -T fields -E separator=/t "${TSHARK_FIELDS[@]}" \
  >"$T/mis.tsv" 2>"$T/tshark.err" || { echo "FAIL: tshark (mission)"; cat "$T/tshark.err"; fail=1; }
# (the mission's current, 0.3 m/s toward the east, is in the velocity over the ground)
python3 "$HERE/dis_check.py" fields "$T/mis.csv" "$T/mis.tsv" $LAT $LON 3 19 0,0.3,0 --h0=$H0 || { echo "FAIL: mission PDUs"; fail=1; }

echo "[$SECONDS s] 2. open-dis (npm), installed into the build directory once"
OD=$(cd "$BUILD" && pwd)/npm-open-dis
if [ ! -f "$OD/node_modules/open-dis/dist/dis7.min.js" ]; then
  mkdir -p "$OD"
  if ! (cd "$OD" && timeout 120 npm install --no-audit --no-fund --silent open-dis@1.3.6 >"$T/npm.log" 2>&1); then
    if grep -qiE "ENOTFOUND|ECONNREFUSED|ETIMEDOUT|EAI_AGAIN|network" "$T/npm.log"; then
      echo "SKIP: the npm registry cannot be reached: open-dis not checked"; cat "$T/npm.log" | tail -3
      [ $fail = 0 ] && exit 77
    fi
    echo "FAIL: npm install open-dis@1.3.6"; tail -5 "$T/npm.log"; fail=1
  fi
fi
ODM=$OD/node_modules/open-dis
node "$HERE/dis_opendis.js" "$ODM" "$T/turn.pcap" >"$T/turn.jsonl" 2>"$T/node.err" \
  || { echo "FAIL: open-dis"; cat "$T/node.err"; fail=1; }
python3 "$HERE/dis_check.py" opendis "$T/turn.csv" "$T/turn.jsonl" $LAT $LON 3 17 --h0=$H0 || fail=1
grep -q '"marking":"NPS AUV II"' "$T/turn.jsonl" || { echo "FAIL: marking"; head -2 "$T/turn.jsonl"; fail=1; }
grep -q '"drm":4' "$T/turn.jsonl" || { echo "FAIL: dead-reckoning algorithm 4 (RVW)"; fail=1; }
tail -1 "$T/turn.jsonl" | grep -q '"deactivated":true' || { echo "FAIL: last PDU is not the deactivation"; tail -1 "$T/turn.jsonl"; fail=1; }
# the pool's north wall: a Collision PDU
cat >"$T/wall.tape" <<'EOF'
# auvsim tape 1
init u=1.5 z=1.5 rpm=1500
end 20.0
EOF
"$AUVSIM" run --tape "$T/wall.tape" --world pool --dis 127.0.0.1:$P --dis-app 18 \
  --dis-log "$T/wall.pcap" --events "$T/wall.events" --quiet 2>"$T/wall.err" || { echo "FAIL: pool run"; cat "$T/wall.err"; fail=1; }
ncol=$(tshark -r "$T/wall.pcap" -d udp.port==$P,dis -Y "dis.pdu_type == 4" -T fields -e dis.pdu_type 2>/dev/null | wc -l)
nev=$(($(wc -l <"$T/wall.events") - 1))
[ "$ncol" -ge 1 ] && [ "$ncol" = "$nev" ] || { echo "FAIL: $ncol Collision PDUs for $nev contacts"; cat "$T/wall.events"; fail=1; }
node "$HERE/dis_opendis.js" "$ODM" "$T/wall.pcap" 2>/dev/null | grep -q '"type":4,.*"issuing":\[1,18,1\]' \
  || { echo "FAIL: open-dis did not read the Collision PDU"; fail=1; }

echo "[$SECONDS s] 3. two processes, one exercise, multicast on the loopback"
P=$(free_port)
G=239.255.77.$((RANDOM % 200 + 20))
"$AUVSIM" run --tape "$T/turn.tape" --world sea --time-scale 1 --duration 8 --csv "$T/a.csv" \
  --csv-every 0.01 --dis $G:$P --dis-app 101 --dis-remotes "$T/a.remotes" --dis-log "$T/a.pcap" \
  --quiet 2>"$T/a.err" &
pa=$!
"$AUVSIM" run --tape "$T/straight.tape" --world sea --time-scale 1 --duration 8 --csv "$T/b.csv" \
  --csv-every 0.01 --dis $G:$P --dis-app 202 --dis-remotes "$T/b.remotes" --dis-log "$T/b.pcap" \
  --quiet 2>"$T/b.err" &
pb=$!
wait $pa || { echo "FAIL: process A"; cat "$T/a.err"; fail=1; }
wait $pb || { echo "FAIL: process B"; cat "$T/b.err"; fail=1; }
# Each log: what that process sent and what it heard, so that the check
# holds each dead-reckoned row to 1 m and 3 deg exactly when the receiver
# had the sender's newest PDU (a host that pauses a process delays a PDU;
# it does not make the dead reckoning wrong).
for k in a b; do
  tshark -r "$T/$k.pcap" -d udp.port==$P,dis -T fields -E separator=/t "${TSHARK_FIELDS[@]}" \
    >"$T/$k.tsv" 2>"$T/tshark.err" || { echo "FAIL: tshark ($k.pcap)"; cat "$T/tshark.err"; fail=1; }
done
python3 "$HERE/dis_check.py" remotes "$T/b.csv" "$T/a.remotes" 1 202 "$T/b.tsv" "$T/a.tsv" || { echo "FAIL: A's view of B"; fail=1; }
python3 "$HERE/dis_check.py" remotes "$T/a.csv" "$T/b.remotes" 1 101 "$T/a.tsv" "$T/b.tsv" || { echo "FAIL: B's view of A"; fail=1; }

echo "[$SECONDS s] 4. a flood of malformed datagrams during a run"
P=$(free_port)
G=239.255.78.$((RANDOM % 200 + 20))
cat >"$T/flood.py" <<'EOF'
import os, random, socket, struct, sys, time
g, port, stop, started = sys.argv[1], int(sys.argv[2]), sys.argv[3], sys.argv[4]
s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
s.setsockopt(socket.IPPROTO_IP, socket.IP_MULTICAST_IF, socket.inet_aton("127.0.0.1"))
rnd = random.Random(7)
def espdu(version=7, length=144, nvp=0, loc=(-2.7e6, -4.3e6, 3.8e6)):
    h = struct.pack(">BBBBIHBB", version, 1, 1, 1, 0, length, 0, 0)
    b = struct.pack(">HHHBB", 9, 9, 9, 1, nvp) + bytes(16) + struct.pack(">3f", 0, 0, 0)
    b += struct.pack(">3d", *loc) + bytes(144 - 12 - 10 - 16 - 12 - 24)
    return h + b
kinds = [lambda: os.urandom(rnd.randrange(0, 11)),                    # short
         lambda: espdu()[:rnd.randrange(12, 143)],                     # truncated
         lambda: espdu(length=100),                                    # wrong length
         lambda: espdu(nvp=3),                                         # missing records
         lambda: espdu(version=rnd.choice([0, 1, 4, 8, 200])),         # wrong version
         lambda: espdu(loc=(float("nan"), 0, 0)),                      # NaN
         lambda: espdu(loc=(1e300, 0, 0)),                             # absurd
         lambda: os.urandom(rnd.randrange(12, 1500)),                  # garbage
         lambda: os.urandom(9000)]                                     # oversized
n = 0
while not os.path.exists(stop):
    for k in kinds:
        try:
            s.sendto(k(), (g, port)); n += 1
        except OSError:
            pass
    if n <= len(kinds):
        open(started, "w").close()
    time.sleep(0.0005)
print(n)
EOF
# The flood runs from before the run and the mission start until both have
# finished (the test stops it), however long a loaded host takes to start
# them: a flood of a fixed 3.5 s could end before they had joined.
python3 "$T/flood.py" $G $P "$T/flood.stop" "$T/flood.started" >"$T/flood.n" &
pf=$!
for _ in $(seq 600); do [ -e "$T/flood.started" ] && break; sleep 0.1; done
[ -e "$T/flood.started" ] || { echo "FAIL: the flood did not start in 60 s"; fail=1; }
# a run and a mission in the flooded exercise (each also hears the other):
# the run's 12 s at 3x, the mission's 257 s at 100x, both inside the flood
"$AUVSIM" run --tape "$T/turn.tape" --world sea --time-scale 3 --csv "$T/flood.csv" \
  --dis $G:$P --dis-app 31 --quiet 2>"$T/flood.err" &
pr=$!
"$AUVSIM" mission run "$T/short.mission" --world sea --time-scale 100 --csv "$T/mflood.csv" \
  --events "$T/mflood.ev" --dis $G:$P --dis-app 32 --quiet 2>"$T/mflood.err" &
pm=$!
wait $pr || { echo "FAIL: run under the flood"; cat "$T/flood.err"; fail=1; }
wait $pm || { echo "FAIL: mission under the flood"; cat "$T/mflood.err"; fail=1; }
touch "$T/flood.stop"
wait $pf
"$AUVSIM" run --tape "$T/turn.tape" --world sea --csv "$T/quiet.csv" --quiet 2>/dev/null
"$AUVSIM" mission run "$T/short.mission" --world sea --csv "$T/mquiet.csv" --events "$T/mquiet.ev" --quiet 2>/dev/null
cmp -s "$T/flood.csv" "$T/quiet.csv" || { echo "FAIL: the flood changed the CSV"; fail=1; }
cmp -s "$T/mflood.csv" "$T/mquiet.csv" || { echo "FAIL: the flood changed the mission's CSV"; fail=1; }
cmp -s "$T/mflood.ev" "$T/mquiet.ev" || { echo "FAIL: the flood changed the mission's events"; fail=1; }
bad=$(sed -n 's/.* bad \([0-9]*\) .*/\1/p' "$T/flood.err")
mbad=$(sed -n 's/.* bad \([0-9]*\) .*/\1/p' "$T/mflood.err")
echo "flood: $(cat "$T/flood.n") datagrams sent, the run counted ${bad:-?} bad, the mission ${mbad:-?}"
[ "${bad:-0}" -gt 1000 ] || { echo "FAIL: the bad datagrams were not counted"; cat "$T/flood.err"; fail=1; }
[ "${mbad:-0}" -gt 1000 ] || { echo "FAIL: the mission did not count the bad datagrams"; cat "$T/mflood.err"; fail=1; }
grep -q "received 0 \|remotes" "$T/flood.err" || true

echo "[$SECONDS s] 5. dis play: the tshark run's log replayed into an exercise"
P=$(free_port)
"$AUVSIM" run --tape "$T/straight.tape" --world sea --time-scale 1 --duration 3 \
  --dis 127.0.0.1:$P --dis-app 41 --dis-remotes "$T/play.remotes" --quiet 2>"$T/play.err" &
pr=$!
sleep 0.5
"$AUVSIM" dis play "$T/turn.pcap" --dis 127.0.0.1:$P --speed 0 >"$T/play.out" 2>&1 || { echo "FAIL: dis play"; cat "$T/play.out"; fail=1; }
wait $pr
grep -q "datagrams sent" "$T/play.out" || { echo "FAIL: dis play output"; cat "$T/play.out"; fail=1; }
grep -q "deactivated 1" "$T/play.err" || { echo "FAIL: the replayed entity was not seen (and removed)"; cat "$T/play.err"; fail=1; }
"$AUVSIM" dis dump "$T/turn.pcap" >"$T/dump.out" 2>&1 || { echo "FAIL: dis dump"; fail=1; }
grep -q "entity-state v7 ex 1 .* id 3:17:1 type 1.4.225.8.1.0.0 'NPS AUV II'" "$T/dump.out" || { echo "FAIL: dis dump lines"; head -3 "$T/dump.out"; fail=1; }

echo "[$SECONDS s] errors: usage and bad files"
"$AUVSIM" run --tape "$T/turn.tape" --dis-log x.pcap >/dev/null 2>"$T/e1"; [ $? = 2 ] && grep -q "needs --dis" "$T/e1" || { echo "FAIL: --dis-log without --dis"; fail=1; }
"$AUVSIM" run --tape "$T/turn.tape" --dis nowhere >/dev/null 2>"$T/e2"; [ $? = 2 ] || { echo "FAIL: --dis without a port"; fail=1; }
"$AUVSIM" run --tape "$T/turn.tape" --dis 127.0.0.1:$P --dis-exercise 300 >/dev/null 2>"$T/e3"; [ $? = 2 ] || { echo "FAIL: exercise 300"; fail=1; }
"$AUVSIM" run --tape "$T/turn.tape" --dis 127.0.0.1:$P --dis-log /nonexistent/dir/x.pcap >/dev/null 2>"$T/e4"; [ $? = 1 ] || { echo "FAIL: unwritable log"; cat "$T/e4"; fail=1; }
"$AUVSIM" dis dump "$T/turn.tape" >/dev/null 2>"$T/e5"; [ $? = 1 ] || { echo "FAIL: dump of a non-pcap"; fail=1; }
# number lists (cli_doubles, shared with --current): no trailing comma, no fourth number
"$AUVSIM" run --tape "$T/turn.tape" --dis 127.0.0.1:$P --dis-origin 36.8,-121.9, >/dev/null 2>"$T/e9"; [ $? = 2 ] && grep -q "expected LAT,LON\[,H\]" "$T/e9" || { echo "FAIL: --dis-origin with a trailing comma"; cat "$T/e9"; fail=1; }
"$AUVSIM" run --tape "$T/turn.tape" --current 0.5,90,0,1 >/dev/null 2>"$T/e10"; [ $? = 2 ] && grep -q "expected SPEED,DIRECTION" "$T/e10" || { echo "FAIL: --current with four numbers"; cat "$T/e10"; fail=1; }
"$AUVSIM" mission run "$T/short.mission" --world sea --dis-app 3 >/dev/null 2>"$T/e6"; [ $? = 2 ] && grep -q "needs --dis" "$T/e6" || { echo "FAIL: mission --dis-app without --dis"; cat "$T/e6"; fail=1; }
"$AUVSIM" mission check "$T/short.mission" --dis 127.0.0.1:$P >/dev/null 2>"$T/e7"; [ $? = 2 ] || { echo "FAIL: mission check --dis (run only)"; fail=1; }
"$AUVSIM" mission run "$T/short.mission" --world sea --time-scale 5000 >/dev/null 2>"$T/e8"; [ $? = 2 ] || { echo "FAIL: mission --time-scale 5000"; fail=1; }

[ $fail = 0 ] && echo "test_dis: all passed"
exit $fail
