#!/usr/bin/python3
"""pair_rows - two selections of sweep rows compared draw by draw.

    pair_rows.py A.csv SEL_A B.csv SEL_B [--column C] [--resamples N] [--seed S]

`cavsim summarize --against` pairs rows within one sweep file, a case with a
case of the same controller or a controller with another in the same case.
This pairs any two selections, from the same file or from two sweeps run
with the same base seed (so with the same draws): vsl with its detectors
against the paper's law with its CAVs, say.  SEL is CASE, or
CONTROLLER/CASE for a file with the controller column.  Rows pair on
(plant, G_km, p_p, p_a, run, seed); for each grid point (G_km, p_p, p_a)
one CSV line on stdout:

  G_km,p_p,p_a,pairs,median_diff,median_diff_lo,median_diff_hi,beaten_share,sign_test_p

with the differences A - B of column C (default tts_veh_h): their median and
its 95 % bootstrap percentile interval (N resamples of the pairs, default
2000, at most 10^6; numpy's default generator seeded with S >= 0, default
1), the share of draws where A is below B by more than 0.01 (A beats B, as
summarize counts it), and the exact two-sided sign test of the non-zero differences
(binomial with p = 1/2).  Rows of one selection without a partner are left
out (pairs counts the rest).  Exit 2 with one line on bad input.
"""

import math
import os
import sys

sys.dont_write_bytecode = True  # keep analysis/ free of __pycache__
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import cavcsv  # noqa: E402

import numpy as np  # noqa: E402

KEY = ("plant", "G_km", "p_p", "p_a", "run", "seed")
BEATEN_BY = 0.01  # veh h, as summarize's beaten share
TEXT_COLUMNS = ("plant", "case", "controller", "observer")
# At most this many resamples: the interval's ends move by less than 0.1 % of
# its width past 10^5; more only costs memory (8 bytes each) and time.
MAX_RESAMPLES = 1000000
CHUNK = 1 << 22  # resampled values drawn at a time: 32 MB of indices


def select(path, sel, column):
    """{key: value} of the rows of path that sel picks."""
    cols = dict(cavcsv.SWEEP_COLS)
    controller, _, case = sel.rpartition("/")
    header = [h.strip() for h in cavcsv.read_text(path).partition("\n")[0].split(",")]
    if controller:
        if "controller" not in header:
            cavcsv.fail(path, f"no controller column, so select a case only, not '{sel}'")
        cols["controller"] = "s"
    if column not in header:
        cavcsv.fail(path, f"no column {column}")
    if column in TEXT_COLUMNS or column in KEY:
        raise cavcsv.InputError(f"arguments: --column {column}: not a measured value "
                                "(a number such as tts_veh_h, messages, fuel_kg)")
    cols.setdefault(column, "fn")
    t = cavcsv.read_table(path, cols)
    pick = t["case"] == case
    if controller:
        pick &= t["controller"] == controller
    if not pick.any():
        cavcsv.fail(path, f"no row of {sel}")
    out = {}
    for i in np.flatnonzero(pick):
        key = tuple(t[k][i].item() if hasattr(t[k][i], "item") else t[k][i] for k in KEY)
        if key in out:
            cavcsv.fail(path, f"{sel}: two rows of draw run={key[4]} at G_km={key[1]}")
        out[key] = float(t[column][i])
    return out


def sign_test_p(d):
    """Exact two-sided sign test of the non-zero differences d."""
    pos, neg = int((d > 0).sum()), int((d < 0).sum())
    n = pos + neg
    if n == 0:
        return 1.0
    k = min(pos, neg)
    tail = sum(math.comb(n, i) for i in range(k + 1)) / 2.0**n
    return min(1.0, 2.0 * tail)


def compare(d, resamples, seed):
    """median, lo, hi, beaten share, sign-test p of the differences d."""
    rng = np.random.default_rng(seed)
    rows = max(1, CHUNK // d.size)  # one draw as before up to CHUNK values, then in chunks
    boot = np.concatenate([
        np.median(d[rng.integers(0, d.size, size=(min(rows, resamples - k), d.size))], axis=1)
        for k in range(0, resamples, rows)])
    lo, hi = np.percentile(boot, [2.5, 97.5])
    return np.median(d), lo, hi, float((d < -BEATEN_BY).mean()), sign_test_p(d)


def main(argv):
    ap = cavcsv.Arguments(prog="pair_rows.py", description=__doc__.split("\n")[1])
    ap.add_argument("a")
    ap.add_argument("sel_a")
    ap.add_argument("b")
    ap.add_argument("sel_b")
    ap.add_argument("--column", default="tts_veh_h")
    ap.add_argument("--resamples", type=int, default=2000)
    ap.add_argument("--seed", type=int, default=1)
    a = ap.parse_args(argv)
    if a.resamples < 1:
        raise cavcsv.InputError("arguments: --resamples must be at least 1")
    if a.resamples > MAX_RESAMPLES:
        raise cavcsv.InputError(f"arguments: --resamples {a.resamples}: at most {MAX_RESAMPLES} "
                                "(the interval no longer moves; each costs 8 bytes)")
    if a.seed < 0:
        raise cavcsv.InputError(f"arguments: --seed {a.seed}: must be 0 or more")
    va = select(a.a, a.sel_a, a.column)
    vb = select(a.b, a.sel_b, a.column)
    points = {}
    for key, x in va.items():
        if key in vb and not (math.isnan(x) or math.isnan(vb[key])):
            points.setdefault(key[1:4], []).append(x - vb[key])
    if not points:
        cavcsv.fail(a.b, f"no draw of {a.sel_a} in {a.a} is also a draw of {a.sel_b}")
    print("G_km,p_p,p_a,pairs,median_diff,median_diff_lo,median_diff_hi,beaten_share,"
          "sign_test_p")
    for (g, pp, pa), diffs in sorted(points.items()):
        med, lo, hi, beaten, p = compare(np.array(diffs), a.resamples, a.seed)
        print(f"{g:g},{pp:g},{pa:g},{len(diffs)},{med:.6g},{lo:.6g},{hi:.6g},{beaten:.4g},{p:.4g}")


if __name__ == "__main__":
    cavcsv.run_main(main)
