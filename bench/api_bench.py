#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""The cost of a step through the Python bindings against one through C.

    PYTHONPATH=build/python python3 bench/api_bench.py [--build build] [--steps N] [--repeats R]

One vehicle, rk4, dt 0.01 s, open world, serial, under way (turning and
diving); the best of R runs of N steps each. The C rows come from
build/auvsim-api-bench (bench/api_step.c), the Python rows from the auvsim
package over the same libauvsim.so. "x C loop" is each row's cost over the
C controller loop's.
"""
import argparse
import ctypes
import datetime
import os
import platform
import subprocess
import sys
import time

import auvsim


def make(count=1):
    sim = auvsim.Sim(count=count)
    for i in range(count):
        sim.set_state(sim.state(i)._replace(z=20.0, u=1.5, rpm=1193.662), vehicle=i)
    return sim


def py_step_n(n):
    sim = make()
    sim.set_command((0.1, 0.05, 0.0, 0.0, 1193.662))
    t0 = time.perf_counter()
    sim.step(steps=n)
    return (time.perf_counter() - t0) / n


def py_step_loop(n):
    """sim.step(cmd) per step, a State tuple back: the documented way."""
    sim = make()
    cmd = [0.0, 0.05, 0.0, 0.0, 1193.662]
    t0 = time.perf_counter()
    for k in range(n):
        cmd[0] = 0.1 if k & 1024 else -0.1
        s = sim.step(cmd)
    dt = time.perf_counter() - t0
    assert s.z == s.z
    return dt / n


def py_raw_ctypes(n):
    """The same three C calls per step straight through ctypes (no wrapper):
    the floor of any ctypes binding."""
    sim = make()
    lib, h = auvsim._lib, sim._h
    cmd = (ctypes.c_double * 5)(0.0, 0.05, 0.0, 0.0, 1193.662)
    st = auvsim._State()
    pst, size = ctypes.byref(st), ctypes.sizeof(st)
    set_command, step, state = lib.auv_sim_set_command, lib.auv_sim_step, lib.auv_sim_state
    t0 = time.perf_counter()
    for k in range(n):
        cmd[0] = 0.1 if k & 1024 else -0.1
        set_command(h, 0, cmd, 5)
        step(h, 1)
        state(h, 0, pst, size)
    return (time.perf_counter() - t0) / n


def py_fleet(n, count=100):
    sim = make(count)
    cmds = [(0.05, 0.05, 0.05, 0.05, 1193.662)] * count
    steps = max(10, n // count)
    t0 = time.perf_counter()
    for _ in range(steps):
        sim.set_commands(cmds)
        sim.step(None)
        sim.states()
    return (time.perf_counter() - t0) / (steps * count)


def best(fn, n, repeats):
    return min(fn(n) for _ in range(repeats))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--build", default="build", help="the build directory (auvsim-api-bench)")
    ap.add_argument("--steps", type=int, default=100000)
    ap.add_argument("--repeats", type=int, default=5)
    args = ap.parse_args()
    exe = os.path.join(args.build, "auvsim-api-bench")
    out = subprocess.run([exe, str(args.steps), str(args.repeats)], check=True,
                         capture_output=True, text=True).stdout
    c = {k: float(v) for k, v in (line.split() for line in out.splitlines())}
    rows = [
        ("C: auv_sim_step(sim, N), one call", c["c_step_n"]),
        ("C: set_command + step(1) + state per step", c["c_loop"]),
        ("Python: sim.step(steps=N), one call", best(py_step_n, args.steps, args.repeats) * 1e6),
        ("Python: s = sim.step(cmd) per step", best(py_step_loop, args.steps, args.repeats) * 1e6),
        ("Python: the 3 C calls via raw ctypes", best(py_raw_ctypes, args.steps, args.repeats) * 1e6),
        ("C: 100 vehicles, per vehicle-step", c["c_fleet100"]),
        ("Python: 100 vehicles, per vehicle-step",
         best(py_fleet, args.steps, args.repeats) * 1e6),
    ]
    base = c["c_loop"]
    numpy = "numpy" if auvsim.have_numpy else "no numpy"
    print("# auvsim API: the cost of a step through Python against one through C")
    print("# command: PYTHONPATH=%s/python python3 bench/api_bench.py --build %s --steps %d "
          "--repeats %d" % (args.build, args.build, args.steps, args.repeats))
    print("# date: %s; machine: %s, %d cores; Python %s (%s); auvsim %s" % (
        datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC"),
        platform.processor() or platform.machine(), os.cpu_count(),
        platform.python_version(), numpy, auvsim.version()))
    print("# one vehicle, rk4, dt 0.01 s, open world, serial; best of %d x %d steps"
          % (args.repeats, args.steps))
    print()
    print("%-44s %10s %12s %10s" % ("how", "us/step", "steps/s", "x C loop"))
    for name, us in rows:
        print("%-44s %10.3f %12.0f %10.2f" % (name, us, 1e6 / us, us / base))
    return 0


if __name__ == "__main__":
    sys.exit(main())
