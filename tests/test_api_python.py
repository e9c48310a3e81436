# SPDX-License-Identifier: MIT
"""The Python bindings against `auvsim run` (docs/library.md):

  1. tapes: Python replays a tape's commands step by step and writes the CSV
     rows of interfaces.md with the CLI's own format; the text must equal
     `auvsim run --csv` on the same tape byte for byte (open world, pool,
     sea with a current, euler integrator);
  2. snapshots: a run saved half-way and restored into a fresh sim continues
     byte-identically (the final snapshots are equal), through bytes and
     through a file;
  3. bad use from Python raises auvsim.Error with the library's message.

usage: test_api_python.py AUVSIM_EXE SOURCE_DIR WORK_DIR
"""
import math
import os
import subprocess
import sys

import auvsim

EXE, SRC, WORK = sys.argv[1], sys.argv[2], sys.argv[3]
os.makedirs(WORK, exist_ok=True)
HEADER = "t,x,y,z,phi,theta,psi,u,v,w,p,q,r,rudder,stern,bow_port,bow_stbd,rpm\n"
failures = []


def check(cond, what):
    print(("ok   " if cond else "FAIL ") + what)
    if not cond:
        failures.append(what)


def row(t, s, psi_cont):
    vals = (t, s.x, s.y, s.z, s.phi, s.theta, psi_cont, s.u, s.v, s.w, s.p, s.q, s.r,
            s.rudder, s.stern, s.bow_port, s.bow_stbd, s.rpm)
    return ",".join("%.10g" % v for v in vals) + "\n"


def python_csv(tape_path, dt, every, world, integrator, current):
    """The run as a controller would drive it: commands set before each step."""
    tape = auvsim.Tape(tape_path)
    sim = auvsim.Sim(world=world, dt=dt, integrator=integrator, current=current)
    sim.set_state(tape.init_state)
    sim.set_command(tape.init_command)
    nsteps = round(tape.duration / dt)
    nevery = round(every / dt)
    due = tape.player(dt)
    faults_due = tape.player(dt, faults=True)
    cmd = list(tape.init_command)
    psi = tape.init_state.psi
    out = [HEADER]
    s = sim.state()
    psi = auvsim.unwrap(psi, s.psi)
    out.append(row(0 * dt, s, psi))
    for n in range(nsteps):
        events = due(n)
        for _, key, value in events:
            cmd[key] = value
        if events:
            sim.set_command(cmd)
        for _, kind, value in faults_due(n):  # after the step's events, as run strikes them
            sim.fault(kind, value)
        s = sim.step()
        psi = auvsim.unwrap(psi, s.psi)
        k = n + 1
        if k % nevery == 0 or k == nsteps:
            out.append(row(k * dt, s, psi))
    sim.close()
    return "".join(out)


def cli_csv(tape_path, dt, every, world, integrator, current):
    csv = os.path.join(WORK, "cli.csv")
    cmd = [EXE, "run", "--tape", tape_path, "--dt", repr(dt), "--csv-every", repr(every),
           "--csv", csv, "--world", world, "--integrator", integrator, "--quiet"]
    if any(current):
        cmd += ["--current", "%r,%r,%r" % current]
    subprocess.run(cmd, check=True)
    with open(csv) as f:
        return f.read()


TAPES = os.path.join(SRC, "tests", "reference", "tapes")
cases = [
    ("zigzag.tape", 0.01, 0.1, "open", "rk4", (0, 0, 0)),
    ("turn_planes.tape", 0.01, 0.05, "open", "rk4", (0, 0, 0)),
    ("coupled_start.tape", 0.02, 0.1, "open", "euler", (0, 0, 0)),
    ("timing_offgrid.tape", 0.01, 0.01, "open", "rk4", (0, 0, 0)),
    ("rpm_step.tape", 0.01, 0.1, "pool", "rk4", (0, 0, 0)),
]
for name, dt, every, world, integ, cur in cases:
    tape = os.path.join(TAPES, name)
    a = python_csv(tape, dt, every, world, integ, cur)
    b = cli_csv(tape, dt, every, world, integ, (0, 0, 0))
    same = a == b
    if not same:
        for i, (x, y) in enumerate(zip(a.splitlines(), b.splitlines())):
            if x != y:
                print("  first difference at line %d:\n  python %s\n  cli    %s" % (i + 1, x, y))
                break
    check(same, "%s (%s, dt %g, %s): Python's CSV equals auvsim run's, %d rows"
          % (name, world, dt, integ, a.count("\n") - 1))

# A current as the CLI takes it (speed, direction toward, vertical),
# turned into the vector the same way run does (speed cos, speed sin).
current = (0.3, 45.0, 0.02)
vec = (current[0] * math.cos(current[1] * (math.pi / 180.0)),
       current[0] * math.sin(current[1] * (math.pi / 180.0)), current[2])
tape = os.path.join(TAPES, "rudder_step.tape")
a = python_csv(tape, 0.01, 0.1, "sea", "rk4", vec)
b = cli_csv(tape, 0.01, 0.1, "sea", "rk4", current)
check(a == b, "rudder_step.tape in the sea world with a current: Python's CSV equals "
      "auvsim run's")

# A tape with fault lines (docs/tapes.md, "Faults"): the library holds the
# actuators from the fault's step whatever is commanded later, as run does;
# a fault and a command at the same time, a jam replaced, limits lowered.
FAULT_TAPE = """# auvsim tape 1
init u=1.5 z=10 rpm=1200
5 stern=-10
10 fault kind=stern_jam angle=8
12 stern=5 rudder=10
20 fault kind=prop_limit fraction=0.5
20 rpm=1500
23.455 fault kind=bow_jam angle=-3.5
25 bow=6
30 fault kind=rudder_lost
31 rudder=-10
33 fault kind=stern_jam angle=2
35 fault kind=prop_limit fraction=0.25
end 40
"""
fault_tape = os.path.join(WORK, "faults.tape")
with open(fault_tape, "w") as f:
    f.write(FAULT_TAPE)
t = auvsim.Tape(fault_tape)
check([(x, auvsim.FAULT_KINDS[k]) for x, k, _ in t.faults]
      == [(10, "stern_jam"), (20, "prop_limit"), (23.455, "bow_jam"), (30, "rudder_lost"),
          (33, "stern_jam"), (35, "prop_limit")], "the tape's fault lines: %r" % (t.faults,))
check(t.sensor_faults == [], "no sensor_fault lines: %r" % (t.sensor_faults,))

# A recorded mission flight's sensor_fault lines (docs/tapes.md, "Faults"):
# read with their times, kinds and rates (compass_drift's deg/s as rad/s);
# the fault lines beside them as before.
sensor_tape = os.path.join(WORK, "sensor.tape")
with open(sensor_tape, "w") as f:
    f.write("init u=1.5\n2 rudder=3\n4.5 sensor_fault kind=depth_dropout\n"
            "4.5 fault kind=prop_lost\n6 sensor_fault kind=compass_drift rate=-0.5\n"
            "7 sensor_fault kind=depth_drift rate=0.02\nend 9\n")
t2 = auvsim.Tape(sensor_tape)
check(auvsim.SENSOR_FAULT_KINDS == ("depth_dropout", "depth_drift", "compass_dropout",
                                    "compass_drift", "altimeter_dropout", "sonar_dropout"),
      "SENSOR_FAULT_KINDS: %r" % (auvsim.SENSOR_FAULT_KINDS,))
check([(x, auvsim.SENSOR_FAULT_KINDS[k], v) for x, k, v in t2.sensor_faults]
      == [(4.5, "depth_dropout", 0.0), (6, "compass_drift", math.radians(-0.5)),
          (7, "depth_drift", 0.02)], "Tape.sensor_faults: %r" % (t2.sensor_faults,))
check([(x, auvsim.FAULT_KINDS[k]) for x, k, _ in t2.faults] == [(4.5, "prop_lost")],
      "the fault line beside them: %r" % (t2.faults,))
for world, integ in (("open", "rk4"), ("sea", "euler")):
    a = python_csv(fault_tape, 0.01, 0.01, world, integ, (0, 0, 0))
    b = cli_csv(fault_tape, 0.01, 0.01, world, integ, (0, 0, 0))
    check(a == b, "faults.tape (%s, %s): Python's CSV equals auvsim run's, every step" % (world, integ))
sim = auvsim.Sim()
sim.fault("stern_jam", math.radians(8))
sim.fault("prop_limit", 0.5)
f = sim.faults()
check(f.struck == ("stern_jam", "prop_limit") and f.held == ("stern",) and f.count == 2
      and f.hold[1] == math.radians(8) and f.rpm_fraction == 0.5, "Sim.faults(): %r" % (f,))
s = sim.step((0.1, -0.2, 0, 0, 1e6), steps=10)
check(sim.command()[1] == math.radians(8) and sim.command()[0] == 0.1
      and sim.command()[4] == 0.5 * sim.limits[4],
      "the stern held and the rpm limited whatever is commanded: %r" % (sim.command(),))
snap = sim.snapshot()
s1 = sim.step(steps=20)
sim.clear_faults()
check(sim.faults().struck == (), "cleared")
sim.restore(snap)
check(sim.faults().struck == ("stern_jam", "prop_limit"), "a snapshot restores the faults")
check(sim.step(steps=20) == s1, "and restarts bit for bit with them")
for bad, what in ((lambda: sim.fault("prop_limit", 1.0), "a fraction of 1"),
                  (lambda: sim.fault(8), "kind 8"),
                  (lambda: sim.fault("rudder_jam", 2.0), "a jam beyond pi/2")):
    try:
        bad()
        check(False, "%s raised nothing" % what)
    except auvsim.Error as e:
        check(e.status == "AUV_ERR_ARGUMENT" and str(e), "%s -> %s: %s" % (what, e.status, e))
sim.close()

# --- snapshots ----------------------------------------------------------
def fly(sim, steps, k0=0):
    for k in range(k0, k0 + steps):
        sim.step((0.2 * math.sin(0.01 * k), 0.1, 0.0, 0.0, 1200.0))


ref = auvsim.Sim(world="pool", count=3)
ref.set_state(ref.state(0)._replace(x=-5.0, z=1.0), vehicle=1)
fly(ref, 400)
half = ref.snapshot()
ref.save(os.path.join(WORK, "half.snap"))
fly(ref, 400, 400)
end_ref = ref.snapshot()

again = auvsim.Sim(world="pool", count=3)
again.restore(half)
check(again.t == 4.0 and again.steps == 400, "restore: the time and step count come back")
fly(again, 400, 400)
check(again.snapshot() == end_ref, "snapshot bytes restored into a new sim continue "
      "byte-identically (800 steps, 3 vehicles, pool)")
check(again.states() is not None and again.state(2) == ref.state(2),
      "restored run: every vehicle's state equal")

from_file = auvsim.Sim(world="pool", count=3)
from_file.load(os.path.join(WORK, "half.snap"))
fly(from_file, 400, 400)
check(from_file.snapshot() == end_ref, "a snapshot file continues byte-identically")

# Workers do not change a bit.
par = auvsim.Sim(world="pool", count=3, workers=2)
par.restore(half)
fly(par, 400, 400)
check(par.snapshot() == end_ref, "the same run on 2 worker threads is byte-identical")


# --- bad use -------------------------------------------------------------
def raises(status, fn, what):
    try:
        fn()
    except auvsim.Error as e:
        check(e.status == status and str(e), "%s -> %s: %s" % (what, e.status, e))
        return
    check(False, "%s raised nothing" % what)


sim = auvsim.Sim()
raises("AUV_ERR_NONFINITE", lambda: sim.step((0, float("nan"), 0, 0, 500)), "a NaN command")
raises("AUV_ERR_SIZE", lambda: sim.step((0, 0, 0)), "a command of 3 values")
raises("AUV_ERR_ARGUMENT", lambda: sim.state(1), "vehicle 1 of 1")
raises("AUV_ERR_SNAPSHOT", lambda: sim.restore(half), "a snapshot of a 3-vehicle pool sim")
raises("AUV_ERR_SNAPSHOT", lambda: sim.restore(b"junk"), "junk bytes as a snapshot")
other = bytearray(auvsim.Sim().snapshot())
other[16:32] = b"9.9.9".ljust(16, b"\0")
raises("AUV_ERR_SNAPSHOT_VERSION", lambda: sim.restore(bytes(other)),
       "a snapshot of auvsim 9.9.9")
raises("AUV_ERR_ARGUMENT", lambda: auvsim.Sim(world="moon"), "an unknown world")
raises("AUV_ERR_FILE", lambda: auvsim.Sim(vehicle=os.path.join(WORK, "nope.h")),
       "a missing vehicle file")
raises("AUV_ERR_ARGUMENT", lambda: auvsim.Sim(dt=0), "dt 0")
raises("AUV_ERR_ARGUMENT", lambda: sim.step_to(-1), "step_to the past")
blown = auvsim.Sim()
s0 = blown.state()
blown.set_state(s0._replace(u=1e200))
raises("AUV_ERR_BLOWN_UP", lambda: blown.step(), "a step that blows up")
raises("AUV_ERR_BLOWN_UP", lambda: blown.step(), "a step after a blow-up")
good = auvsim.Sim().snapshot()
blown.restore(good)
blown.step()
check(blown.steps == 1, "restoring a snapshot clears a blow-up")
closed = auvsim.Sim()
closed.close()
raises("AUV_ERR_NULL", lambda: closed.step(), "a step on a closed sim")

if auvsim.have_numpy:
    arr = ref.states()
    check(arr.shape == (3, 21) and tuple(arr[2]) == tuple(ref.state(2)),
          "numpy: states() is a (3, 21) array equal to the tuples")
else:
    print("note: numpy is not installed: the array path was not exercised")

if failures:
    print("%d check(s) failed" % len(failures))
    sys.exit(1)
print("all checks passed")
