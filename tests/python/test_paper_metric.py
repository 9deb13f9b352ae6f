"""analysis/paper_metric.py on hand-made sweep files: the median delay ratio
over every draw (the paper's), with the empty ratios computed from the TTS
of the draw's none row, against the median over the defined ones
(summarize's); bad input.

TTS_min is 160 veh h throughout.  At G = 0.5 km, p_p = 0.1 (adaptive):
    run  TTS_none  den    TTS    ratio in the file   ratio of every draw
    0    170       10     163    0.3                 0.3
    1    180       20     184    1.2                 1.2
    2    160.5     0.5    161    (empty)             1 / 0.5 = 2.0
    3    158       -2     159    (empty)             -1 / -2 = 0.5
    4    (no none row)    170    (empty)             left out, unpaired
so every draw: median of 0.3, 0.5, 1.2, 2.0 = 0.85 (15 % removed); the
defined: median of 0.3, 1.2 = 0.75 (25 %); the paper's headline 65 %.
At G = 1 km (full): none 160, 160, 170, 180 against 165, 160, 165, 170:
+inf (5 / 0), 0/0 (left out), 0.5, 0.5 (defined): median 0.5 of 3."""
import csv
import os
import subprocess
import sys

import pytest

from conftest import ROOT

PY = sys.executable
SCRIPT = os.path.join(ROOT, "analysis", "paper_metric.py")
HEADER = ("plant,G_km,p_p,p_a,run,seed,case,tts_veh_h,tts_min_veh_h,delay_ratio,"
          "tts_free_veh_h,removable_ratio,messages,rmse,veh_in,veh_out,queue_end_veh,"
          "fuel_kg,co2_kg,fuel_ratio,co2_ratio,wall_s")


def row(g, run, case, tts, ratio, extra=""):
    return (f"ctm,{g},0.1,0.3,{run},{run + 1},{case},{tts},160,{ratio},160,,0,,1,1,0,"
            f",,,,1{extra}")


ROWS = [row(0.5, 0, "none", 170, 1), row(0.5, 0, "adaptive", 163, 0.3),
        row(0.5, 1, "none", 180, 1), row(0.5, 1, "adaptive", 184, 1.2),
        row(0.5, 2, "none", 160.5, ""), row(0.5, 2, "adaptive", 161, ""),
        row(0.5, 3, "none", 158, ""), row(0.5, 3, "adaptive", 159, ""),
        row(0.5, 4, "adaptive", 170, ""),
        row(1, 0, "none", 160, ""), row(1, 0, "full", 165, ""),
        row(1, 1, "none", 160, ""), row(1, 1, "full", 160, ""),
        row(1, 2, "none", 170, 1), row(1, 2, "full", 165, 0.5),
        row(1, 3, "none", 180, 1), row(1, 3, "full", 170, 0.5)]


def sweep(tmp_path, rows, header=HEADER):
    p = tmp_path / "s.csv"
    p.write_text(header + "\n" + "".join(r + "\n" for r in rows))
    return str(p)


def run(*args):
    r = subprocess.run([PY, SCRIPT, *map(str, args)], capture_output=True, text=True, timeout=60)
    return r.returncode, r.stdout, r.stderr


def table(path):
    rc, out, err = run(path, "--csv")
    assert rc == 0, err
    return {(r["G_km"], r["case"], r.get("controller", "")): r
            for r in csv.DictReader(out.splitlines())}


def test_every_draw_against_defined(tmp_path):
    t = table(sweep(tmp_path, ROWS))
    a = t[("0.5", "adaptive", "")]
    assert float(a["median_delay_ratio_every"]) == pytest.approx(0.85)
    assert float(a["reduction_every_pct"]) == pytest.approx(15.0)
    assert float(a["median_delay_ratio_defined"]) == pytest.approx(0.75)
    assert float(a["reduction_defined_pct"]) == pytest.approx(25.0)
    assert (a["runs"], a["every_runs"], a["delay_runs"], a["unpaired_runs"]) == ("5", "4", "2", "1")
    assert a["paper_reduction_pct"] == "65"
    n = t[("0.5", "none", "")]
    assert n["median_delay_ratio_every"] == n["median_delay_ratio_defined"] == "1.0000"
    assert n["every_runs"] == "4" and n["paper_reduction_pct"] == ""
    f = t[("1", "full", "")]
    assert float(f["median_delay_ratio_every"]) == pytest.approx(0.5)
    assert (f["every_runs"], f["delay_runs"]) == ("3", "2")
    assert f["paper_reduction_pct"] == ""  # the paper gives G = 0.5 km only


def test_the_table(tmp_path):
    rc, out, err = run(sweep(tmp_path, ROWS))
    assert rc == 0, err
    line = next(x for x in out.splitlines() if " adaptive " in x).split()
    assert line[:6] == ["ctm", "0.5", "0.1", "0.3", "adaptive", "5"]
    assert line[6:] == ["0.8500", "15.0", "%", "4", "0.7500", "25.0", "%", "2", "65", "%", "1"]


def test_pairs_within_a_controller(tmp_path):
    """paper's none 158 (den -2): adaptive 159 gives 0.5; jad's none 162
    (den 2): its 161 gives 0.5 as written.  Paired across controllers,
    paper's would be (159 - 160) / 2 = -0.5."""
    rows = [row(0.5, 0, "none", 158, "", ",paper"), row(0.5, 0, "adaptive", 159, "", ",paper"),
            row(0.5, 0, "none", 162, 1, ",jad"), row(0.5, 0, "adaptive", 161, 0.5, ",jad")]
    t = table(sweep(tmp_path, rows, HEADER + ",controller"))
    assert float(t[("0.5", "adaptive", "paper")]["median_delay_ratio_every"]) == 0.5
    assert t[("0.5", "adaptive", "paper")]["median_delay_ratio_defined"] == ""
    assert float(t[("0.5", "adaptive", "jad")]["median_delay_ratio_every"]) == 0.5


def test_bad_input(tmp_path):
    p = sweep(tmp_path, ["ctm,0.5,0.1,0.3,0,1,adaptive,abc,160,,160,,0,,1,1,0,,,,,1"])
    rc, out, err = run(p)
    assert rc == 2 and out == "" and len(err.strip().splitlines()) == 1
    assert "s.csv: line 2: column tts_veh_h: not a number: 'abc'" in err
    p = sweep(tmp_path, [row(0.5, 0, "fast", 163, 0.3)])
    rc, _, err = run(p)
    assert rc == 2 and "column case: unknown value 'fast'" in err
    rc, _, err = run(str(tmp_path / "none.csv"))
    assert rc == 2 and "none.csv: cannot read" in err
    rc, _, err = run()
    assert rc == 2 and "arguments:" in err
