"""cavsim - the Python package of cavsim: a thin ctypes layer over
include/cavsim.h (build/libcavsim.so), with no model logic of its own.

    import sys; sys.path.insert(0, "python")
    import cavsim
    with cavsim.Simulation("scenarios/short.ini") as sim:
        sim.reset(seed=3, case="adaptive")
        while not sim.done:
            rho_hat = sim.estimate          # numpy array, veh/km per cell
            sim.command(ids, speeds)        # optional: override the controller
            sim.step()
        print(sim.result()["tts_veh_h"])

Every array returned is a fresh copy (numpy), safe to keep.  Errors are
CavsimError with cavsim's own message.  Every argument is checked before
it reaches the library (ids are whole numbers in range, once each; text
holds no NUL byte; seeds are whole numbers), and the library checks every
call, so no input crashes the interpreter.  One Simulation may be used by
several threads: each holds a lock of its own for every call.  Ctrl-C in
run() stops the run at the next step (KeyboardInterrupt).  After
os.fork(), a Simulation inherited by the child refuses every call and its
close() touches nothing of the parent's (no SUMO, no file).
See docs/PYTHON.md.
"""
import csv
import ctypes
import functools
import os
import signal
import threading
import weakref

import numpy as np

from ._lib import lib, SEED_SCENARIO, EMISUSE, EINTR, STOP_FN, DATA, LIB_FILE
from . import _paths

__all__ = ["CavsimError", "Simulation", "run", "read_sweep", "version", "load_plugin",
           "scenarios", "data_dirs"]

CAV_DTYPE = np.dtype([("id", np.int32), ("type", np.int32), ("y_km", np.float64),
                      ("v_kmh", np.float64), ("u_kmh", np.float64), ("lane", np.int32),
                      ("sensing", np.bool_)])
WAVE_DTYPE = np.dtype([("id", np.int32), ("tail_cell", np.int32), ("head_cell", np.int32),
                       ("z_km", np.float64), ("rho_c", np.float64), ("rho_d", np.float64),
                       ("lambda_kmh", np.float64)])
CAV_TYPES = ("inactive", "probe", "actuator")
_ID_MAX = 2**31 - 1  # the C int of cavsim_command's ids


class CavsimError(Exception):
    """A failure of cavsim: .code is the library's CAVSIM_E* code (negative)."""

    def __init__(self, message, code=-1):
        super().__init__(message)
        self.code = code


def version():
    return lib.cavsim_version().decode()


def load_plugin(path):
    """Load a controller plug-in (a shared object defining cavsim_plugin_init,
    include/cavsim.h) into this process: its controllers are then names like
    the built-in ones (the scenario key controller, reset(controller=...),
    sweep variants) and their keys scenario keys.  It runs the object's
    code: load only files you trust.  A registration is never undone."""
    if not isinstance(path, (str, bytes, os.PathLike)):
        raise CavsimError("load_plugin: a path", EMISUSE)
    raw = os.fsencode(path)
    if b"\0" in raw:
        raise CavsimError("load_plugin: a NUL byte in the path", EMISUSE)
    err = ctypes.create_string_buffer(512)
    rc = lib.cavsim_load_plugin(raw, err, len(err))
    if rc != 0:
        raise CavsimError(err.value.decode(errors="replace"), rc)


def scenarios():
    """The names of the shipped scenarios (Simulation("paper") finds one)."""
    return _paths.scenario_names(DATA)


def data_dirs():
    """Where the package found the library, the scenarios and the SUMO
    networks (_paths.py): {"library", "scenarios", "sumo"}."""
    return {"library": LIB_FILE, "scenarios": DATA.scenarios, "sumo": DATA.sumo}


def _plant_options(plant, opts):
    """A SUMO plant's network from the data directory, not the working one."""
    if plant == "sumo" and "sumo-net" not in opts and "sumo-net-dir" not in opts:
        net_dir = _paths.sumo_net_dir(DATA)
        if net_dir is not None:
            opts["sumo-net-dir"] = net_dir
    return opts


def _text(value, what):
    """value (str, bytes or a path) as the bytes of a C string: no NUL byte."""
    if isinstance(value, os.PathLike):
        value = os.fspath(value)
    if isinstance(value, str):
        try:
            value = value.encode()
        except UnicodeEncodeError as e:
            raise CavsimError(f"{what}: not valid text ({e.reason})", EMISUSE) from None
    if not isinstance(value, bytes):
        raise CavsimError(f"{what}: expected a string, not {type(value).__name__}", EMISUSE)
    at = value.find(b"\0")
    if at >= 0:
        raise CavsimError(f"{what}: holds a NUL byte at {at} (the text after it would be cut "
                          "off)", EMISUSE)
    return value


def _setting(key, value, what):
    if isinstance(value, bool):
        value = int(value)
    if isinstance(value, (list, tuple)):
        value = ",".join(str(v) for v in value)
    key = _text(key, what).decode()
    return _text(f"{key}={value}", f"{what} {key}")


def _strings(items):
    arr = (ctypes.c_char_p * max(len(items), 1))(*items)
    return arr, len(items)


def _ptr(a):
    return a.ctypes.data  # the address (argtypes c_void_p); a outlives the call


def _whole(x):
    return isinstance(x, (int, np.integer)) and not isinstance(x, (bool, np.bool_))


def _array(values, what):
    """values as a 1-d numpy array: numbers (kind i, u, f) or, for values
    numpy cannot type, objects to check one by one."""
    if isinstance(values, (str, bytes)):
        raise CavsimError(f"command: {what} {values!r}: expected numbers", EMISUSE)
    try:
        a = np.asarray(values)
    except (ValueError, TypeError) as e:  # ragged lists
        raise CavsimError(f"command: {what}: {e}", EMISUSE) from None
    a = a.reshape(1) if a.ndim == 0 else a
    if a.ndim != 1:
        raise CavsimError(f"command: {what} of shape {a.shape}: expected a list", EMISUSE)
    return a


def _ids(ids):
    """ids as int32 CAV ids: whole numbers in 0 .. 2^31 - 1, each once."""
    a = _array(ids, "ids")
    if a.size == 0:
        return np.zeros(0, dtype=np.int32)
    if a.dtype.kind == "O":
        for x in a.tolist():
            if not _whole(x):
                raise CavsimError(f"command: id {x!r}: expected a whole number (a CAV id)",
                                  EMISUSE)
        low, high = min(a.tolist()), max(a.tolist())
    elif a.dtype.kind in "iu":
        low, high = int(a.min()), int(a.max())
    else:
        bad = a[0] if a.dtype.kind != "f" else a[a != np.floor(a)][0] if (a != np.floor(a)).any() \
            else a[0]
        raise CavsimError(f"command: id {bad!r}: expected a whole number (a CAV id)", EMISUSE)
    if low < 0 or high > _ID_MAX:
        raise CavsimError(f"command: id {low if low < 0 else high}: out of range "
                          f"(0 .. {_ID_MAX})", EMISUSE)
    out = a.astype(np.int32) if a.dtype.kind != "O" else np.array(a.tolist(), dtype=np.int32)
    if out.size > 1:
        s = np.sort(out)
        same = s[1:] == s[:-1]
        if same.any():
            raise CavsimError(f"command: CAV {int(s[1:][same][0])} given twice", EMISUSE)
    return out


def _speeds(speeds, n):
    a = _array(speeds, "speeds")
    if a.shape != (n,):
        raise CavsimError(f"command: {n} ids and {a.size} speeds", EMISUSE)
    if a.dtype.kind == "O":
        for x in a.tolist():
            if isinstance(x, (bool, np.bool_)) or not isinstance(x, (int, float, np.number)):
                raise CavsimError(f"command: speed {x!r}: expected a number (km/h)", EMISUSE)
        return np.array([float(x) for x in a.tolist()], dtype=np.float64)
    if n and a.dtype.kind not in "iuf":
        raise CavsimError(f"command: speed {a[0]!r}: expected a number (km/h)", EMISUSE)
    return a.astype(np.float64)  # a copy: the address is ours


def _seed(seed):
    if seed is None:
        return SEED_SCENARIO
    if not _whole(seed):
        raise CavsimError(f"seed: {seed!r}: expected a whole number", EMISUSE)
    if not 0 <= int(seed) < SEED_SCENARIO:
        raise CavsimError(f"seed: {seed} out of range (0 .. 2^64 - 2)", EMISUSE)
    return int(seed)


class _SigintWatch:
    """Ctrl-C during a C call that runs many steps (run()): while it lasts,
    SIGINT only records itself, and the stop check the library makes
    before every step (cavsim_set_stop) says so; the caller then raises
    KeyboardInterrupt.  Only in the main thread with Python's default
    handler in place (elsewhere nothing changes)."""

    def __init__(self):
        self.caught = 0
        self.active = (threading.current_thread() is threading.main_thread()
                       and signal.getsignal(signal.SIGINT) is signal.default_int_handler)
        self.fn = STOP_FN(lambda ctx: self.caught)  # running it lets the handler run

    def _handler(self, signum, frame):
        self.caught = signum

    def __enter__(self):
        if self.active:
            signal.signal(signal.SIGINT, self._handler)
        return self

    def __exit__(self, *exc):
        if self.active:
            signal.signal(signal.SIGINT, signal.default_int_handler)


_LIVE = weakref.WeakSet()  # every Simulation, to renew its lock in a fork's child


def _after_fork_in_child():
    for sim in list(_LIVE):
        sim._lock = threading.RLock()  # the parent's may have been held by another thread


os.register_at_fork(after_in_child=_after_fork_in_child)


def _locked(fn):
    @functools.wraps(fn)  # its name, text and signature (help(), the type hints' test)
    def call(self, *args, **kwargs):
        with self._lock:
            return fn(self, *args, **kwargs)
    return call


class Simulation:
    """One simulation (one handle of the C library).

    scenario: a scenario file path, a shipped scenario by name ("paper",
    cavsim.scenarios()), or its INI text (a string holding a newline).
    overrides: {key: value} of scenario keys (`cavsim run
    --keys`), as `cavsim run --set`.  plant: "ctm" (or None) or "sumo";
    plant_options: {option: value} of the SUMO options without dashes
    ({"sumo-backend": "traci"}).  out: a directory for the per-step tables,
    params.ini and summary.csv of the next run (as `cavsim run --out`): new,
    empty, or holding only a run's files (else reset() refuses it).
    """

    def __init__(self, scenario, plant="ctm", overrides=None, plant_options=None, out=None):
        self._lock = threading.RLock()
        self._h = None
        sets = [_setting(k, v, "override") for k, v in (overrides or {}).items()]
        arr, n = _strings(sets)
        err = ctypes.create_string_buffer(1200)
        h = ctypes.c_void_p()
        if isinstance(scenario, (str, bytes, os.PathLike)):
            scenario = os.fspath(scenario)
        if isinstance(scenario, str):
            scenario = _paths.resolve_scenario(scenario, DATA)
        text = _text(scenario, "scenario")
        if b"\n" in text:
            rc = lib.cavsim_open(None, text, arr, n, ctypes.byref(h), err, 1200)
        else:
            rc = lib.cavsim_open(text, None, arr, n, ctypes.byref(h), err, 1200)
        if rc != 0:
            raise CavsimError(err.value.decode(errors="replace"), rc)
        self._h = h
        _LIVE.add(self)
        self.plant = "ctm" if plant is None else plant
        self._bufs = {}
        self._n_cells = lib.cavsim_n_cells(h)
        try:
            opts = _plant_options(self.plant, dict(plant_options or {}))
            if self.plant != "ctm" or opts:
                oarr, on = _strings([_setting(k, v, "plant option") for k, v in opts.items()])
                self._check(lib.cavsim_set_plant(self._h, _text(self.plant, "plant"), oarr, on))
            if out is not None:
                self._check(lib.cavsim_set_output_dir(self._h, _text(out, "out")))
        except BaseException:
            self.close()
            raise

    # ---- plumbing ----
    def _handle(self):
        if self._h is None:
            raise CavsimError("the simulation is closed", EMISUSE)
        return self._h

    def _check(self, rc):
        if rc < 0:
            raise CavsimError(lib.cavsim_errmsg(self._h).decode(errors="replace"), rc)
        return rc

    def close(self):
        """End the simulation (its SUMO, its memory); closing twice is fine
        (the library sets the handle to NULL, and the package to None)."""
        lock = getattr(self, "_lock", None)
        if lock is None:
            return
        with lock:
            if getattr(self, "_h", None) is not None:
                lib.cavsim_close(ctypes.byref(self._h))
                self._h = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def __del__(self):
        self.close()

    # ---- the run ----
    @_locked
    def reset(self, seed=None, case="adaptive", controller=None):
        """Start a run: the draw of seed (None: the scenario's; else a whole
        number 0 .. 2^64 - 2), the case (none, predefined, adaptive, full),
        the controller (None: the scenario's).  Returns self; the state is
        that of t = 0.  A refused reset changes nothing."""
        h = self._handle()
        s = _seed(seed)
        c = None if case is None else _text(case, "case")
        k = None if controller is None else _text(controller, "controller")
        self._check(lib.cavsim_reset(h, s, c, k))
        return self

    @_locked
    def step(self):
        """One sampling time T."""
        self._check(lib.cavsim_step(self._handle()))

    @_locked
    def run(self):
        """Every remaining step; returns result().  Ctrl-C stops it at the
        next step (the run is then over) and raises KeyboardInterrupt."""
        h = self._handle()
        with _SigintWatch() as watch:
            if watch.active:
                self._check(lib.cavsim_set_stop(h, watch.fn, None, None))
            try:
                rc = lib.cavsim_run(h)
                msg = lib.cavsim_errmsg(h).decode(errors="replace")
            finally:
                if watch.active:
                    lib.cavsim_set_stop(h, STOP_FN(), None, None)
        if rc == EINTR and watch.caught:
            raise KeyboardInterrupt(msg)
        if rc < 0:
            raise CavsimError(msg, rc)
        return self.result()

    @_locked
    def command(self, ids, speeds):
        """At the next step, CAVs ids get speeds (km/h) instead of the
        controller's: ids whole numbers, each once, of CAVs on the road now;
        a speed below V only for an actuator (a probe or an inactive CAV
        takes only a release, u >= V, which changes nothing)."""
        ids = _ids(ids)  # copies: the addresses are ours
        u = _speeds(speeds, ids.size)
        self._check(lib.cavsim_command(self._handle(), int(ids.size), _ptr(ids), _ptr(u)))

    @_locked
    def result(self):
        """The run's result record: summary.csv's columns as a dict (numbers
        as float, NaN where summary.csv is empty; text columns as str).
        The first call after the last step runs the reference runs."""
        h = self._handle()
        self._check(lib.cavsim_finish(h))
        out, buf, v = {}, ctypes.create_string_buffer(8192), ctypes.c_double()
        for k in range(lib.cavsim_result_count()):
            name = lib.cavsim_result_name(k).decode()
            if name in ("seed", "messages"):  # whole numbers, a seed beyond 2^53 too
                self._check(lib.cavsim_result_text(h, k, buf, 8192))
                out[name] = int(buf.value)
            elif lib.cavsim_result_value(h, k, ctypes.byref(v)) == 0:
                out[name] = v.value
            else:
                self._check(lib.cavsim_result_text(h, k, buf, 8192))
                out[name] = buf.value.decode()
        return out

    @_locked
    def result_text(self):
        """The result record as summary.csv writes it: {column: text}."""
        h = self._handle()
        self._check(lib.cavsim_finish(h))
        buf, out = ctypes.create_string_buffer(8192), {}
        for k in range(lib.cavsim_result_count()):
            self._check(lib.cavsim_result_text(h, k, buf, 8192))
            out[lib.cavsim_result_name(k).decode()] = buf.value.decode()
        return out

    @_locked
    def set_local_view(self, on=True):
        """From the next reset on, the plant reads every actuator's gap and
        leader speed (SUMO; cav_gaps), as for a controller acting from them."""
        self._check(lib.cavsim_set_local_view(self._handle(), 1 if on else 0))

    @property
    @_locked
    def cav_gaps(self):
        """(gap_m, leader_v_kmh) per CAV of cavs, in its order: an actuator's
        gap to the vehicle ahead (m) and that vehicle's speed (km/h) where
        the plant reads them (SUMO after set_local_view); else inf and NaN."""
        h = self._handle()
        n = self._check(lib.cavsim_cav_count(h))
        arrays, addrs = self._scratch("gaps", [np.float64, np.float64], n)
        self._check(lib.cavsim_cav_gaps(h, addrs[0], addrs[1], len(arrays[0])))
        return arrays[0][:n].copy(), arrays[1][:n].copy()

    @_locked
    def param(self, key):
        """A numeric parameter of the run by scenario key (as the estimator
        knows the plant), e.g. "v_kmh", "cell_km", "step_s"."""
        v = ctypes.c_double()
        k = None if key is None else _text(key, "param")  # None: the library's refusal
        self._check(lib.cavsim_param(self._handle(), k, ctypes.byref(v)))
        return v.value

    # ---- the state at the current t ----
    @property
    @_locked
    def n_cells(self):
        return self._check(lib.cavsim_n_cells(self._handle()))

    @property
    @_locked
    def n_steps(self):
        return self._check(lib.cavsim_n_steps(self._handle()))

    @property
    @_locked
    def step_index(self):
        return self._check(lib.cavsim_step_index(self._handle()))

    @property
    @_locked
    def t_s(self):
        self._check(lib.cavsim_step_index(self._handle()))  # raises without a run
        return lib.cavsim_time_s(self._handle())

    @property
    @_locked
    def tts_veh_h(self):
        """The plant's total time spent so far (segment and queue), veh*h."""
        self._check(lib.cavsim_step_index(self._handle()))  # raises without a run
        return lib.cavsim_tts_veh_h(self._handle())

    @property
    @_locked
    def done(self):
        return self._check(lib.cavsim_done(self._handle())) == 1

    def _cells(self, fn, dtype):
        with self._lock:
            n = self._n_cells
            arrays, addrs = self._scratch(fn.__name__, [dtype], n)
            self._check(fn(self._handle(), addrs[0], len(arrays[0])))
            return arrays[0][:n].copy()

    @property
    def density(self):
        """True density per cell, veh/km (copy)."""
        return self._cells(lib.cavsim_density, np.float64)

    @property
    def estimate(self):
        """The observer's estimate per cell, veh/km (copy)."""
        return self._cells(lib.cavsim_estimate, np.float64)

    @property
    def measured(self):
        """Cells measured at this t (bool array)."""
        return self._cells(lib.cavsim_measured, np.int32).astype(bool)

    def _scratch(self, key, dtypes, n):
        """Scratch arrays reused between calls (their addresses kept), so
        a read costs one C call and one copy; grown when n passes them."""
        have = self._bufs.get(key)
        if have is None or len(have[0][0]) < n:
            arrays = [np.empty(max(n, 64), dtype=t) for t in dtypes]
            have = (arrays, [a.ctypes.data for a in arrays])
            self._bufs[key] = have
        return have

    @_locked
    def _records(self, key, dtype, count_fn, fill_fn):
        h = self._handle()
        n = self._check(count_fn(h))
        types = [dtype.fields[name][0] for name in dtype.names]
        arrays, addrs = self._scratch(key, [np.int32 if t == np.bool_ else t for t in types], n)
        self._check(fill_fn(h, *addrs, len(arrays[0])))
        r = np.empty(n, dtype=dtype)
        for name, a in zip(dtype.names, arrays):
            r[name] = a[:n]
        return r.view(np.recarray)

    @property
    def cavs(self):
        """The CAVs on the road, downstream first: a record array (copy)
        with id, type (0 inactive, 1 probe, 2 actuator), y_km, v_kmh, u_kmh
        (speed last commanded), lane (-1: unknown), sensing."""
        return self._records("cavs", CAV_DTYPE, lib.cavsim_cav_count, lib.cavsim_cavs)

    @property
    def waves(self):
        """The tracked waves, downstream first: a record array (copy) with
        id, tail_cell, head_cell, z_km, rho_c, rho_d, lambda_kmh."""
        return self._records("waves", WAVE_DTYPE, lib.cavsim_wave_count, lib.cavsim_waves)


def run(scenario, seed=None, case="adaptive", controller=None, plant="ctm", overrides=None,
        plant_options=None, out=None):
    """One whole run; returns its result record (a dict)."""
    with Simulation(scenario, plant=plant, overrides=overrides, plant_options=plant_options,
                    out=out) as sim:
        sim.reset(seed=seed, case=case, controller=controller)
        return sim.run()


_INT_COLUMNS = {"run": np.int64, "messages": np.int64, "latency_steps": np.int64,
                "seed": np.uint64}
_TEXT_COLUMNS = {"plant", "case", "observer", "scenario", "overrides", "cavsim_version"}


def read_sweep(path):
    """A sweep file (or summary.csv / compare.csv): a pandas DataFrame when
    pandas imports, else a numpy record array; an empty field is NaN."""
    with open(path, newline="", encoding="utf-8") as f:
        rows = list(csv.reader(f))
    if not rows:
        raise CavsimError(f"{path}: empty file", -2)
    header, body = rows[0], rows[1:]
    try:
        import pandas
    except ImportError:
        pandas = None
    cols = []
    for j, name in enumerate(header):
        vals = [r[j] if j < len(r) else "" for r in body]
        try:
            if name in _TEXT_COLUMNS:
                cols.append(np.array(vals, dtype=str))
            elif name in _INT_COLUMNS:
                cols.append(np.array([int(v) for v in vals], dtype=_INT_COLUMNS[name]))
            else:
                cols.append(np.array([float(v) if v != "" else np.nan for v in vals]))
        except ValueError as e:
            raise CavsimError(f"{path}: {name}: {e}", -2) from None
    if pandas is not None:
        return pandas.DataFrame({n: c for n, c in zip(header, cols)})
    return np.rec.fromarrays(cols, names=header)
