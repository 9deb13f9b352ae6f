"""cavcsv - reading and checking the CSV files cavsim writes, for the figure scripts.

Every figure script reads its input only through this module, so that all of them
treat bad input the same way: a missing file, a missing column, a value that is not
a number, a ragged row, an empty table, an incomplete run directory or a wrong
argument raises InputError, and run_main() turns it into ONE line on stderr,
"SCRIPT: FILE: line N: column C: not a number: 'x'" (SCRIPT the script's file name;
"SCRIPT: arguments: ..." for a wrong argument), and exit status 2.  An output that
cannot be written is one line too, with exit status 1.  Nothing here draws; the plotting helpers shared by several figures
(trajectories, heatmaps) are at the end and take already-checked data.

Formats (see docs/OUTPUTS.md): a run directory holds density.csv, estimate.csv,
cavs.csv, waves.csv, summary.csv and params.ini; a sweep file one row per
(plant, G, p_p, p_a, run, case); a compare directory compare.csv plus ctm/<case>/
and sumo/<case>/ run directories.
"""

import argparse
import configparser
import csv
import math
import os
import stat
import sys

import numpy as np

PROG = "analysis"  # the script's file name once run_main() runs: prefixes every message

CASES = ("none", "predefined", "adaptive", "all", "full")
CONTROLLED = ("predefined", "adaptive", "all", "full")
PLANTS = ("ctm", "sumo")
CAV_TYPES = ("inactive", "probe", "actuator")

# Column types: "f" number, "fn" number or empty (NaN), "i" integer, "s" text,
# "u" a seed: 0 .. 2^64 - 1 written in digits, as cavsim writes it (a float
# such as "6120290701404397629.0" cannot hold every 64-bit seed, so it is
# refused, not rounded to another draw's seed).  Numbers must be finite.
# tts_free_veh_h and removable_ratio (TTS of the draw without its waves, and
# (TTS - TTS_free)/(TTS_unc - TTS_free), empty when the waves cost < 1 veh h)
# are newer than the other columns: they are in OPTIONAL_COLS, so a file of an
# older cavsim without them still reads, with those columns all NaN.
SWEEP_COLS = {
    "plant": "s", "G_km": "f", "p_p": "f", "p_a": "f", "run": "i", "seed": "u",
    "case": "s", "tts_veh_h": "f", "tts_min_veh_h": "f", "delay_ratio": "fn",
    "tts_free_veh_h": "fn", "removable_ratio": "fn",
    "messages": "f", "rmse": "fn", "veh_in": "f", "veh_out": "f",
    "queue_end_veh": "f", "wall_s": "f",
}
DENSITY_COLS = {"t_s": "f", "cell": "i", "rho_veh_per_km": "f"}
ESTIMATE_COLS = {"t_s": "f", "cell": "i", "rho_hat": "f"}
CAVS_COLS = {"t_s": "f", "id": "i", "type": "s", "y_km": "f", "v_kmh": "f",
             "u_kmh": "f", "sensing": "i"}
WAVES_COLS = {"t_s": "f", "wave": "i", "tail_cell": "i", "head_cell": "i",
              "head_km": "f", "rho_c": "f"}
COMPARE_COLS = {"plant": "s", "case": "s", "seed": "u", "tts_veh_h": "f",
                "tts_min_veh_h": "f", "delay_ratio": "fn", "tts_free_veh_h": "fn",
                "removable_ratio": "fn", "messages": "f", "rmse": "fn"}
SUMMARY_COLS = {"scenario": "s", "plant": "s", "case": "s", "seed": "u", "G_km": "f",
                "p_p": "f", "p_a": "f", "overrides": "s", "tts_veh_h": "f",
                "tts_min_veh_h": "f", "tts_unc_veh_h": "f", "delay_ratio": "fn",
                "tts_free_veh_h": "fn", "removable_ratio": "fn", "messages": "f",
                "rmse": "fn", "veh_in": "f", "veh_out": "f", "queue_end_veh": "f",
                "wall_s": "f", "cavsim_version": "s"}
# Columns a file may lack (it was written before they existed): read as NaN.
OPTIONAL_COLS = frozenset({"tts_free_veh_h", "removable_ratio", "cavsim_version"})


class InputError(Exception):
    """Bad or missing input; str() is the whole message, file first."""


class OutputError(Exception):
    """An output that cannot be written; str() is the whole message, file first."""


class Arguments(argparse.ArgumentParser):
    """argparse.ArgumentParser whose errors (a missing or extra argument, a bad
    value) raise InputError, so that they are one line and exit 2 like any bad
    input: "SCRIPT: arguments: REASON (usage: ...)"."""

    def error(self, message):
        usage = " ".join(self.format_usage().split())
        raise InputError(f"arguments: {message} ({usage})")


def fail(path, what, line=None):
    """Raise InputError for path (and 1-based line, if given)."""
    where = f"{path}: line {line}: " if line is not None else f"{path}: "
    raise InputError(where + what)


def run_main(main):
    """Call main(sys.argv[1:]) and exit: 0, its return code, 2 on InputError or
    1 on OutputError, each error one line on stderr prefixed with the script's name;
    1 without a word when stdout's reader has gone (a pipe into head)."""
    global PROG
    PROG = os.path.basename(sys.argv[0]) or PROG
    try:
        rc = main(sys.argv[1:])
    except (InputError, OutputError) as e:
        msg = " ".join(str(e).split())  # always one line
        print(f"{PROG}: {msg}", file=sys.stderr)
        sys.exit(2 if isinstance(e, InputError) else 1)
    except BrokenPipeError:
        # the reader of stdout left (a pipe into head): no traceback, now or
        # at the interpreter's last flush, and the status of a failed write
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        sys.exit(1)
    sys.exit(rc or 0)


def _parse(value, kind, path, line, col):
    v = value.strip()
    if kind == "s":
        return v
    if kind == "u":
        if not (v.isascii() and v.isdigit()) or int(v) >= 2**64:
            fail(path, f"column {col}: not a seed (digits, 0 to 2^64 - 1): {value!r}", line)
        return int(v)
    if kind == "fn" and v == "":
        return math.nan
    if kind == "i":
        try:
            return int(v)
        except ValueError:
            pass
        try:
            f = float(v)
        except ValueError:
            fail(path, f"column {col}: not a number: {value!r}", line)
        if not f.is_integer():
            fail(path, f"column {col}: not an integer: {value!r}", line)
        return int(f)
    try:
        f = float(v)
    except ValueError:
        fail(path, f"column {col}: not a number: {value!r}", line)
    if kind == "f" and math.isnan(f):
        fail(path, f"column {col}: not a number: {value!r}", line)
    if math.isinf(f):
        fail(path, f"column {col}: not a finite number: {value!r}", line)
    return f


def read_text(path):
    """The whole text of regular file path.  A FIFO, a device or a directory
    is refused at once (opened without waiting for a writer, then checked),
    as is a file that cannot be read or is not text: InputError."""
    try:
        fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK)
    except OSError as e:
        fail(path, f"cannot read: {e.strerror or e}")
    try:
        if not stat.S_ISREG(os.fstat(fd).st_mode):
            fail(path, "cannot read: not a regular file (a FIFO, device or directory)")
        os.set_blocking(fd, True)
        with open(fd, newline="", closefd=False) as f:
            return f.read()
    except OSError as e:
        fail(path, f"cannot read: {e.strerror or e}")
    except UnicodeDecodeError:
        fail(path, "not a text file")
    finally:
        os.close(fd)


def read_table(path, columns, allow_empty=False, allow_partial_tail=False):
    """Read CSV path and return {column: numpy array} for the named columns.

    columns maps name -> kind ("f", "fn", "i", "s"); other columns are ignored.
    A column of OPTIONAL_COLS (kind "fn", or "s") missing from the header comes back
    all NaN.  Numbers come back as float64 (ints as int64), text as an object
    array.
    allow_partial_tail drops a short last row that has no final newline (a sweep
    interrupted mid-write) with a note on stderr.  Raises InputError otherwise.
    """
    text = read_text(path)
    try:
        rows = list(csv.reader(text.splitlines()))
    except csv.Error as e:
        fail(path, f"not a CSV file: {e}")
    if not rows or not any(h.strip() for h in rows[0]):
        fail(path, "empty file (no header line)")
    header = [h.strip() for h in rows[0]]
    index = {}
    absent = [n for n in columns if n not in header and n in OPTIONAL_COLS]
    columns = {n: k for n, k in columns.items() if n not in absent}
    for name in columns:
        if name not in header:
            fail(path, f"missing column {name!r} (header: {','.join(header)})")
        index[name] = header.index(name)
    data = {name: [] for name in columns}
    body = rows[1:]
    for k, row in enumerate(body):
        line = k + 2
        if not row or (len(row) == 1 and row[0].strip() == ""):
            continue  # blank line
        if len(row) != len(header):
            last = k == len(body) - 1
            if last and allow_partial_tail and len(row) < len(header) \
                    and not text.endswith("\n"):
                print(f"{PROG}: {path}: line {line}: ignoring incomplete last row",
                      file=sys.stderr)
                break
            fail(path, f"expected {len(header)} fields, got {len(row)}", line)
        for name, kind in columns.items():
            data[name].append(_parse(row[index[name]], kind, path, line, name))
    n = len(data[next(iter(columns))]) if columns else 0
    if n == 0 and not allow_empty:
        fail(path, "no data rows")
    out = {}
    for name, kind in columns.items():
        if kind == "s":
            out[name] = np.array(data[name], dtype=object)
        elif kind == "i":
            out[name] = np.array(data[name], dtype=np.int64)
        elif kind == "u":
            out[name] = np.array(data[name], dtype=np.uint64)
        else:
            out[name] = np.array(data[name], dtype=np.float64)
    for name in absent:
        out[name] = np.full(n, math.nan)
    return out


def check_values(path, table, column, allowed):
    """Raise InputError if a text column holds a value outside allowed."""
    bad = sorted(set(table[column]) - set(allowed))
    if bad:
        fail(path, f"column {column}: unknown value {bad[0]!r} "
                   f"(expected one of {', '.join(allowed)})")


def read_sweep(path):
    """Rows of a sweep file, checked (plant and case names included)."""
    t = read_table(path, SWEEP_COLS, allow_partial_tail=True)
    check_values(path, t, "plant", PLANTS)
    check_values(path, t, "case", CASES)
    return t


def select_sweep_rows(path, t, plant, pa):
    """(row mask, plant, p_a) of a sweep table for one plant and one p_a.

    plant None: the only plant in the file (InputError if several); pa None: 0.3 if
    present, else the lowest.  InputError if nothing is left."""
    plants = sorted(set(t["plant"]))
    if plant is None:
        if len(plants) > 1:
            fail(path, f"holds several plants ({', '.join(plants)}): choose one with --plant")
        plant = plants[0]
    sel = t["plant"] == plant
    if not np.any(sel):
        fail(path, f"no rows for plant {plant!r}")
    pas = np.unique(t["p_a"][sel])
    if pa is None:
        pa = 0.3 if np.any(np.isclose(pas, 0.3)) else float(pas[0])
    sel &= np.isclose(t["p_a"], pa)
    if not np.any(sel):
        fail(path, f"no rows for p_a = {pa:g}")
    return sel, plant, pa


def sweep_arguments(ap):
    """Add the arguments every sweep figure takes: SWEEP, OUT, --plant, --pa."""
    ap.add_argument("sweep")
    ap.add_argument("out")
    ap.add_argument("--plant", choices=PLANTS)
    ap.add_argument("--pa", type=float, help="p_a to show (default 0.3 if present)")


def read_sweep_selection(a):
    """The rows of sweep file a.sweep for one plant and one p_a (see
    select_sweep_rows), as a table, with that plant and p_a."""
    t = read_sweep(a.sweep)
    sel, plant, pa = select_sweep_rows(a.sweep, t, a.plant, a.pa)
    return {k: v[sel] for k, v in t.items()}, plant, pa


def read_summary(path):
    """The one row of a run directory's summary.csv, checked, as a table."""
    t = read_table(path, SUMMARY_COLS)
    check_values(path, t, "plant", PLANTS)
    check_values(path, t, "case", CASES)
    return t


def read_compare(path):
    t = read_table(path, COMPARE_COLS)
    check_values(path, t, "plant", PLANTS)
    check_values(path, t, "case", CASES)
    return t


def read_params(path):
    """params.ini as a flat {key: text} over all sections."""
    cp = configparser.ConfigParser(interpolation=None, strict=False)
    try:
        cp.read_string(read_text(path), source=path)
    except configparser.Error as e:
        fail(path, f"not a valid INI file: {e}")
    flat = {}
    for sec in cp.sections():
        for k, v in cp.items(sec):
            flat[k] = v.split(";")[0].split("#")[0].strip()
    return flat


def param_float(params, key, path, positive=True):
    """params[key] as a number, else InputError naming path and key."""
    if key not in params:
        fail(path, f"missing key {key!r}")
    try:
        v = float(params[key])
    except ValueError:
        fail(path, f"key {key}: not a number: {params[key]!r}")
    if not math.isfinite(v) or (positive and v <= 0):
        fail(path, f"key {key}: must be a positive number: {params[key]!r}")
    return v


def grid_from_table(path, t, value_col, n_cells=None):
    """(times_s, grid[time, cell]) from a long table t_s,cell,value.

    Cells must be integers in 0..N-1 (N = n_cells or max+1); a missing
    (time, cell) pair is NaN.
    """
    cells = t["cell"]
    if cells.min() < 0:
        fail(path, f"column cell: negative cell index {cells.min()}")
    n = int(cells.max()) + 1 if n_cells is None else n_cells
    if cells.max() >= n:
        fail(path, f"column cell: index {cells.max()} outside 0..{n - 1}")
    times, ti = np.unique(t["t_s"], return_inverse=True)
    grid = np.full((len(times), n), np.nan)
    grid[ti, cells] = t[value_col]
    return times, grid


class RunDir:
    """One run directory: params, true density grid, optional estimate/cavs/waves.

    Attributes: path, cell_km, step_s, road_km, p_jam, times_s, rho (time x cell),
    est_times_s / rho_hat (None if estimate.csv is absent), cavs and waves (tables,
    None if absent).  Files that are present must be well formed.
    """

    def __init__(self, path, need_estimate=False, need_cavs=False, need_waves=False):
        self.path = path
        if not os.path.isdir(path):
            fail(path, "no such run directory")
        if not os.path.isfile(os.path.join(path, "summary.csv")):
            # cavsim writes summary.csv last: without it the tables may be cut short
            fail(path, "incomplete run: no summary.csv (cavsim writes it last)")
        ini = os.path.join(path, "params.ini")
        params = read_params(ini)
        self.cell_km = param_float(params, "cell_km", ini)
        self.step_s = param_float(params, "step_s", ini)
        self.p_jam = param_float(params, "p_jam", ini)
        dens = os.path.join(path, "density.csv")
        self.times_s, self.rho = grid_from_table(dens, read_table(dens, DENSITY_COLS),
                                                 "rho_veh_per_km")
        n = self.rho.shape[1]
        self.road_km = (param_float(params, "road_km", ini)
                        if "road_km" in params else n * self.cell_km)
        self.est_times_s = self.rho_hat = None
        est = os.path.join(path, "estimate.csv")
        if need_estimate or os.path.exists(est):
            self.est_times_s, self.rho_hat = grid_from_table(
                est, read_table(est, ESTIMATE_COLS), "rho_hat", n_cells=n)
        self.cavs = self._optional("cavs.csv", CAVS_COLS, need_cavs)
        if self.cavs is not None:
            check_values(os.path.join(path, "cavs.csv"), self.cavs, "type", CAV_TYPES)
        self.waves = self._optional("waves.csv", WAVES_COLS, need_waves)

    def _optional(self, name, cols, needed):
        p = os.path.join(self.path, name)
        if needed or os.path.exists(p):
            return read_table(p, cols, allow_empty=True)
        return None

    def first_wave_s(self):
        """Time of the first row in waves.csv, s, or None."""
        if self.waves is None or len(self.waves["t_s"]) == 0:
            return None
        return float(self.waves["t_s"].min())


def medians(keys, values):
    """{key tuple: nanmedian of values} over the rows grouped by keys (a list of
    arrays).  A group whose values are all NaN gets NaN."""
    groups = {}
    for i, k in enumerate(zip(*keys)):
        groups.setdefault(k, []).append(values[i])
    out = {}
    for k, v in groups.items():
        v = np.asarray(v, dtype=float)
        out[k] = float(np.nanmedian(v)) if np.any(np.isfinite(v)) else math.nan
    return out


# ---------------------------------------------------------------- drawing helpers

CASE_STYLE = {  # controlled case -> (colour, marker), shared by the sweep figures
    "predefined": ("tab:blue", "o"),
    "adaptive": ("tab:green", "s"),
    "all": ("tab:orange", "^"),
    "full": ("tab:purple", "D"),
}

def density_image(ax, times_s, grid, cell_km, vmax, t0_h=None, t1_h=None, cmap="inferno"):
    """Draw grid (time x cell) as a heatmap: time in h on x, position in km on y.
    Returns the image for a colour bar."""
    t_h = times_s / 3600.0
    step_h = (t_h[1] - t_h[0]) if len(t_h) > 1 else 0.001
    sel = np.ones(len(t_h), dtype=bool)
    if t0_h is not None:
        sel &= (t_h >= t0_h - step_h) & (t_h <= t1_h + step_h)
    if not np.any(sel):
        sel[:] = True
    tt, g = t_h[sel], grid[sel]
    n = g.shape[1]
    im = ax.imshow(np.ma.masked_invalid(g.T), origin="lower", aspect="auto",
                   interpolation="antialiased", cmap=cmap, vmin=0.0, vmax=vmax,
                   extent=(tt[0] - step_h / 2, tt[-1] + step_h / 2, 0.0, n * cell_km))
    if t0_h is not None:
        ax.set_xlim(t0_h, t1_h)
    ax.set_ylim(0.0, n * cell_km)
    return im


# style name -> (colour, linestyle); "triggered" is an inactive CAV while sensing.
TRAJ_STYLES = {
    "inactive": ("black", "-"),
    "probe": ("limegreen", "-"),
    "actuator": ("red", "-"),
    "triggered": ("limegreen", "--"),
}


def trajectory_paths(cavs, step_s, t0_h=None, t1_h=None):
    """Split cavs.csv rows into polylines of one style each.

    Returns {style: [array (k, 2) of (t_h, y_km)]}.  A CAV's trajectory breaks
    where it is absent for more than 1.5 steps; a change of style starts a new
    polyline that begins at the last point of the previous one, so the line is
    continuous.
    """
    out = {s: [] for s in TRAJ_STYLES}
    if cavs is None or len(cavs["t_s"]) == 0:
        return out
    t_h = cavs["t_s"] / 3600.0
    ids = cavs["id"]
    style = np.where(cavs["type"] == "inactive",
                     np.where(cavs["sensing"] != 0, "triggered", "inactive"),
                     cavs["type"]).astype(object)
    keep = np.ones(len(t_h), dtype=bool)
    if t0_h is not None:
        pad = 2 * step_s / 3600.0
        keep = (t_h >= t0_h - pad) & (t_h <= t1_h + pad)
    order = np.lexsort((t_h, ids))
    order = order[keep[order]]
    gap_h = 1.5 * step_s / 3600.0
    cur, cur_style, prev = None, None, None
    for j in order:
        pt = (t_h[j], cavs["y_km"][j])
        broken = prev is None or ids[j] != ids[prev] or t_h[j] - t_h[prev] > gap_h
        if broken or style[j] != cur_style:
            if cur is not None and len(cur) > 1:
                out[cur_style].append(np.array(cur))
            cur = [] if broken else [cur[-1]]
            cur_style = style[j]
        cur.append(pt)
        prev = j
    if cur is not None and len(cur) > 1:
        out[cur_style].append(np.array(cur))
    return out


def draw_trajectories(ax, cavs, step_s, t0_h=None, t1_h=None, lw=1.0):
    """Overlay CAV trajectories (inactive black, probe green, actuator red,
    triggered inactive dashed green)."""
    from matplotlib.collections import LineCollection
    paths = trajectory_paths(cavs, step_s, t0_h, t1_h)
    for name in ("inactive", "probe", "triggered", "actuator"):
        if paths[name]:
            colour, ls = TRAJ_STYLES[name]
            ax.add_collection(LineCollection(paths[name], colors=colour,
                                             linestyles=ls, linewidths=lw))
    return paths


def trajectory_legend_handles():
    from matplotlib.lines import Line2D
    labels = {"inactive": "inactive CAV", "probe": "probe", "actuator": "actuator",
              "triggered": "triggered (inactive, sensing)"}
    return [Line2D([], [], color=c, linestyle=ls, label=labels[n])
            for n, (c, ls) in TRAJ_STYLES.items()]


def save(fig, out, dpi):
    """Save fig to out (making its directory), PNG at the figure's own pixel size.
    Raises OutputError if it cannot be written."""
    try:
        d = os.path.dirname(out)
        if d:
            os.makedirs(d, exist_ok=True)
        fig.savefig(out, dpi=dpi)  # no bbox_inches: the pixel size stays as set
    except OSError as e:
        raise OutputError(f"{out}: cannot write: {e.strerror or e}") from None


def setup_matplotlib():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt
