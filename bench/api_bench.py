#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""The cost of a step through the Python bindings against one through C.

    PYTHONPATH=build/python python3 bench/api_bench.py [--build build] [--steps N] [--repeats R]

One vehicle, rk4, dt 0.01 s, open world, serial, under way (turning and
diving); R interleaved rounds of N steps each (the C rows, every Python
row, the C rows again), us/step the best round's. The C rows come from
build/auvsim-api-bench (bench/api_step.c), the Python rows from the auvsim
package over the same libauvsim.so. "x C loop" is each row's cost over the
C controller loop's in the same round (the geometric mean of the C loop
just before and just after it), the median of the rounds with its spread;
each is also printed as a "# ratio" line for bench/repeat.sh.

Round r runs on one core, core r mod n of the cores this process may use
(the C side, a child process, inherits it): the two vCPUs of this kind of
VM do not run at one speed, and a ratio of a C loop on one core to a
Python loop on the other measured the cores. A round in which a side's run
delay (the time it was runnable but waiting for a CPU) was above 2 % of its
wall time was disturbed and is left out of the median, as in the C
benchmarks (bench/README.md); fewer than 3 clean rounds: every round is
used and the line is marked "loaded".
"""
import argparse
import ctypes
import datetime
import math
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


WAIT_LIMIT = 0.02  # run delay over wall time above which a sample was disturbed
MIN_CLEAN = 3       # fewer clean rounds: every round used, the figure marked loaded


def c_rows(exe, steps):
    """{row: (us_per_step, wait)} from one run of auvsim-api-bench."""
    out = subprocess.run([exe, str(steps), "1"], check=True, capture_output=True,
                         text=True).stdout
    rows = {}
    for line in out.splitlines():
        f = line.split()
        rows[f[0]] = (float(f[1]), float(f[2]) if len(f) > 2 else 0.0)
    return rows


def run_delay():
    """This thread's run delay so far, s (None where the kernel has none)."""
    try:
        with open("/proc/thread-self/schedstat") as f:
            return int(f.read().split()[1]) * 1e-9
    except (OSError, IndexError, ValueError):
        return None


def py_row(how, steps):
    """(us_per_step, wait) of one Python row."""
    w0, t0 = run_delay(), time.perf_counter()
    us = how(steps) * 1e6
    dt, w1 = time.perf_counter() - t0, run_delay()
    wait = (w1 - w0) / dt if w0 is not None and w1 is not None and dt > 0 else 0.0
    return us, wait


def spread(v):
    """Median, half the range in per cent of it, least, most (issue 15)."""
    v = sorted(v)
    n = len(v)
    med = v[n // 2] if n % 2 else 0.5 * (v[n // 2 - 1] + v[n // 2])
    return med, (100 * (v[-1] - v[0]) / 2 / med if med else 0), v[0], v[-1]


def ratio_of(rounds):
    """bench_ratio_of (bench/bench_common.c): rounds = [(ratio, bad)]."""
    clean = [x for x, bad in rounds if not bad]
    loaded = len(clean) < MIN_CLEAN and len(clean) < len(rounds)
    return spread([x for x, _ in rounds] if loaded else clean), len(clean), loaded


def cores():
    try:
        return sorted(os.sched_getaffinity(0))
    except (AttributeError, OSError):
        return []


def one_round(exe, steps, core):
    """One round on `core` (None: wherever the kernel puts it): the C rows,
    every Python row, the C rows again. {row: (us, ratio, bad)}."""
    allowed = cores()
    if core is not None:
        os.sched_setaffinity(0, {core})
    try:
        before = c_rows(exe, steps)
        py = {name: py_row(how, steps) for name, _, how in ROWS if not isinstance(how, str)}
        after = c_rows(exe, steps)
    finally:
        if core is not None and allowed:
            os.sched_setaffinity(0, set(allowed))
    lb, la = before["c_loop"], after["c_loop"]
    ref = math.sqrt(lb[0] * la[0])
    ref_bad = lb[1] > WAIT_LIMIT or la[1] > WAIT_LIMIT
    out = {}
    for name, _, how in ROWS:
        if isinstance(how, str):
            b, a = before[how], after[how]
            # The C rows against the C loop of the same run, both runs.
            x = math.sqrt(b[0] / lb[0] * a[0] / la[0])
            bad = ref_bad or b[1] > WAIT_LIMIT or a[1] > WAIT_LIMIT
            out[name] = (min(b[0], a[0]), x, bad)
        else:
            us, wait = py[name]
            out[name] = (us, us / ref, ref_bad or wait > WAIT_LIMIT)
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--build", default="build", help="the build directory (auvsim-api-bench)")
    ap.add_argument("--steps", type=int, default=50000)
    ap.add_argument("--repeats", type=int, default=15, help="rounds")
    args = ap.parse_args()
    exe = os.path.join(args.build, "auvsim-api-bench")
    core_ids = cores()
    # An untimed round first: the first one paid for the caches, the
    # library's pages and Python's own warm-up.
    one_round(exe, max(1000, args.steps // 10), None)
    per = {name: [] for name, _, _ in ROWS}
    on_core = {}
    for r in range(args.repeats):
        core = core_ids[r % len(core_ids)] if len(core_ids) > 1 else None
        got = one_round(exe, args.steps, core)
        for name, _, _ in ROWS:
            per[name].append(got[name])
        on_core.setdefault(core, []).append(got[ROWS[1][0]][0])
    rows = []
    for name, key, _ in ROWS:
        figure, clean, loaded = ratio_of([(x, bad) for _, x, bad in per[name]])
        rows.append((name, key, min(u for u, _, _ in per[name]), figure, clean, loaded))
    numpy = "numpy" if auvsim.have_numpy else "no numpy"
    print("# auvsim API: the cost of a step through Python against one through C")
    print("# command: PYTHONPATH=%s/python python3 bench/api_bench.py --build %s --steps %d "
          "--repeats %d" % (args.build, args.build, args.steps, args.repeats))
    load = " ".join(open("/proc/loadavg").read().split()[:3]) if os.path.exists(
        "/proc/loadavg") else "?"
    print("# date: %s; machine: %s, %d cores; Python %s (%s); auvsim %s; load average %s" % (
        datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC"),
        platform.processor() or platform.machine(), os.cpu_count(),
        platform.python_version(), numpy, auvsim.version(), load))
    print("# one vehicle, rk4, dt 0.01 s, open world, serial; %d interleaved rounds of %d steps "
          "after an untimed one (the C rows, each Python row, the C rows again; round r on core "
          "r mod %d, both sides): us/step the best round, x C loop the median over the clean "
          "rounds of the ratio to the geometric mean of the same round's two C loops, spread "
          "half their range; clean: rounds with no side's run delay above %.0f %% of its time "
          "(! fewer than %d: every round used)"
          % (args.repeats, args.steps, max(1, len(core_ids)), 100 * WAIT_LIMIT, MIN_CLEAN))
    print()
    print("%-44s %10s %12s %10s %8s %7s" % ("how", "us/step", "steps/s", "x C loop", "spread",
                                            "clean"))
    for name, _, us, (med, pct, lo, hi), clean, loaded in rows:
        print("%-44s %10.3f %12.0f %10.2f %7.1f%% %4d/%-2d%s" % (
            name, us, 1e6 / us, med, pct, clean, args.repeats, "!" if loaded else ""))
    for name, key, _, (med, pct, lo, hi), clean, loaded in rows:
        if key != "c_loop":  # the reference itself
            print("# ratio api/%s/x_c_loop %.4f %.1f%% %.4f %.4f %d/%d%s"
                  % (key, med, pct, lo, hi, clean, args.repeats, " loaded" if loaded else ""))
            print("# rounds api/%s/x_c_loop %s" % (key, " ".join(
                "%.3f%s" % (x, "*" if bad else "") for _, x, bad in per[name])))
    print("# the C loop by core (us/step, median over the rounds of the better of each "
          "round's two C runs): %s" % ", ".join(
        "core %s %.3f (%d rounds)" % ("any" if c is None else c, spread(v)[0], len(v))
        for c, v in sorted(on_core.items(), key=lambda kv: -1 if kv[0] is None else kv[0])))
    return 0


if __name__ == "__main__":
    sys.exit(main())
