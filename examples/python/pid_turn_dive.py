#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""A heading and depth autopilot flying the NPS AUV II through a turn and a
dive, the way a controller under test drives auvsim (docs/library.md).

The vehicle starts at 5 m depth, heading north, at 1.5 m/s. At t = 10 s it
is told to turn to 090 (east); at t = 30 s to dive to 15 m. Heading: a PID
on the heading error commands the rudder. Depth: a PID on the depth error
commands a pitch angle, and a PD on the pitch error the stern planes (the
cascade the thesis's autopilot uses). Prints a table every 5 s and exits 1
when the vehicle did not reach both targets, so it doubles as a test.

    PYTHONPATH=build/python python3 examples/python/pid_turn_dive.py [--world sea] [--real-time]
"""
import argparse
import math
import sys

import auvsim


class PID:
    def __init__(self, kp, ki, kd, limit, window=math.inf):
        self.kp, self.ki, self.kd, self.limit = kp, ki, kd, limit
        self.window = window  # integrate only this close to the set point
        self.integral = 0.0

    def __call__(self, error, error_rate, dt):
        """error_rate: the error's derivative from measured rates (no
        derivative kick when the set point steps)."""
        out = self.kp * error + self.ki * self.integral + self.kd * error_rate
        # No wind-up while saturated or far from the set point (a long dive
        # would otherwise store an overshoot in the integral).
        if abs(out) < self.limit and abs(error) < self.window:
            self.integral += error * dt
        return max(-self.limit, min(self.limit, out))


def wrap(angle):
    """An angle in (-pi, pi]."""
    return math.atan2(math.sin(angle), math.cos(angle))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--world", default="sea", help="open, sea, pool, bay, terrain:FILE")
    ap.add_argument("--vehicle", default=None, help="vehicle file (default: built-in)")
    ap.add_argument("--duration", type=float, default=90.0)
    ap.add_argument("--real-time", action="store_true", help="pace the steps at real time")
    args = ap.parse_args()

    dt = 0.02
    sim = auvsim.Sim(vehicle=args.vehicle, world=args.world, dt=dt,
                     time_scale=1.0 if args.real_time else 0.0)
    rudder_max, stern_max, _, _, rpm_max = sim.limits
    start = sim.state()._replace(z=5.0, u=1.5, rpm=1193.662)
    sim.set_state(start)

    heading = PID(kp=1.5, ki=0.1, kd=4.0, limit=rudder_max)
    depth = PID(kp=0.3, ki=0.02, kd=1.0, limit=math.radians(20), window=1.0)
    pitch = PID(kp=4.0, ki=0.0, kd=2.0, limit=stern_max)

    print("auvsim %s, %s in the %s world, dt %g s" % (auvsim.version(), sim.vehicle_name,
                                                       sim.world_name, dt))
    print("%6s %8s %8s %8s %8s %8s %8s" % ("t s", "x m", "y m", "z m", "hdg deg",
                                           "rud deg", "stn deg"))
    steps = round(args.duration / dt)
    every = round(5.0 / dt)
    s = sim.state()
    psi_cont = s.psi
    for n in range(steps + 1):
        t = n * dt
        psi_ref = math.radians(90.0) if t >= 10.0 else 0.0
        z_ref = 15.0 if t >= 30.0 else 5.0
        psi_cont = auvsim.unwrap(psi_cont, s.psi)
        # + rudder turns the vehicle to port: to turn to starboard (heading
        # up) the rudder goes negative. The heading error changes at -r.
        rudder = -heading(wrap(psi_ref - s.psi), -s.r, dt)
        # Deeper wanted: nose down (theta < 0), and + stern pitches the nose
        # down. The depth error changes at minus the depth rate.
        z_rate = s.w * math.cos(s.theta) - s.u * math.sin(s.theta)
        theta_ref = -depth(z_ref - s.z, -z_rate, dt)
        stern = -pitch(theta_ref - s.theta, -s.q, dt)
        if n % every == 0:
            print("%6.1f %8.2f %8.2f %8.2f %8.1f %8.2f %8.2f" % (
                t, s.x, s.y, s.z, math.degrees(psi_cont) % 360, math.degrees(rudder),
                math.degrees(stern)))
        if n == steps:
            break
        s = sim.step((rudder, stern, 0.0, 0.0, 1193.662))

    forces = sim.forces()
    print("final: heading %.1f deg (asked 90), depth %.2f m (asked 15), surge force %.2f N"
          % (math.degrees(s.psi) % 360, s.z, forces.tau[0]))
    if args.real_time:
        print("paced: %s" % sim.timing())
    ok = abs(math.degrees(wrap(s.psi - math.radians(90)))) < 2.0 and abs(s.z - 15.0) < 0.5
    print("targets reached" if ok else "targets NOT reached")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
