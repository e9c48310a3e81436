# SPDX-License-Identifier: MIT
"""auvsim: the NPS AUV dynamic simulator, stepped from Python.

ctypes bindings (standard library only) over libauvsim.so and its C API,
auvsim.h (docs/library.md)::

    import auvsim
    with auvsim.Sim(world="pool") as sim:
        state = sim.step((0.0, 0.0, 0.0, 0.0, 700.0))   # rudder, stern, bow_port, bow_stbd (rad), rpm
        print(sim.t, state.z, state.psi)

States come back as State named tuples (x, y, z, qw, qx, qy, qz, u, v, w,
p, q, r, rudder, stern, bow_port, bow_stbd, rpm, phi, theta, psi); where
numpy is installed, Sim.states() and Sim.state_array() give numpy arrays of
the same 21 numbers. Units SI (m, s, rad; rpm), world north-east-down.

Every failure of the library raises auvsim.Error, whose .status names the
auv_status and whose message is the library's.

The library is found through, in order: the AUVSIM_LIBRARY environment
variable (a path), the location recorded when this package was built or
installed, the system's library path.
"""

import collections
import ctypes
import ctypes.util
import os
import struct

try:  # optional
    import numpy as _np
except ImportError:  # pragma: no cover - depends on the machine
    _np = None

__all__ = ["Sim", "Tape", "State", "Forces", "Contact", "Faults", "Error", "STATE_FIELDS",
           "COMMAND_FIELDS", "FAULT_KINDS", "SENSOR_FAULT_KINDS", "version", "unwrap", "quat_from_euler",
           "have_numpy"]

COMMAND_LEN = 5
STATE_LEN = 21
AXES = 6
PARTS = 7

STATE_FIELDS = ("x", "y", "z", "qw", "qx", "qy", "qz", "u", "v", "w", "p", "q", "r",
                "rudder", "stern", "bow_port", "bow_stbd", "rpm", "phi", "theta", "psi")
COMMAND_FIELDS = ("rudder", "stern", "bow_port", "bow_stbd", "rpm")

State = collections.namedtuple("State", STATE_FIELDS)
State.__doc__ = ("One vehicle's state: position (m, NED), attitude quaternion (body to world), "
                 "body velocities (m/s, rad/s), actuator states (rad, rpm), Euler angles (rad).")
Forces = collections.namedtuple("Forces", ("tau", "nu_dot", "parts"))
Faults = collections.namedtuple("Faults", ("struck", "count", "held", "hold", "rpm_fraction"))
Faults.__doc__ = ("The actuator faults in force on a vehicle: the kinds struck (names), how "
                  "many faults, the fins held (names) and where (rad, by actuator), the "
                  "propeller's limit (fraction of the rpm limit, 1 none).")
Contact = collections.namedtuple("Contact", ("point", "normal", "depth", "speed", "force",
                                             "material", "feature"))

have_numpy = _np is not None


class Error(RuntimeError):
    """A failure reported by libauvsim: .status is the auv_status name."""

    def __init__(self, status, message):
        super().__init__(message)
        self.code = status
        self.status = _STATUS_NAMES.get(status, "AUV_ERR_%d" % status)


_STATUS_NAMES = {0: "AUV_OK", 1: "AUV_ERR_NULL", 2: "AUV_ERR_SIZE", 3: "AUV_ERR_ARGUMENT",
                 4: "AUV_ERR_NONFINITE", 5: "AUV_ERR_FILE", 6: "AUV_ERR_PARSE",
                 7: "AUV_ERR_BLOWN_UP", 8: "AUV_ERR_SNAPSHOT_VERSION", 9: "AUV_ERR_SNAPSHOT",
                 10: "AUV_ERR_MEMORY", 11: "AUV_ERR_SYSTEM"}


# ---------------------------------------------------------------------------
# The C structs, exactly as auvsim.h lays them out (every call passes their
# size, so a mismatch is an AUV_ERR_SIZE, never a corruption).

_d = ctypes.c_double


class _Error(ctypes.Structure):
    _fields_ = [("code", ctypes.c_int), ("msg", ctypes.c_char * 512)]


class _Config(ctypes.Structure):
    _fields_ = [("size", ctypes.c_size_t), ("vehicle", ctypes.c_char_p),
                ("world", ctypes.c_char_p), ("count", ctypes.c_int), ("dt", _d),
                ("integrator", ctypes.c_char_p), ("current", _d * 3),
                ("workers", ctypes.c_int), ("time_scale", _d)]


class _State(ctypes.Structure):
    _fields_ = [("pos", _d * 3), ("quat", _d * 4), ("nu", _d * 6), ("act", _d * 5),
                ("euler", _d * 3)]


_STATE_SIZE = ctypes.sizeof(_State)


class _Forces(ctypes.Structure):
    _fields_ = [("tau", _d * AXES), ("nu_dot", _d * AXES), ("part", (_d * PARTS) * AXES)]


class _Contact(ctypes.Structure):
    _fields_ = [("point", _d * 3), ("normal", _d * 3), ("depth", _d), ("speed", _d),
                ("force", _d), ("material", ctypes.c_int), ("feature", ctypes.c_int)]


class _Timing(ctypes.Structure):
    _fields_ = [("time_scale", _d), ("late_steps", ctypes.c_uint64), ("slipped_s", _d),
                ("step_wall_s", _d)]


class _Faults(ctypes.Structure):
    _fields_ = [("struck", ctypes.c_uint), ("count", ctypes.c_int), ("held", ctypes.c_uint),
                ("hold", _d * COMMAND_LEN), ("rpm_fraction", _d)]


def _find_library():
    path = os.environ.get("AUVSIM_LIBRARY")
    if path:
        return path
    here = os.path.dirname(os.path.abspath(__file__))
    try:
        from . import _location
        libdir = _location.LIBDIR
        if _location.RELATIVE:
            libdir = os.path.normpath(os.path.join(here, libdir))
        candidate = os.path.join(libdir, _location.SONAME)
        if os.path.exists(candidate):
            return candidate
    except ImportError:
        pass
    found = ctypes.util.find_library("auvsim")
    if found:
        return found
    raise ImportError("auvsim: libauvsim.so not found: set AUVSIM_LIBRARY to its path, or "
                      "install auvsim (cmake --install) so that the system finds it")


def _load():
    lib = ctypes.CDLL(_find_library())
    P = ctypes.c_void_p
    st = ctypes.c_int
    sz = ctypes.c_size_t
    dp = ctypes.POINTER(_d)
    sigs = {
        "auv_version": (ctypes.c_char_p, []),
        "auv_status_name": (ctypes.c_char_p, [st]),
        "auv_config_init": (st, [ctypes.POINTER(_Config), sz]),
        "auv_sim_create": (st, [ctypes.POINTER(_Config), ctypes.POINTER(P),
                                ctypes.POINTER(_Error)]),
        "auv_sim_destroy": (None, [P]),
        "auv_sim_error": (ctypes.c_char_p, [P]),
        "auv_sim_notes": (ctypes.c_char_p, [P]),
        "auv_sim_count": (ctypes.c_int, [P]),
        "auv_sim_dt": (_d, [P]),
        "auv_sim_vehicle_name": (ctypes.c_char_p, [P]),
        "auv_sim_world_name": (ctypes.c_char_p, [P]),
        "auv_sim_state": (st, [P, ctypes.c_int, ctypes.POINTER(_State), sz]),
        "auv_sim_states": (st, [P, P, ctypes.c_int, sz]),
        "auv_sim_set_state": (st, [P, ctypes.c_int, ctypes.POINTER(_State), sz]),
        "auv_quat_from_euler": (None, [_d, _d, _d, dp]),
        "auv_sim_set_command": (st, [P, ctypes.c_int, dp, sz]),
        "auv_sim_set_commands": (st, [P, dp, sz]),
        "auv_sim_command": (st, [P, ctypes.c_int, dp, sz]),
        "auv_sim_limits": (st, [P, dp, sz]),
        "auv_sim_step": (st, [P, ctypes.c_long]),
        "auv_sim_step_to": (st, [P, _d]),
        "auv_sim_time": (_d, [P]),
        "auv_sim_steps": (ctypes.c_uint64, [P]),
        "auv_sim_set_time_scale": (st, [P, _d]),
        "auv_sim_timing": (st, [P, ctypes.POINTER(_Timing), sz]),
        "auv_sim_forces": (st, [P, ctypes.c_int, ctypes.POINTER(_Forces), sz]),
        "auv_sim_contacts": (st, [P, ctypes.c_int, ctypes.POINTER(_Contact), ctypes.c_int, sz,
                                  ctypes.POINTER(ctypes.c_int), ctypes.POINTER(ctypes.c_int)]),
        "auv_axis_name": (ctypes.c_char_p, [ctypes.c_int]),
        "auv_part_name": (ctypes.c_char_p, [ctypes.c_int]),
        "auv_actuator_name": (ctypes.c_char_p, [ctypes.c_int]),
        "auv_material_name": (ctypes.c_char_p, [ctypes.c_int]),
        "auv_feature_name": (ctypes.c_char_p, [ctypes.c_int]),
        "auv_angle_unwrap": (_d, [_d, _d]),
        "auv_sim_snapshot_size": (sz, [P]),
        "auv_sim_snapshot_save": (st, [P, P, sz, ctypes.POINTER(sz)]),
        "auv_sim_snapshot_load": (st, [P, P, sz]),
        "auv_sim_save": (st, [P, ctypes.c_char_p]),
        "auv_sim_load": (st, [P, ctypes.c_char_p]),
        "auv_tape_load": (st, [ctypes.c_char_p, ctypes.POINTER(P), ctypes.POINTER(_Error)]),
        "auv_tape_free": (None, [P]),
        "auv_tape_init": (st, [P, ctypes.POINTER(_State), sz, dp, sz]),
        "auv_tape_event_count": (ctypes.c_int, [P]),
        "auv_tape_event": (st, [P, ctypes.c_int, dp, ctypes.POINTER(ctypes.c_int), dp]),
        "auv_tape_duration": (_d, [P]),
        "auv_fault_kind_name": (ctypes.c_char_p, [ctypes.c_int]),
        "auv_sim_fault": (st, [P, ctypes.c_int, ctypes.c_int, _d]),
        "auv_sim_faults": (st, [P, ctypes.c_int, ctypes.POINTER(_Faults), sz]),
        "auv_sim_clear_faults": (st, [P, ctypes.c_int]),
        "auv_tape_fault_count": (ctypes.c_int, [P]),
        "auv_tape_fault": (st, [P, ctypes.c_int, dp, ctypes.POINTER(ctypes.c_int), dp]),
        "auv_sensor_fault_kind_name": (ctypes.c_char_p, [ctypes.c_int]),
        "auv_tape_sensor_fault_count": (ctypes.c_int, [P]),
        "auv_tape_sensor_fault": (st, [P, ctypes.c_int, dp, ctypes.POINTER(ctypes.c_int), dp]),
    }
    for name, (res, args) in sigs.items():
        fn = getattr(lib, name)
        fn.restype = res
        fn.argtypes = args
    return lib


_lib = _load()


def version():
    """The library's version string, e.g. "0.1.0"."""
    return _lib.auv_version().decode()


def unwrap(prev, psi):
    """psi brought within pi of prev (a heading continuous through north)."""
    return _lib.auv_angle_unwrap(prev, psi)


def quat_from_euler(phi, theta, psi):
    """The attitude quaternion (w, x, y, z) of Euler angles in radians."""
    q = (_d * 4)()
    _lib.auv_quat_from_euler(phi, theta, psi, q)
    return tuple(q)


def _name(fn, i):
    s = fn(i)
    return s.decode() if s else None


def _enc(s):
    return None if s is None else os.fsencode(s)


_make_state = State._make
_unpack_state = struct.Struct("=%dd" % STATE_LEN).unpack_from  # faster than ctypes' items


def _state_tuple(s):
    return State(*s.pos, *s.quat, *s.nu, *s.act, *s.euler)


def _vec(values, n, what):
    """A ctypes double array of exactly n values from any sequence."""
    try:
        seq = list(values)
    except TypeError:
        raise Error(2, "%s: expected a sequence of %d numbers" % (what, n)) from None
    if len(seq) != n:
        raise Error(2, "%s: %d values, expected %d" % (what, len(seq), n))
    return (_d * n)(*[float(v) for v in seq])


class Sim:
    """A simulation of `count` vehicles of one vehicle file in one world.

    vehicle: a vehicle file (None: the built-in NPS AUV II); world: "open",
    "sea", "pool", "bay", "terrain:FILE" (as `auvsim run --world`); dt in s;
    integrator "rk4", "euler" or "modified-euler"; current (north, east, down)
    in m/s; workers: 0 serial, N threads, -1 as the cores allow; time_scale:
    0 lockstep (step as fast as you like), 1 paced at real time.
    """

    def __init__(self, vehicle=None, world="open", count=1, dt=0.01, integrator="rk4",
                 current=(0.0, 0.0, 0.0), workers=0, time_scale=0.0):
        self._h = None
        cfg = _Config()
        _lib.auv_config_init(ctypes.byref(cfg), ctypes.sizeof(cfg))
        self._keep = (_enc(vehicle), _enc(world), _enc(integrator))
        cfg.vehicle, cfg.world, cfg.integrator = self._keep
        cfg.count = int(count)
        cfg.dt = float(dt)
        cfg.current = _vec(current, 3, "current")
        cfg.workers = int(workers)
        cfg.time_scale = float(time_scale)
        h = ctypes.c_void_p()
        err = _Error()
        rc = _lib.auv_sim_create(ctypes.byref(cfg), ctypes.byref(h), ctypes.byref(err))
        if rc:
            raise Error(rc, err.msg.decode(errors="replace"))
        self._h = h
        self.count = _lib.auv_sim_count(h)
        self.dt = _lib.auv_sim_dt(h)
        self._st = _State()
        self._pst = ctypes.byref(self._st)
        self._cmd = (_d * COMMAND_LEN)()

    # -- lifetime -----------------------------------------------------------
    def close(self):
        """Free the simulation (also done when it is garbage-collected)."""
        if self._h:
            _lib.auv_sim_destroy(self._h)
            self._h = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def __del__(self):
        self.close()

    def _check(self, rc):
        if rc:
            msg = _lib.auv_sim_error(self._h) if self._h else b"the sim is closed"
            raise Error(rc, msg.decode(errors="replace"))

    def _handle(self):
        if not self._h:
            raise Error(1, "the sim is closed")
        return self._h

    # -- what it is ---------------------------------------------------------
    @property
    def vehicle_name(self):
        return _lib.auv_sim_vehicle_name(self._handle()).decode()

    @property
    def world_name(self):
        return _lib.auv_sim_world_name(self._handle()).decode()

    @property
    def notes(self):
        """Warnings from loading the vehicle file ("" when none)."""
        return _lib.auv_sim_notes(self._handle()).decode()

    @property
    def limits(self):
        """The actuator limits (rad, rad, rad, rad, rpm)."""
        out = (_d * COMMAND_LEN)()
        self._check(_lib.auv_sim_limits(self._handle(), out, COMMAND_LEN))
        return tuple(out)

    @property
    def t(self):
        """Simulated time, s (steps * dt)."""
        return _lib.auv_sim_time(self._handle())

    @property
    def steps(self):
        return _lib.auv_sim_steps(self._handle())

    # -- commands and stepping ---------------------------------------------
    def set_command(self, command, vehicle=0):
        """Commanded rudder, stern, bow_port, bow_stbd (rad) and rpm."""
        self._check(_lib.auv_sim_set_command(self._handle(), vehicle,
                                             _vec(command, COMMAND_LEN, "command"),
                                             COMMAND_LEN))

    def set_commands(self, commands):
        """Every vehicle's command: count rows of 5 (or a flat sequence)."""
        flat = []
        for row in commands:
            if isinstance(row, (int, float)):
                flat.append(row)
            else:
                flat.extend(row)
        n = len(flat)
        self._check(_lib.auv_sim_set_commands(self._handle(), (_d * n)(*map(float, flat)), n))

    def command(self, vehicle=0):
        out = (_d * COMMAND_LEN)()
        self._check(_lib.auv_sim_command(self._handle(), vehicle, out, COMMAND_LEN))
        return tuple(out)

    # -- actuator faults -----------------------------------------------------
    def fault(self, kind, value=0.0, vehicle=0):
        """Strike an actuator fault (a name of FAULT_KINDS or its index) from
        the next step on: value the jam angle (rad) or the propeller's
        fraction; the library holds it whatever is commanded later."""
        k = FAULT_KINDS.index(kind) if isinstance(kind, str) else int(kind)
        self._check(_lib.auv_sim_fault(self._handle(), vehicle, k, float(value)))

    def faults(self, vehicle=0):
        f = _Faults()
        self._check(_lib.auv_sim_faults(self._handle(), vehicle, ctypes.byref(f),
                                        ctypes.sizeof(f)))
        return Faults(tuple(n for i, n in enumerate(FAULT_KINDS) if f.struck >> i & 1), f.count,
                      tuple(n for i, n in enumerate(COMMAND_FIELDS) if f.held >> i & 1),
                      tuple(f.hold), f.rpm_fraction)

    def clear_faults(self, vehicle=0):
        self._check(_lib.auv_sim_clear_faults(self._handle(), vehicle))

    def step(self, command=None, steps=1, vehicle=0):
        """Set vehicle's command (when given), take `steps` steps of dt and
        return its state, as HoloOcean's env.step(action) does."""
        h = self._handle()
        if command is not None:
            try:
                self._cmd[:] = command  # ctypes checks the length and the types
            except (TypeError, ValueError):
                raise Error(2, "command: expected %d numbers (rudder, stern, bow_port, "
                            "bow_stbd in rad, rpm), got %r" % (COMMAND_LEN, command)) from None
            self._check(_lib.auv_sim_set_command(h, vehicle, self._cmd, COMMAND_LEN))
        self._check(_lib.auv_sim_step(h, steps))
        return self.state(vehicle)

    def step_to(self, t):
        """Step until the time is t (a whole number of steps ahead)."""
        self._check(_lib.auv_sim_step_to(self._handle(), float(t)))

    def set_time_scale(self, scale):
        """0 lockstep; 1 paced at real time; 0.01 to 1000."""
        self._check(_lib.auv_sim_set_time_scale(self._handle(), float(scale)))

    def timing(self):
        out = _Timing()
        self._check(_lib.auv_sim_timing(self._handle(), ctypes.byref(out), ctypes.sizeof(out)))
        return {"time_scale": out.time_scale, "late_steps": out.late_steps,
                "slipped_s": out.slipped_s, "step_wall_s": out.step_wall_s}

    # -- state --------------------------------------------------------------
    def state(self, vehicle=0):
        """Vehicle's state as a State named tuple."""
        rc = _lib.auv_sim_state(self._handle(), vehicle, self._pst, _STATE_SIZE)
        if rc:
            self._check(rc)
        return _make_state(_unpack_state(self._st))

    def state_array(self, vehicle=0):
        """Vehicle's state as a numpy array of 21 (needs numpy)."""
        if _np is None:
            raise ImportError("numpy is not installed: use Sim.state() (a tuple)")
        out = _np.empty(STATE_LEN)
        self._check(_lib.auv_sim_state(self._handle(), vehicle,
                                       out.ctypes.data_as(ctypes.POINTER(_State)),
                                       ctypes.sizeof(_State)))
        return out

    def states(self):
        """Every vehicle's state: a (count, 21) numpy array where numpy is
        installed, else a list of State tuples."""
        n = self.count
        if _np is not None:
            out = _np.empty((n, STATE_LEN))
            self._check(_lib.auv_sim_states(self._handle(), out.ctypes.data, n,
                                            ctypes.sizeof(_State)))
            return out
        arr = (_State * n)()
        self._check(_lib.auv_sim_states(self._handle(), ctypes.cast(arr, ctypes.c_void_p), n,
                                        ctypes.sizeof(_State)))
        return [_state_tuple(s) for s in arr]

    def set_state(self, state, vehicle=0):
        """Set vehicle's state from a State (or 18 or 21 numbers: x y z, qw qx qy
        qz, u v w p q r, 5 actuators[, Euler angles, ignored])."""
        vals = list(state)
        if len(vals) not in (18, STATE_LEN):
            raise Error(2, "state: %d values, expected 18 or %d" % (len(vals), STATE_LEN))
        vals = [float(v) for v in vals] + [0.0] * (STATE_LEN - len(vals))
        s = _State()
        s.pos[:] = vals[0:3]
        s.quat[:] = vals[3:7]
        s.nu[:] = vals[7:13]
        s.act[:] = vals[13:18]
        self._check(_lib.auv_sim_set_state(self._handle(), vehicle, ctypes.byref(s),
                                           ctypes.sizeof(s)))

    # -- forces and contacts ----------------------------------------------
    def forces(self, vehicle=0):
        """Forces at the current state and command: tau and nu_dot (6 each, body
        axes) and parts[axis][part] (6 x 7)."""
        f = _Forces()
        self._check(_lib.auv_sim_forces(self._handle(), vehicle, ctypes.byref(f),
                                        ctypes.sizeof(f)))
        return Forces(tuple(f.tau), tuple(f.nu_dot), tuple(tuple(r) for r in f.part))

    def contacts(self, vehicle=0):
        """The deepest contacts (up to 4) as Contact tuples, material and feature
        by name."""
        arr = (_Contact * 4)()
        kept = ctypes.c_int()
        total = ctypes.c_int()
        self._check(_lib.auv_sim_contacts(self._handle(), vehicle, arr, 4,
                                          ctypes.sizeof(_Contact), ctypes.byref(kept),
                                          ctypes.byref(total)))
        return [Contact(tuple(c.point), tuple(c.normal), c.depth, c.speed, c.force,
                        _name(_lib.auv_material_name, c.material),
                        _name(_lib.auv_feature_name, c.feature))
                for c in arr[:kept.value]]

    # -- snapshots ----------------------------------------------------------
    def snapshot(self):
        """The whole state as bytes, for restore()."""
        h = self._handle()
        n = _lib.auv_sim_snapshot_size(h)
        buf = ctypes.create_string_buffer(n)
        written = ctypes.c_size_t()
        self._check(_lib.auv_sim_snapshot_save(h, buf, n, ctypes.byref(written)))
        return buf.raw[:written.value]

    def restore(self, data):
        """Continue exactly from a snapshot() of this same simulation."""
        data = bytes(data)
        self._check(_lib.auv_sim_snapshot_load(self._handle(), data, len(data)))

    def save(self, path):
        self._check(_lib.auv_sim_save(self._handle(), os.fsencode(path)))

    def load(self, path):
        self._check(_lib.auv_sim_load(self._handle(), os.fsencode(path)))


class Tape:
    """A tape (docs/tapes.md) read by the library's own parser: .init_state,
    .init_command, .events [(t, actuator index, value)], .faults [(t, fault
    kind index, value)], .sensor_faults [(t, sensor fault kind index, rate)]
    (what struck the recorded flight's sensors: for a replay to report, never
    to apply), .duration."""

    def __init__(self, path):
        h = ctypes.c_void_p()
        err = _Error()
        rc = _lib.auv_tape_load(os.fsencode(path), ctypes.byref(h), ctypes.byref(err))
        if rc:
            raise Error(rc, err.msg.decode(errors="replace"))
        try:
            s = _State()
            c = (_d * COMMAND_LEN)()
            _lib.auv_tape_init(h, ctypes.byref(s), ctypes.sizeof(s), c, COMMAND_LEN)
            self.init_state = _state_tuple(s)
            self.init_command = tuple(c)
            events = []
            t, key, value = _d(), ctypes.c_int(), _d()
            for i in range(_lib.auv_tape_event_count(h)):
                _lib.auv_tape_event(h, i, ctypes.byref(t), ctypes.byref(key), ctypes.byref(value))
                events.append((t.value, key.value, value.value))
            self.events = events
            faults = []
            for i in range(_lib.auv_tape_fault_count(h)):
                _lib.auv_tape_fault(h, i, ctypes.byref(t), ctypes.byref(key), ctypes.byref(value))
                faults.append((t.value, key.value, value.value))
            self.faults = faults
            sensor_faults = []
            for i in range(_lib.auv_tape_sensor_fault_count(h)):
                _lib.auv_tape_sensor_fault(h, i, ctypes.byref(t), ctypes.byref(key),
                                           ctypes.byref(value))
                sensor_faults.append((t.value, key.value, value.value))
            self.sensor_faults = sensor_faults
            self.duration = _lib.auv_tape_duration(h)
        finally:
            _lib.auv_tape_free(h)

    def player(self, dt, faults=False):
        """A function of the step index n that returns the events due at the
        step starting at t = n dt (within a millionth of a step), in order,
        as `auvsim run` applies them; with faults=True the fault lines due
        instead (strike them with Sim.fault after that step's events)."""
        pending = list(self.faults if faults else self.events)
        pos = [0]

        def due(n):
            limit = n * dt + 1e-6 * abs(dt)
            out = []
            while pos[0] < len(pending) and pending[pos[0]][0] <= limit:
                out.append(pending[pos[0]])
                pos[0] += 1
            return out
        return due


def _fault_kinds():
    names = []
    while _lib.auv_fault_kind_name(len(names)):
        names.append(_lib.auv_fault_kind_name(len(names)).decode())
    return tuple(names)


FAULT_KINDS = _fault_kinds()  # "rudder_jam", ..., "prop_limit" (AUV_FAULT_*)


def _sensor_fault_kinds():
    names = []
    while _lib.auv_sensor_fault_kind_name(len(names)):
        names.append(_lib.auv_sensor_fault_kind_name(len(names)).decode())
    return tuple(names)


# "depth_dropout", ..., "sonar_dropout" (AUV_SENSOR_FAULT_*): a tape's sensor_fault kinds
SENSOR_FAULT_KINDS = _sensor_fault_kinds()


def axis_names():
    return tuple(_name(_lib.auv_axis_name, i) for i in range(AXES))


def part_names():
    return tuple(_name(_lib.auv_part_name, i) for i in range(PARTS))


def actuator_names():
    return tuple(_name(_lib.auv_actuator_name, i) for i in range(COMMAND_LEN))

