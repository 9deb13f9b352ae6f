"""analysis/wave_facts.py on hand-made run directories whose answers follow
from how they are built, on bad input, and on a short real CTM run.

The fields are piecewise constant in x at every step, with fronts moving on
straight lines; each cell holds the exact mean of the field over it (as the
CTM's wave profile does), so a front inside a cell shows as a partly filled
cell.  One fundamental diagram per lane throughout: V = 100 km/h,
sigma = 22, P = 118 veh/km (W = V sigma / (P - sigma)); two lanes, so the
tables hold twice these densities, as cavsim's do (per lanes_ref lanes).
The jam threshold is (sigma + P)/2 = 70 veh/km per lane.
- A standing jam (118, flow 0) discharging at 18 veh/km (flow V 18 = 1800
  veh/h per lane) has its head at (1800 - 0)/(18 - 118) = -18 km/h; fed
  with k_u = 5 P / (V + 5), flow V k_u, its tail moves at
  V k_u / (k_u - P) = -5 km/h.
- Fed with 20 veh/km (2000 veh/h per lane, under sigma) for 900 s before a
  jam enters from downstream, its tail moves at 2000 / (20 - 118) =
  -20.41 km/h; every cell carries 2000 until the jam reaches it, but for a
  2-min pulse of 2150, so the highest 5-min mean there is 2060 and the
  drop 1 - 1800/2060 = 0.126 (against V sigma = 2200: 1 - 1800/2200); a
  30-s blip above sigma later on is no breakdown (that takes a minute).
- A train of such jams, 0.5 km long every 1.8 km, moving at -18 km/h
  (both fronts: the tail's upstream state is the previous jam's discharge),
  passes every location every 1.8 / 18 h = 360 s; density swings between
  18 and 118 (100 veh/km per lane), the FD's speed between 100 and 0."""
import csv
import math
import os
import subprocess
import sys

import numpy as np
import pytest

from conftest import CAVSIM, ROOT

PY = sys.executable
SCRIPT = os.path.join(ROOT, "analysis", "wave_facts.py")
sys.path.insert(0, os.path.join(ROOT, "analysis"))
import wave_facts  # noqa: E402

V, SIGMA, P, LANES = 100.0, 22.0, 118.0, 2
W = V * SIGMA / (P - SIGMA)
L_KM, T_S = 0.1, 3.6
SUMMARY = ("scenario,plant,case,seed,G_km,p_p,p_a,overrides,tts_veh_h,tts_min_veh_h,"
           "tts_unc_veh_h,delay_ratio,tts_free_veh_h,removable_ratio,messages,rmse,veh_in,"
           "veh_out,queue_end_veh,fuel_kg,co2_kg,fuel_ratio,co2_ratio,wall_s,cavsim_version")


def cell_means(bounds, values, n_cells):
    """Exact means over cells [i L, (i+1) L) of the field that is values[j]
    on [bounds[j], bounds[j+1]) (bounds from 0 to the road's end)."""
    b = np.asarray(bounds, dtype=float)
    cum = np.concatenate([[0.0], np.cumsum(np.diff(b) * np.asarray(values, dtype=float))])
    edges = np.arange(n_cells + 1) * L_KM
    return np.diff(np.interp(edges, b, cum)) / L_KM


def write_run(d, field, road_km=10.0, steps=1000, plant="ctm", case="none", cavs=None,
              params_extra=""):
    """A run directory d whose density at step n is field(t_s) -> (bounds,
    per-lane values); cavs: {id: [speed per step]} (km/h), or None."""
    os.makedirs(d, exist_ok=True)
    n_cells = int(round(road_km / L_KM))
    with open(os.path.join(d, "params.ini"), "w") as f:
        f.write(f"#@run case = {case}\n#@run plant = {plant}\n[road]\nroad_km = {road_km:g}\n"
                f"cell_km = {L_KM:g}\nstep_s = {T_S:g}\nduration_h = {steps * T_S / 3600:g}\n"
                f"[fd]\nv_kmh = {V:g}\nw_kmh = {W!r}\nsigma = {LANES * SIGMA:g}\n"
                f"p_jam = {LANES * P:g}\nalpha = 0\n{params_extra}")
    with open(os.path.join(d, "summary.csv"), "w") as f:
        f.write(SUMMARY + f"\nhand,{plant},{case},1,0.5,0.1,0.3,,1,1,1,1,1,1,0,0,1,1,0,"
                          ",,,,0,test\n")
    with open(os.path.join(d, "density.csv"), "w") as f:
        f.write("t_s,cell,rho_veh_per_km\n")
        for n in range(steps):
            bounds, values = field(n * T_S)
            rho = LANES * cell_means(bounds, values, n_cells)
            f.writelines(f"{n * T_S:.6g},{i},{r:.10g}\n" for i, r in enumerate(rho))
    with open(os.path.join(d, "cavs.csv"), "w") as f:
        f.write("t_s,id,type,y_km,v_kmh,u_kmh,sensing\n")
        for cav, speeds in (cavs or {}).items():
            f.writelines(f"{n * T_S:.6g},{cav},probe,1,{v:g},100,1\n" for n, v in enumerate(speeds))
    return str(d)


def run_facts(*args):
    r = subprocess.run([PY, SCRIPT, *map(str, args)], capture_output=True, text=True,
                       timeout=300)
    return r.returncode, r.stdout, r.stderr


def facts_of(*args):
    """{(fact, item, id): row} of the script's CSV on stdout."""
    rc, out, err = run_facts(*args)
    assert rc == 0, err
    rows = list(csv.DictReader(out.splitlines()))
    assert rows and list(rows[0]) == list(wave_facts.COLUMNS)
    return {(r["fact"], r["item"], r["id"]): r for r in rows}


def value(facts, fact, item, i=""):
    v = facts[(fact, item, str(i))]["value"]
    return float(v) if v != "" else math.nan


# ---------------------------------------------------------------- the fields

K_U = 5 * P / (V + 5)          # feeds a tail moving at -5 km/h
K_D = 18.0                     # discharge density: V 18 = 1800 veh/h per lane
MEET_S = 4.0 / 13.0 * 3600     # head 9.5 - 18 t meets tail 5.5 - 5 t (t in h)


def shrinking_jam(t_s):
    """Head at 9.5 - 18 t, tail at 5.5 - 5 t, until they meet."""
    h = t_s / 3600.0
    head, tail = 9.5 - 18 * h, 5.5 - 5 * h
    if head > tail:
        return [0, tail, head, 10], [K_U, P, K_D]
    meet = 9.5 - 18 * MEET_S / 3600
    return [0, meet, 10], [K_U, K_D]


C_TAIL = 2000.0 / (20.0 - P)   # km/h: the tail fed with 2000 veh/h per lane


PULSE = (200.0, 320.0, 21.5)  # s, s, veh/km per lane: 2150 veh/h for 2 min
BLIP = (700.0, 730.0, 23.0)    # 30 s above sigma: too short for a breakdown


def arriving_jam(t_s):
    """Free at 20 veh/km per lane, but for a 2-min pulse of 21.5 and a 30-s
    blip of 23 entering at x = 0 and moving at V; from 900 s a jam enters
    at 10 km: tail at C_TAIL, head at -18 km/h, discharge 18 downstream."""
    h = (t_s - 900.0) / 3600.0
    if h <= 0:
        pieces = []
        for t0, t1, k in (PULSE, BLIP):
            a, b = (max(0.0, min(10.0, V * (t_s - e) / 3600)) for e in (t1, t0))
            if b > a:
                pieces.append((a, b, k))
        bounds = sorted({0.0, 10.0} | {x for a, b, _ in pieces for x in (a, b)})
        return bounds, [next((k for a, b, k in pieces if a <= x0 and x1 <= b), 20.0)
                        for x0, x1 in zip(bounds, bounds[1:])]
    tail, head = 10 + C_TAIL * h, 10 - 18 * h
    pieces = [(max(0.0, tail), 20.0), (max(0.0, head), P), (10.0, K_D)]
    bounds, values = [0.0], []
    for x, k in pieces:
        if x > bounds[-1]:
            bounds.append(x)
            values.append(k)
    return bounds, values


def jam_train(t_s):
    """Jams 0.5 km long every 1.8 km, all moving at -18 km/h."""
    shift = 18 * t_s / 3600.0  # xi = x + shift; jam where xi mod 1.8 < 0.5
    bounds, values = [0.0], []
    first = math.floor(shift / 1.8) * 1.8 - shift  # start of a period, <= 0
    x = first
    while x < 10:
        for a, b, k in ((x, x + 0.5, P), (x + 0.5, x + 1.8, K_D)):
            a, b = max(a, 0.0), min(b, 10.0)
            if b > a:
                bounds.append(b)
                values.append(k)
        x += 1.8
    return bounds, values


# ---------------------------------------------------------------- fronts, discharge

def test_shrinking_jam_head_tail_discharge_and_jam_density(tmp_path):
    f = facts_of(write_run(tmp_path / "r", shrinking_jam))
    assert value(f, "jam_threshold", "fd") == pytest.approx((SIGMA + P) / 2)
    heads = [k for k in f if k[0] == "front_speed" and k[1] == "head"]
    tails = [k for k in f if k[0] == "front_speed" and k[1] == "tail"]
    assert len(heads) == 1 and len(tails) == 1
    assert value(f, "front_speed", "head", 0) == pytest.approx(-18.0, abs=0.5)
    assert value(f, "front_speed", "tail", 0) == pytest.approx(-5.0, abs=0.5)
    assert value(f, "front_speed_median", "head") == pytest.approx(-18.0, abs=0.5)
    assert value(f, "front_speed_median", "tail") == pytest.approx(-5.0, abs=0.5)
    # a sharp front filling a cell in part is found between the cell centres
    # to within 0.09 of a cell when theta is halfway (here 52 % of the way:
    # 70 between 18 and 118; docs/WAVES.md): the points lie on the line
    for kind in ("head", "tail"):
        assert value(f, "front_fit_rms", kind, 0) < 0.1 * L_KM
    # the head's track starts at 9.5 km and lasts until the jam is gone
    row = f[("front_speed", "head", "0")]
    assert float(row["x0_km"]) == pytest.approx(9.5, abs=L_KM)
    assert float(row["t1_s"]) == pytest.approx(MEET_S, abs=60)
    assert value(f, "discharge", "head", 0) == pytest.approx(1800.0, rel=0.02)
    assert value(f, "discharge_median", "head") == pytest.approx(1800.0, rel=0.02)
    assert value(f, "jam_density", "cells") == pytest.approx(P, rel=1e-9)
    # the cell under the head at mid-life was in the jam from the start:
    # no flow before its breakdown, so no capacity and no drop
    assert value(f, "capacity", "head", 0) != value(f, "capacity", "head", 0)
    assert f[("capacity_drop_median", "head", "")]["value"] == ""
    # against V sigma = 2200 the drop exists: 1 - 1800/2200
    assert value(f, "capacity_drop_fd", "head") == pytest.approx(1 - 1800 / 2200, abs=0.01)


def test_arriving_jam_capacity_drop(tmp_path):
    f = facts_of(write_run(tmp_path / "r", arriving_jam))
    assert value(f, "front_speed_median", "head") == pytest.approx(-18.0, abs=0.5)
    assert value(f, "front_speed_median", "tail") == pytest.approx(C_TAIL, abs=0.5)
    # the highest 5-min mean: 83 steps (298.8 s) holding the whole pulse,
    # 2000 + (2150 - 2000) x (120 s / 3.6 s) / 83, not the pulse's 2150
    cap = 2000.0 + 150.0 * (120.0 / T_S) / round(300 / T_S)
    assert value(f, "capacity", "head", 0) == pytest.approx(cap, rel=1e-6)
    assert value(f, "discharge", "head", 0) == pytest.approx(1800.0, rel=0.02)
    assert value(f, "capacity_drop_median", "head") == pytest.approx(1 - 1800 / cap, abs=0.02)
    assert value(f, "capacity_drop_fd", "head") == pytest.approx(1 - 1800 / 2200, abs=0.02)
    # the capacity is read in the cell under the head half-way through its
    # track (the head is at 10 - 18 (t - 900 s)), before the tail reaches it
    head = f[("front_speed", "head", "0")]
    t_mid = (float(head["t0_s"]) + float(head["t1_s"])) / 2
    x = 10 - 18 * (t_mid - 900) / 3600
    cap = f[("capacity", "head", "0")]
    assert float(cap["x0_km"]) == pytest.approx(x, abs=1.5 * L_KM)
    assert float(cap["t1_s"]) == pytest.approx(900 + (10 - x) / -C_TAIL * 3600, abs=2 * 36)


def test_jam_train_period_and_swing(tmp_path):
    at = [1.05, 4.05, 7.05]
    f = facts_of(write_run(tmp_path / "r", jam_train), "--at-km", ",".join(map(str, at)))
    for j in range(len(at)):
        # the field repeats every 100 steps at a fixed cell: arrivals exactly 360 s apart
        assert value(f, "period_passage", "location", j) == pytest.approx(360.0, abs=0.1)
        # the periodogram's grid (16x zero padding): within 1 %
        assert value(f, "period_spectral", "location", j) == pytest.approx(360.0, rel=0.01)
        assert value(f, "passages", "location", j) in (9.0, 10.0, 11.0)
        assert value(f, "swing_density", "location", j) == pytest.approx(100.0, abs=1e-6)
        assert value(f, "swing_speed", "location", j) == pytest.approx(100.0, abs=1e-6)
    assert value(f, "period_passage_median", "location") == pytest.approx(360.0, abs=0.1)
    assert value(f, "front_speed_median", "head") == pytest.approx(-18.0, abs=0.5)
    assert value(f, "front_speed_median", "tail") == pytest.approx(-18.0, abs=0.5)
    assert value(f, "discharge_median", "head") == pytest.approx(1800.0, rel=0.02)
    assert value(f, "jam_density", "cells") == pytest.approx(P, rel=1e-9)


def test_jam_frac_moves_the_jam_threshold(tmp_path):
    """The shrinking jam's fronts holding 50 veh/km per lane instead of P:
    a queue, not a jam, under the default threshold 70; --jam-frac 0.2
    (22 + 0.2 x 96 = 41.2) finds both fronts."""
    def queue(t_s):
        b, v = shrinking_jam(t_s)
        return b, [50.0 if k == P else k for k in v]

    d = write_run(tmp_path / "r", queue)
    f = facts_of(d)
    assert f[("front_speed_median", "head", "")]["n"] == "0"
    g = facts_of(d, "--jam-frac", "0.2")
    assert value(g, "jam_threshold", "fd") == pytest.approx(41.2)
    assert value(g, "front_speed_median", "head") == pytest.approx(-18.0, abs=0.5)
    assert value(g, "front_speed_median", "tail") == pytest.approx(-5.0, abs=0.5)
    assert value(g, "jam_density", "cells") == pytest.approx(50.0)
    rc, _, err = run_facts(d, "--jam-frac", "1")
    refused(rc, err, "arguments: --jam-frac 1: must be in [0, 1)")


def test_discharge_only_where_the_cells_downstream_are_free(tmp_path):
    """Jams 0.5 km long with 0.4 km of discharge between them: the default
    window, 0.2-0.6 km downstream of a head, always reaches the next jam, so
    no discharge is measured; 0.1-0.3 km lies in the free gap: 1800."""
    def close_train(t_s):
        shift = 18 * t_s / 3600.0
        bounds, values = [0.0], []
        x = math.floor(shift / 0.9) * 0.9 - shift
        while x < 10:
            for a, c, k in ((x, x + 0.5, P), (x + 0.5, x + 0.9, K_D)):
                a, c = max(a, 0.0), min(c, 10.0)
                if c > a:
                    bounds.append(c)
                    values.append(k)
            x += 0.9
        return bounds, values

    d = write_run(tmp_path / "r", close_train)
    f = facts_of(d)
    assert value(f, "front_speed_median", "head") == pytest.approx(-18.0, abs=0.5)
    assert f[("discharge_median", "head", "")]["value"] == ""
    g = facts_of(d, "--discharge-km", "0.1,0.3")
    assert value(g, "discharge_median", "head") == pytest.approx(1800.0, rel=0.02)


def test_noisy_fronts_smoothed_as_on_sumo(tmp_path):
    """The shrinking jam with +-5 veh/km per lane of noise (seeded) on a
    SUMO plant's run: the default smoothing (0.3 km, 18 s) keeps both
    front speeds within 0.5 km/h."""
    rng = np.random.default_rng(34)
    noise = rng.normal(0.0, 5.0, size=(1000, 100))
    steps = iter(range(10 ** 6))

    def noisy(t_s):
        b, v = shrinking_jam(t_s)
        n = next(steps)
        # as a piece per cell: the cell means plus the noise
        means = cell_means(b, v, 100) + noise[n]
        return list(np.arange(101) * L_KM), list(np.maximum(means, 0.0))

    f = facts_of(write_run(tmp_path / "r", noisy, plant="sumo"), "--no-fcd")
    assert value(f, "smoothing", "km") == pytest.approx(0.3)
    assert value(f, "front_speed_median", "head") == pytest.approx(-18.0, abs=0.5)
    assert value(f, "front_speed_median", "tail") == pytest.approx(-5.0, abs=0.5)


# ---------------------------------------------------------------- stops

# speeds per step (km/h), each with its count of stops: below 10 after being
# above 30 (or from the first sample); a dip under 10 that never went
# above 30 in between is the same stop
STOPS = {
    0: ([60] * 20, 0),
    1: ([60] * 5 + [5] * 5 + [60] * 10, 1),
    2: ([60, 5, 25, 8, 25, 40, 0, 60] + [60] * 12, 2),
    3: ([5, 35, 9, 31, 2] + [50] * 15, 3),
    4: ([0] * 20, 1),
    5: ([60, 5, 25, 8, 25] + [60] * 15, 1),
}


def test_stop_counts_exact():
    cavs = {"t_s": [], "id": [], "v_kmh": []}
    for cav, (speeds, _) in STOPS.items():
        for n, v in enumerate(speeds):
            cavs["t_s"].append(n * T_S)
            cavs["id"].append(cav)
            cavs["v_kmh"].append(v)
    cavs = {k: np.array(v) for k, v in cavs.items()}
    order = np.argsort(-cavs["t_s"], kind="stable")  # rows in any order
    cavs = {k: v[order] for k, v in cavs.items()}
    assert wave_facts.cav_stops(cavs, 0.0) == [c for _, c in STOPS.values()]
    # from 3.6 s on, CAV 3 is first seen at 35 km/h: two stops
    assert wave_facts.cav_stops(cavs, T_S)[3] == 2


def test_cav_stops_counted_with_hysteresis(tmp_path):
    free = lambda t: ([0, 10], [10.0])  # noqa: E731
    f = facts_of(write_run(tmp_path / "r", free, steps=20,
                           cavs={k: s for k, (s, _) in STOPS.items()}))
    counts = [c for _, c in STOPS.values()]
    assert value(f, "stopped_once_share", "cavs") == pytest.approx(5 / 6)
    assert value(f, "stopped_twice_share", "cavs") == pytest.approx(2 / 6)
    assert [sum(c >= 1 for c in counts), sum(c >= 2 for c in counts)] == [5, 2]
    assert f[("stopped_once_share", "cavs", "")]["n"] == "6"
    # no jam: the front facts are there, empty
    assert f[("front_speed_median", "head", "")]["value"] == ""
    assert f[("front_speed_median", "head", "")]["n"] == "0"


def write_fcd(path, steps, offset_m=500.0):
    """SUMO's fcd.xml: steps[n] a list of (id, lane, pos_m, speed_ms); x is
    pos + offset (netconvert moves the origin), SUMO's time 0.6 s late."""
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, "w") as f:
        f.write('<?xml version="1.0" encoding="UTF-8"?>\n<fcd-export>\n')
        for n, vehicles in enumerate(steps):
            f.write(f'    <timestep time="{n * T_S + 0.6:.2f}">\n')
            for vid, lane, pos, v in vehicles:
                f.write(f'        <vehicle id="{vid}" x="{pos + offset_m:.2f}" y="-4.80" '
                        f'angle="90.00" type="t" speed="{v:.2f}" pos="{pos:.2f}" '
                        f'lane="{lane}" slope="0.00"/>\n')
            f.write("    </timestep>\n")
        f.write("</fcd-export>\n")


def fcd_steps():
    """Three vehicles on main (0, 2 and 1 stops), one on the on-ramp that
    stops 3 times and one on the exit that stops: only main's count."""
    seq = {"h0": [20] * 8, "h1": [20, 1, 1, 20, 2, 20, 20, 20], "c0": [20, 20, 0, 0, 20, 20, 20, 20],
           "r0": [0, 20, 0, 20, 0, 20, 20, 20], "x0": [0] * 8}
    lane = {"h0": "main_0", "h1": "main_1", "c0": "main_0", "r0": "on0_0", "x0": "exit_0"}
    return [[(vid, lane[vid], 1000.0 + 10 * n, s[n]) for vid, s in seq.items()]
            for n in range(8)]


def test_every_vehicle_stops_from_fcd(tmp_path):
    free = lambda t: ([0, 10], [10.0])  # noqa: E731
    d = write_run(tmp_path / "r", free, steps=8, plant="sumo", case="full",
                  cavs={0: [72] * 8})
    write_fcd(os.path.join(d, "sumo", "full", "fcd.xml"), fcd_steps())
    f = facts_of(d)
    assert value(f, "stopped_once_share", "vehicles") == pytest.approx(2 / 3)
    assert value(f, "stopped_twice_share", "vehicles") == pytest.approx(1 / 3)
    assert f[("stopped_once_share", "vehicles", "")]["n"] == "3"
    assert value(f, "stopped_once_share", "cavs") == 0.0
    # --no-fcd: CAVs only
    g = facts_of(d, "--no-fcd")
    assert ("stopped_once_share", "vehicles", "") not in g
    assert g[("discharge_median", "head", "")]["method"] == "fd"


def test_fcd_flow_and_speed_per_lane(tmp_path):
    """Two vehicles in one 0.1 km cell of two lanes at 10 and 20 m/s: Edie's
    flow (36 + 72 km/h) / (0.1 km x 2 lanes) = 540 veh/h per lane, mean
    speed 54 km/h; positions are x minus the origin learnt on main."""
    free = lambda t: ([0, 10], [10.0])  # noqa: E731
    d = write_run(tmp_path / "r", free, steps=2, plant="sumo")
    path = os.path.join(d, "fcd.xml")
    write_fcd(path, [[("a", "main_0", 4210.0, 10.0), ("b", "main_1", 4290.0, 20.0),
                      ("g", "gate_0", 20.0, 5.0)], []])
    road = wave_facts.Road(d)
    fcd = wave_facts.Fcd(path, road, 2)
    q, v = fcd.flow(), fcd.speed()
    assert q[0, 42] == pytest.approx(540.0)
    assert v[0, 42] == pytest.approx(54.0)
    assert q[0].sum() == pytest.approx(540.0) and q[1].sum() == 0.0
    assert np.isnan(v[1, 42])


# ---------------------------------------------------------------- a real run

def test_a_short_ctm_run_end_to_end(tmp_path):
    """On the CTM a wave's head moves at lambda_d = -V (1 - a) s / (P - (1 - a) s)
    and discharges at V rho_d, rho_d = (W/V)(P - (1 - a) s - a rho_c)
    (docs/MODEL.md section 2), with rho_c the wave's from waves.csv."""
    d = tmp_path / "r"
    subprocess.run([CAVSIM, "run", "scenarios/short.ini", "--case", "none", "--out", str(d)],
                   check=True, capture_output=True)
    rc, out, err = run_facts(d, "--out", tmp_path / "f.csv")
    assert rc == 0 and out == "", err
    assert "heads 1" in err  # the summary on stderr
    with open(tmp_path / "f.csv") as fh:
        rows = list(csv.DictReader(fh))
    f = {(r["fact"], r["item"], r["id"]): r for r in rows}
    road = wave_facts.Road(str(d))
    s, pj, a = road.sigma * road.lanes, road.p_jam * road.lanes, 0.25
    lam = -road.v * (1 - a) * s / (pj - (1 - a) * s)
    assert value(f, "front_speed_median", "head") == pytest.approx(lam, abs=0.5)
    with open(d / "waves.csv") as fh:
        rho_c = {float(r["rho_c"]) for r in csv.DictReader(fh) if r["source"] == "plant"}
    assert len(rho_c) == 1  # short.ini draws one wave
    rho_d = road.w / road.v * (pj - (1 - a) * s - a * rho_c.pop())
    assert value(f, "discharge", "head", 0) == pytest.approx(road.v * rho_d / road.lanes,
                                                              rel=0.02)
    assert f[("front_speed", "head", "0")]["plant"] == "ctm"


# ---------------------------------------------------------------- bad input

def refused(rc, err, *parts):
    assert rc == 2, err
    assert "Traceback" not in err
    assert len(err.strip().splitlines()) == 1, err
    for p in parts:
        assert p in err, err


@pytest.fixture
def good(tmp_path):
    free = lambda t: ([0, 10], [10.0])  # noqa: E731
    return write_run(tmp_path / "r", free, steps=20, cavs={0: [60] * 20})


def test_missing_file(good):
    os.remove(os.path.join(good, "density.csv"))
    rc, out, err = run_facts(good)
    refused(rc, err, "density.csv", "cannot read")
    assert out == ""


def test_not_a_number_names_file_line_and_column(good):
    p = os.path.join(good, "density.csv")
    lines = open(p).read().splitlines()
    lines[4] = "3.6,3,abc"
    open(p, "w").write("\n".join(lines) + "\n")
    rc, out, err = run_facts(good)
    refused(rc, err, "density.csv: line 5: column rho_veh_per_km: not a number: 'abc'")
    assert out == ""


def test_wrong_columns(good):
    p = os.path.join(good, "cavs.csv")
    open(p, "w").write("t_s,id,type,y_km,speed,u_kmh,sensing\n0,0,probe,1,60,100,1\n")
    rc, _, err = run_facts(good)
    refused(rc, err, "cavs.csv", "missing column 'v_kmh'")


def test_ragged_row(good):
    p = os.path.join(good, "density.csv")
    with open(p, "a") as f:
        f.write("72,0\n")
    rc, _, err = run_facts(good)
    refused(rc, err, "density.csv: line ", "expected 3 fields, got 2")


def test_params_without_the_fd(good):
    p = os.path.join(good, "params.ini")
    text = open(p).read().replace("sigma = 44", "")
    open(p, "w").write(text)
    rc, _, err = run_facts(good)
    refused(rc, err, "params.ini", "missing key 'sigma'")


def test_cells_against_params(good):
    p = os.path.join(good, "params.ini")
    text = open(p).read().replace("road_km = 10", "road_km = 5")
    open(p, "w").write(text)
    rc, _, err = run_facts(good)
    refused(rc, err, "density.csv", "column cell", "road_km / cell_km = 50")


def test_bad_fcd(tmp_path):
    free = lambda t: ([0, 10], [10.0])  # noqa: E731
    d = write_run(tmp_path / "r", free, steps=8, plant="sumo", case="full", cavs={0: [72] * 8})
    fcd = os.path.join(d, "sumo", "full", "fcd.xml")
    write_fcd(fcd, fcd_steps())
    text = open(fcd).read().splitlines()
    text[5] = text[5].replace('speed="', 'sped="')  # line 6: a vehicle without speed
    open(fcd, "w").write("\n".join(text) + "\n")
    rc, _, err = run_facts(d)
    refused(rc, err, "fcd.xml: line 6: attribute speed: missing")
    text[5] = text[5].replace('sped="', 'speed="')
    open(fcd, "w").write("\n".join(text[:9]) + "\n<vehicle")  # cut short
    rc, _, err = run_facts(d)
    refused(rc, err, "fcd.xml: line 10: not valid XML")
    text[5] = text[5].replace('pos="1000.00"', 'pos="fast"')
    open(fcd, "w").write("\n".join(text) + "\n")
    rc, _, err = run_facts(d)
    refused(rc, err, "fcd.xml: line 6: attribute pos: not a number: 'fast'")


def test_bad_arguments(good):
    rc, _, err = run_facts(good, "--at-km", "12")
    refused(rc, err, "--at-km 12: not on the road")
    rc, _, err = run_facts(good, "--discharge-km", "0.5")
    refused(rc, err, "arguments:", "--discharge-km")
    rc, _, err = run_facts(good, "--skip-s", "-1")
    refused(rc, err, "arguments:", "--skip-s")
    rc, _, err = run_facts(good, "--skip-s", "1000")
    refused(rc, err, "--skip-s 1000: the run ends at 68.4 s")
    rc, _, err = run_facts()
    refused(rc, err, "arguments:")


def test_incomplete_run(good):
    os.remove(os.path.join(good, "summary.csv"))
    rc, _, err = run_facts(good)
    refused(rc, err, "incomplete run: no summary.csv")


def test_unwritable_output(good, tmp_path):
    rc, _, err = run_facts(good, "--out", tmp_path / "no" / "such" / "f.csv")
    assert rc == 1 and "cannot write" in err and len(err.strip().splitlines()) == 1
