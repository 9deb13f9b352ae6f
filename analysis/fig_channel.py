#!/usr/bin/python3
"""fig_channel - the closed loop on a real sensing channel: delay ratio, RMSE and
messages against measurement noise and message loss, per case and observer.

    fig_channel.py SWEEP.csv OUT.png [--plant ctm|sumo] [--pa P_A]

SWEEP is a sweep over the channel (its rows have the columns noise, p_loss,
latency_steps and observer: cavsim sweep --set sweep.noise=... --set
sweep.p_loss=... --set sweep.observer=paper,enkf).  One G and p_p (the first in
the file) and latency 0.  Columns of panels: against noise (at the lowest p_loss),
against p_loss (at the lowest noise).  Rows: median delay ratio, median RMSE of
rho_hat (veh/km), median messages per run.  Colour = case, solid = the paper's
observer, dashed = the EnKF.  Exit 2 with one line on stderr on bad input.
"""

import os
import sys

import numpy as np

sys.dont_write_bytecode = True  # keep analysis/ free of __pycache__
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import cavcsv  # noqa: E402

WIDTH_PX, HEIGHT_PX, DPI = 1200, 1000, 100
CHANNEL_COLS = {"noise": "f", "p_loss": "f", "latency_steps": "f", "observer": "s"}
OBSERVER_LINE = {"paper": "-", "enkf": "--"}
METRICS = (("delay_ratio", "median delay ratio"), ("rmse", "median RMSE of ρ̂ (veh/km)"),
           ("messages", "median messages per run"))


def main(argv):
    ap = cavcsv.Arguments(description=__doc__.split("\n")[0])
    cavcsv.sweep_arguments(ap)
    a = ap.parse_args(argv)

    t = cavcsv.read_sweep(a.sweep)
    t.update(cavcsv.read_table(a.sweep, CHANNEL_COLS, allow_partial_tail=True))
    cavcsv.check_values(a.sweep, t, "observer", tuple(OBSERVER_LINE))
    sel, plant, pa = cavcsv.select_sweep_rows(a.sweep, t, a.plant, a.pa)
    sel &= np.isclose(t["G_km"], t["G_km"][sel][0]) & np.isclose(t["p_p"], t["p_p"][sel][0])
    sel &= t["latency_steps"] == np.min(t["latency_steps"][sel])
    t = {k: v[sel] for k, v in t.items()}
    g, pp = float(t["G_km"][0]), float(t["p_p"][0])
    noises, losses = np.unique(t["noise"]), np.unique(t["p_loss"])
    if len(noises) < 2 and len(losses) < 2:
        cavcsv.fail(a.sweep, "one noise and one p_loss only: nothing to draw against")
    keys = [t["case"], t["observer"], t["noise"], t["p_loss"]]
    med = {m: cavcsv.medians(keys, t[m]) for m, _ in METRICS}

    plt = cavcsv.setup_matplotlib()
    fig, axes = plt.subplots(3, 2, figsize=(WIDTH_PX / DPI, HEIGHT_PX / DPI), dpi=DPI,
                             sharex="col", squeeze=False)
    for col, (xname, xs, other) in enumerate((("noise", noises, ("p_loss", losses[0])),
                                              ("p_loss", losses, ("noise", noises[0])))):
        for row, (metric, label) in enumerate(METRICS):
            ax = axes[row][col]
            for case, (colour, marker) in cavcsv.CASE_STYLE.items():
                for obs, ls in OBSERVER_LINE.items():
                    pts = []
                    for x in xs:
                        k = (case, obs, x, other[1]) if xname == "noise" else (case, obs, other[1], x)
                        if k in med[metric]:
                            pts.append((x, med[metric][k]))
                    if pts:
                        px, py = zip(*pts)
                        ax.plot(px, py, color=colour, linestyle=ls, marker=marker, markersize=4,
                                label=f"{case}, {obs}")
            if metric == "messages":
                ax.set_yscale("log")
            if row == 0:
                ax.set_title(f"against {xname} ({other[0]} = {other[1]:g})", fontsize=10)
            if col == 0:
                ax.set_ylabel(label)
            if row == len(METRICS) - 1:
                ax.set_xlabel("relative noise sd (log-normal)" if xname == "noise"
                              else "message loss probability")
            ax.grid(True, alpha=0.3)
    axes[0][0].legend(fontsize=7, ncol=2)
    fig.suptitle(f"{plant}: G = {g:g} km, p_p = {pp:g}, p_a = {pa:g}; "
                 "solid: paper's observer, dashed: EnKF", fontsize=11)
    fig.tight_layout()
    cavcsv.save(fig, a.out, DPI)
    return 0


if __name__ == "__main__":
    cavcsv.run_main(main)
