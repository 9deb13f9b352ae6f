#!/usr/bin/python3
"""controller_table.py MEDIANS.csv [PAIRED.csv] [--pp 0.1] [--against paper]

A Markdown table of controllers x cases from a sweep with a controller
column, for docs/RESULTS.md:

    cavsim summarize SWEEP --csv > medians.csv
    cavsim summarize SWEEP --csv --against paper > paired.csv
    analysis/controller_table.py medians.csv paired.csv

One row per (G, controller, case) at p_p = --pp: the median delay,
removable and fuel ratios with their 95 % bootstrap intervals (fuel only
where the plant meters it: SUMO), the share of draws worse than no control
and their total excess TTS, the median messages, and, against --against on the same
draws, the median paired TTS difference, the share of draws where it is
beaten and the Wilcoxon p-value.  Case none is left out (its ratios are 1).
A sweep of one controller (no controller column) names it --against, and
without PAIRED.csv the paired columns are dashes.  A raw sweep, the two
files swapped, a file cut short or no row at --pp: one line, exit 2.
"""
import math
import os
import sys

sys.dont_write_bytecode = True  # keep analysis/ free of __pycache__
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import cavcsv  # noqa: E402

# The columns read (summarize --csv, and --against --csv); G_km and the
# names as text, as they are printed.
MEDIANS = {"G_km": "s", "p_p": "f", "case": "s", "worse_share": "fn",
           "excess_bad_veh_h": "fn", "median_messages": "fn"}
for _k in ("median_delay_ratio", "median_removable_ratio", "median_fuel_ratio"):
    MEDIANS.update({_k: "fn", _k + "_lo": "fn", _k + "_hi": "fn"})
PAIRED = {"G_km": "s", "p_p": "f", "case": "s", "controller": "s", "against": "s",
          "median_tts_diff_veh_h": "fn", "median_tts_diff_lo_veh_h": "fn",
          "median_tts_diff_hi_veh_h": "fn", "beaten_share": "fn", "wilcoxon_p": "fn"}


def num(value):
    """A field as a float; NaN when empty."""
    return float(value) if value not in ("", None) else math.nan


def interval(row, key, places=2):
    """'0.34 [0.28, 0.40]' from a median and its _lo/_hi fields."""
    mid, lo, hi = num(row[key]), num(row[key + "_lo"]), num(row[key + "_hi"])
    if math.isnan(mid):
        return "–"
    return f"{mid:.{places}f} [{lo:.{places}f}, {hi:.{places}f}]"


def paired_cell(row):
    """The paired columns of one row of summarize --against, or dashes."""
    if row is None:
        return ["–", "–", "–"]
    p = num(row["wilcoxon_p"])
    return [
        f"{num(row['median_tts_diff_veh_h']):+.2f} [{num(row['median_tts_diff_lo_veh_h']):+.2f}, "
        f"{num(row['median_tts_diff_hi_veh_h']):+.2f}]",
        f"{100 * num(row['beaten_share']):.0f} %",
        "–" if math.isnan(p) else f"{p:.2g}",
    ]


def read_rows(path, columns, paired, pp):
    """The rows of a summarize CSV (paired: of --against) at p_p = pp, as
    dicts in file order.  A raw sweep, the two files swapped, a file cut
    short or one without a row at pp is refused (InputError, one line)."""
    text = cavcsv.read_text(path)
    header = [h.strip() for h in text.partition("\n")[0].split(",")]
    which = "cavsim summarize SWEEP --csv" + (" --against X" if paired else "")
    if "run" in header and "tts_veh_h" in header:
        cavcsv.fail(path, f"a sweep file, not a summary: give the output of {which}")
    if paired != ("against" in header):
        cavcsv.fail(path, "the paired summary (summarize --against --csv), given first: "
                          "MEDIANS.csv comes first" if not paired else
                          f"no column 'against': not the output of {which}")
    if text and not text.endswith("\n"):
        cavcsv.fail(path, "the last line has no line end: the file is cut short")
    cols = dict(columns)
    if not paired and "controller" in header:
        cols["controller"] = "s"
    t = cavcsv.read_table(path, cols)
    rows = [{k: t[k][i] for k in cols} for i in range(len(t["case"]))]
    rows = [r for r in rows if abs(r["p_p"] - pp) < 1e-9]
    if not rows:
        ps = ", ".join(f"{v:g}" for v in sorted(set(t["p_p"])))
        cavcsv.fail(path, f"no row at p_p = {pp:g} (p_p here: {ps}; choose one with --pp)")
    return rows


def main(argv):
    ap = cavcsv.Arguments(prog="controller_table.py", description=__doc__.split("\n")[0])
    ap.add_argument("medians")
    ap.add_argument("paired", nargs="?")
    ap.add_argument("--pp", type=float, default=0.1)
    ap.add_argument("--against", default="paper")
    a = ap.parse_args(argv)
    medians = read_rows(a.medians, MEDIANS, False, a.pp)
    for r in medians:
        r.setdefault("controller", a.against)
    paired = {}
    if a.paired:
        paired = {(r["G_km"], r["controller"], r["case"]): r
                  for r in read_rows(a.paired, PAIRED, True, a.pp) if r["against"] == a.against}
    fuel = any(not math.isnan(num(r["median_fuel_ratio"])) for r in medians)
    print(f"| G km | controller | case | delay ratio | removable ratio |"
          + (" fuel ratio |" if fuel else "")
          + f" worse than none (excess veh·h) | messages | TTS − {a.against}, veh·h "
          f"| beats {a.against} | Wilcoxon p |")
    print("|---|---|---|---|---|---|---|---|---|---|" + ("---|" if fuel else ""))
    for r in medians:
        if r["case"] == "none":
            continue
        key = (r["G_km"], r["controller"], r["case"])
        cells = [r["G_km"], r["controller"], r["case"],
                 interval(r, "median_delay_ratio"), interval(r, "median_removable_ratio")]
        cells += [interval(r, "median_fuel_ratio", 3)] if fuel else []
        cells += [f"{100 * num(r['worse_share']):.0f} % ({num(r['excess_bad_veh_h']):.1f})",
                  f"{num(r['median_messages']):.0f}"]
        cells += paired_cell(paired.get(key)) if r["controller"] != a.against else ["", "", ""]
        print("| " + " | ".join(cells) + " |")


if __name__ == "__main__":
    cavcsv.run_main(main)
