#!/usr/bin/python3
"""wave_facts - the facts of a run's stop-and-go waves, measured as in the field.

    wave_facts.py RUN [RUN ...] [--out FILE] [--skip-s S] [--at-km X[,X...]]
                  [--smooth-km KM] [--smooth-s S] [--min-front-s S]
                  [--discharge-km D0,D1] [--no-fcd] [--jam-frac F]

RUN is a directory of `cavsim run ... --out RUN` on either plant (density.csv,
cavs.csv, params.ini, summary.csv; docs/OUTPUTS.md).  When the run was made
on SUMO with `--sumo-output fcd`, RUN/sumo/<case>/fcd.xml is read too (unless
--no-fcd): every vehicle's speed then gives the flow and speed fields and the
stops of all vehicles.  Everything comes from the run's own params.ini: cell
length, step, lanes (lanes_ref; 2, cavsim's default, on a road without a
[corridor] section) and the fundamental diagram (V, W, sigma, P).

Writes one CSV (to FILE, else stdout), a fact a row:
    run,plant,case,fact,item,id,value,unit,n,t0_s,t1_s,x0_km,x1_km,method
and a short summary on stderr.  The facts, per lane (densities are per
lanes_ref lanes in cavsim's tables, so per lane is that over lanes_ref):
  jam_threshold       a cell is in a jam when its density is above
                      (sigma + P)/2 (the slow half of the congested branch;
                      --jam-frac F: sigma + F (P - sigma), 0 for any
                      congestion, a bottleneck's queue too);
  front_speed         each jam head (where vehicles leave the jam, its
                      downstream front) and tail (upstream front): where the
                      density crosses the jam threshold along x, between cell
                      centres, linked step to step, a least-squares line
                      x(t) over each front lasting --min-front-s; km/h;
  discharge           flow in the cells --discharge-km downstream of a head,
                      while it exists and those cells are free (<= sigma):
                      veh/h per lane, the median over the head's life;
  capacity            at the cell of a head's mid-life position: the highest
                      5-min mean flow there before that cell's breakdown
                      (above sigma for a minute on end); capacity_drop 1 - discharge /
                      capacity; capacity_drop_fd against V sigma instead;
  jam_density         median density of jam cells whose two neighbours are
                      in the jam too (no front cell), veh/km per lane;
  passages, period_passage, period_spectral, swing_density, swing_speed
                      at fixed locations (--at-km; default every km at
                      0.5, 1.5, ...): jams passing (density above the jam
                      threshold, until it falls below halfway back to sigma),
                      the median spacing of their arrivals, the periodogram's
                      peak, and the swing (95th - 5th percentile) of density
                      and speed;
  stopped_once_share, stopped_twice_share
                      the share of CAVs (cavs.csv) and, with fcd, of every
                      vehicle on the main line, that stopped at least once /
                      twice: a stop is its speed falling below 10 km/h after
                      it was above 30 km/h since its last stop or since it
                      was first seen (analysis/stopgo.py's rule).
Flow without fcd is the fundamental diagram's, min(V k, W (P - k)) per lane
(exact on the CTM in free flow, where it is measured); speed likewise.
Medians (_median facts) are over the fronts or locations that have the fact.
An empty field is a fact that does not exist in the run.  docs/WAVES.md
gives the reasons for each threshold.  Exit 2 with one line naming file, line
and field on bad input.
"""

import csv
import math
import os
import re
import sys
import xml.parsers.expat

sys.dont_write_bytecode = True  # keep analysis/ free of __pycache__
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import cavcsv  # noqa: E402
from stopgo import GO_KMH, STOP_KMH, smooth  # noqa: E402

import numpy as np  # noqa: E402

COLUMNS = ("run", "plant", "case", "fact", "item", "id", "value", "unit", "n",
           "t0_s", "t1_s", "x0_km", "x1_km", "method")
CAPACITY_WINDOW_S = 300.0      # "sustained": a 5-min mean, as loop-detector studies use
BREAKDOWN_S = 60.0             # a breakdown lasts: not one noisy count of SUMO's above sigma
MIN_POINTS = 5                 # fewest boundary points a fitted front has
SMOOTH_SUMO_KM, SMOOTH_SUMO_S = 0.3, 18.0  # SUMO's counts: a few vehicles a cell
DISCHARGE_KM = (0.2, 0.6)      # downstream of a head: past its own cell, before the next jam
MIN_SPECTRAL_PERIOD_STEPS = 4  # the periodogram's band: 4 steps to half the series


class Road:
    """What a run's params.ini says about the road and its FD, per lane."""

    def __init__(self, path, jam_frac=0.5):
        ini = os.path.join(path, "params.ini")
        p = cavcsv.read_params(ini)
        f = lambda k: cavcsv.param_float(p, k, ini)  # noqa: E731
        self.cell_km, self.step_s, self.road_km = f("cell_km"), f("step_s"), f("road_km")
        self.lanes = f("lanes_ref") if "lanes_ref" in p else 2.0
        self.v, self.w = f("v_kmh"), f("w_kmh")
        self.sigma, self.p_jam = f("sigma") / self.lanes, f("p_jam") / self.lanes
        if not self.sigma < self.p_jam:
            cavcsv.fail(ini, f"key sigma: must be below p_jam ({p['sigma']} >= {p['p_jam']})")
        self.theta = self.sigma + jam_frac * (self.p_jam - self.sigma)  # the jam threshold
        self.theta_out = 0.5 * (self.sigma + self.theta)  # a passage ends below this
        self.n_cells = int(round(self.road_km / self.cell_km))
        self.cell_lanes = self._cell_lanes(p, ini)

    def _cell_lanes(self, p, ini):
        """Lanes of each cell: the corridor's sections, else lanes_ref."""
        lanes = np.full(self.n_cells, self.lanes)
        if not p.get("section_km") or not p.get("section_lanes"):
            return lanes
        try:
            starts = [float(v) for v in p["section_km"].split(",")]
            counts = [float(v) for v in p["section_lanes"].split(",")]
        except ValueError:
            cavcsv.fail(ini, f"key section_km or section_lanes: not a list of numbers")
        if len(starts) != len(counts):
            cavcsv.fail(ini, "key section_lanes: not one count per section_km")
        centres = (np.arange(self.n_cells) + 0.5) * self.cell_km
        for x0, m in zip(starts, counts):
            lanes[centres >= x0] = m
        return lanes

    def flow(self, k):
        """The FD's flow at per-lane density k, veh/h per lane."""
        return np.maximum(0.0, np.minimum(self.v * k, self.w * (self.p_jam - k)))

    def speed(self, k):
        """The FD's speed at per-lane density k, km/h (V on an empty road)."""
        with np.errstate(divide="ignore", invalid="ignore"):
            return np.where(k > 0, np.minimum(self.v, self.flow(k) / k), self.v)


# ------------------------------------------------------------------ fcd

MAIN_EDGE = re.compile(r"^(main\d*|m\d+)$")  # the main line's edges (docs/SUMO.md)
FIRST_EDGE = ("main", "main0", "m0")         # the edge that starts at x = 0


class Fcd:
    """SUMO's fcd.xml read in one pass: per (plant step, cell) the vehicles'
    count and sum of speeds on the main line, and each vehicle's stops."""

    def __init__(self, path, road, n_steps):
        self.path, self.road = path, road
        self.count = np.zeros((n_steps, road.n_cells))
        self.sum_v = np.zeros((n_steps, road.n_cells))
        self.stops = {}    # vehicle id -> [stops, going]
        self.t_first = None
        self.offset_m = None  # network x of road position 0 (netconvert moves the origin)
        self.step = -1
        self.pending = []  # vehicles seen before the offset is known (first snapshot)
        p = xml.parsers.expat.ParserCreate()
        p.StartElementHandler = self._start
        self.parser = p
        try:
            with open(path, "rb") as f:
                p.ParseFile(f)
        except xml.parsers.expat.ExpatError as e:
            cavcsv.fail(path, f"not valid XML: {xml.parsers.expat.ErrorString(e.code)}",
                        e.lineno)
        except OSError as e:
            cavcsv.fail(path, f"cannot read: {e.strerror or e}")
        self._flush()
        if self.t_first is None:
            cavcsv.fail(path, "no <timestep> element")

    def _attr(self, attrs, name, number=True):
        line = self.parser.CurrentLineNumber
        if name not in attrs:
            cavcsv.fail(self.path, f"attribute {name}: missing", line)
        if not number:
            return attrs[name]
        try:
            v = float(attrs[name])
        except ValueError:
            v = math.nan
        if not math.isfinite(v):
            cavcsv.fail(self.path, f"attribute {name}: not a number: {attrs[name]!r}", line)
        return v

    def _start(self, name, attrs):
        if name == "timestep":
            t = self._attr(attrs, "time")
            if self.t_first is None:
                self.t_first = t
            self.step = int(round((t - self.t_first) / self.road.step_s))
            if self.step < 0:
                cavcsv.fail(self.path, f"attribute time: {t:g} before the first timestep",
                            self.parser.CurrentLineNumber)
        elif name == "vehicle":
            if self.step < 0:
                cavcsv.fail(self.path, "element vehicle: outside a timestep",
                            self.parser.CurrentLineNumber)
            vid = self._attr(attrs, "id", number=False)
            lane = self._attr(attrs, "lane", number=False)
            x, pos = self._attr(attrs, "x"), self._attr(attrs, "pos")
            v = self._attr(attrs, "speed") * 3.6
            edge = lane.rsplit("_", 1)[0]
            if not MAIN_EDGE.match(edge):
                return
            if self.offset_m is None and edge in FIRST_EDGE:
                self.offset_m = x - pos
            self.pending.append((self.step, vid, x, v))
            if self.offset_m is not None:
                self._flush()

    def _flush(self):
        road = self.road
        for step, vid, x, v in self.pending:
            y_km = (x - (self.offset_m or 0.0)) / 1000.0
            if step < self.count.shape[0] and 0.0 <= y_km < road.road_km:
                c = min(int(y_km / road.cell_km), road.n_cells - 1)
                self.count[step, c] += 1
                self.sum_v[step, c] += v
            s = self.stops.setdefault(vid, [0, True])
            stop_step(s, v)
        self.pending = []

    def flow(self):
        """Edie's flow of each (step, cell): sum of speeds / (cell length x lanes)."""
        return self.sum_v / (self.road.cell_km * self.road.cell_lanes)

    def speed(self):
        """Mean speed of each (step, cell), km/h; NaN where the cell is empty."""
        with np.errstate(divide="ignore", invalid="ignore"):
            return np.where(self.count > 0, self.sum_v / np.maximum(self.count, 1), np.nan)


def stop_step(state, v):
    """Advance one vehicle's [stops, going] by its speed v (km/h)."""
    if state[1] and v < STOP_KMH:
        state[0], state[1] = state[0] + 1, False
    elif v > GO_KMH:
        state[1] = True


def stop_shares(counts):
    """(share stopped >= 1, share >= 2, vehicles) of a list of stop counts."""
    if not counts:
        return math.nan, math.nan, 0
    c = np.asarray(counts)
    return float((c >= 1).mean()), float((c >= 2).mean()), len(c)


def cav_stops(cavs, skip_s):
    """Stops of each CAV of cavs.csv from time skip_s on."""
    keep = cavs["t_s"] >= skip_s
    ids, t, v = cavs["id"][keep], cavs["t_s"][keep], cavs["v_kmh"][keep]
    order = np.lexsort((t, ids))
    counts, state, last = [], None, None
    for j in order:
        if ids[j] != last:
            if state is not None:
                counts.append(state[0])
            state, last = [0, True], ids[j]
        stop_step(state, v[j])
    if state is not None:
        counts.append(state[0])
    return counts


# ------------------------------------------------------------------ fronts

def crossings(row, theta, cell_km):
    """(heads, tails): positions (km) where row crosses theta between cell
    centres, linearly interpolated; a head has the jam upstream of it."""
    above = row > theta
    i = np.nonzero(above[:-1] != above[1:])[0]
    a, b = row[i], row[i + 1]
    x = (i + 0.5 + (theta - a) / (b - a)) * cell_km
    head = above[i]
    return x[head], x[~head]


def link(points, tol_km, max_gap):
    """Tracks of one kind of front: points[n] the positions at step n; a
    track goes on with the nearest position within tol_km x (steps since it
    was last seen), one position per track, after at most max_gap steps
    unseen.  Returns a list of (steps, xs) arrays."""
    tracks, active = [], []
    for n, xs in enumerate(points):
        active = [k for k in active if n - tracks[k][0][-1] <= max_gap]
        pairs = []
        for k in active:
            steps, xk = tracks[k]
            d = np.abs(xs - xk[-1])
            for j in np.nonzero(d <= tol_km * (n - steps[-1]))[0]:
                pairs.append((d[j], k, j))
        pairs.sort()
        used_k, used_j = set(), set()
        for _, k, j in pairs:
            if k in used_k or j in used_j:
                continue
            used_k.add(k)
            used_j.add(j)
            tracks[k][0].append(n)
            tracks[k][1].append(xs[j])
        for j in range(len(xs)):
            if j not in used_j:
                tracks.append(([n], [xs[j]]))
                active.append(len(tracks) - 1)
    return [(np.array(s), np.array(x)) for s, x in tracks]


def fit_front(t_s, x_km):
    """(speed km/h, intercept km, rms residual km) of the least-squares line x(t)."""
    b, a = np.polyfit(t_s, x_km, 1)
    rms = float(np.sqrt(np.mean((x_km - (a + b * t_s)) ** 2)))
    return float(b * 3600.0), float(a), rms


def fronts(field, times, road, min_s):
    """Fitted fronts: a list of dicts kind, steps, xs, speed, rms."""
    heads, tails = [], []
    for row in field:
        h, t = crossings(row, road.theta, road.cell_km)
        heads.append(h)
        tails.append(t)
    # a front moves at most at max(V, W); one cell of slack for the interpolation
    tol = max(road.v, road.w) * road.step_s / 3600.0 + road.cell_km
    max_gap = max(1, int(round(30.0 / road.step_s)))
    out = []
    for kind, pts in (("head", heads), ("tail", tails)):
        for steps, xs in link(pts, tol, max_gap):
            t = times[steps]
            if len(steps) < MIN_POINTS or t[-1] - t[0] < min_s:
                continue
            speed, _, rms = fit_front(t, xs)
            out.append({"kind": kind, "steps": steps, "xs": xs, "speed": speed, "rms": rms})
    out.sort(key=lambda f: (f["kind"], f["steps"][0], f["xs"][0]))
    return out


def discharge(front, k, q, road, d_km):
    """Median flow (veh/h per lane) in the cells d_km downstream of a head
    over its life, at the steps where those cells are all on the road and
    free (<= sigma); (value, steps used)."""
    vals = []
    for n, x in zip(front["steps"], front["xs"]):
        lo = int(math.ceil((x + d_km[0]) / road.cell_km - 0.5))
        hi = int(math.floor((x + d_km[1]) / road.cell_km - 0.5))
        if lo > hi or hi >= road.n_cells:
            continue
        if np.all(k[n, lo:hi + 1] <= road.sigma):
            vals.append(float(np.mean(q[n, lo:hi + 1])))
    return (float(np.median(vals)) if vals else math.nan), len(vals)


def capacity(cell, k, q, road, first):
    """Highest 5-min mean flow at cell before its breakdown, the first step
    from which it stays congested (k > sigma) for BREAKDOWN_S, from step
    first on; (value, breakdown step), NaN when that leaves under 5 min."""
    w = max(1, int(round(CAPACITY_WINDOW_S / road.step_s)))
    m = max(1, int(round(BREAKDOWN_S / road.step_s)))
    above = (k[first:, cell] > road.sigma).astype(int)
    runs = np.convolve(above, np.ones(m, dtype=int), mode="valid")  # runs[n]: above in n..n+m-1
    congested = np.nonzero(runs == m)[0]
    end = first + (int(congested[0]) if len(congested) else k.shape[0] - first)
    if end - first < w:
        return math.nan, end
    series = q[first:end, cell]
    means = np.convolve(series, np.ones(w) / w, mode="valid")
    return float(means.max()), end


# ------------------------------------------------------------------ locations

def passages(series, times, road):
    """Arrival times (s) of the jams passing: above theta, until below theta_out."""
    arrivals, in_jam = [], False
    for n in range(len(series)):
        s = series[n]
        if not in_jam and s > road.theta:
            in_jam = True
            if n == 0:
                arrivals.append(float(times[0]))
            else:
                a = series[n - 1]
                arrivals.append(float(times[n - 1] + (times[n] - times[n - 1])
                                      * (road.theta - a) / (s - a)))
        elif in_jam and s < road.theta_out:
            in_jam = False
    return arrivals


def spectral_period(series, step_s):
    """Period (s) of the periodogram's highest peak (Hann window, zero-padded
    16 times) between 4 steps and half the series; NaN for a flat series."""
    n = len(series)
    y = series - np.mean(series)
    if n < 2 * MIN_SPECTRAL_PERIOD_STEPS or not np.any(np.abs(y) > 1e-9):
        return math.nan
    nfft = 1 << int(math.ceil(math.log2(16 * n)))
    power = np.abs(np.fft.rfft(y * np.hanning(n), nfft)) ** 2
    f = np.fft.rfftfreq(nfft, step_s)
    band = (f >= 2.0 / (n * step_s)) & (f <= 1.0 / (MIN_SPECTRAL_PERIOD_STEPS * step_s))
    if not np.any(band):
        return math.nan
    j = np.nonzero(band)[0][np.argmax(power[band])]
    return float(1.0 / f[j])


def swing(series):
    """95th minus 5th percentile of the finite values (NaN if none)."""
    s = series[np.isfinite(series)]
    return float(np.percentile(s, 95) - np.percentile(s, 5)) if len(s) else math.nan


# ------------------------------------------------------------------ one run

class Run:
    """One run directory read and checked: road, plant, case, per-lane
    density k (raw) and ks (smoothed) per (step, cell), flow q and speed v
    (fcd's when read, else the FD's), CAV stops, fcd (or None)."""

    def __init__(self, path, a):
        rd = cavcsv.RunDir(path, need_cavs=True)
        summary = cavcsv.read_summary(os.path.join(path, "summary.csv"))
        self.path, self.plant, self.case = path, summary["plant"][0], summary["case"][0]
        road = self.road = Road(path, a.jam_frac)
        dens = os.path.join(path, "density.csv")
        if rd.rho.shape[1] != road.n_cells:
            cavcsv.fail(dens, f"column cell: {rd.rho.shape[1]} cells, params.ini has "
                              f"road_km / cell_km = {road.n_cells}")
        if np.isnan(rd.rho).any():
            n = int(np.nonzero(np.isnan(rd.rho).any(axis=1))[0][0])
            cavcsv.fail(dens, f"column rho_veh_per_km: no value for some cell at t_s = "
                              f"{rd.times_s[n]:g}")
        self.times = rd.times_s
        self.k = rd.rho / road.lanes
        sk = a.smooth_km if a.smooth_km is not None else (
            SMOOTH_SUMO_KM if self.plant == "sumo" else 0.0)
        ss = a.smooth_s if a.smooth_s is not None else (
            SMOOTH_SUMO_S if self.plant == "sumo" else 0.0)
        odd = lambda span, unit: 2 * int(round(span / unit / 2.0)) + 1  # noqa: E731
        self.smooth = (sk, ss)
        self.ks = smooth(self.k, odd(ss, road.step_s), odd(sk, road.cell_km))
        self.first = int(np.searchsorted(self.times, a.skip_s - 1e-9))
        if self.first >= len(self.times) - 1:
            cavcsv.fail(path, f"--skip-s {a.skip_s:g}: the run ends at {self.times[-1]:g} s")
        fcd = os.path.join(path, "sumo", self.case, "fcd.xml")
        self.fcd = None
        if self.plant == "sumo" and not a.no_fcd and os.path.exists(fcd):
            self.fcd = Fcd(fcd, road, len(self.times))
            self.q, self.v, self.flow_method = self.fcd.flow(), self.fcd.speed(), "fcd"
        else:
            self.q, self.v = road.flow(self.k), road.speed(self.ks)
            self.flow_method = "fd"
        self.cav_counts = cav_stops(rd.cavs, a.skip_s)


def num(v):
    """A value as cavsim writes it: empty when missing."""
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return ""
    return f"{v:.6g}" if isinstance(v, float) else str(v)


def median(values):
    v = [x for x in values if math.isfinite(x)]
    return (float(np.median(v)) if v else math.nan), len(v)


def front_rows(run, a, fact):
    """Front speeds, discharges, capacities and capacity drops."""
    road, times, first = run.road, run.times, run.first
    found = fronts(run.ks[first:], times[first:], road, a.min_front_s)
    speeds = {"head": [], "tail": []}
    dis, drops = [], []
    count = {"head": 0, "tail": 0}
    for f in found:
        kind = f["kind"]
        i = count[kind]
        count[kind] += 1
        steps = f["steps"] + first
        t0, t1 = float(times[steps[0]]), float(times[steps[-1]])
        span = dict(n=len(steps), t0_s=t0, t1_s=t1, x0_km=float(f["xs"][0]),
                    x1_km=float(f["xs"][-1]))
        fact("front_speed", kind, i, f["speed"], "km/h", method="least squares x(t)", **span)
        fact("front_fit_rms", kind, i, f["rms"], "km", method="least squares x(t)", **span)
        speeds[kind].append(f["speed"])
        if kind != "head":
            continue
        g = dict(f, steps=steps)
        d, nd = discharge(g, run.ks, run.q, road, a.discharge_km)
        fact("discharge", "head", i, d, "veh/h/lane", n=nd, t0_s=t0, t1_s=t1,
             x0_km=a.discharge_km[0], x1_km=a.discharge_km[1],
             method=f"{run.flow_method}: cells this far downstream of the head and free")
        dis.append(d)
        mid = len(steps) // 2
        cell = min(int(f["xs"][mid] / road.cell_km), road.n_cells - 1)
        x = (cell + 0.5) * road.cell_km
        cap, end = capacity(cell, run.ks, run.q, road, first)
        fact("capacity", "head", i, cap, "veh/h/lane", n=end - first, t0_s=float(times[first]),
             t1_s=float(times[min(end, len(times) - 1)]), x0_km=x, x1_km=x,
             method=f"{run.flow_method}: highest 5-min mean before k > sigma for 60 s")
        drop = 1.0 - d / cap if math.isfinite(d) and math.isfinite(cap) and cap > 0 else math.nan
        fact("capacity_drop", "head", i, drop, "1", x0_km=x, x1_km=x,
             method="1 - discharge / capacity")
        drops.append(drop)
    for kind in ("head", "tail"):
        m, n = median(speeds[kind])
        fact("front_speed_median", kind, "", m, "km/h", n=n)
    m, nd = median(dis)
    fact("discharge_median", "head", "", m, "veh/h/lane", n=nd, method=run.flow_method)
    cap_fd = road.v * road.sigma
    fact("capacity_fd", "fd", "", cap_fd, "veh/h/lane", method="V sigma")
    md, n = median(drops)
    fact("capacity_drop_median", "head", "", md, "1", n=n, method="1 - discharge / capacity")
    fact("capacity_drop_fd", "head", "", 1.0 - m / cap_fd if math.isfinite(m) else math.nan,
         "1", n=nd, method="1 - discharge_median / (V sigma)")
    return speeds, m, md


def jam_density(run):
    """(median per-lane density of the interior jam cells, their count)."""
    ks = run.ks[run.first:]
    jam = ks > run.road.theta
    inner = jam[:, 1:-1] & jam[:, :-2] & jam[:, 2:]
    vals = run.k[run.first:, 1:-1][inner]
    return (float(np.median(vals)) if len(vals) else math.nan), int(len(vals))


def location_rows(run, a, fact):
    """Passages, periods and swings at fixed locations, with their medians."""
    road, first = run.road, run.first
    times = run.times[first:]
    xs = a.at_km if a.at_km else list(np.arange(0.5, road.road_km, 1.0))
    res = {"period_passage": [], "period_spectral": [], "swing_density": [],
           "swing_speed": []}
    for j, x in enumerate(xs):
        if not 0 <= x < road.road_km:
            cavcsv.fail(run.path, f"--at-km {x:g}: not on the road (0-{road.road_km:g} km)")
        cell = min(int(x / road.cell_km), road.n_cells - 1)
        s = run.ks[first:, cell]
        arr = passages(s, times, road)
        pos = dict(x0_km=float(x), x1_km=float(x), t0_s=float(times[0]), t1_s=float(times[-1]))
        fact("passages", "location", j, float(len(arr)), "1", method="k > jam threshold",
             **pos)
        per = float(np.median(np.diff(arr))) if len(arr) >= 2 else math.nan
        vals = {"period_passage": (per, "s", max(0, len(arr) - 1), "median spacing of arrivals"),
                "period_spectral": (spectral_period(s, road.step_s), "s", len(s),
                                    "periodogram peak of k"),
                "swing_density": (swing(s), "veh/km/lane", len(s), "p95 - p5 of k"),
                "swing_speed": (swing(run.v[first:, cell]), "km/h", len(s),
                                f"p95 - p5 of speed ({run.flow_method})")}
        for name, (v, unit, n, how) in vals.items():
            fact(name, "location", j, v, unit, n=n, method=how, **pos)
            res[name].append(v)
    units = {"period_passage": "s", "period_spectral": "s", "swing_density": "veh/km/lane",
             "swing_speed": "km/h"}
    out = {}
    for name, vals in res.items():
        m, n = median(vals)
        fact(name + "_median", "location", "", m, units[name], n=n)
        out[name] = m
    return out


def facts(run, a):
    """The rows of one run, and its stderr summary."""
    rows = []
    road = run.road

    def fact(name, item, i, value, unit, n="", t0_s=None, t1_s=None, x0_km=None,
             x1_km=None, method=""):
        rows.append([run.path, run.plant, run.case, name, item, i, num(value), unit,
                     num(n), num(t0_s), num(t1_s), num(x0_km), num(x1_km), method])

    fact("jam_threshold", "fd", "", road.theta, "veh/km/lane",
         method="(sigma + P) / 2" if a.jam_frac == 0.5 else f"sigma + {a.jam_frac:g} (P - sigma)")
    fact("congestion_threshold", "fd", "", road.sigma, "veh/km/lane", method="sigma")
    fact("smoothing", "km", "", float(run.smooth[0]), "km", method="centred moving mean")
    fact("smoothing", "s", "", float(run.smooth[1]), "s", method="centred moving mean")
    speeds, dis, drop = front_rows(run, a, fact)
    jd, nj = jam_density(run)
    fact("jam_density", "cells", "", jd, "veh/km/lane", n=nj,
         method="median of jam cells with jam on both sides")
    loc = location_rows(run, a, fact)
    how = f"below {STOP_KMH:g} km/h after above {GO_KMH:g}"
    shares = [("cavs", stop_shares(run.cav_counts))]
    if run.fcd is not None:
        shares.append(("vehicles", stop_shares([s[0] for s in run.fcd.stops.values()])))
    for item, (once, twice, n) in shares:
        fact("stopped_once_share", item, "", once, "1", n=n, method=how)
        fact("stopped_twice_share", item, "", twice, "1", n=n, method=how)
    m = lambda v: median(v)[0]  # noqa: E731
    lines = [f"{run.path} ({run.plant}, {run.case}; flow from {run.flow_method}): "
             f"jam above {road.theta:.4g} veh/km/lane",
             f"  heads {len(speeds['head'])}, median {m(speeds['head']):.1f} km/h; "
             f"tails {len(speeds['tail'])}, median {m(speeds['tail']):.1f} km/h",
             f"  discharge {dis:.0f} veh/h/lane, capacity drop {drop:.3f} "
             f"({1 - dis / (road.v * road.sigma):.3f} against V sigma), jam density "
             f"{jd:.1f} veh/km/lane",
             f"  period {loc['period_passage']:.0f} s (spectral "
             f"{loc['period_spectral']:.0f} s), swing {loc['swing_density']:.1f} veh/km/lane, "
             f"{loc['swing_speed']:.1f} km/h",
             "  stopped at least once / twice: " + "; ".join(
                 f"{item} {o:.1%} / {t:.1%} of {n}" for item, (o, t, n) in shares)]
    return rows, "\n".join(lines)


def pair(text):
    v = [float(x) for x in text.split(",")]
    if len(v) != 2 or not 0 <= v[0] < v[1]:
        raise ValueError(text)
    return tuple(v)


def km_list(text):
    return [float(x) for x in text.split(",") if x.strip()]


def main(argv):
    ap = cavcsv.Arguments(description=__doc__.split("\n")[0])
    ap.add_argument("runs", nargs="+")
    ap.add_argument("--out", help="the CSV (default: stdout)")
    ap.add_argument("--skip-s", type=float, default=0.0, help="leave out the first S seconds")
    ap.add_argument("--at-km", type=km_list, help="locations of the oscillation facts, km")
    ap.add_argument("--smooth-km", type=float, help="smoothing span in x (CTM 0, SUMO 0.3)")
    ap.add_argument("--smooth-s", type=float, help="smoothing span in t (CTM 0, SUMO 18)")
    ap.add_argument("--min-front-s", type=float, default=120.0,
                    help="shortest front fitted, s")
    ap.add_argument("--discharge-km", type=pair, default=DISCHARGE_KM,
                    help="D0,D1: where downstream of a head its discharge is measured, km")
    ap.add_argument("--no-fcd", action="store_true", help="do not read SUMO's fcd.xml")
    ap.add_argument("--jam-frac", type=float, default=0.5,
                    help="F: a jam is above sigma + F (P - sigma) (default 0.5; 0: any congestion)")
    a = ap.parse_args(argv)
    if not (math.isfinite(a.jam_frac) and 0 <= a.jam_frac < 1):
        raise cavcsv.InputError(f"arguments: --jam-frac {a.jam_frac:g}: must be in [0, 1)")
    for name in ("skip_s", "smooth_km", "smooth_s", "min_front_s"):
        v = getattr(a, name)
        if v is not None and not (math.isfinite(v) and v >= 0):
            raise cavcsv.InputError(f"arguments: --{name.replace('_', '-')} {v:g}: "
                                    "must be a number >= 0")
    rows, notes = [], []
    for path in a.runs:  # every run read before anything is written
        r, note = facts(Run(path, a), a)
        rows += r
        notes.append(note)
    try:
        f = open(a.out, "w", newline="") if a.out else sys.stdout
        w = csv.writer(f, lineterminator="\n")
        w.writerow(COLUMNS)
        w.writerows(rows)
        if a.out:
            f.close()
    except OSError as e:
        raise cavcsv.OutputError(f"{a.out}: cannot write: {e.strerror or e}") from None
    print("\n".join(notes), file=sys.stderr)
    return 0


if __name__ == "__main__":
    cavcsv.run_main(main)
