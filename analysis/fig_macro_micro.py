#!/usr/bin/python3
"""fig_macro_micro - one random draw under the CTM plant and under SUMO.

    fig_macro_micro.py COMPAREDIR OUT.png [--case CASE]

COMPAREDIR is what `cavsim compare SCENARIO --seed N --out COMPAREDIR` writes:
compare.csv and run directories ctm/<case>/ and sumo/<case>/.  Left: the true
density, CTM beside SUMO, for no control (top) and one controlled case (bottom:
--case, default full, else the first controlled case both plants ran), with CAV
trajectories.  Right: the delay ratio of every case under each plant, from
compare.csv (none is 1 by definition where its ratio is empty).  Exit 2 with one
line on stderr on bad input.
"""

import math
import os
import sys

import numpy as np

sys.dont_write_bytecode = True  # keep analysis/ free of __pycache__
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import cavcsv  # noqa: E402

WIDTH_PX, HEIGHT_PX, DPI = 1600, 700, 100
PLANT_COLOUR = {"ctm": "tab:blue", "sumo": "tab:orange"}


def pick_case(compdir, wanted):
    both = [c for c in cavcsv.CONTROLLED
            if all(os.path.isdir(os.path.join(compdir, p, c)) for p in cavcsv.PLANTS)]
    if wanted is not None:
        if wanted not in both:
            cavcsv.fail(os.path.join(compdir, "{ctm,sumo}", wanted), "no such run directories")
        return wanted
    if "full" in both:
        return "full"
    if not both:
        cavcsv.fail(compdir, "no controlled case with both ctm/<case> and sumo/<case>")
    return both[0]


def main(argv):
    ap = cavcsv.Arguments(description=__doc__.split("\n")[0])
    ap.add_argument("compare_dir")
    ap.add_argument("out")
    ap.add_argument("--case", choices=cavcsv.CONTROLLED)
    a = ap.parse_args(argv)

    d = a.compare_dir
    if not os.path.isdir(d):
        cavcsv.fail(d, "no such directory")
    table_path = os.path.join(d, "compare.csv")
    table = cavcsv.read_compare(table_path)
    case = pick_case(d, a.case)
    rows = ("none", case)
    runs = {(p, c): cavcsv.RunDir(os.path.join(d, p, c), need_cavs=False)
            for c in rows for p in cavcsv.PLANTS}
    seed = int(table["seed"][0])

    plt = cavcsv.setup_matplotlib()
    fig = plt.figure(figsize=(WIDTH_PX / DPI, HEIGHT_PX / DPI), dpi=DPI)
    gs = fig.add_gridspec(2, 5, width_ratios=(1, 1, 0.04, 0.14, 0.9), wspace=0.25, hspace=0.3,
                          left=0.05, right=0.98, top=0.9, bottom=0.09)
    vmax = max(r.p_jam for r in runs.values())
    im = None
    t_max = max(r.times_s.max() for r in runs.values()) / 3600
    for i, c in enumerate(rows):
        for j, p in enumerate(cavcsv.PLANTS):
            ax = fig.add_subplot(gs[i, j])
            r = runs[(p, c)]
            im = cavcsv.density_image(ax, r.times_s, r.rho, r.cell_km, vmax, cmap="inferno")
            ax.set_xlim(0.0, t_max)
            ax.set_title(f"{p.upper()}: {c}, true density", fontsize=10)
            if i == 1:
                ax.set_xlabel("time (h)")
            if j == 0:
                ax.set_ylabel("position (km)")
    fig.colorbar(im, cax=fig.add_subplot(gs[:, 2]), label="density (veh/km)")

    ax = fig.add_subplot(gs[:, 4])
    present = [c for c in cavcsv.CASES if np.any(table["case"] == c)]
    width = 0.38
    for k, p in enumerate(cavcsv.PLANTS):
        ys = []
        for c in present:
            m = (table["plant"] == p) & (table["case"] == c)
            v = float(table["delay_ratio"][m][0]) if np.any(m) else math.nan
            if c == "none" and math.isnan(v) and np.any(m):
                v = 1.0  # by definition
            ys.append(v)
        x = np.arange(len(present)) + (k - 0.5) * width
        bars = ax.bar(x, np.nan_to_num(ys), width, color=PLANT_COLOUR[p], label=p.upper())
        for b, v in zip(bars, ys):
            ax.annotate("n/a" if math.isnan(v) else f"{v:.2f}",
                        (b.get_x() + b.get_width() / 2, 0 if math.isnan(v) else v),
                        xytext=(0, 2), textcoords="offset points", ha="center", fontsize=7)
    ax.set_xticks(np.arange(len(present)))
    ax.set_xticklabels(present, rotation=20)
    ax.set_ylabel("delay ratio")
    ax.axhline(1.0, color="gray", linestyle="--", linewidth=1)
    ax.set_ylim(0, max(1.15, float(np.nanmax(np.append(table["delay_ratio"], 1.0))) * 1.1))
    ax.legend(fontsize=8)
    ax.set_title("delay ratio per case", fontsize=10)
    fig.suptitle(f"Macroscopic (CTM) against microscopic (SUMO) plant, seed {seed}",
                 x=0.01, ha="left", fontsize=11)
    cavcsv.save(fig, a.out, DPI)
    return 0


if __name__ == "__main__":
    cavcsv.run_main(main)
