#!/usr/bin/python3
"""fig3_delay - the paper's Fig. 3: median delay ratio against p_p, one panel per G.

    fig3_delay.py SWEEP.csv OUT.png [--plant ctm|sumo] [--pa P_A]

One line per controlled case (predefined, adaptive, all, full) with markers; no
control is 1 by definition (dashed).  Medians are taken here over the sweep's runs
(NaN ignored).  On the G = 0.5 km panel the paper's headline values are drawn as
hollow markers labelled "paper": full ~0.20 and all ~0.28 (at every p_p: neither
depends on p_p), predefined ~0.40 and adaptive ~0.35 at the lowest p_p.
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

PAPER_G_KM = 0.5
PAPER_VALUES = {"full": 0.20, "all": 0.28, "predefined": 0.40, "adaptive": 0.35}
PAPER_LOWEST_PP_ONLY = ("predefined", "adaptive")


def main(argv):
    ap = cavcsv.Arguments(description=__doc__.split("\n")[0])
    cavcsv.sweep_arguments(ap)
    a = ap.parse_args(argv)

    t, plant, pa = cavcsv.read_sweep_selection(a)
    med = cavcsv.medians([t["G_km"], t["p_p"], t["case"]], t["delay_ratio"])
    runs = len(np.unique(t["run"]))
    gs = np.unique(t["G_km"])
    pps = np.unique(t["p_p"])

    plt = cavcsv.setup_matplotlib()
    fig, axes = plt.subplots(1, len(gs), figsize=(WIDTH_PX / DPI, HEIGHT_PX / DPI),
                             dpi=DPI, sharey=True, squeeze=False)
    axes = axes[0]
    ymax = 1.1
    for ax, g in zip(axes, gs):
        ax.axhline(1.0, color="gray", linestyle="--", linewidth=1.2, label="none (no control)")
        for case, (colour, marker) in cavcsv.CASE_STYLE.items():
            y = np.array([med.get((g, p, case), math.nan) for p in pps])
            if np.all(np.isnan(y)):
                continue
            ax.plot(pps, y, color=colour, marker=marker, linewidth=1.5, label=case)
            ymax = max(ymax, float(np.nanmax(y)) * 1.05)
        if math.isclose(g, PAPER_G_KM):
            for case, value in PAPER_VALUES.items():
                colour, marker = cavcsv.CASE_STYLE[case]
                xs = pps[:1] if case in PAPER_LOWEST_PP_ONLY else pps
                ax.plot(xs, [value] * len(xs), linestyle="none", marker=marker,
                        markersize=11, markerfacecolor="none", markeredgecolor=colour,
                        markeredgewidth=1.6)
                ax.annotate(f"paper {case} {value:.2f}", (xs[0], value), xytext=(8, -3),
                            textcoords="offset points", fontsize=7, color=colour)
        ax.set_title(f"G = {g:g} km")
        ax.set_xlabel("$p_p$")
        ax.set_xticks(pps)
        ax.grid(True, alpha=0.3)
    axes[0].set_ylabel("median delay ratio")
    axes[0].set_ylim(0.0, ymax)
    handles, labels = [], []
    for ax in axes:
        for h, lab in zip(*ax.get_legend_handles_labels()):
            if lab not in labels:
                handles.append(h)
                labels.append(lab)
    if any(math.isclose(g, PAPER_G_KM) for g in gs):
        from matplotlib.lines import Line2D
        handles.append(Line2D([], [], linestyle="none", marker="o", markersize=10,
                              markerfacecolor="none", markeredgecolor="black"))
        labels.append(f"paper (G = {PAPER_G_KM:g} km)")
    fig.legend(handles, labels, loc="upper right", fontsize=8, ncol=len(labels))
    fig.suptitle(f"Median delay ratio ({plant}, $p_a$ = {pa:g}, {runs} runs per point)",
                 x=0.01, ha="left", fontsize=11)
    fig.tight_layout(rect=(0, 0, 1, 0.95))
    cavcsv.save(fig, a.out, DPI)
    return 0


if __name__ == "__main__":
    cavcsv.run_main(main)
