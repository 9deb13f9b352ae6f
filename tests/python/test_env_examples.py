"""test_env_examples.py - the examples (the environment: test_env.py)."""
import os
import subprocess
import sys

from conftest import ROOT


def run_example(*args):
    r = subprocess.run([sys.executable, *args], cwd=ROOT, capture_output=True, text=True,
                       timeout=600)
    assert r.returncode == 0, r.stdout + r.stderr
    return r.stdout


def test_example_python_controller():
    out = run_example("examples/python_controller.py", "scenarios/paper.ini", "30")
    line = [x for x in out.splitlines() if x.startswith("python_controller:")][0]
    a, b = line.split("TTS ")[1].split(" veh*h")[0], line.split(", ")[1].split(" with")[0]
    assert a == b


def test_example_parallel_batch():
    out = run_example("examples/parallel_batch.py", "2", "1")
    rows = [x for x in out.splitlines() if "(process " in x]
    assert len(rows) == 2  # seed 1, cases none and adaptive
    pids = {x.split("(process ")[1].rstrip(")") for x in rows}
    assert len(pids) == 2  # one process per SUMO run
    assert "case none: mean delay ratio 1.0000" in out


def test_example_train_cem_small():
    """The training example end to end, made small: one CEM iteration on
    0.2 h of the CTM, evaluated on two CTM draws and one SUMO draw."""
    import json
    out = os.path.join(os.environ.get("TMPDIR", "/tmp"), f"train_cem_{os.getpid()}.json")
    try:
        text = run_example("examples/train_cem.py", "--iters", "1", "--pop", "4",
                           "--train-draws", "1", "--eval-ctm", "2", "--eval-sumo", "1",
                           "--set", "duration_h=0.2", "--set", "wave_start_max_h=0.1",
                           "--json", out)
        got = json.load(open(out))
    finally:
        if os.path.exists(out):
            os.unlink(out)
    assert "trained in" in text and "| ctm | 2 |" in text and "| sumo | 1 |" in text
    assert [r["seed"] for r in got["rows"]] == [7301, 7302, 7301]
    for r in got["rows"]:
        # the paper's law and the policy both between the draw without waves and a bound
        assert r["tts_free"] < r["tts_paper"] and r["tts_free"] < r["tts_policy"]
    ctm = got["rows"][0]  # the paper's law on the CTM is the built-in run of that draw
    import cavsim
    ref = cavsim.run("sumo_fit", seed=7301, overrides={"duration_h": 0.2,
                                                       "wave_start_max_h": 0.1})
    assert ctm["tts_paper"] == ref["tts_veh_h"] and ctm["tts_none"] == ref["tts_unc_veh_h"]
