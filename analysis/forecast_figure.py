#!/usr/bin/python3
"""forecast_figure - how far the observer's CTM sees: `cavsim forecast` files
as a table and a figure.

    forecast_figure.py OUT.png LABEL=FILE.csv [LABEL=FILE.csv ...] [--csv]

Each FILE is a `cavsim forecast` output (a row per draw, case and lead; one
file or the files of several --case runs each under its own LABEL).  Per
(LABEL, case, lead) over the draws: the median density RMSE (veh/km) and its
90th percentile, and the median relative error of the TTS over the lead,
tts_abs_err_veh_h / tts_plant_veh_h of the draw (each a sum over the draw's
origins), in %.  Percentiles are numpy's (linear between order statistics).
The table goes to stdout (markdown, or CSV with --csv:
label,case,lead_min,draws,rmse_median_vehkm,rmse_p90_vehkm,tts_error_median_pct);
the figure, one line per (LABEL, case) of the median RMSE against the lead
with its 10-90 % band, to OUT.png.  Exit 2 with one line on bad input.
"""

import os
import sys

sys.dont_write_bytecode = True  # keep analysis/ free of __pycache__
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import cavcsv  # noqa: E402

import numpy as np  # noqa: E402

FORECAST_COLS = {"plant": "s", "run": "i", "case": "s", "lead_min": "f", "origins": "i",
                 "rmse_vehkm": "f", "tts_plant_veh_h": "f", "tts_abs_err_veh_h": "f"}
CASE_ORDER = ("none", "predefined", "adaptive", "all", "full")


def read_forecast(path):
    """A forecast file's rows, checked: known cases, each (run, case, lead) once."""
    t = cavcsv.read_table(path, FORECAST_COLS)
    cavcsv.check_values(path, t, "case", cavcsv.CASES)
    seen = set()
    for k, key in enumerate(zip(t["run"], t["case"], t["lead_min"])):
        if key in seen:
            cavcsv.fail(path, f"run {key[0]}, case {key[1]}, lead {key[2]:g} min twice", k + 2)
        seen.add(key)
        if t["tts_plant_veh_h"][k] <= 0:
            cavcsv.fail(path, "column tts_plant_veh_h: must be positive", k + 2)
    return t


def lead_rows(label, t):
    """[(label, case, lead, draws, rmse median, rmse p90, TTS error median %)]."""
    out = []
    cases = sorted(set(t["case"]), key=CASE_ORDER.index)
    for case in cases:
        for lead in sorted(set(t["lead_min"][t["case"] == case])):
            m = (t["case"] == case) & (t["lead_min"] == lead)
            rmse = t["rmse_vehkm"][m]
            err = 100.0 * t["tts_abs_err_veh_h"][m] / t["tts_plant_veh_h"][m]
            out.append((label, case, lead, int(m.sum()), float(np.median(rmse)),
                        float(np.percentile(rmse, 90)), float(np.median(err))))
    return out


def parse_args(argv):
    ap = cavcsv.Arguments(prog="forecast_figure.py", add_help=False)
    ap.add_argument("out")
    ap.add_argument("files", nargs="+", metavar="LABEL=FILE.csv")
    ap.add_argument("--csv", action="store_true")
    a = ap.parse_args(argv)
    pairs = []
    for arg in a.files:
        label, sep, path = arg.partition("=")
        if not sep or not label or not path:
            raise cavcsv.InputError(f"arguments: expected LABEL=FILE.csv, got {arg!r}")
        pairs.append((label, path))
    return a, pairs


def print_table(rows, as_csv):
    if as_csv:
        print("label,case,lead_min,draws,rmse_median_vehkm,rmse_p90_vehkm,tts_error_median_pct")
        for r in rows:
            print("%s,%s,%g,%d,%.4f,%.4f,%.4f" % r)
        return
    print("| plant | case | lead min | draws | RMSE veh/km, median | p90 | TTS error, median |")
    print("|---|---|---|---|---|---|---|")
    for r in rows:
        print("| %s | %s | %g | %d | %.1f | %.1f | %.1f %% |" % r)


def draw(out, tables):
    plt = cavcsv.setup_matplotlib()
    fig, ax = plt.subplots(figsize=(6.4, 4.0))
    for label, t in tables:
        for case in sorted(set(t["case"]), key=CASE_ORDER.index):
            m = t["case"] == case
            leads = sorted(set(t["lead_min"][m]))
            q = [np.percentile(t["rmse_vehkm"][m & (t["lead_min"] == x)], [10, 50, 90])
                 for x in leads]
            line, = ax.plot(leads, [v[1] for v in q], marker="o", label=f"{label}, {case}")
            ax.fill_between(leads, [v[0] for v in q], [v[2] for v in q], alpha=0.12,
                            color=line.get_color())
    ax.set_xlabel("lead time, min")
    ax.set_ylabel("density RMSE, veh/km (median, 10-90 %)")
    ax.set_xticks([1, 5, 10, 20])
    ax.legend(fontsize=7)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    cavcsv.save(fig, out, 120)


def main(argv):
    a, pairs = parse_args(argv)
    tables = [(label, read_forecast(path)) for label, path in pairs]
    rows = [r for label, t in tables for r in lead_rows(label, t)]
    print_table(rows, a.csv)
    draw(a.out, tables)
    return 0


if __name__ == "__main__":
    cavcsv.run_main(main)
