"""test_traci.py - the traci backend from Python as the header promises
(include/cavsim.h, "Threads and processes"): several traci simulations in
one process, stepped in turn and in threads, each giving its run alone;
a fork's child that closes an inherited handle leaves the parent's SUMO
running; a stranger that takes the TraCI port before sumo binds it is never
talked to.  Real SUMO runs (about 4 s each)."""
import json
import os
import stat
import subprocess
import sys
import threading

import pytest

from conftest import ROOT
import cavsim

SHORT = "scenarios/short.ini"
DRAW = {"duration_h": 0.1, "wave_start_max_h": 0.05}
TRACI = {"sumo-backend": "traci"}


def alone(seed):
    return cavsim.run(SHORT, seed=seed, plant="sumo", overrides=DRAW,
                      plant_options=TRACI)["tts_veh_h"]


@pytest.fixture(scope="module")
def runs_alone():
    return {3: alone(3), 4: alone(4)}


def test_two_traci_handles_stepped_in_turn(runs_alone):
    a = cavsim.Simulation(SHORT, plant="sumo", overrides=DRAW, plant_options=TRACI)
    b = cavsim.Simulation(SHORT, plant="sumo", overrides=DRAW, plant_options=TRACI)
    a.reset(seed=3)
    b.reset(seed=4)
    while not (a.done and b.done):
        for s in (a, b):
            if not s.done:
                s.step()
    ra, rb = a.result()["tts_veh_h"], b.result()["tts_veh_h"]
    a.close()
    # the second runs on after the first is closed (its connection alone is gone)
    b.reset(seed=3)
    rb3 = b.run()["tts_veh_h"]
    b.close()
    assert (ra, rb, rb3) == (runs_alone[3], runs_alone[4], runs_alone[3])
    assert runs_alone[3] != runs_alone[4]


def test_two_traci_handles_in_two_threads(runs_alone):
    out = {}

    def work(seed):
        try:
            out[seed] = alone(seed)
        except Exception as e:  # noqa: BLE001 (reported below)
            out[seed] = e

    t = [threading.Thread(target=work, args=(s,)) for s in (3, 4)]
    [x.start() for x in t]
    [x.join() for x in t]
    assert out == runs_alone


def test_second_libsumo_still_refused_the_docs_say_so():
    """The other way: libsumo holds one SUMO per process (test_api.py runs
    the refusal); the header says so, and that traci is the way."""
    with open(os.path.join(ROOT, "include", "cavsim.h")) as f:
        header = f.read()
    assert "libsumo holds one simulation per process" in header
    assert "any number of them work in one process" in header


FORK = r"""
import json, os, sys
sys.path.insert(0, "python")
import cavsim
sim = cavsim.Simulation("scenarios/short.ini", plant="sumo", overrides=json.loads(sys.argv[1]),
                        plant_options={"sumo-backend": "traci"})
sim.reset(seed=3)
for _ in range(10):
    sim.step()
pid = os.fork()
if pid == 0:
    code = 3
    try:
        sim.step()
    except cavsim.CavsimError as e:
        code = 0 if "inherited by fork" in str(e) else 4
    sim.close()
    os._exit(code)
_, st = os.waitpid(pid, 0)
print("child", os.waitstatus_to_exitcode(st))
print("tts", json.dumps(sim.run()["tts_veh_h"]))
"""


def test_fork_child_close_leaves_the_parents_sumo(runs_alone):
    """Finding 7: the child's close() shut down the parent's SUMO."""
    r = subprocess.run([sys.executable, "-c", FORK, json.dumps(DRAW)], cwd=ROOT,
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr[-2000:]
    assert "child 0" in r.stdout, r.stdout
    assert f"tts {json.dumps(runs_alone[3])}" in r.stdout


STRANGER = r"""
import os, socket, sys, time
s = socket.socket()
s.bind(("127.0.0.1", int(sys.argv[1])))
s.listen(4)
open(os.path.join(sys.argv[2], "ready"), "w").close()
s.settimeout(60)
try:
    while True:
        c, _ = s.accept()
        open(os.path.join(sys.argv[2], "talked"), "a").write("a client\n")
        c.close()
except OSError:
    pass
"""

WRAPPER = r"""#!/bin/bash
# sumo, but the first time a stranger takes its port first
port=""; prev=""
for a in "$@"; do [ "$prev" = "--remote-port" ] && port=$a; prev=$a; done
echo "$port" >> "$STRANGER_DIR/ports"
if [ ! -e "$STRANGER_DIR/taken" ]; then
    touch "$STRANGER_DIR/taken"
    /usr/bin/python3 "$STRANGER_DIR/stranger.py" "$port" "$STRANGER_DIR" &
    echo $! > "$STRANGER_DIR/stranger.pid"
    for i in $(seq 400); do [ -e "$STRANGER_DIR/ready" ] && break; sleep 0.025; done
fi
exec sumo "$@"
"""


def test_a_stranger_on_the_port_is_never_talked_to(tmp_path, runs_alone):
    """Finding 17: the port was found by binding port 0 and closing it; a
    process that took it before sumo got cavsim's connection."""
    (tmp_path / "stranger.py").write_text(STRANGER)
    wrapper = tmp_path / "sumo-wrapper"
    wrapper.write_text(WRAPPER)
    wrapper.chmod(wrapper.stat().st_mode | stat.S_IXUSR)
    env = dict(os.environ, STRANGER_DIR=str(tmp_path))
    code = ("import json, sys; sys.path.insert(0, 'python'); import cavsim; "
            "print(json.dumps(cavsim.run('scenarios/short.ini', seed=3, plant='sumo', "
            "overrides=json.loads(sys.argv[1]), plant_options={'sumo-backend': 'traci', "
            "'sumo-binary': sys.argv[2]})['tts_veh_h']))")
    try:
        r = subprocess.run([sys.executable, "-c", code, json.dumps(DRAW), str(wrapper)],
                           cwd=ROOT, env=env, capture_output=True, text=True, timeout=300)
    finally:
        pid_file = tmp_path / "stranger.pid"
        if pid_file.exists():
            try:
                os.kill(int(pid_file.read_text()), 9)
            except ProcessLookupError:
                pass
    ports = (tmp_path / "ports").read_text().split()
    assert (tmp_path / "ready").exists(), "the stranger never listened: the test tests nothing"
    assert not (tmp_path / "talked").exists(), "cavsim connected to the stranger"
    assert r.returncode == 0, r.stderr[-2000:]
    assert len(ports) == 2 and ports[0] != ports[1]  # sumo again, on another port
    assert float(r.stdout) == runs_alone[3]
