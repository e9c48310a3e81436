#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# DIS fleets and the geoid, checked by programs no one here wrote:
#  1. `auvsim stress --dis`: every vehicle of the campaign is its own entity.
#     tshark decodes the log: as many distinct entity ids as vehicles
#     (SITE:APP:1..N), markings AUV0001.., the subsurface AUV type, every
#     location inside the pool once converted back to world metres by
#     dis_check.py's own WGS84 (and cs2cs's EGM96 undulation), a 5 s
#     heartbeat per entity, one deactivation each at the end, and one
#     Collision PDU per contact the stress table counts. The campaign's state
#     digest is the same with and without --dis, and with a rate cap.
#  2. receiving: an Entity State PDU written here (not by auvsim) for a
#     place 300 m above mean sea level over the bay's origin (ellipsoidal
#     height 300 m + cs2cs's undulation) is 300 m above auvsim's sea (z = -300).
#  3. no geoid grid (PROJ_DATA without egm96_15.gtx): said once on stderr,
#     and heights fall back to the ellipsoid (the log's locations then fit
#     an origin at ellipsoidal height 0).
# Usage: test_dis_fleet.sh AUVSIM_BINARY SOURCE_DIR
set -u
AUVSIM=$1
SRC=$2
HERE=$SRC/tests
T=$(mktemp -d)
trap 'kill $(jobs -p) 2>/dev/null; rm -rf "$T"' EXIT
fail=0
command -v tshark >/dev/null || { echo "FAIL: tshark is not installed (scripts/setup.sh installs it)"; exit 1; }
command -v cs2cs >/dev/null || { echo "FAIL: cs2cs is not installed (proj-bin; scripts/setup.sh installs it)"; exit 1; }
free_port() { python3 -c 'import socket; s=socket.socket(socket.AF_INET, socket.SOCK_DGRAM); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])'; }
undulation() { echo "$1 $2 0" | cs2cs -f %.4f EPSG:4326+5773 EPSG:4979 | awk '{print $3}'; }
FIELDS=(-e dis.pdu_type -e dis.timestamp -e dis.entity_id_site -e dis.entity_id_application
  -e dis.entity_id_entity -e dis.entity_location.x -e dis.entity_location.y -e dis.entity_location.z
  -e dis.entity_marking -e dis.appearance)
# the NPS pool's stated origin (docs/dis.md) and the pool's box, with a
# hull's reach beyond the walls' tolerance: x, y +-0.5 m, z -1.5 .. depth + 0.5
PLAT=36.5955
PLON=-121.8755
PN=$(undulation $PLAT $PLON)
BOX=-18.8,18.8,-9.65,9.65,-1.5,2.94
NV=24
STRESS=(stress --vehicles $NV --seconds 20 --seed 11 --world pool --workers 1)

echo "[$SECONDS s] 1. a stress fleet as $NV entities"
"$AUVSIM" "${STRESS[@]}" >"$T/plain.txt" 2>"$T/plain.err" || { echo "FAIL: stress"; cat "$T/plain.err"; fail=1; }
P=$(free_port)
"$AUVSIM" "${STRESS[@]}" --dis 127.0.0.1:$P --dis-site 5 --dis-app 55 --dis-log "$T/fleet.pcap" \
  >"$T/dis.txt" 2>"$T/dis.err" || { echo "FAIL: stress --dis"; cat "$T/dis.err"; fail=1; }
P2=$(free_port)
"$AUVSIM" "${STRESS[@]}" --dis 127.0.0.1:$P2 --dis-app 56 --dis-rate 5 \
  >"$T/capped.txt" 2>"$T/capped.err" || { echo "FAIL: stress --dis --dis-rate 5"; cat "$T/capped.err"; fail=1; }
d0=$(grep "state digest" "$T/plain.txt"); d1=$(grep "state digest" "$T/dis.txt"); d2=$(grep "state digest" "$T/capped.txt")
[ -n "$d0" ] && [ "$d0" = "$d1" ] && [ "$d0" = "$d2" ] || { echo "FAIL: digests differ: '$d0' '$d1' '$d2'"; fail=1; }
grep -q "^auvsim stress: dis: sent [0-9]" "$T/dis.err" || { echo "FAIL: no DIS summary"; cat "$T/dis.err"; fail=1; }
contacts=$(sed -n 's/^contacts by material: //p' "$T/dis.txt" | tr ',' '\n' | awk '{s += $2} END {print s + 0}')
tshark -r "$T/fleet.pcap" -d udp.port==$P,dis -T fields -E separator=/t "${FIELDS[@]}" \
  >"$T/fleet.tsv" 2>"$T/tshark.err" || { echo "FAIL: tshark"; cat "$T/tshark.err"; fail=1; }
python3 "$HERE/dis_check.py" fleet "$T/fleet.tsv" $PLAT $PLON 5 55 $NV $BOX $contacts --h0=$PN || fail=1
[ "$contacts" -gt 0 ] || { echo "FAIL: the campaign had no contacts to publish"; fail=1; }
# the cap: at 5 PDU/s the queue drains slowly, and what is left 1 s after
# the campaign ends is dropped and counted (nothing lost unsaid)
counts() { sed -n 's/^auvsim stress: dis: sent \([0-9]*\) .*queue full \([0-9]*\), dropped at exit \([0-9]*\)$/\1 \2 \3/p' "$1"; }
read -r s1 q1 x1 <<<"$(counts "$T/dis.err")"
read -r s2 q2 x2 <<<"$(counts "$T/capped.err")"
echo "digest ${d0#state digest: }, $contacts contacts; sent ${s1:-?} (queue full ${q1:-?}, dropped at exit ${x1:-?});" \
  "capped at 5 PDU/s: sent ${s2:-?} (queue full ${q2:-?}, dropped at exit ${x2:-?})"
[ "${q1:-x}" = 0 ] && [ "${x1:-x}" = 0 ] && [ "${q2:-x}" = 0 ] && [ "${x2:-0}" -gt 0 ] && [ $((s2 + x2)) = "$s1" ] \
  || { echo "FAIL: the rate cap's counts"; cat "$T/dis.err" "$T/capped.err"; fail=1; }
"$AUVSIM" "${STRESS[@]}" --dis 127.0.0.1:$P --shard 1/2 >/dev/null 2>"$T/e1"; [ $? = 2 ] || { echo "FAIL: --dis with --shard"; fail=1; }
"$AUVSIM" "${STRESS[@]}" --dis 127.0.0.1:$P --dis-marking LONGNAME >/dev/null 2>"$T/e2"; [ $? = 2 ] && grep -q "at most 7" "$T/e2" || { echo "FAIL: a fleet marking of 8 characters"; cat "$T/e2"; fail=1; }
"$AUVSIM" stress --vehicles 5000 --seconds 1 --seed 1 --dis 127.0.0.1:$P >/dev/null 2>"$T/e3"; [ $? = 2 ] || { echo "FAIL: 5000 entities"; fail=1; }
"$AUVSIM" "${STRESS[@]}" --dis-rate 10 >/dev/null 2>"$T/e4"; [ $? = 2 ] && grep -q "needs --dis" "$T/e4" || { echo "FAIL: --dis-rate without --dis"; fail=1; }

echo "[$SECONDS s] 2. an aircraft 300 m above mean sea level"
BLAT=36.7900
BLON=-121.9000
BN=$(undulation $BLAT $BLON)
P=$(free_port)
printf '# auvsim tape 1\ninit u=1.5 z=10 rpm=1000\nend 4.0\n' >"$T/s.tape"
"$AUVSIM" run --tape "$T/s.tape" --world sea --time-scale 1 --dis 127.0.0.1:$P --dis-app 61 \
  --dis-remotes "$T/air.csv" --quiet 2>"$T/air.err" &
pr=$!
python3 - "$P" "$BLAT" "$BLON" "$BN" $pr <<'PY' || { echo "FAIL: sending the aircraft"; fail=1; }
import math, os, socket, struct, sys, time
port, lat, lon, n = int(sys.argv[1]), float(sys.argv[2]), float(sys.argv[3]), float(sys.argv[4])
A, F = 6378137.0, 1 / 298.257223563
E2 = F * (2 - F)
p, l, h = math.radians(lat), math.radians(lon), 300.0 + n   # 300 m above the geoid
N = A / math.sqrt(1 - E2 * math.sin(p) ** 2)
loc = ((N + h) * math.cos(p) * math.cos(l), (N + h) * math.cos(p) * math.sin(l), (N * (1 - E2) + h) * math.sin(p))
def espdu():  # IEEE 1278.1 Entity State PDU, v7, static (DRM 1), an aircraft
    b = struct.pack(">BBBBIHBB", 7, 1, 1, 1, 0, 144, 0, 0)
    b += struct.pack(">HHHBB", 9, 9, 1, 2, 0) + struct.pack(">BBHBBBB", 1, 2, 225, 1, 0, 0, 0) * 2
    b += struct.pack(">3f", 0, 0, 0) + struct.pack(">3d", *loc) + struct.pack(">3f", 0, 0, 0)
    b += struct.pack(">I", 0) + bytes([1]) + bytes(15) + bytes(24) + bytes([1]) + b"F-16".ljust(11, b"\0")
    return b + struct.pack(">I", 0)
s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
end = time.time() + 60
while time.time() < end:  # every 0.1 s while the run lives (it may start slowly under load)
    try:  # (a finished run is a zombie until the shell waits for it)
        with open(f"/proc/{sys.argv[5]}/stat") as f:
            if f.read().split(")")[-1].split()[0] == "Z":
                break
    except OSError:
        break
    s.sendto(espdu(), ("127.0.0.1", port))
    time.sleep(0.1)
PY
wait $pr || { echo "FAIL: run receiving the aircraft"; cat "$T/air.err"; fail=1; }
z=$(awk -F, 'NR > 1 && $2 == 9 && $4 == 1 {z = $13} END {print z}' "$T/air.csv")
awk -v z="${z:-x}" 'BEGIN { exit !(z != "x" && z > -300.01 && z < -299.99) }' \
  || { echo "FAIL: the aircraft 300 m above sea level is at z '${z:-}' (not -300)"; head -3 "$T/air.csv"; fail=1; }
echo "the aircraft at z = $z m (undulation $BN m applied)"

echo "[$SECONDS s] 3. no geoid grid: said once, heights on the ellipsoid"
PD=$T/projdata
mkdir -p "$PD"
ln -s /usr/share/proj/proj.db "$PD/proj.db"
P=$(free_port)
PROJ_DATA=$PD PROJ_LIB=$PD "$AUVSIM" stress --vehicles 3 --seconds 6 --seed 2 --world pool \
  --dis 127.0.0.1:$P --dis-site 5 --dis-app 57 --dis-log "$T/nogeoid.pcap" >/dev/null 2>"$T/ng.err" \
  || { echo "FAIL: stress without the grid"; cat "$T/ng.err"; fail=1; }
[ "$(grep -c "warning: no geoid" "$T/ng.err")" = 1 ] || { echo "FAIL: the missing grid not said once"; cat "$T/ng.err"; fail=1; }
grep "warning: no geoid" "$T/ng.err"
tshark -r "$T/nogeoid.pcap" -d udp.port==$P,dis -T fields -E separator=/t "${FIELDS[@]}" >"$T/ng.tsv" 2>/dev/null
ncol=$(awk -F'\t' '$1 == 4' "$T/ng.tsv" | wc -l)
python3 "$HERE/dis_check.py" fleet "$T/ng.tsv" $PLAT $PLON 5 57 3 $BOX $ncol --h0=0 || { echo "FAIL: the fallback's locations"; fail=1; }

[ $fail = 0 ] && echo "test_dis_fleet: all passed"
exit $fail
