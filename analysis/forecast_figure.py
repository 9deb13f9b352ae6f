#!/usr/bin/python3
"""forecast_figure.py OUT.png LABEL=FILE.csv ... - the forecast's density RMSE
against lead time (median over draws, with the 10-90 % band), one line per
(file, case), from `cavsim forecast` files."""
import sys

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
import pandas as pd


def main(argv):
    if len(argv) < 3:
        sys.exit(__doc__)
    fig, ax = plt.subplots(figsize=(6.4, 4.0))
    for arg in argv[2:]:
        label, path = arg.split("=", 1)
        d = pd.read_csv(path)
        for case, g in d.groupby("case"):
            q = g.groupby("lead_min").rmse_vehkm.quantile([0.1, 0.5, 0.9]).unstack()
            line, = ax.plot(q.index, q[0.5], marker="o", label=f"{label}, {case}")
            ax.fill_between(q.index, q[0.1], q[0.9], alpha=0.12, color=line.get_color())
    ax.set_xlabel("lead time, min")
    ax.set_ylabel("density RMSE, veh/km (median, 10-90 %)")
    ax.set_xticks([1, 5, 10, 20])
    ax.legend(fontsize=7)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(argv[1], dpi=120)


if __name__ == "__main__":
    main(sys.argv)
