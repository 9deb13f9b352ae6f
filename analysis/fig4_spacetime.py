#!/usr/bin/python3
"""fig4_spacetime - the paper's Fig. 4: space-time density with CAV trajectories.

    fig4_spacetime.py RUNROOT OUT.png [--window T0 T1 | --full] [--cmap NAME]

RUNROOT holds run directories none/, predefined/, adaptive/, full/ (from
`cavsim run ... --out RUNROOT/<case>`); those present are drawn, each as its true
density and, beside it, its reconstructed density (estimate.csv; for none, shown
only if present).  Time in h on x, position in km on y, brighter = denser (0 to
the jam density p_jam of params.ini).  CAV trajectories from cavs.csv: inactive
black, probe green, actuator red, an inactive CAV while it senses (triggered)
dashed green.  The time window is --window T0 T1 (h), or --full for the whole
run, or by default from 0.05 h before the first wave of waves.csv (none case
first) to 0.25 h after it.  Exit 2 with one line on stderr on bad input, an
incomplete run directory (no summary.csv, which cavsim writes last) included.
"""

import os
import sys

sys.dont_write_bytecode = True  # keep analysis/ free of __pycache__
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import cavcsv  # noqa: E402

WIDTH_PX, HEIGHT_PX, DPI = 1800, 800, 100
CASES = ("none", "predefined", "adaptive", "full")
BEFORE_H, AFTER_H = 0.05, 0.25


def pick_window(runs, args):
    """(t0_h, t1_h, how) for the figure."""
    first = next(iter(runs.values()))
    t_min = float(first.times_s.min()) / 3600
    t_max = float(first.times_s.max()) / 3600
    if args.window:
        t0, t1 = args.window
        if not t0 < t1:
            raise cavcsv.InputError(f"--window {t0:g} {t1:g}: T0 must be below T1")
        return t0, t1, "window"
    if not args.full:
        for run in runs.values():
            tw = run.first_wave_s()
            if tw is not None:
                tw /= 3600
                return max(t_min, tw - BEFORE_H), min(t_max, tw + AFTER_H), \
                    f"first wave at {tw:.3f} h"
    return t_min, t_max, "whole run"


def main(argv):
    ap = cavcsv.Arguments(description=__doc__.split("\n")[0])
    ap.add_argument("runroot")
    ap.add_argument("out")
    g = ap.add_mutually_exclusive_group()
    g.add_argument("--window", nargs=2, type=float, metavar=("T0", "T1"),
                   help="time window in hours")
    g.add_argument("--full", action="store_true", help="the whole run")
    ap.add_argument("--cmap", default="inferno")
    a = ap.parse_args(argv)

    if not os.path.isdir(a.runroot):
        cavcsv.fail(a.runroot, "no such directory")
    runs = {}
    for case in CASES:
        d = os.path.join(a.runroot, case)
        if os.path.isdir(d):
            runs[case] = cavcsv.RunDir(d, need_estimate=case != "none",
                                       need_cavs=True, need_waves=case == "none")
    if not runs:
        cavcsv.fail(a.runroot, f"no run directory of {', '.join(CASES)}")
    t0, t1, how = pick_window(runs, a)

    plt = cavcsv.setup_matplotlib()
    fig, axes = plt.subplots(2, 4, figsize=(WIDTH_PX / DPI, HEIGHT_PX / DPI), dpi=DPI,
                             sharex=True, sharey=True)
    vmax = max(r.p_jam for r in runs.values())
    im = None
    for k, case in enumerate(CASES):
        ax_true, ax_est = axes[k // 2][2 * (k % 2)], axes[k // 2][2 * (k % 2) + 1]
        run = runs.get(case)
        if run is None:
            for ax in (ax_true, ax_est):
                ax.text(0.5, 0.5, f"{case}: no run", ha="center", va="center",
                        transform=ax.transAxes)
            continue
        im = cavcsv.density_image(ax_true, run.times_s, run.rho, run.cell_km, vmax,
                                  t0, t1, a.cmap)
        cavcsv.draw_trajectories(ax_true, run.cavs, run.step_s, t0, t1)
        ax_true.set_title(f"{case}: true density $\\rho$", fontsize=10)
        if run.rho_hat is not None:
            cavcsv.density_image(ax_est, run.est_times_s, run.rho_hat, run.cell_km, vmax,
                                 t0, t1, a.cmap)
            cavcsv.draw_trajectories(ax_est, run.cavs, run.step_s, t0, t1)
            ax_est.set_title(f"{case}: reconstructed $\\hat\\rho$", fontsize=10)
        else:
            ax_est.text(0.5, 0.5, f"{case}: no sensors,\nno reconstruction",
                        ha="center", va="center", transform=ax_est.transAxes)
        ax_true.set_xlim(t0, t1)
    for ax in axes[1]:
        ax.set_xlabel("time (h)")
    for row in axes:
        row[0].set_ylabel("position (km)")
    fig.suptitle(f"Space-time density, {t0:.2f}-{t1:.2f} h ({how})", x=0.01, ha="left",
                 fontsize=11)
    fig.legend(handles=cavcsv.trajectory_legend_handles(), loc="upper right", ncol=4,
               fontsize=8)
    fig.tight_layout(rect=(0, 0, 0.94, 0.95))
    if im is not None:
        cax = fig.add_axes((0.95, 0.1, 0.012, 0.78))
        fig.colorbar(im, cax=cax, label="density (veh/km)")
    cavcsv.save(fig, a.out, DPI)
    return 0


if __name__ == "__main__":
    cavcsv.run_main(main)
