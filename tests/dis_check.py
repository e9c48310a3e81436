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
import csv
import json
import math
import sys

A = 6378137.0
F = 1 / 298.257223563
E2 = F * (2 - F)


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
    o = ecef_of(lat, lon, 0.0)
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


def check_remotes(sender_csv, remotes_csv, site, app):
    truth = read_csv(sender_csv)
    ts = [r["t"] for r in truth]
    n = bad = 0
    worst_p = worst_a = 0.0
    with open(remotes_csv) as f:
        for r in csv.DictReader(f):
            if (int(r["site"]), int(r["app"])) != (site, app):
                continue
            t = float(r["sender_t"])
            if t < ts[0] or t > ts[-1]:
                continue
            # the truth at t, linear between the sender's steps
            import bisect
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
            worst_p, worst_a = max(worst_p, dp), max(worst_a, da)
            n += 1
            # the thresholds, and what moves while a PDU is on its way: two
            # I/O threads polling every 5 ms and a loaded host, allowed 50 ms
            # at the rates flown here (under 2 m/s, 10 deg/s)
            if dp > 1.0 + 0.1 or da > 3.0 + 0.5:
                bad += 1
                if bad < 5:
                    print(f"remote {site}:{app} at sender t={t:.3f}: {dp:.3f} m, {da:.3f} deg off")
    print(f"remotes {site}:{app}: {n} samples, worst {worst_p:.3f} m, {worst_a:.3f} deg")
    if n < 20:
        print("too few samples of the other entity")
        return 1
    return 1 if bad else 0


def main():
    mode = sys.argv[1]
    if mode in ("fields", "opendis"):
        rows = read_csv(sys.argv[2])
        recs = tshark_records(sys.argv[3]) if mode == "fields" else opendis_records(sys.argv[3])
        lat, lon = float(sys.argv[4]), float(sys.argv[5])
        site, app = int(sys.argv[6]), int(sys.argv[7])
        current = [float(c) for c in sys.argv[8].split(",")] if len(sys.argv) > 8 else [0.0] * 3
        sys.exit(1 if check_records(rows, recs, lat, lon, site, app, mode, current) else 0)
    if mode == "remotes":
        sys.exit(check_remotes(sys.argv[2], sys.argv[3], int(sys.argv[4]), int(sys.argv[5])))
    sys.exit(2)


if __name__ == "__main__":
    main()
