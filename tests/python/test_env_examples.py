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
