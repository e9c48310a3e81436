#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""The cost of a step through the Python bindings against one through C.

    PYTHONPATH=build/python python3 bench/api_bench.py [--build build] [--steps N] [--repeats R]

One vehicle, rk4, dt 0.01 s, open world, serial, under way (turning and
diving); R interleaved rounds of N steps each (the C rows, then every
Python row, again), us/step the best round's. The C rows come from
build/auvsim-api-bench (bench/api_step.c), the Python rows from the auvsim
package over the same libauvsim.so. "x C loop" is each row's cost over the
C controller loop's in the same round, the median of the rounds with its
spread; each is also printed as a "# ratio" line for bench/repeat.sh.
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


ROWS = [  # (row, key of its "# ratio" line, C row name or Python function)
    ("C: auv_sim_step(sim, N), one call", "c_step_n", "c_step_n"),
    ("C: set_command + step(1) + state per step", "c_loop", "c_loop"),
    ("Python: sim.step(steps=N), one call", "py_step_n", py_step_n),
    ("Python: s = sim.step(cmd) per step", "py_step_loop", py_step_loop),
    ("Python: the 3 C calls via raw ctypes", "py_raw_ctypes", py_raw_ctypes),
    ("C: 100 vehicles, per vehicle-step", "c_fleet100", "c_fleet100"),
    ("Python: 100 vehicles, per vehicle-step", "py_fleet100", py_fleet),
]


def c_rows(exe, steps):
    out = subprocess.run([exe, str(steps), "1"], check=True, capture_output=True,
                         text=True).stdout
    return {k: float(v) for k, v in (line.split() for line in out.splitlines())}


def spread(v):
    """Median, half the range in per cent of it, least, most (issue 15)."""
    v = sorted(v)
    n = len(v)
    med = v[n // 2] if n % 2 else 0.5 * (v[n // 2 - 1] + v[n // 2])
    return med, (100 * (v[-1] - v[0]) / 2 / med if med else 0), v[0], v[-1]


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--build", default="build", help="the build directory (auvsim-api-bench)")
    ap.add_argument("--steps", type=int, default=100000)
    ap.add_argument("--repeats", type=int, default=5)
    args = ap.parse_args()
    exe = os.path.join(args.build, "auvsim-api-bench")
    # Rounds interleaved (issue 15 item 3): each round runs the C rows once
    # and every Python row once, and each row's cost over the C loop is
    # taken within the round; "x C loop" is the median of the rounds'
    # ratios, us/step the best round's.
    per = {name: [] for name, _, _ in ROWS}
    for _ in range(args.repeats):
        c = c_rows(exe, args.steps)
        for name, _, how in ROWS:
            us = c[how] if isinstance(how, str) else how(args.steps) * 1e6
            per[name].append((us, us / c["c_loop"]))
    rows = [(name, key, min(u for u, _ in per[name]), spread([x for _, x in per[name]]))
            for name, key, _ in ROWS]
    numpy = "numpy" if auvsim.have_numpy else "no numpy"
    print("# auvsim API: the cost of a step through Python against one through C")
    print("# command: PYTHONPATH=%s/python python3 bench/api_bench.py --build %s --steps %d "
          "--repeats %d" % (args.build, args.build, args.steps, args.repeats))
    print("# date: %s; machine: %s, %d cores; Python %s (%s); auvsim %s" % (
        datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC"),
        platform.processor() or platform.machine(), os.cpu_count(),
        platform.python_version(), numpy, auvsim.version()))
    print("# one vehicle, rk4, dt 0.01 s, open world, serial; %d interleaved rounds of %d steps "
          "(the C rows, then each Python row, again): us/step the best round, x C loop the "
          "median of the rounds' ratios to the same round's C loop, spread half their range"
          % (args.repeats, args.steps))
    print()
    print("%-44s %10s %12s %10s %8s" % ("how", "us/step", "steps/s", "x C loop", "spread"))
    for name, _, us, (med, pct, lo, hi) in rows:
        print("%-44s %10.3f %12.0f %10.2f %7.1f%%" % (name, us, 1e6 / us, med, pct))
    for _, key, us, (med, pct, lo, hi) in rows:
        if key != "c_loop":  # the reference itself
            print("# ratio api/%s/x_c_loop %.4f %.1f%% %.4f %.4f %d/%d"
                  % (key, med, pct, lo, hi, args.repeats, args.repeats))
    return 0


if __name__ == "__main__":
    sys.exit(main())
