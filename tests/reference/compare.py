#!/usr/bin/env python3
"""Compare two auvsim-format CSV files (reference vs program output).

usage: compare.py REF.csv OUT.csv [--tol-pos 0.02] [--tol-ang DEG]

Rows are matched by their t column.  Prints the maximum absolute difference
per column group: position (x, y, z; also the largest 3-D distance), Euler
angles (deg; the psi difference is wrapped to +-180 deg so that a wrapped
and a continuous heading compare equal), body velocities (m/s), body rates
(deg/s), fins (deg) and rpm.  Exits 1 when the largest 3-D position
distance exceeds --tol-pos (or the angle difference exceeds --tol-ang when
given), or when the files do not have the same rows; 2 on usage errors.
"""
import argparse
import csv
import math
import sys

COLS = ['t', 'x', 'y', 'z', 'phi', 'theta', 'psi', 'u', 'v', 'w', 'p', 'q', 'r',
        'rudder', 'stern', 'bow_port', 'bow_stbd', 'rpm']


def load(path):
    with open(path, newline='') as f:
        rd = csv.reader(f)
        hdr = [h.strip() for h in next(rd)]
        missing = [c for c in COLS if c not in hdr]
        if missing:
            raise ValueError('%s: missing columns %s' % (path, ','.join(missing)))
        idx = [hdr.index(c) for c in COLS]
        rows = {}
        for line in rd:
            if not line:
                continue
            vals = [float(line[i]) for i in idx]
            rows[round(vals[0], 6)] = dict(zip(COLS, vals))
    return rows


def wrap(a):
    return (a + math.pi) % (2 * math.pi) - math.pi


def main(argv=None):
    ap = argparse.ArgumentParser(description='compare two auvsim CSV files')
    ap.add_argument('ref')
    ap.add_argument('out')
    ap.add_argument('--tol-pos', type=float, default=0.02, help='m (3-D distance)')
    ap.add_argument('--tol-ang', type=float, default=None, help='deg (optional)')
    a = ap.parse_args(argv)
    try:
        ref = load(a.ref)
        out = load(a.out)
    except (OSError, ValueError, StopIteration, IndexError) as e:
        print('compare: %s' % e, file=sys.stderr)
        return 1
    common = sorted(set(ref) & set(out))
    ok = True
    if set(ref) != set(out):
        print('row times differ: %d reference rows, %d output rows, %d in common'
              % (len(ref), len(out), len(common)))
        ok = False
    if not common:
        print('no rows in common')
        return 1

    d = {c: (0.0, None) for c in COLS[1:]}
    dist = (0.0, None)
    r2d = 180.0 / math.pi
    for t in common:
        A, B = ref[t], out[t]
        for c in COLS[1:]:
            diff = B[c] - A[c]
            if c == 'psi':
                diff = wrap(diff)
            diff = abs(diff)
            if c in ('phi', 'theta', 'psi', 'p', 'q', 'r',
                     'rudder', 'stern', 'bow_port', 'bow_stbd'):
                diff *= r2d
            if not math.isfinite(diff):
                diff = math.inf
            if diff > d[c][0] or (diff == math.inf and d[c][1] is None):
                d[c] = (diff, t)
        e = math.sqrt(sum((B[c] - A[c]) ** 2 for c in 'xyz'))
        if not math.isfinite(e):
            e = math.inf
        if e > dist[0] or (e == math.inf and dist[1] is None):
            dist = (e, t)

    def grp(name, cols, unit):
        worst = max(cols, key=lambda c: d[c][0])
        print('%-10s max %-12.6g %-6s (%s at t=%s)  %s' % (
            name, d[worst][0], unit, worst, d[worst][1],
            ' '.join('%s=%.3g' % (c, d[c][0]) for c in cols)))
        return d[worst][0]

    print('%d rows compared, t = %g .. %g' % (len(common), common[0], common[-1]))
    print('%-10s max %-12.6g %-6s (at t=%s)' % ('pos3d', dist[0], 'm', dist[1]))
    grp('position', ['x', 'y', 'z'], 'm')
    ang = grp('angles', ['phi', 'theta', 'psi'], 'deg')
    grp('velocity', ['u', 'v', 'w'], 'm/s')
    grp('rates', ['p', 'q', 'r'], 'deg/s')
    grp('fins', ['rudder', 'stern', 'bow_port', 'bow_stbd'], 'deg')
    grp('rpm', ['rpm'], 'rpm')

    if not dist[0] <= a.tol_pos:
        print('FAIL: position difference %.6g m exceeds %g m' % (dist[0], a.tol_pos))
        ok = False
    if a.tol_ang is not None and not ang <= a.tol_ang:
        print('FAIL: angle difference %.6g deg exceeds %g deg' % (ang, a.tol_ang))
        ok = False
    if ok:
        print('OK')
    return 0 if ok else 1


if __name__ == '__main__':
    sys.exit(main())
