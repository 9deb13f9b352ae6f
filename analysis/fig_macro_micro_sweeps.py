#!/usr/bin/python3
"""fig_macro_micro_sweeps - the CTM against SUMO over many draws, per case.

    fig_macro_micro_sweeps.py CTM_SWEEP.csv OUT.png --sumo SUMO_SWEEP.csv

Both files are `cavsim sweep` outputs of the same scenario and draws, one with
--plant ctm, one with --plant sumo.  One panel per G (the first p_p and p_a of
the files): for every controlled case, the median removable ratio of each
plant as a bar, with the 25-75 % range of the draws as a line, and the median
delay ratio as a marker.  Removable ratio = (TTS - TTS_free)/(TTS_unc -
TTS_free); rows whose waves cost nothing (empty ratio) are left out.
Exit 2 with one line on stderr on bad input.
"""

import math
import os
import sys

import numpy as np

sys.dont_write_bytecode = True  # keep analysis/ free of __pycache__
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import cavcsv  # noqa: E402

WIDTH_PX, HEIGHT_PX, DPI = 1600, 600, 100
PLANT_COLOUR = {"ctm": "tab:blue", "sumo": "tab:orange"}


def read_plant(path, plant):
    t = cavcsv.read_sweep(path)
    if not np.any(t["plant"] == plant):
        cavcsv.fail(path, f"no rows of plant {plant}")
    if np.all(np.isnan(t["removable_ratio"])):
        cavcsv.fail(path, "no removable_ratio values (a sweep of an older cavsim?)")
    return t


def quantiles(values):
    v = values[~np.isnan(values)]
    if v.size == 0:
        return math.nan, math.nan, math.nan
    return tuple(float(x) for x in np.percentile(v, [25, 50, 75]))


def main(argv):
    ap = cavcsv.Arguments(description=__doc__.split("\n")[0])
    ap.add_argument("ctm_sweep")
    ap.add_argument("out")
    ap.add_argument("--sumo", dest="sumo_sweep", required=True)
    a = ap.parse_args(argv)
    tables = {"ctm": read_plant(a.ctm_sweep, "ctm"), "sumo": read_plant(a.sumo_sweep, "sumo")}
    pp = float(np.min(tables["sumo"]["p_p"]))
    pa = float(np.min(tables["sumo"]["p_a"]))
    gs = np.unique(tables["sumo"]["G_km"])

    plt = cavcsv.setup_matplotlib()
    fig, axes = plt.subplots(1, len(gs), figsize=(WIDTH_PX / DPI, HEIGHT_PX / DPI), dpi=DPI,
                             sharey=True, squeeze=False)
    width = 0.38
    cases = cavcsv.CONTROLLED
    for ax, g in zip(axes[0], gs):
        for k, plant in enumerate(cavcsv.PLANTS):
            t = tables[plant]
            base = (t["plant"] == plant) & np.isclose(t["G_km"], g) & np.isclose(t["p_p"], pp) \
                & np.isclose(t["p_a"], pa)
            x = np.arange(len(cases)) + (k - 0.5) * width
            runs = 0
            for i, c in enumerate(cases):
                m = base & (t["case"] == c)
                runs = max(runs, int(np.sum(m)))
                lo, med, hi = quantiles(t["removable_ratio"][m])
                dr = quantiles(t["delay_ratio"][m])[1]
                ax.bar(x[i], 0 if math.isnan(med) else med, width, color=PLANT_COLOUR[plant],
                       label=f"{plant.upper()} removable ratio ({runs} draws)" if i == 0 else None)
                ax.plot([x[i], x[i]], [lo, hi], color="black", linewidth=1)
                ax.plot(x[i], dr, marker="D", color="black", markersize=4, linestyle="none",
                        label="median delay ratio" if (i == 0 and k == 0) else None)
                ax.annotate("n/a" if math.isnan(med) else f"{med:.2f}", (x[i], 0),
                            xytext=(0, 2), textcoords="offset points", ha="center", fontsize=7,
                            color="white")
        ax.set_xticks(np.arange(len(cases)))
        ax.set_xticklabels(cases)
        ax.axhline(1.0, color="gray", linestyle="--", linewidth=1)
        ax.set_title(f"G = {g:g} km, p_p = {pp:g}, p_a = {pa:g}", fontsize=10)
        ax.set_ylim(0, 1.2)
        ax.legend(fontsize=8, loc="upper right")
    axes[0][0].set_ylabel("median over draws (bar: removable ratio, 25-75 %)")
    fig.suptitle("Macroscopic (CTM) against microscopic (SUMO) plant: what control removes",
                 x=0.01, ha="left", fontsize=11)
    cavcsv.save(fig, a.out, DPI)
    return 0


if __name__ == "__main__":
    cavcsv.run_main(main)
