#!/usr/bin/env python3
"""Independent reference model of the NPS AUV II (Healey & Lienard 1993).

Written from docs/vehicle-model.md and docs/interfaces.md only, without
reading auvsim's C sources.  Pure Python 3, standard library only.

Formulation (deliberately different from auvsim where possible):
  * attitude integrated as zyx Euler angles through T(phi, theta);
  * M nu_dot = tau solved by Gaussian elimination with partial pivoting at
    every evaluation (no stored inverse);
  * actuator first-order lags in the same 17-state ODE, classical RK4.

usage: npsauv_ref.py --tape T.tape --csv OUT.csv [--dt 0.01]
                     [--duration S] [--csv-every 0.1] [--rpm-max 1500]
"""
import argparse
import math
import sys

DEG = math.pi / 180.0

# --------------------------------------------------------------------------
# Parameters (vehicle-model.md section 2)
# --------------------------------------------------------------------------
L = 5.3
G = 9.81
W = 53400.0
BUOY = 53400.0
MASS = W / G
RHO = 1025.0
XG, YG, ZG = 0.0, 0.0, 0.061
XB, YB, ZB = 0.0, 0.0, 0.0
IX, IY, IZ = 2038.0, 13587.0, 13587.0
IXY, IYZ, IXZ = -13.58, -13.58, -13.58
CDY, CDZ = 0.5, 0.6
NSTATIONS = 11
STATION_X = [-L / 2 + k * L / 10 for k in range(NSTATIONS)]
STATION_H = [0.53] * NSTATIONS
STATION_B = [0.53] * NSTATIONS
CD0 = 0.00385
T_ACT = 0.1
FIN_MAX = 20.0 * DEG
RPM_MAX_DEFAULT = 1500.0

C = dict(
    # X
    Xudot=-7.6e-3, Xpp=7.0e-3, Xqq=-1.5e-2, Xrr=4.0e-3, Xpr=7.5e-4,
    Xwq=-2.0e-1, Xvp=-3.0e-3, Xvr=2.0e-2, Xvv=5.3e-2, Xww=1.7e-1,
    Xqds=2.5e-2, Xqdb2=-1.3e-3, Xrdr=-1.0e-3, Xvdr=1.7e-3, Xwds=4.6e-2,
    Xwdb2=5.0e-3, Xdsds=-1.0e-2, Xdrdr=-1.0e-2, Xqdsn=2.0e-3,
    Xwdsn=3.5e-3, Xdsdsn=-1.6e-3,
    # Y
    Yvdot=-5.5e-2, Ypdot=1.2e-4, Yrdot=1.2e-3, Ypq=4.0e-3, Yqr=-6.5e-3,
    Yp=3.0e-3, Yr=3.0e-2, Yvq=2.4e-2, Ywp=2.3e-1, Ywr=-1.9e-2, Yv=-1.0e-1,
    Yvw=6.8e-2, Ydr=2.7e-2,
    # Z
    Zwdot=-2.4e-1, Zqdot=-6.8e-3, Zpp=1.3e-4, Zpr=6.7e-3, Zrr=-7.4e-3,
    Zq=-1.4e-1, Zvp=-4.8e-2, Zvr=4.5e-2, Zw=-3.0e-1, Zvv=-6.8e-2,
    Zds=-7.3e-2, Zdb2=-1.3e-2, Zqn=-2.9e-3, Zwn=-5.1e-3, Zdsn=-1.0e-2,
    # K
    Kpdot=-1.0e-3, Kvdot=1.2e-4, Krdot=-3.4e-5, Kpq=-6.9e-5, Kqr=1.7e-2,
    Kp=-1.1e-2, Kr=-8.4e-4, Kvq=-5.1e-3, Kwp=-1.3e-4, Kwr=1.4e-2,
    Kv=3.1e-3, Kvw=-1.9e-1, Kdb2=0.0, Kpn=-5.7e-4, Kprop=0.0,
    # M
    Mqdot=-1.7e-2, Mwdot=-6.8e-3, Mpp=5.3e-5, Mpr=5.0e-3, Mrr=2.9e-3,
    Muq=-6.8e-2, Mvp=1.2e-3, Mvr=1.7e-2, Muw=1.0e-1, Mvv=-2.6e-2,
    Mds=-4.1e-2, Mdb2=3.5e-3, Mqn=-1.6e-3, Mwn=-2.9e-3, Mdsn=-5.2e-3,
    # N
    Nrdot=-3.4e-3, Nvdot=1.2e-3, Npdot=-3.4e-5, Npq=-2.1e-2, Nqr=2.7e-3,
    Np=-8.4e-4, Nr=-1.6e-2, Nvq=-1.0e-2, Nwp=-1.7e-2, Nwr=7.4e-3,
    Nv=-7.4e-3, Nvw=-2.7e-2, Ndr=-1.3e-2, Nprop=0.0,
)

R2 = RHO * L ** 2 / 2
R3 = RHO * L ** 3 / 2
R4 = RHO * L ** 4 / 2
R5 = RHO * L ** 5 / 2


def mass_matrix():
    """M = M_RB + M_A, built term by term (6x6 list of lists)."""
    m = MASS
    M = [[0.0] * 6 for _ in range(6)]
    # rigid body, translational block m I3
    for i in range(3):
        M[i][i] = m
    # coupling: upper right -m S(rG), lower left m S(rG)
    # S(a) = [[0,-a3,a2],[a3,0,-a1],[-a2,a1,0]]
    S = [[0.0, -ZG, YG], [ZG, 0.0, -XG], [-YG, XG, 0.0]]
    for i in range(3):
        for j in range(3):
            M[i][3 + j] += -m * S[i][j]
            M[3 + i][j] += m * S[i][j]
    # inertia about the origin; products enter with a minus sign
    I0 = [[IX, -IXY, -IXZ], [-IXY, IY, -IYZ], [-IXZ, -IYZ, IZ]]
    for i in range(3):
        for j in range(3):
            M[3 + i][3 + j] += I0[i][j]
    # added mass (1-based indices in the doc)
    add = {
        (1, 1): -R3 * C['Xudot'],
        (2, 2): -R3 * C['Yvdot'], (2, 4): -R4 * C['Ypdot'],
        (2, 6): -R4 * C['Yrdot'],
        (3, 3): -R3 * C['Zwdot'], (3, 5): -R4 * C['Zqdot'],
        (4, 2): -R4 * C['Kvdot'], (4, 4): -R5 * C['Kpdot'],
        (4, 6): -R5 * C['Krdot'],
        (5, 3): -R4 * C['Mwdot'], (5, 5): -R5 * C['Mqdot'],
        (6, 2): -R4 * C['Nvdot'], (6, 4): -R5 * C['Npdot'],
        (6, 6): -R5 * C['Nrdot'],
    }
    for (i, j), val in add.items():
        M[i - 1][j - 1] += val
    return M


MASS_MATRIX = mass_matrix()


def solve(A, b):
    """Gaussian elimination with partial pivoting; A, b are not modified."""
    n = len(b)
    a = [row[:] + [b[i]] for i, row in enumerate(A)]
    for k in range(n):
        piv = max(range(k, n), key=lambda i: abs(a[i][k]))
        if a[piv][k] == 0.0:
            raise ZeroDivisionError("singular mass matrix")
        if piv != k:
            a[k], a[piv] = a[piv], a[k]
        akk = a[k][k]
        for i in range(k + 1, n):
            f = a[i][k] / akk
            if f != 0.0:
                ai, ak = a[i], a[k]
                for j in range(k, n + 1):
                    ai[j] -= f * ak[j]
    x = [0.0] * n
    for i in range(n - 1, -1, -1):
        s = a[i][n]
        for j in range(i + 1, n):
            s -= a[i][j] * x[j]
        x[i] = s / a[i][i]
    return x


def sgn(x):
    return (x > 0) - (x < 0)


def clamp(x, lim):
    return -lim if x < -lim else (lim if x > lim else x)


def forces(nu, eta_ang, dr, ds, dbp, dbs, rpm):
    """Sum of all force buckets (section 3), actuator values already clamped."""
    u, v, w, p, q, r = nu
    phi, th = eta_ang
    m = MASS
    c = C
    db = dbp + dbs

    # Newton-Euler velocity products
    X = m * (v * r - w * q + XG * (q * q + r * r) - YG * p * q - ZG * p * r)
    Y = -m * (u * r - w * p + XG * p * q - YG * (p * p + r * r) + ZG * q * r)
    Z = -m * (v * p - u * q + XG * p * r + YG * q * r - ZG * (p * p + q * q))
    K = ((IY - IZ) * q * r - IXY * p * r + IYZ * (q * q - r * r) + IXZ * p * q
         - m * (YG * (v * p - u * q) - ZG * (u * r - w * p)))
    Mm = ((IZ - IX) * p * r + IXY * q * r - IYZ * p * q + IXZ * (r * r - p * p)
          + m * (XG * (v * p - u * q) - ZG * (w * q - v * r)))
    N = ((IX - IY) * p * q + IXY * (p * p - q * q) + IYZ * p * r - IXZ * q * r
         - m * (XG * (u * r - w * p) - YG * (w * q - v * r)))

    # angular-angular
    X += R4 * (c['Xpp'] * p * p + c['Xqq'] * q * q + c['Xrr'] * r * r + c['Xpr'] * p * r)
    Y += R4 * (c['Ypq'] * p * q + c['Yqr'] * q * r)
    Z += R4 * (c['Zpp'] * p * p + c['Zpr'] * p * r + c['Zrr'] * r * r)
    K += R5 * (c['Kpq'] * p * q + c['Kqr'] * q * r)
    Mm += R5 * (c['Mpp'] * p * p + c['Mpr'] * p * r + c['Mrr'] * r * r)
    N += R5 * (c['Npq'] * p * q + c['Nqr'] * q * r)

    # linear-angular
    X += R3 * (c['Xwq'] * w * q + c['Xvp'] * v * p + c['Xvr'] * v * r)
    Y += R3 * (c['Yp'] * u * p + c['Yr'] * u * r + c['Yvq'] * v * q
               + c['Ywp'] * w * p + c['Ywr'] * w * r)
    Z += R3 * (c['Zq'] * u * q + c['Zvp'] * v * p + c['Zvr'] * v * r)
    K += R4 * (c['Kp'] * u * p + c['Kr'] * u * r + c['Kvq'] * v * q
               + c['Kwp'] * w * p + c['Kwr'] * w * r)
    Mm += R4 * (c['Muq'] * u * q + c['Mvp'] * v * p + c['Mvr'] * v * r)
    N += R4 * (c['Np'] * u * p + c['Nr'] * u * r + c['Nvq'] * v * q
               + c['Nwp'] * w * p + c['Nwr'] * w * r)

    # linear-linear
    X += R2 * (c['Xvv'] * v * v + c['Xww'] * w * w)
    Y += R2 * (c['Yv'] * u * v + c['Yvw'] * v * w)
    Z += R2 * (c['Zw'] * u * w + c['Zvv'] * v * v)
    K += R3 * (c['Kv'] * u * v + c['Kvw'] * v * w)
    Mm += R3 * (c['Muw'] * u * w + c['Mvv'] * v * v)
    N += R3 * (c['Nv'] * u * v + c['Nvw'] * v * w)

    # propulsion
    n_rad = rpm * 2.0 * math.pi / 60.0
    ug = u + 1e-10
    eta = 0.012 * n_rad / ug
    xprop = CD0 * (eta * abs(eta) - 1.0)
    ct = 0.008 * L * L * eta * abs(eta) / 2.0
    ct1 = 0.008 * L * L / 2.0
    su = sgn(ug) or 1
    eps = -1.0 + (sgn(n_rad) / su) * (math.sqrt(ct + 1.0) - 1.0) / (math.sqrt(ct1 + 1.0) - 1.0)

    # control surfaces and propeller wake
    uu = u * u
    X += (R3 * (c['Xrdr'] * u * r * dr + (c['Xqds'] * ds + c['Xqdb2'] * db) * u * q)
          + R2 * (c['Xvdr'] * u * v * dr + (c['Xwds'] * ds + c['Xwdb2'] * db) * u * w
                  + (c['Xdsds'] * ds * ds + c['Xdrdr'] * dr * dr) * uu)
          + eps * (R3 * c['Xqdsn'] * u * q * ds
                   + R2 * (c['Xwdsn'] * u * w * ds + c['Xdsdsn'] * uu * ds * ds))
          + R2 * uu * xprop)
    Y += R2 * c['Ydr'] * uu * dr
    Z += (R2 * uu * (c['Zds'] * ds + c['Zdb2'] * db)
          + eps * (R3 * c['Zqn'] * u * q + R2 * (c['Zwn'] * u * w + c['Zdsn'] * uu * ds)))
    K += eps * R4 * c['Kpn'] * u * p + R3 * c['Kprop'] * u ** 3 + R3 * c['Kdb2'] * uu * db
    Mm += (R3 * uu * (c['Mds'] * ds + c['Mdb2'] * db)
           + eps * (R4 * c['Mqn'] * u * q + R3 * (c['Mwn'] * u * w + c['Mdsn'] * uu * ds)))
    N += R3 * uu * (c['Ndr'] * dr + c['Nprop'])

    # cross-flow drag, trapezoid rule over the stations
    fy = []
    fz = []
    for xk, hk, bk in zip(STATION_X, STATION_H, STATION_B):
        a = v + xk * r
        b = w - xk * q
        U = math.sqrt(a * a + b * b)
        if U < 1e-12:
            fy.append(0.0)
            fz.append(0.0)
            continue
        D = CDY * hk * a * a + CDZ * bk * b * b
        fy.append(D * a / U)
        fz.append(D * b / U)
    iy = iz = im = inn = 0.0
    for k in range(len(STATION_X) - 1):
        h = STATION_X[k + 1] - STATION_X[k]
        x0, x1 = STATION_X[k], STATION_X[k + 1]
        iy += 0.5 * h * (fy[k] + fy[k + 1])
        iz += 0.5 * h * (fz[k] + fz[k + 1])
        im += 0.5 * h * (x0 * fz[k] + x1 * fz[k + 1])
        inn += 0.5 * h * (x0 * fy[k] + x1 * fy[k + 1])
    hr = RHO / 2.0
    Y += -hr * iy
    Z += -hr * iz
    Mm += hr * im
    N += -hr * inn

    # hydrostatics
    sph, cph = math.sin(phi), math.cos(phi)
    sth, cth = math.sin(th), math.cos(th)
    WB = W - BUOY
    X += -WB * sth
    Y += WB * cth * sph
    Z += WB * cth * cph
    K += (YG * W - YB * BUOY) * cth * cph - (ZG * W - ZB * BUOY) * cth * sph
    Mm += -(ZG * W - ZB * BUOY) * sth - (XG * W - XB * BUOY) * cth * cph
    N += (XG * W - XB * BUOY) * cth * sph + (YG * W - YB * BUOY) * sth

    return [X, Y, Z, K, Mm, N]


def deriv(s, cmd, rpm_max):
    """s = [x y z phi theta psi u v w p q r dr ds dbp dbs rpm]."""
    phi, th, psi = s[3], s[4], s[5]
    u, v, w, p, q, r = s[6:12]
    dr = clamp(s[12], FIN_MAX)
    ds = clamp(s[13], FIN_MAX)
    dbp = clamp(s[14], FIN_MAX)
    dbs = clamp(s[15], FIN_MAX)
    rpm = clamp(s[16], rpm_max)

    tau = forces(s[6:12], (phi, th), dr, ds, dbp, dbs, rpm)
    nudot = solve(MASS_MATRIX, tau)

    cph, sph = math.cos(phi), math.sin(phi)
    cth, sth = math.cos(th), math.sin(th)
    cps, sps = math.cos(psi), math.sin(psi)
    # R_zyx (body -> world)
    xd = (cps * cth) * u + (cps * sth * sph - sps * cph) * v + (cps * sth * cph + sps * sph) * w
    yd = (sps * cth) * u + (sps * sth * sph + cps * cph) * v + (sps * sth * cph - cps * sph) * w
    zd = (-sth) * u + (cth * sph) * v + (cth * cph) * w
    # T(phi, theta)
    tth = sth / cth
    phid = p + sph * tth * q + cph * tth * r
    thd = cph * q - sph * r
    psid = (sph * q + cph * r) / cth

    act = [(cmd[i] - s[12 + i]) / T_ACT for i in range(5)]
    return [xd, yd, zd, phid, thd, psid] + nudot + act


def rk4_step(s, cmd, dt, rpm_max):
    k1 = deriv(s, cmd, rpm_max)
    s2 = [a + 0.5 * dt * b for a, b in zip(s, k1)]
    k2 = deriv(s2, cmd, rpm_max)
    s3 = [a + 0.5 * dt * b for a, b in zip(s, k2)]
    k3 = deriv(s3, cmd, rpm_max)
    s4 = [a + dt * b for a, b in zip(s, k3)]
    k4 = deriv(s4, cmd, rpm_max)
    return [a + dt / 6.0 * (b1 + 2 * b2 + 2 * b3 + b4)
            for a, b1, b2, b3, b4 in zip(s, k1, k2, k3, k4)]


# --------------------------------------------------------------------------
# Tape
# --------------------------------------------------------------------------
INIT_KEYS = ['x', 'y', 'z', 'phi', 'theta', 'psi', 'u', 'v', 'w', 'p', 'q', 'r',
             'rudder', 'stern', 'bow_port', 'bow_stbd', 'rpm']
ACT_KEYS = ['rudder', 'stern', 'bow_port', 'bow_stbd', 'rpm']
ANGLE_KEYS = {'phi', 'theta', 'psi', 'p', 'q', 'r', 'rudder', 'stern', 'bow_port', 'bow_stbd'}


class TapeError(Exception):
    pass


def to_si(key, val):
    return val * DEG if key in ANGLE_KEYS else val


def parse_kv(tok, path, ln):
    if '=' not in tok:
        raise TapeError("%s:%d: expected key=value, got '%s'" % (path, ln, tok))
    k, v = tok.split('=', 1)
    try:
        fv = float(v)
    except ValueError:
        raise TapeError("%s:%d: bad number '%s'" % (path, ln, v))
    if not math.isfinite(fv):
        raise TapeError("%s:%d: non-finite value '%s'" % (path, ln, v))
    return k, fv


def parse_tape(path):
    init = dict.fromkeys(INIT_KEYS, 0.0)
    events = []  # (t, {act_key: si_value})
    end = None
    seen_init = False
    last_t = -math.inf
    with open(path) as f:
        for ln, raw in enumerate(f, 1):
            line = raw.split('#', 1)[0].strip()
            if not line:
                continue
            toks = line.split()
            if end is not None:
                raise TapeError("%s:%d: content after end" % (path, ln))
            if toks[0] == 'init':
                if seen_init or events:
                    raise TapeError("%s:%d: init must come first, once" % (path, ln))
                seen_init = True
                for tok in toks[1:]:
                    k, v = parse_kv(tok, path, ln)
                    if k == 'bow':
                        init['bow_port'] = init['bow_stbd'] = to_si('bow_port', v)
                    elif k in init:
                        init[k] = to_si(k, v)
                    else:
                        raise TapeError("%s:%d: unknown init key '%s'" % (path, ln, k))
            elif toks[0] == 'end':
                if len(toks) != 2:
                    raise TapeError("%s:%d: end takes one time" % (path, ln))
                try:
                    end = float(toks[1])
                except ValueError:
                    raise TapeError("%s:%d: bad end time" % (path, ln))
            else:
                try:
                    t = float(toks[0])
                except ValueError:
                    raise TapeError("%s:%d: unrecognised line" % (path, ln))
                if t < last_t:
                    raise TapeError("%s:%d: times must be non-decreasing" % (path, ln))
                last_t = t
                cmds = {}
                for tok in toks[1:]:
                    k, v = parse_kv(tok, path, ln)
                    if k == 'bow':
                        cmds['bow_port'] = cmds['bow_stbd'] = to_si('bow_port', v)
                    elif k in ACT_KEYS:
                        cmds[k] = to_si(k, v)
                    else:
                        raise TapeError("%s:%d: unknown command '%s'" % (path, ln, k))
                if not cmds:
                    raise TapeError("%s:%d: change line without commands" % (path, ln))
                events.append((t, cmds))
    return init, events, end


# --------------------------------------------------------------------------
# Main
# --------------------------------------------------------------------------
def simulate(init, events, duration, dt, csv_every, rpm_max, out):
    s = [init[k] for k in INIT_KEYS]
    cmd = [init[k] for k in ACT_KEYS]
    nsteps = int(round(duration / dt))
    every = max(1, int(round(csv_every / dt)))
    out.write('t,x,y,z,phi,theta,psi,u,v,w,p,q,r,rudder,stern,bow_port,bow_stbd,rpm\n')
    ei = 0

    def row(n):
        out.write(','.join(['%.6f' % (n * dt)] + ['%.10g' % val for val in s]) + '\n')

    for n in range(nsteps + 1):
        if n % every == 0 or n == nsteps:
            row(n)
        if n == nsteps:
            break
        tn = n * dt
        while ei < len(events) and events[ei][0] <= tn + 1e-6 * dt:
            for k, v in events[ei][1].items():
                cmd[ACT_KEYS.index(k)] = v
            ei += 1
        s = rk4_step(s, cmd, dt, rpm_max)
        if not all(math.isfinite(x) for x in s):
            sys.stderr.write('state diverged at t=%g\n' % ((n + 1) * dt))
            return 1
    return 0


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    ap.add_argument('--tape', required=True)
    ap.add_argument('--csv', required=True)
    ap.add_argument('--dt', type=float, default=0.01)
    ap.add_argument('--duration', type=float, default=None)
    ap.add_argument('--csv-every', type=float, default=0.1)
    ap.add_argument('--rpm-max', type=float, default=RPM_MAX_DEFAULT)
    a = ap.parse_args(argv)
    try:
        init, events, end = parse_tape(a.tape)
    except TapeError as e:
        sys.stderr.write(str(e) + '\n')
        return 1
    except OSError as e:
        sys.stderr.write('%s: %s\n' % (a.tape, e))
        return 1
    if a.duration is not None:
        duration = a.duration
    elif end is not None:
        duration = end
    else:
        duration = (events[-1][0] if events else 0.0) + 10.0
    if a.dt <= 0 or duration < 0 or a.csv_every <= 0:
        sys.stderr.write('dt and csv-every must be > 0, duration >= 0\n')
        return 2
    with open(a.csv, 'w') as out:
        return simulate(init, events, duration, a.dt, a.csv_every, a.rpm_max, out)


if __name__ == '__main__':
    sys.exit(main())
