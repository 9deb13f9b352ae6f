#!/usr/bin/python3
"""fig_messages - messages against delay: what the trigger saves.

    fig_messages.py SWEEP.csv OUT.png [--pp P_P] [--all-pp] [--plant ctm|sumo] [--pa P_A]

One point per (controlled case, G): median messages per run (y, log scale) against
the median delay ratio (x), at one p_p (--pp, default the lowest in the file);
colour = case, marker = G, points of one case joined in order of G.  --all-pp adds
the other p_p values as small faded markers.  No control (ratio 1, no messages)
is the dashed line.  The adaptive trigger should sit well below "all" at a similar
delay ratio.  Exit 2 with one line on stderr on bad input.
"""

import math
import os
import sys

import numpy as np

sys.dont_write_bytecode = True  # keep analysis/ free of __pycache__
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import cavcsv  # noqa: E402

WIDTH_PX, HEIGHT_PX, DPI = 1200, 700, 100
G_MARKERS = ("o", "s", "^", "D", "v", "P", "X", "*")


def main(argv):
    ap = cavcsv.Arguments(description=__doc__.split("\n")[0])
    cavcsv.sweep_arguments(ap)
    ap.add_argument("--pp", type=float, help="p_p to show (default the lowest)")
    ap.add_argument("--all-pp", action="store_true", help="also the other p_p, smaller")
    a = ap.parse_args(argv)

    t, plant, pa = cavcsv.read_sweep_selection(a)
    pps = np.unique(t["p_p"])
    pp = float(pps[0]) if a.pp is None else a.pp
    if not np.any(np.isclose(pps, pp)):
        cavcsv.fail(a.sweep, f"no rows for p_p = {pp:g} (has {', '.join(f'{p:g}' for p in pps)})")
    pp = float(pps[np.isclose(pps, pp)][0])
    keys = [t["G_km"], t["p_p"], t["case"]]
    delay = cavcsv.medians(keys, t["delay_ratio"])
    msgs = cavcsv.medians(keys, t["messages"])
    gs = np.unique(t["G_km"])
    marker_of = {g: G_MARKERS[i % len(G_MARKERS)] for i, g in enumerate(gs)}

    plt = cavcsv.setup_matplotlib()
    fig, ax = plt.subplots(figsize=(WIDTH_PX / DPI, HEIGHT_PX / DPI), dpi=DPI)
    ax.axvline(1.0, color="gray", linestyle="--", linewidth=1.2)
    ax.text(1.0, 0.02, "no control ", ha="right", color="gray", transform=ax.get_xaxis_transform(),
            fontsize=8)
    all_y = []
    for case, (colour, _) in cavcsv.CASE_STYLE.items():
        if a.all_pp:
            for p in pps:
                if math.isclose(p, pp):
                    continue
                for g in gs:
                    x, y = delay.get((g, p, case)), msgs.get((g, p, case))
                    if x is not None and y is not None and y > 0:
                        ax.plot(x, y, marker=marker_of[g], color=colour, alpha=0.35,
                                markersize=4, linestyle="none")
        xs, ys = [], []
        for g in gs:
            x, y = delay.get((g, pp, case)), msgs.get((g, pp, case))
            if x is None or y is None or not math.isfinite(x) or not y > 0:
                continue
            xs.append(x)
            ys.append(y)
            ax.plot(x, y, marker=marker_of[g], color=colour, markersize=9, linestyle="none")
            ax.annotate(f"{g:g}", (x, y), xytext=(6, 4), textcoords="offset points",
                        fontsize=7, color=colour)
        if xs:
            ax.plot(xs, ys, color=colour, linewidth=1.0, alpha=0.6, label=case)
            all_y += ys
    if not all_y:
        cavcsv.fail(a.sweep, f"no controlled case with messages > 0 at p_p = {pp:g}")
    ax.set_yscale("log")
    ax.set_xlim(0.0, max(1.15, max(v for v in delay.values() if math.isfinite(v)) * 1.05))
    ax.set_xlabel("median delay ratio")
    ax.set_ylabel("median messages per run")
    ax.grid(True, which="both", alpha=0.3)
    from matplotlib.lines import Line2D
    g_handles = [Line2D([], [], color="black", marker=marker_of[g], linestyle="none",
                        label=f"G = {g:g} km") for g in gs]
    leg = ax.legend(loc="upper right", fontsize=8, title="case")
    ax.add_artist(leg)
    ax.legend(handles=g_handles, loc="lower left", fontsize=8, title="gap")
    extra = ", other p_p faded" if a.all_pp else ""
    ax.set_title(f"Messages against delay ({plant}, $p_p$ = {pp:g}, $p_a$ = {pa:g}{extra})",
                 fontsize=11)
    fig.tight_layout()
    cavcsv.save(fig, a.out, DPI)
    return 0


if __name__ == "__main__":
    cavcsv.run_main(main)
