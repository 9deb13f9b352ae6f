"""analysis/forecast_figure.py on hand-made `cavsim forecast` files: the
table's medians and percentiles worked by hand, the figure written, bad
input one line and exit 2.

Case full, lead 1 min, five draws: RMSE 1, 2, 3, 4, 10 veh/km: median 3;
the 90th percentile, linear between order statistics, at rank 0.9 * 4 =
3.6: 4 + 0.6 * (10 - 4) = 7.6.  TTS over the lead (plant, |pred - plant|):
(10, 1), (20, 1), (10, 3), (40, 2), (50, 5): errors 10, 5, 30, 5, 10 %:
median 10 %.  Lead 5 min, two draws: RMSE 2 and 6, median 4, p90 5.6; TTS
errors 50 % and 25 %, median 37.5 %.  Case none (one draw) beside it."""
import csv
import os
import subprocess
import sys

import pytest

from conftest import ROOT

PY = sys.executable
SCRIPT = os.path.join(ROOT, "analysis", "forecast_figure.py")
HEADER = ("plant,run,seed,case,lead_min,origins,rmse_vehkm,tts_pred_veh_h,tts_plant_veh_h,"
          "tts_abs_err_veh_h")


def row(run, case, lead, rmse, plant, err):
    return f"sumo,{run},{run + 7},{case},{lead},8,{rmse},{plant + err},{plant},{err}"


ROWS = [row(0, "full", 1, 1, 10, 1), row(1, "full", 1, 2, 20, 1), row(2, "full", 1, 3, 10, 3),
        row(3, "full", 1, 4, 40, 2), row(4, "full", 1, 10, 50, 5),
        row(0, "full", 5, 2, 10, 5), row(1, "full", 5, 6, 20, 5),
        row(0, "none", 1, 20, 10, 4)]


def forecast(tmp_path, rows, name="f.csv", header=HEADER):
    p = tmp_path / name
    p.write_text(header + "\n" + "".join(r + "\n" for r in rows))
    return str(p)


def run(*args):
    r = subprocess.run([PY, SCRIPT, *map(str, args)], capture_output=True, text=True, timeout=120)
    return r.returncode, r.stdout, r.stderr


def test_table_by_hand(tmp_path):
    png = tmp_path / "fig" / "f.png"
    rc, out, err = run(png, "SUMO=" + forecast(tmp_path, ROWS), "--csv")
    assert rc == 0, err
    t = {(r["case"], r["lead_min"]): r for r in csv.DictReader(out.splitlines())}
    assert list(t) == [("none", "1"), ("full", "1"), ("full", "5")]  # the cases' order
    f1 = t[("full", "1")]
    assert (f1["label"], f1["draws"]) == ("SUMO", "5")
    assert float(f1["rmse_median_vehkm"]) == pytest.approx(3.0)
    assert float(f1["rmse_p90_vehkm"]) == pytest.approx(7.6)
    assert float(f1["tts_error_median_pct"]) == pytest.approx(10.0)
    f5 = t[("full", "5")]
    assert float(f5["rmse_median_vehkm"]) == pytest.approx(4.0)
    assert float(f5["rmse_p90_vehkm"]) == pytest.approx(5.6)
    assert float(f5["tts_error_median_pct"]) == pytest.approx(37.5)
    assert float(t[("none", "1")]["tts_error_median_pct"]) == pytest.approx(40.0)
    assert png.stat().st_size > 5000  # a figure was drawn


def test_two_files_and_the_markdown_table(tmp_path):
    a = forecast(tmp_path, ROWS[:5], "a.csv")
    b = forecast(tmp_path, ROWS[5:], "b.csv")
    rc, out, err = run(tmp_path / "f.png", "A=" + a, "B=" + b)
    assert rc == 0, err
    lines = [x for x in out.splitlines() if x.startswith("| A") or x.startswith("| B")]
    assert lines == ["| A | full | 1 | 5 | 3.0 | 7.6 | 10.0 % |",
                     "| B | none | 1 | 1 | 20.0 | 20.0 | 40.0 % |",  # none first
                     "| B | full | 5 | 2 | 4.0 | 5.6 | 37.5 % |"]


@pytest.mark.parametrize("rows,header,want", [
    (ROWS, HEADER.replace("rmse_vehkm", "rmse"), "missing column 'rmse_vehkm'"),
    (ROWS[:1] + [row(0, "full", 1, 2, 10, 1)], HEADER, "line 3: run 0, case full, lead 1 min twice"),
    ([row(0, "fast", 1, 2, 10, 1)], HEADER, "unknown value 'fast'"),
    ([row(0, "full", 1, "x", 10, 1)], HEADER, "line 2: column rmse_vehkm"),
    ([row(0, "full", 1, 2, 0, 1)], HEADER, "line 2: column tts_plant_veh_h: must be positive"),
])
def test_bad_input_one_line(tmp_path, rows, header, want):
    png = tmp_path / "f.png"
    rc, out, err = run(png, "X=" + forecast(tmp_path, rows, header=header))
    assert rc == 2 and want in err and len(err.splitlines()) == 1, err
    assert err.startswith("forecast_figure.py: ")
    assert not png.exists()


def test_bad_arguments_one_line(tmp_path):
    rc, _, err = run(tmp_path / "f.png", forecast(tmp_path, ROWS))
    assert rc == 2 and "expected LABEL=FILE.csv" in err and len(err.splitlines()) == 1, err
    rc, _, err = run(tmp_path / "f.png", "X=" + str(tmp_path / "missing.csv"))
    assert rc == 2 and "missing.csv" in err and len(err.splitlines()) == 1, err


def test_a_reader_that_leaves_is_no_crash(tmp_path):
    """stdout into `head -1`, which exits after the first line: no Python
    traceback (BrokenPipeError)."""
    rows = [row(r, "full", lead, 1, 10, 1) for r in range(3) for lead in (1, 5, 10, 20)]
    f = forecast(tmp_path, rows)
    big = [f"L{k}={f}" for k in range(400)]  # more lines than a pipe buffers
    r = subprocess.run(["sh", "-c", '"$@" | head -1', "sh", PY, SCRIPT,
                        str(tmp_path / "f.png"), *big], capture_output=True, text=True,
                       timeout=300)
    assert r.stdout.startswith("| plant |")
    assert "Traceback" not in r.stderr and "Error" not in r.stderr, r.stderr
