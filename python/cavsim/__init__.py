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
CavsimError with cavsim's own message; nothing here can crash the
interpreter on bad input (every call is checked by the library).
See docs/PYTHON.md.
"""
import csv
import ctypes
import os

import numpy as np

from ._lib import lib, SEED_SCENARIO, EMISUSE

__all__ = ["CavsimError", "Simulation", "run", "read_sweep", "version", "load_plugin"]

CAV_DTYPE = np.dtype([("id", np.int32), ("type", np.int32), ("y_km", np.float64),
                      ("v_kmh", np.float64), ("u_kmh", np.float64), ("lane", np.int32),
                      ("sensing", np.bool_)])
WAVE_DTYPE = np.dtype([("id", np.int32), ("tail_cell", np.int32), ("head_cell", np.int32),
                       ("z_km", np.float64), ("rho_c", np.float64), ("rho_d", np.float64),
                       ("lambda_kmh", np.float64)])
CAV_TYPES = ("inactive", "probe", "actuator")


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
        raise CavsimError("load_plugin: a path", -1)
    raw = os.fsencode(path)
    if b"\0" in raw:
        raise CavsimError("load_plugin: a NUL byte in the path", -1)
    err = ctypes.create_string_buffer(512)
    rc = lib.cavsim_load_plugin(raw, err, len(err))
    if rc != 0:
        raise CavsimError(err.value.decode(errors="replace"), rc)


def _setting(key, value):
    if isinstance(value, bool):
        value = int(value)
    if isinstance(value, (list, tuple)):
        value = ",".join(str(v) for v in value)
    return f"{key}={value}".encode()


def _strings(items):
    arr = (ctypes.c_char_p * max(len(items), 1))(*items)
    return arr, len(items)


def _ptr(a):
    return a.ctypes.data  # the address (argtypes c_void_p); a outlives the call


class Simulation:
    """One simulation (one handle of the C library).

    scenario: a scenario file path, or its INI text (a string holding a
    newline).  overrides: {key: value} of scenario keys (`cavsim run
    --keys`), as `cavsim run --set`.  plant: "ctm" or "sumo";
    plant_options: {option: value} of the SUMO options without dashes
    ({"sumo-backend": "traci"}).  out: a directory for the per-step tables,
    params.ini and summary.csv of the next run (as `cavsim run --out`).
    """

    def __init__(self, scenario, plant="ctm", overrides=None, plant_options=None, out=None):
        sets = [_setting(k, v) for k, v in (overrides or {}).items()]
        arr, n = _strings(sets)
        err = ctypes.create_string_buffer(1200)
        h = ctypes.c_void_p()
        scenario = os.fspath(scenario)
        if "\n" in scenario:
            rc = lib.cavsim_open(None, scenario.encode(), arr, n, ctypes.byref(h), err, 1200)
        else:
            rc = lib.cavsim_open(scenario.encode(), None, arr, n, ctypes.byref(h), err, 1200)
        if rc != 0:
            raise CavsimError(err.value.decode(errors="replace"), rc)
        self._h = h
        self.plant = plant
        self._bufs = {}
        self._n_cells = lib.cavsim_n_cells(h)
        try:
            opts = dict(plant_options or {})
            if plant != "ctm" or opts:
                oarr, on = _strings([_setting(k, v) for k, v in opts.items()])
                self._check(lib.cavsim_set_plant(self._h, plant.encode(), oarr, on))
            if out is not None:
                self._check(lib.cavsim_set_output_dir(self._h, os.fspath(out).encode()))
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
        """End the simulation (its SUMO, its memory); closing twice is fine."""
        h, self._h = getattr(self, "_h", None), None
        if h is not None:
            lib.cavsim_close(h)

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def __del__(self):
        self.close()

    # ---- the run ----
    def reset(self, seed=None, case="adaptive", controller=None):
        """Start a run: the draw of seed (None: the scenario's), the case
        (none, predefined, adaptive, full), the controller (None: the
        scenario's).  Returns self; the state is that of t = 0."""
        h = self._handle()
        s = SEED_SCENARIO if seed is None else int(seed)
        if seed is not None and not 0 <= s < SEED_SCENARIO:
            raise CavsimError(f"seed: {seed} out of range (0 .. 2^64 - 2)", -1)
        self._check(lib.cavsim_reset(h, s, case.encode() if case else None,
                                     controller.encode() if controller else None))
        return self

    def step(self):
        """One sampling time T."""
        self._check(lib.cavsim_step(self._handle()))

    def run(self):
        """Every remaining step; returns result()."""
        self._check(lib.cavsim_run(self._handle()))
        return self.result()

    def command(self, ids, speeds):
        """At the next step, CAVs ids get speeds (km/h) instead of the
        controller's; every id must be a CAV on the road now."""
        ids = np.array(ids, dtype=np.int32, ndmin=1)  # copies: the addresses are ours
        u = np.array(speeds, dtype=np.float64, ndmin=1)
        if ids.shape != u.shape or ids.ndim != 1:
            raise CavsimError(f"command: {ids.size} ids and {u.size} speeds", -1)
        self._check(lib.cavsim_command(self._handle(), int(ids.size), _ptr(ids), _ptr(u)))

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

    def result_text(self):
        """The result record as summary.csv writes it: {column: text}."""
        h = self._handle()
        self._check(lib.cavsim_finish(h))
        buf, out = ctypes.create_string_buffer(8192), {}
        for k in range(lib.cavsim_result_count()):
            self._check(lib.cavsim_result_text(h, k, buf, 8192))
            out[lib.cavsim_result_name(k).decode()] = buf.value.decode()
        return out

    def param(self, key):
        """A numeric parameter of the run by scenario key (as the estimator
        knows the plant), e.g. "v_kmh", "cell_km", "step_s"."""
        v = ctypes.c_double()
        self._check(lib.cavsim_param(self._handle(), key.encode(), ctypes.byref(v)))
        return v.value

    # ---- the state at the current t ----
    @property
    def n_cells(self):
        return self._check(lib.cavsim_n_cells(self._handle()))

    @property
    def n_steps(self):
        return self._check(lib.cavsim_n_steps(self._handle()))

    @property
    def step_index(self):
        return self._check(lib.cavsim_step_index(self._handle()))

    @property
    def t_s(self):
        self.step_index  # raises without a run
        return lib.cavsim_time_s(self._handle())

    @property
    def tts_veh_h(self):
        """The plant's total time spent so far (segment and queue), veh*h."""
        self.step_index  # raises without a run
        return lib.cavsim_tts_veh_h(self._handle())

    @property
    def done(self):
        return self._check(lib.cavsim_done(self._handle())) == 1

    def _cells(self, fn, dtype):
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
