"""The analysis scripts on valid input they used to crash on, and on bad input
that must be one line naming file, line and field with exit status 2 (never a
traceback, a hang, or an empty result with status 0): seeds above 2^63 (cavsim
draws up to 2^64 - 2), pair_rows.py's arguments, a FIFO, a seed written as a
float, an infinite TTS, and controller_table.py on the wrong files."""
import os
import resource
import subprocess
import sys

import pytest

from conftest import CAVSIM, ROOT

PY = sys.executable
ANALYSIS = os.path.join(ROOT, "analysis")
SEED_MAX = 2**64 - 2  # the largest seed cavsim draws (2^64 - 1 is reserved)
HEADER = ("plant,G_km,p_p,p_a,run,seed,case,tts_veh_h,tts_min_veh_h,delay_ratio,"
          "tts_free_veh_h,removable_ratio,messages,rmse,veh_in,veh_out,queue_end_veh,"
          "fuel_kg,co2_kg,fuel_ratio,co2_ratio,wall_s")


def row(run, seed, case, tts):
    return (f"ctm,0.5,0.1,0.3,{run},{seed},{case},{tts},10,1,9,0.5,0,,100,100,0,"
            ",,,,1")


def sweep(path, rows):
    path.write_text(HEADER + "\n" + "".join(r + "\n" for r in rows))
    return str(path)


def script(name, *args, mem_mb=None, timeout=60):
    """Run analysis/NAME with args; (status, stdout, stderr).  mem_mb caps the
    address space (as ulimit -v does)."""
    def cap():
        b = mem_mb * 1024 * 1024
        resource.setrlimit(resource.RLIMIT_AS, (b, b))
    r = subprocess.run([PY, os.path.join(ANALYSIS, name), *map(str, args)],
                       capture_output=True, text=True, timeout=timeout,
                       preexec_fn=cap if mem_mb else None,
                       env=dict(os.environ, MPLBACKEND="Agg"))
    return r.returncode, r.stdout, r.stderr


def refused(rc, err, *parts):
    """Exit 2, one line on stderr holding every part, no traceback."""
    assert rc == 2, err
    assert "Traceback" not in err
    assert len(err.strip().splitlines()) == 1, err
    for p in parts:
        assert p in err, err


def test_seeds_above_2_63_read_exactly(tmp_path):
    sys.path.insert(0, ANALYSIS)
    import cavcsv
    f = sweep(tmp_path / "s.csv", [row(0, SEED_MAX, "none", 20), row(1, 2**63, "none", 21)])
    t = cavcsv.read_sweep(f)
    assert [int(s) for s in t["seed"]] == [SEED_MAX, 2**63]
    # pair_rows pairs the draws on those seeds
    g = sweep(tmp_path / "g.csv", [row(0, SEED_MAX, "adaptive", 18), row(1, 2**63, "adaptive", 22)])
    rc, out, err = script("pair_rows.py", f, "none", g, "adaptive")
    assert rc == 0, err
    assert out.splitlines()[1].startswith("0.5,0.1,0.3,2,")


def test_figures_of_a_draw_with_a_seed_above_2_63(tmp_path):
    cmp = tmp_path / "cmp"
    subprocess.run([CAVSIM, "compare", "scenarios/short.ini", "--seed", str(SEED_MAX), "--case",
                    "adaptive", "--out", str(cmp)], check=True, capture_output=True)
    rc, out, err = script("fig_macro_micro.py", cmp, tmp_path / "mm.png")
    assert rc == 0, err
    assert os.path.getsize(tmp_path / "mm.png") > 0
    for case in ("none", "adaptive"):
        subprocess.run([CAVSIM, "run", "scenarios/short.ini", "--seed", str(SEED_MAX), "--case",
                        case, "--out", str(tmp_path / "mech" / "ctm" / case)],
                       check=True, capture_output=True)
    rc, out, err = script("fig_mechanism.py", tmp_path / "mech", tmp_path / "m.png",
                          "--at-km", 1)
    assert rc == 0, err


@pytest.fixture
def pair(tmp_path):
    a = sweep(tmp_path / "a.csv", [row(r, 100 + r, "none", 20 + r) for r in range(5)])
    b = sweep(tmp_path / "b.csv", [row(r, 100 + r, "adaptive", 18 + r) for r in range(5)])
    return a, b


@pytest.mark.parametrize("args,want", [
    (["--column", "case"], "arguments: --column case: not a measured value"),
    (["--column", "plant"], "arguments: --column plant: not a measured value"),
    (["--seed", "-1"], "arguments: --seed -1: must be 0 or more"),
    (["--resamples", "100000000"], "arguments: --resamples 100000000: at most 1000000"),
])
def test_pair_rows_bad_arguments_one_line(pair, args, want):
    rc, out, err = script("pair_rows.py", pair[0], "none", pair[1], "adaptive", *args,
                          mem_mb=1024)
    refused(rc, err, "pair_rows.py: " + want)
    assert out == ""


def test_pair_rows_most_resamples_fit_in_little_memory(pair):
    # 10^6 resamples of 5 pairs drawn in chunks: 5e6 indices would take 40 MB at once
    rc, out, err = script("pair_rows.py", pair[0], "none", pair[1], "adaptive",
                          "--resamples", 1000000, mem_mb=1024, timeout=120)
    assert rc == 0, err
    # differences 20+r - (18+r) = 2 for every draw: median and interval 2
    assert out.splitlines()[1] == "0.5,0.1,0.3,5,2,2,2,0,0.0625"


def test_pair_rows_fifo_refused_at_once(pair, tmp_path):
    fifo = tmp_path / "f.csv"
    os.mkfifo(fifo)
    rc, out, err = script("pair_rows.py", fifo, "none", pair[1], "adaptive", timeout=20)
    refused(rc, err, f"{fifo}: cannot read: not a regular file")


def test_pair_rows_seed_written_as_float_refused(pair, tmp_path):
    b = sweep(tmp_path / "b2.csv", [row(0, "6120290701404397629.0", "adaptive", 18)])
    rc, out, err = script("pair_rows.py", pair[0], "none", b, "adaptive")
    refused(rc, err, f"{b}: line 2: column seed: not a seed (digits, 0 to 2^64 - 1): "
                     "'6120290701404397629.0'")
    big = sweep(tmp_path / "b3.csv", [row(0, 2**64, "adaptive", 18)])
    rc, out, err = script("pair_rows.py", pair[0], "none", big, "adaptive")
    refused(rc, err, f"{big}: line 2: column seed")


def test_pair_rows_infinite_tts_refused(pair, tmp_path):
    b = sweep(tmp_path / "inf.csv", [row(0, 100, "adaptive", 18), row(1, 101, "adaptive", "inf")])
    rc, out, err = script("pair_rows.py", pair[0], "none", b, "adaptive")
    refused(rc, err, f"{b}: line 3: column tts_veh_h: not a finite number: 'inf'")
    assert "nan" not in out


MEDIANS = ("plant,G_km,p_p,p_a,case,runs,median_delay_ratio,median_delay_ratio_lo,"
           "median_delay_ratio_hi,median_removable_ratio,median_removable_ratio_lo,"
           "median_removable_ratio_hi,median_fuel_ratio,median_fuel_ratio_lo,"
           "median_fuel_ratio_hi,worse_share,excess_bad_veh_h,median_messages,controller\n"
           "sumo,0.5,0.1,0.3,adaptive,100,0.66,0.49,0.82,0.35,0.18,0.49,,,,0.05,3.25,9872,"
           "paper\n")
PAIRED = ("plant,G_km,p_p,p_a,case,median_tts_diff_veh_h,median_tts_diff_lo_veh_h,"
          "median_tts_diff_hi_veh_h,beaten_share,wilcoxon_p,against,controller\n"
          "sumo,0.5,0.1,0.3,adaptive,1.4,0.05,7.04,0.17,0.0163,paper,jad\n")


@pytest.fixture
def tables(tmp_path):
    (tmp_path / "med.csv").write_text(MEDIANS)
    (tmp_path / "pair.csv").write_text(PAIRED)
    return str(tmp_path / "med.csv"), str(tmp_path / "pair.csv")


def test_controller_table_reads_its_two_files(tables):
    rc, out, err = script("controller_table.py", *tables)
    assert rc == 0, err
    assert len(out.splitlines()) == 3  # header, rule, the adaptive row


def test_controller_table_raw_sweep_refused(pair):
    rc, out, err = script("controller_table.py", pair[0])
    refused(rc, err, f"{pair[0]}: a sweep file, not a summary: give the output of "
                     "cavsim summarize SWEEP --csv")


def test_controller_table_swapped_arguments_refused(tables):
    med, paired = tables
    rc, out, err = script("controller_table.py", paired, med)
    refused(rc, err, f"{paired}: the paired summary")
    rc, out, err = script("controller_table.py", med, med)
    refused(rc, err, f"{med}: no column 'against'")


@pytest.mark.parametrize("cut,want", [
    (lambda t: t[:-10], "the last line has no line end"),    # mid-line
    (lambda t: t.splitlines(True)[0], "no data rows"),         # the header alone
    (lambda t: t[:-1].rsplit(",", 3)[0] + "\n", "line 2: expected 19 fields, got 16"),
])
def test_controller_table_truncated_file_refused(tables, cut, want):
    med, _ = tables
    with open(med) as f:
        text = f.read()
    with open(med, "w") as f:
        f.write(cut(text))
    rc, out, err = script("controller_table.py", med)
    refused(rc, err, f"{med}: ", want)
    assert out == ""


def test_controller_table_no_row_at_pp_refused(tables):
    rc, out, err = script("controller_table.py", tables[0], "--pp", 0.3)
    refused(rc, err, "no row at p_p = 0.3 (p_p here: 0.1; choose one with --pp)")
