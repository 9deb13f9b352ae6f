#!/usr/bin/python3
"""fig_controllers - controllers side by side: median removable ratio with its interval.

    fig_controllers.py OUT.png SUMMARY.csv [SUMMARY.csv ...] [--pp P]

Each SUMMARY is a `cavsim summarize --csv` of a sweep over controllers (the
controller column); together they may hold several plants and grid points.
One panel per (plant, G) at p_p = P (default 0.1): for every case but none,
one marker per controller at its median removable ratio (0: all the
removable delay removed, 1: none, above 1: worse than no control) with the
95 % bootstrap interval as a bar, and above it the share of draws worse
than no control; the scale stops at 2 (twice no control's removable
delay): a median beyond it is a triangle at the top with its value.  Exit 2 with one line on bad input (a summary without the
controller column, no rows at p_p = P).
"""

import csv
import os
import sys

sys.dont_write_bytecode = True  # keep analysis/ free of __pycache__
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import cavcsv  # noqa: E402

DPI = 100
PANEL_W_PX, PANEL_H_PX, MAX_COLS = 560, 420, 3
Y_TOP = 2.0
COLS = {"plant": "s", "G_km": "f", "p_p": "f", "case": "s", "controller": "s",
        "median_removable_ratio": "f", "median_removable_ratio_lo": "f",
        "median_removable_ratio_hi": "f", "worse_share": "f"}
CASE_ORDER = ("predefined", "adaptive", "all", "full", "detectors")


def read_points(paths, pp):
    """{(plant, G): {(case, controller): (median, lo, hi, worse)}} at p_p = pp."""
    panels = {}
    for path in paths:
        with open(path, newline="") as f:
            if "controller" not in next(csv.reader(f), []):
                cavcsv.fail(path, "no controller column (summarize a sweep over sweep.controller)")
        t = cavcsv.read_table(path, COLS)
        for i in range(len(t["case"])):
            if t["case"][i] == "none" or abs(t["p_p"][i] - pp) > 1e-9:
                continue
            key = (t["plant"][i], float(t["G_km"][i]))
            panels.setdefault(key, {})[(t["case"][i], t["controller"][i])] = (
                t["median_removable_ratio"][i], t["median_removable_ratio_lo"][i],
                t["median_removable_ratio_hi"][i], t["worse_share"][i])
    if not panels:
        cavcsv.fail(paths[0], f"no rows other than case none at p_p = {pp:g}")
    return panels


def draw_panel(ax, points, colours):
    cases = [c for c in CASE_ORDER if any(k[0] == c for k in points)]
    controllers = sorted({k[1] for k in points})
    width = 0.8 / max(1, len(controllers))
    seen = set()
    for j, ctl in enumerate(controllers):
        for x, case in enumerate(cases):
            if (case, ctl) not in points:
                continue
            med, lo, hi, worse = points[(case, ctl)]
            xj = x - 0.4 + width * (j + 0.5)
            label = ctl if ctl not in seen else None
            seen.add(ctl)
            if med > Y_TOP:  # off the scale: its value at the top
                ax.plot([xj], [Y_TOP * 0.97], "^", color=colours[ctl], label=label)
                ax.annotate(f"{med:.1f}, {100 * worse:.0f}%", (xj, Y_TOP * 0.97), fontsize=6,
                            ha="center", xytext=(0, -10), textcoords="offset points")
                continue
            ax.errorbar([xj], [med], yerr=[[med - lo], [min(hi, Y_TOP) - med]], fmt="o", ms=5,
                        color=colours[ctl], capsize=3, label=label)
            ax.annotate(f"{100 * worse:.0f}%", (xj, min(hi, Y_TOP)), fontsize=6, ha="center",
                        xytext=(0, 3), textcoords="offset points")
    ax.axhline(1.0, color="grey", lw=0.8, ls="--")
    ax.set_ylim(0.0, min(Y_TOP, max(1.1, ax.get_ylim()[1])))
    ax.set_xticks(range(len(cases)))
    ax.set_xticklabels(cases, fontsize=8)
    ax.grid(alpha=0.3, axis="y")


def main(argv):
    ap = cavcsv.Arguments(description=__doc__.split("\n")[0])
    ap.add_argument("out")
    ap.add_argument("summaries", nargs="+")
    ap.add_argument("--pp", type=float, default=0.1)
    a = ap.parse_args(argv)
    panels = read_points(a.summaries, a.pp)
    plt = cavcsv.setup_matplotlib()
    names = sorted({k[1] for pts in panels.values() for k in pts})
    cmap = plt.get_cmap("tab10")
    colours = {n: cmap(i % 10) for i, n in enumerate(names)}
    keys = sorted(panels)
    n_cols = min(MAX_COLS, len(keys))
    n_rows = (len(keys) + n_cols - 1) // n_cols
    fig, axes = plt.subplots(n_rows, n_cols, dpi=DPI, squeeze=False,
                             figsize=(PANEL_W_PX * n_cols / DPI, PANEL_H_PX * n_rows / DPI))
    for k, ax in enumerate(axes.flat):
        if k >= len(keys):
            ax.set_visible(False)
            continue
        draw_panel(ax, panels[keys[k]], colours)
        ax.set_title(f"{keys[k][0]}, G = {keys[k][1]:g} km, p_p = {a.pp:g}", fontsize=10)
        ax.legend(fontsize=7, loc="best")
    for row in axes:
        row[0].set_ylabel("median removable ratio (95 % interval)")
    fig.suptitle("Controllers on the same draws (labels: draws worse than no control; "
                 "dashed: no control)", x=0.01, ha="left", fontsize=10)
    fig.tight_layout(rect=(0, 0, 1, 0.94))
    cavcsv.save(fig, a.out, DPI)
    return 0


if __name__ == "__main__":
    cavcsv.run_main(main)
