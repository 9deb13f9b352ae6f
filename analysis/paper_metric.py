#!/usr/bin/python3
"""paper_metric - the paper's metric: the median delay ratio over every draw.

    paper_metric.py SWEEP [--csv]

The paper (Sec. V) reports per (G, p_p, case) "the median of the delay
ratio" (TTS - TTS_min)/(TTS_unc - TTS_min) over its 100 runs, and leaves no
run out.  A sweep file leaves the ratio empty where case none's delay
TTS_unc - TTS_min is under 1 veh h (docs/OUTPUTS.md), and `cavsim
summarize` takes its median over the rows that have one (delay_runs).  Here
each empty ratio is computed from the row's TTS and TTS_min and the TTS of
case none's row of the same draw (same plant, G, p_p, p_a, channel point,
controller and run), as the paper would have: near-zero or negative
denominators included (a zero one gives +-inf, or NaN for 0/0, left out and
counted).  Case none is 1 by definition.  A row whose draw has no none row
is left out and counted.

One line per group (plant, G, p_p, p_a, channel point, controller, case):
runs, the median over every draw and its reduction 100 (1 - median) %, the
median over the defined ratios (summarize's) and its reduction, their
counts, and the paper's headline reduction where it gives one (G = 0.5 km,
p_a = 0.3: full 80 %, all 72 %, and at p_p = 0.1 adaptive 65 %, predefined
60 %).  --csv: the same as CSV, columns
    plant,G_km,p_p,p_a,case,runs,median_delay_ratio_every,reduction_every_pct,
    every_runs,median_delay_ratio_defined,reduction_defined_pct,delay_runs,
    paper_reduction_pct,unpaired_runs
then the channel's noise,p_loss,latency_steps,observer and controller when
the sweep has them.  Exit 2 with one line on bad input.
"""

import math
import os
import sys

sys.dont_write_bytecode = True  # keep analysis/ free of __pycache__
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import cavcsv  # noqa: E402

import numpy as np  # noqa: E402

EXTRA = ("noise", "p_loss", "latency_steps", "observer", "controller")  # grouping columns
PAPER = {"full": 80.0, "all": 72.0, "adaptive": 65.0, "predefined": 60.0}
COLUMNS = ("plant,G_km,p_p,p_a,case,runs,median_delay_ratio_every,reduction_every_pct,"
           "every_runs,median_delay_ratio_defined,reduction_defined_pct,delay_runs,"
           "paper_reduction_pct,unpaired_runs")


def paper_reduction(g, pp, pa, case):
    """The paper's headline reduction, %, or NaN (summarize_paper_reduction)."""
    if not (abs(g - 0.5) < 1e-9 and abs(pa - 0.3) < 1e-9) or case not in PAPER:
        return math.nan
    if case in ("adaptive", "predefined") and abs(pp - 0.1) >= 1e-9:
        return math.nan
    return PAPER[case]


def read(path):
    """The sweep's rows, with the grouping columns it has (as text)."""
    t = cavcsv.read_sweep(path)
    header = [h.strip() for h in cavcsv.read_text(path).splitlines()[0].split(",")]
    extra = [c for c in EXTRA if c in header]
    if extra:
        t.update(cavcsv.read_table(path, {c: "s" for c in extra}, allow_partial_tail=True))
        n = len(t["case"])
        for c in extra:
            t[c] = t[c][:n]
    return t, extra


def every_draw_ratios(t, extra):
    """Each row's delay ratio, its own where the file has one, else from
    the TTS of its draw's none row; and whether its draw had a none row."""
    n = len(t["case"])
    point = lambda i: (t["plant"][i], t["G_km"][i], t["p_p"][i], t["p_a"][i],  # noqa: E731
                       *(t[c][i] for c in extra), t["run"][i])
    none = {point(i): t["tts_veh_h"][i] for i in range(n) if t["case"][i] == "none"}
    ratio = np.full(n, math.nan)
    paired = np.zeros(n, dtype=bool)
    for i in range(n):
        if t["case"][i] == "none":
            ratio[i], paired[i] = 1.0, True
            continue
        unc = none.get(point(i))
        if unc is None:
            continue
        paired[i] = True
        if math.isfinite(t["delay_ratio"][i]):
            ratio[i] = t["delay_ratio"][i]
            continue
        num, den = t["tts_veh_h"][i] - t["tts_min_veh_h"][i], unc - t["tts_min_veh_h"][i]
        ratio[i] = num / den if den != 0 else (math.copysign(math.inf, num) if num else math.nan)
    return ratio, paired


def groups(t, extra):
    """[(key, rows)] sorted by plant, p_a, channel point and controller, G,
    p_p, then the cases in cavcsv.CASES order."""
    order = {}
    for i in range(len(t["case"])):
        k = (t["plant"][i], t["p_a"][i], *(t[c][i] for c in extra), t["G_km"][i],
             t["p_p"][i], cavcsv.CASES.index(t["case"][i]))
        order.setdefault(k, []).append(i)
    return [(k, order[k]) for k in sorted(order)]


def med(v):
    v = v[~np.isnan(v)]
    return (float(np.median(v)) if len(v) else math.nan), len(v)


def fmt(v, places=4):
    return "" if not math.isfinite(v) else f"{v:.{places}f}"


def main(argv):
    ap = cavcsv.Arguments(description=__doc__.split("\n")[0])
    ap.add_argument("sweep")
    ap.add_argument("--csv", action="store_true")
    a = ap.parse_args(argv)
    t, extra = read(a.sweep)
    ratio, paired = every_draw_ratios(t, extra)
    lines = []
    for k, rows in groups(t, extra):
        i = rows[0]
        plant, pa, g, pp, case = t["plant"][i], t["p_a"][i], t["G_km"][i], t["p_p"][i], \
            cavcsv.CASES[k[-1]]
        rows = np.array(rows)
        every, n_every = med(ratio[rows[paired[rows]]])
        own = t["delay_ratio"][rows]
        if case == "none":
            own = np.ones(len(rows))  # summarize's none: 1 by definition
        defined, n_def = med(own)
        cells = [plant, f"{g:g}", f"{pp:g}", f"{pa:g}", case, str(len(rows)), fmt(every),
                 fmt(100 * (1 - every), 1), str(n_every), fmt(defined),
                 fmt(100 * (1 - defined), 1), str(n_def),
                 fmt(paper_reduction(g, pp, pa, case), 0),
                 str(int(len(rows) - paired[rows].sum()))]
        cells += [t[c][i] for c in extra]
        lines.append(cells)
    if a.csv:
        print(",".join([COLUMNS, *extra]))
        for c in lines:
            print(",".join(c))
        return 0
    head = ["plant", "G_km", "p_p", "p_a", "case", "runs", "every draw", "removed",
            "draws", "defined", "removed", "draws", "paper", "unpaired", *extra]
    table = [head] + [c[:6] + [c[6], c[7] + " %" if c[7] else "", c[8], c[9],
                               c[10] + " %" if c[10] else "", c[11],
                               c[12] + " %" if c[12] else "", c[13]] + c[14:] for c in lines]
    width = [max(len(r[j]) for r in table) for j in range(len(head))]
    print("median delay ratio over every draw (the paper's metric) and over the draws "
          "with a defined ratio (summarize's)")
    for r in table:
        print("  ".join(x.rjust(w) for x, w in zip(r, width)).rstrip())
    return 0


if __name__ == "__main__":
    cavcsv.run_main(main)
