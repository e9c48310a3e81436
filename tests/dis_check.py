#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
# Checks for test_dis.sh, independent of auvsim's code: WGS84 geodesy
# written out here from the ellipsoid's definition (auvsim uses PROJ), the
# DIS Euler convention, and comparisons of what tshark and open-dis decoded
# with the run's CSV.
#
#   dis_check.py fields CSV TSHARK.tsv LAT LON SITE APP   (tshark's fields)
#   dis_check.py opendis CSV OPENDIS.jsonl LAT LON SITE APP
#   (either with a last argument N,E,D: the world's current, m/s, which the
#   velocity over the ground includes)
#   dis_check.py remotes SENDER.csv RECEIVER_REMOTES.csv SITE APP
#   dis_check.py fleet TSHARK.tsv LAT LON SITE APP N BOX COLLISIONS
#   (a stress campaign's fleet: entities 1..N, markings AUV0001.., every
#   location inside BOX = XMIN,XMAX,YMIN,YMAX,ZMIN,ZMAX world metres, a 5 s
#   heartbeat, one deactivation each, COLLISIONS Collision PDUs)
#   --h0=H (anywhere): the world origin's ellipsoidal height, m (default 0):
#   sea level is the geoid, so H is the EGM96 undulation there, which
#   test_dis.sh takes from PROJ's cs2cs program
import csv
import json
import math
import sys

A = 6378137.0
F = 1 / 298.257223563
E2 = F * (2 - F)
H0 = 0.0


def ecef_of(lat, lon, h):
    p, l = math.radians(lat), math.radians(lon)
    n = A / math.sqrt(1 - E2 * math.sin(p) ** 2)
    return [(n + h) * math.cos(p) * math.cos(l), (n + h) * math.cos(p) * math.sin(l),
            (n * (1 - E2) + h) * math.sin(p)]


def ned_axes(lat, lon):
    """Columns: north, east, down in ECEF."""
    p, l = math.radians(lat), math.radians(lon)
    sp, cp, sl, cl = math.sin(p), math.cos(p), math.sin(l), math.cos(l)
    n = [-sp * cl, -sp * sl, cp]
    e = [-sl, cl, 0.0]
    d = [-cp * cl, -cp * sl, -sp]
    return [[n[i], e[i], d[i]] for i in range(3)]


def mul(a, b):
    return [[sum(a[i][k] * b[k][j] for k in range(3)) for j in range(3)] for i in range(3)]


def mulv(a, v):
    return [sum(a[i][k] * v[k] for k in range(3)) for i in range(3)]


def tr(a):
    return [[a[j][i] for j in range(3)] for i in range(3)]


def rot_zyx(phi, theta, psi):
    cf, sf, ct, st, cp, sp = (math.cos(phi), math.sin(phi), math.cos(theta), math.sin(theta),
                              math.cos(psi), math.sin(psi))
    return [[cp * ct, cp * st * sf - sp * cf, cp * st * cf + sp * sf],
            [sp * ct, sp * st * sf + cp * cf, sp * st * cf - cp * sf],
            [-st, ct * sf, ct * cf]]


def angle_between(a, b):
    m = mul(tr(a), b)
    c = max(-1.0, min(1.0, 0.5 * (m[0][0] + m[1][1] + m[2][2] - 1)))
    return math.acos(c)


def read_csv(path):
    with open(path) as f:
        # a mission CSV's altitude is empty in a world without a floor
        return [{k: float(v) for k, v in r.items() if v != ""} for r in csv.DictReader(f)]


def expected(row, lat, lon, current=(0.0, 0.0, 0.0)):
    """The ESPDU fields a CSV row should give: ECEF location, velocity and
    the body's rotation relative to ECEF."""
    o = ecef_of(lat, lon, H0)
    # The world is the tangent plane at the origin: ECEF = o + R_en * ned.
    R = ned_axes(lat, lon)
    ned = [row["x"], row["y"], row["z"]]
    loc = [o[i] + mulv(R, ned)[i] for i in range(3)]
    Rnb = rot_zyx(row["phi"], row["theta"], row["psi"])
    ground = [a + c for a, c in zip(mulv(Rnb, [row["u"], row["v"], row["w"]]), current)]
    vel = mulv(R, ground)
    return loc, vel, mul(R, Rnb)


def check_records(rows, recs, lat, lon, site, app, who, current=(0.0, 0.0, 0.0)):
    by_t = {round(r["t"], 6): r for r in rows}
    dt = rows[1]["t"] - rows[0]["t"]
    bad = 0
    n = 0
    last_t = None
    for rec in recs:
        if rec["type"] != 1:
            continue
        if rec.get("deactivated"):
            continue
        t = round(round(rec["ts"] / dt) * dt, 6)
        row = by_t.get(t)
        if row is None:
            print(f"{who}: ESPDU at t={rec['ts']} has no CSV row")
            bad += 1
            continue
        n += 1
        loc, vel, Reb = expected(row, lat, lon, current)
        dl = math.dist(loc, rec["loc"])
        dv = math.dist(vel, rec["vel"])
        dang = angle_between(Reb, rot_zyx(rec["ori"][2], rec["ori"][1], rec["ori"][0]))
        ids_ok = (rec["site"], rec["app"], rec["entity"]) == (site, app, 1)
        type_ok = rec["etype"][:5] == [1, 4, 225, 8, 1]
        # location to 1 mm (doubles), velocity to float32 and tshark's 6
        # printed digits, orientation to 6 digits of radians
        if dl > 1e-3 or dv > 2e-4 * max(1.0, math.hypot(*vel)) or dang > 2e-5 or not ids_ok or not type_ok:
            print(f"{who}: t={t}: location off {dl:.3g} m, velocity off {dv:.3g} m/s, "
                  f"orientation off {math.degrees(dang):.3g} deg, ids {ids_ok}, type {type_ok}: "
                  f"{rec}")
            bad += 1
        if last_t is not None and t - last_t > 5.0 + dt + 1e-9:
            print(f"{who}: {t - last_t:.2f} s between updates (heartbeat is 5 s)")
            bad += 1
        last_t = t
    if n < 3:
        print(f"{who}: only {n} Entity State PDUs")
        bad += 1
    print(f"{who}: {n} Entity State PDUs match the CSV" if not bad else f"{who}: {bad} mismatches")
    return bad


def tshark_records(path):
    recs = []
    with open(path) as f:
        for line in f:
            c = line.rstrip("\n").split("\t")
            if len(c) < 16 or c[1] == "":
                continue
            first = lambda s: s.split(",")[0]
            rec = {"type": int(c[1]), "ts": float(c[2])}
            if rec["type"] == 1:
                rec.update(site=int(first(c[3])), app=int(first(c[4])), entity=int(first(c[5])),
                           etype=[int(first(c[i])) for i in (6, 7, 8, 9, 10)],
                           loc=[float(c[i]) for i in (11, 12, 13)],
                           vel=[float(c[i]) for i in (14, 15, 16)],
                           ori=[float(c[i]) for i in (17, 18, 19)])
            recs.append(rec)
    return recs


def opendis_records(path):
    recs = []
    with open(path) as f:
        for line in f:
            recs.append(json.loads(line))
    return recs


def pdu_times(tsv, site, app):
    """The sender time stamps of (site, app)'s Entity State PDUs in a
    --dis-log's tshark fields: in the sender's own log, those it sent; in
    another's, those that one received (a log holds what its process sends
    and the others' PDUs it receives), in order."""
    return sorted(r["ts"] for r in tshark_records(tsv)
                  if r["type"] == 1 and (r["site"], r["app"]) == (site, app))


def _newer_sent(sent, t0, t):
    """Whether the sender sent a PDU after the one stamped t0 and by t."""
    import bisect
    j = bisect.bisect_right(sent, t0 + 1e-9)
    return j < len(sent) and sent[j] <= t + 1e-9


def check_remotes(sender_csv, remotes_csv, site, app, sender_tsv=None, receiver_tsv=None):
    """The receiver's dead reckoning of (site, app) against the sender's
    truth at the sender time each row stands for. The protocol's promise,
    1 m and 3 deg, holds while the receiver has the newest PDU the sender
    had sent by then. The sender decides from sim time alone, so which rows
    those are follows from the two logs: row with `updates` u reckons from
    the u-th PDU the receiver heard (receiver_tsv), and is current unless
    the sender (sender_tsv) sent another after that one and by the row's
    time. A stale row (the sender's host paused it, a slow hop) is off by
    wall-clock latency, not by the protocol: counted and shown, not held to
    the threshold. Without the logs every row is."""
    truth = read_csv(sender_csv)
    ts = [r["t"] for r in truth]
    sent = pdu_times(sender_tsv, site, app) if sender_tsv else None
    heard = pdu_times(receiver_tsv, site, app) if receiver_tsv else None
    n = bad = stale = 0
    worst_p = worst_a = worst_stale_p = worst_stale_a = 0.0
    import bisect
    with open(remotes_csv) as f:
        for r in csv.DictReader(f):
            if (int(r["site"]), int(r["app"])) != (site, app):
                continue
            t = float(r["sender_t"])
            if t < ts[0] or t > ts[-1]:
                continue
            # the truth at t, linear between the sender's steps
            k = min(max(bisect.bisect_right(ts, t) - 1, 0), len(ts) - 2)
            a, b = truth[k], truth[k + 1]
            s = (t - a["t"]) / (b["t"] - a["t"])
            p = [a[c] + s * (b[c] - a[c]) for c in ("x", "y", "z")]
            q = [float(r[c]) for c in ("x", "y", "z")]
            dp = math.dist(p, q)
            Rt = rot_zyx(a["phi"] + s * (b["phi"] - a["phi"]), a["theta"] + s * (b["theta"] - a["theta"]),
                         a["psi"] + s * (b["psi"] - a["psi"]))
            Rr = rot_zyx(float(r["phi"]), float(r["theta"]), float(r["psi"]))
            da = math.degrees(angle_between(Rt, Rr))
            u = int(r["updates"])
            if sent is not None and (u > len(heard) or _newer_sent(sent, heard[u - 1], t)):
                stale += 1
                worst_stale_p, worst_stale_a = max(worst_stale_p, dp), max(worst_stale_a, da)
                continue
            worst_p, worst_a = max(worst_p, dp), max(worst_a, da)
            n += 1
            # the thresholds, and what moves while a PDU is on its way: two
            # I/O threads polling every 5 ms, allowed 50 ms at the rates
            # flown here (under 2 m/s, 10 deg/s); without the logs a row
            # the host delayed longer than that fails here
            if dp > 1.0 + 0.1 or da > 3.0 + 0.5:
                bad += 1
                if bad < 5:
                    print(f"remote {site}:{app} at sender t={t:.3f}: {dp:.3f} m, {da:.3f} deg off")
    print(f"remotes {site}:{app}: {n} samples, worst {worst_p:.3f} m, {worst_a:.3f} deg"
          + (f"; {stale} stale (the sender's newer PDU not yet heard), worst {worst_stale_p:.3f} m, "
             f"{worst_stale_a:.3f} deg" if sent is not None else ""))
    if n < 20:
        print("too few samples of the other entity")
        return 1
    return 1 if bad else 0


def fleet_tsv(path):
    """tshark's fields for a fleet: type, ts, site, app, entity (the first:
    the issuing entity of a Collision PDU), loc x y z, marking, appearance."""
    recs = []
    with open(path) as f:
        for line in f:
            c = line.rstrip("\n").split("\t")
            if len(c) < 10 or c[0] == "":
                continue
            first = lambda s: s.split(",")[0]
            rec = {"type": int(c[0]), "ts": float(c[1]), "id": tuple(int(first(c[i])) for i in (2, 3, 4))}
            if rec["type"] == 1:
                rec.update(loc=[float(c[i]) for i in (5, 6, 7)], marking=c[8],
                           appearance=int(c[9], 0))
            recs.append(rec)
    return recs


def check_fleet(path, lat, lon, site, app, n, box, collisions):
    recs = fleet_tsv(path)
    o = ecef_of(lat, lon, H0)
    R = ned_axes(lat, lon)
    bad = 0
    by = {}
    ncol = 0
    for r in recs:
        if r["type"] == 4:
            ncol += 1
            if r["id"][:2] != (site, app) or not 1 <= r["id"][2] <= n:
                print(f"fleet: Collision PDU from {r['id']}")
                bad += 1
            continue
        if r["type"] != 1:
            continue
        by.setdefault(r["id"], []).append(r)
        e = r["id"][2]
        if r["id"][:2] != (site, app) or r["marking"] != f"AUV{e:04d}":
            print(f"fleet: entity {r['id']} marked '{r['marking']}'")
            bad += 1
        # ECEF -> world: R^T (loc - o), R's columns north, east, down
        d = [r["loc"][i] - o[i] for i in range(3)]
        w = [sum(R[k][j] * d[k] for k in range(3)) for j in range(3)]
        if not all(box[2 * j] <= w[j] <= box[2 * j + 1] for j in range(3)):
            print(f"fleet: entity {e} at t={r['ts']:.2f} s is at world {w}, outside {box}")
            bad += 1
    ids = sorted(by)
    if ids != [(site, app, e) for e in range(1, n + 1)]:
        print(f"fleet: {len(ids)} distinct entities, expected {n}: {ids[:5]}...")
        bad += 1
    worst_gap = 0.0
    for k, rs in by.items():
        live = [r for r in rs if not r["appearance"] & (1 << 23)]
        ts = [r["ts"] for r in live]
        gaps = [b - a for a, b in zip(ts, ts[1:])]
        worst_gap = max([worst_gap] + gaps)
        if not rs[-1]["appearance"] & (1 << 23) or len(rs) - len(live) != 1:
            print(f"fleet: entity {k}: {len(rs) - len(live)} deactivations, last not one")
            bad += 1
    if worst_gap > 5.0 + 0.1 + 1e-6:
        print(f"fleet: {worst_gap:.2f} s between one entity's updates (heartbeat 5 s)")
        bad += 1
    if ncol != collisions:
        print(f"fleet: {ncol} Collision PDUs for {collisions} contacts")
        bad += 1
    print(f"fleet: {len(ids)} entities, {sum(len(v) for v in by.values())} Entity State PDUs, "
          f"{ncol} Collision PDUs, longest gap {worst_gap:.2f} s" + (f", {bad} faults" if bad else ""))
    return bad


def main():
    global H0
    for a in list(sys.argv):
        if a.startswith("--h0="):
            H0 = float(a[5:])
            sys.argv.remove(a)
    mode = sys.argv[1]
    if mode == "fleet":
        box = [float(v) for v in sys.argv[8].split(",")]
        sys.exit(1 if check_fleet(sys.argv[2], float(sys.argv[3]), float(sys.argv[4]),
                                  int(sys.argv[5]), int(sys.argv[6]), int(sys.argv[7]), box,
                                  int(sys.argv[9])) else 0)
    if mode in ("fields", "opendis"):
        rows = read_csv(sys.argv[2])
        recs = tshark_records(sys.argv[3]) if mode == "fields" else opendis_records(sys.argv[3])
        lat, lon = float(sys.argv[4]), float(sys.argv[5])
        site, app = int(sys.argv[6]), int(sys.argv[7])
        current = [float(c) for c in sys.argv[8].split(",")] if len(sys.argv) > 8 else [0.0] * 3
        sys.exit(1 if check_records(rows, recs, lat, lon, site, app, mode, current) else 0)
    if mode == "remotes":
        logs = sys.argv[6:8] if len(sys.argv) > 7 else [None, None]
        sys.exit(check_remotes(sys.argv[2], sys.argv[3], int(sys.argv[4]), int(sys.argv[5]), *logs))
    sys.exit(2)


if __name__ == "__main__":
    main()
