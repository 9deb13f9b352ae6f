"""test_rules.py - the Python package as careless or hostile callers use it
(issue 31): every call on a closed handle and with bad arguments raises
CavsimError; ids, seeds and text are checked (no wrap-around, no cut at a
NUL); one handle shared by threads never crashes; Ctrl-C stops run();
a user's directory is not written into; a refused reset keeps the result
before it; 1000 runs hold no growing memory."""
import os
import signal
import subprocess
import sys
import textwrap
import time

import numpy as np
import pytest

from conftest import ROOT
import cavsim
from cavsim import CavsimError

SHORT = "scenarios/short.ini"


def on_road(sim, want_type):
    """Step until a CAV of want_type is on the first km of the road (so
    that it is still there a few steps later); its id."""
    while not sim.done:
        c = sim.cavs
        hit = c.id[(c.type == want_type) & (c.y_km < 1.0)]
        if len(hit):
            return int(hit[0])
        sim.step()
    pytest.fail(f"no CAV of type {want_type} in the run")


# ---- the NULL/misuse table: every method and property --------------------

EVERY_CALL = [
    ("reset", lambda s: s.reset()),
    ("step", lambda s: s.step()),
    ("run", lambda s: s.run()),
    ("command", lambda s: s.command([], [])),
    ("result", lambda s: s.result()),
    ("result_text", lambda s: s.result_text()),
    ("param", lambda s: s.param("v_kmh")),
    ("n_cells", lambda s: s.n_cells),
    ("n_steps", lambda s: s.n_steps),
    ("step_index", lambda s: s.step_index),
    ("t_s", lambda s: s.t_s),
    ("tts_veh_h", lambda s: s.tts_veh_h),
    ("done", lambda s: s.done),
    ("density", lambda s: s.density),
    ("estimate", lambda s: s.estimate),
    ("measured", lambda s: s.measured),
    ("cavs", lambda s: s.cavs),
    ("waves", lambda s: s.waves),
]


@pytest.mark.parametrize("name,call", EVERY_CALL, ids=[n for n, _ in EVERY_CALL])
def test_every_call_on_a_closed_simulation(name, call):
    sim = cavsim.Simulation(SHORT)
    sim.close()
    with pytest.raises(CavsimError, match="closed") as e:
        call(sim)
    assert e.value.code == -7  # CAVSIM_EMISUSE
    sim.close()  # a second close does nothing


NEEDS_A_RUN = ["step", "run", "result", "result_text", "step_index", "t_s", "tts_veh_h",
               "done", "density", "estimate", "measured", "cavs", "waves"]


@pytest.mark.parametrize("name", NEEDS_A_RUN)
def test_every_state_call_before_a_run_says_why(name):
    """Finding 16: done, cav_count, wave_count... fail with a message."""
    call = dict(EVERY_CALL)[name]
    with cavsim.Simulation(SHORT) as sim:
        with pytest.raises(CavsimError, match="reset") as e:
            call(sim)
        assert e.value.code == -7


def test_no_stale_message_after_a_finished_run():
    with cavsim.Simulation(SHORT) as sim:
        with pytest.raises(CavsimError, match="nothing"):
            sim.param("nothing")
        sim.reset(seed=3)
        sim.run()
        assert sim.done
        with pytest.raises(CavsimError) as e:
            sim.cavs
        assert "finished" in str(e.value) and "nothing" not in str(e.value)


BAD_SEEDS = [1.5, 2.0, True, "3", -1, 2**64 - 1, 2**64, [3]]


@pytest.mark.parametrize("seed", BAD_SEEDS, ids=[repr(s) for s in BAD_SEEDS])
def test_reset_refuses_seeds_that_are_not_whole(seed):
    with cavsim.Simulation(SHORT) as sim:
        with pytest.raises(CavsimError, match="seed"):
            sim.reset(seed=seed)


def test_numpy_and_large_seeds_are_whole():
    with cavsim.Simulation(SHORT) as sim:
        sim.reset(seed=np.uint64(2**64 - 2))
        assert sim.run()["seed"] == 2**64 - 2
        sim.reset(seed=np.int32(3))
        assert sim.run()["seed"] == 3


def test_plant_none_is_the_ctm_and_param_none_is_refused():
    with cavsim.Simulation(SHORT, plant=None) as sim:
        assert sim.plant == "ctm"
        with pytest.raises(CavsimError) as e:
            sim.param(None)
        assert e.value.code == -7 and "param" in str(e.value)
        with pytest.raises(CavsimError, match="expected a string"):
            sim.param(3)
    with pytest.raises(CavsimError, match="expected a string"):
        cavsim.Simulation(SHORT, plant=3)


BAD_IDS = [([2**32], "out of range"), ([-1], "out of range"), ([1.9], "whole number"),
           ([2.0], "whole number"), (["3"], "whole number"), ("3", "expected numbers"),
           ([True], "whole number"), ([[1, 2]], "shape")]


@pytest.mark.parametrize("ids,why", BAD_IDS, ids=[repr(i) for i, _ in BAD_IDS])
def test_command_refuses_ids_that_are_not_cav_ids(ids, why):
    """Finding 9: no int32 wrap, no truncation, no string, no bool."""
    with cavsim.Simulation(SHORT, overrides={"p_probe": 0, "p_actuator": 1}) as sim:
        sim.reset(seed=5, case="full")
        a = on_road(sim, 2)
        u_before = sim.cavs.u_kmh.copy()
        n = 2 if isinstance(ids, list) and ids and isinstance(ids[0], list) else 1
        with pytest.raises(CavsimError, match=why):
            sim.command(ids, [33.0] * n)
        sim.command([a], [33.0])  # a good one still works
        assert np.array_equal(sim.cavs.u_kmh, u_before)  # nothing set by the refusal


def test_command_refuses_duplicates_and_bad_speeds():
    with cavsim.Simulation(SHORT, overrides={"p_probe": 0, "p_actuator": 1}) as sim:
        sim.reset(seed=5, case="full")
        a = on_road(sim, 2)
        with pytest.raises(CavsimError, match=f"CAV {a} given twice"):
            sim.command([a, a], [40.0, 50.0])
        with pytest.raises(CavsimError, match="expected a number"):
            sim.command([a], ["40"])
        with pytest.raises(CavsimError, match="1 ids and 2 speeds"):
            sim.command([a], [40.0, 50.0])
        sim.command(np.array([a], dtype=np.int64), np.array([40.0]))
        sim.step()
        c = sim.cavs
        assert c.u_kmh[c.id == a][0] == 40.0


def test_commands_to_probes_refused_releases_accepted():
    """Finding 12: a probe is no bottleneck: it takes only a release."""
    with cavsim.Simulation(SHORT, overrides={"p_probe": 1, "p_actuator": 0}) as sim:
        sim.reset(seed=5, case="full")
        p = on_road(sim, 1)
        v = sim.param("v_kmh")
        with pytest.raises(CavsimError, match="a probe, not an actuator"):
            sim.command([p], [30.0])
        sim.command([p], [v])  # a release: changes nothing
        sim.step()
        c = sim.cavs
        assert c.u_kmh[c.id == p][0] == v


NUL_PLACES = [
    ("scenario text", lambda t: cavsim.Simulation(t + "\n\0[fd]\nsigma = 35\n")),
    ("scenario path", lambda t: cavsim.Simulation("scenarios/short.ini\0.txt")),
    ("override value", lambda t: cavsim.Simulation(SHORT, overrides={"sigma": "35\0x"})),
    ("override key", lambda t: cavsim.Simulation(SHORT, overrides={"sig\0ma": 35})),
    ("plant", lambda t: cavsim.Simulation(SHORT, plant="sumo\0x")),
    ("plant option", lambda t: cavsim.Simulation(SHORT, plant="sumo",
                                                 plant_options={"sumo-step": "0.2\0"})),
    ("out", lambda t: cavsim.Simulation(SHORT, out="/tmp/x\0y")),
    ("case", lambda t: cavsim.Simulation(SHORT).reset(case="adaptive\0none")),
    ("controller", lambda t: cavsim.Simulation(SHORT).reset(controller="paper\0x")),
    ("param", lambda t: cavsim.Simulation(SHORT).param("v_kmh\0x")),
]


@pytest.mark.parametrize("where,call", NUL_PLACES, ids=[w for w, _ in NUL_PLACES])
def test_embedded_nul_refused(where, call):
    """Finding 10: a NUL would cut the text there (sigma 40 instead of 35)."""
    with open(os.path.join(ROOT, SHORT)) as f:
        text = f.read()
    with pytest.raises(CavsimError, match="NUL"):
        call(text)


def test_nul_text_would_have_run_with_the_text_before_it():
    """The control of the test above: the text before the NUL is a whole
    scenario, so a C string cut there runs (sigma 40, not 35)."""
    with open(os.path.join(ROOT, SHORT)) as f:
        text = f.read()
    with cavsim.Simulation(text + "\n") as sim:
        assert sim.param("sigma") == 40.0
    with cavsim.Simulation(text + "\n[fd]\nsigma = 35\n") as sim:
        assert sim.param("sigma") == 35.0


def test_refused_reset_keeps_the_previous_result():
    with cavsim.Simulation(SHORT) as sim:
        sim.reset(seed=3, case="none")
        sim.run()
        first = sim.result_text()
        with pytest.raises(CavsimError, match="sideways"):
            sim.reset(seed=4, case="sideways")
        with pytest.raises(CavsimError, match="seed"):
            sim.reset(seed=1.5)
        with pytest.raises(CavsimError, match="nobody"):
            sim.reset(seed=4, controller="nobody")
        assert sim.done and sim.result_text() == first


def test_out_into_a_users_directory_is_refused(tmp_path):
    mine = tmp_path / "mine"
    mine.mkdir()
    (mine / "density.csv").write_text("my own data\n")
    (mine / "notes.txt").write_text("notes\n")
    with pytest.raises(CavsimError, match="it holds notes.txt"):
        cavsim.run(SHORT, seed=3, out=mine)
    assert (mine / "density.csv").read_text() == "my own data\n"
    assert sorted(p.name for p in mine.iterdir()) == ["density.csv", "notes.txt"]
    # an earlier run's directory is taken again, a new one made
    cavsim.run(SHORT, seed=3, out=tmp_path / "r")
    cavsim.run(SHORT, seed=4, out=tmp_path / "r")
    assert "seed=4" in (tmp_path / "r" / "summary.csv").read_text()


def test_plant_and_out_fixed_once_a_run_exists():
    """Finding 11 through the package (the library refuses)."""
    with cavsim.Simulation(SHORT) as sim:
        sim.reset(seed=3)
        for fn, args in ((cavsim._lib.lib.cavsim_set_output_dir, (b"/tmp/nowhere",)),
                         (cavsim._lib.lib.cavsim_set_plant, (b"sumo", None, 0))):
            assert fn(sim._h, *args) == -7
            assert b"fixed while a run is in progress" in cavsim._lib.lib.cavsim_errmsg(sim._h)
    assert not os.path.exists("/tmp/nowhere")


THREADS = r"""
import sys, threading, time
sys.path.insert(0, "python")
import cavsim
sim = cavsim.Simulation("scenarios/short.ini", overrides={"p_probe": 0.5, "p_actuator": 0.5})
sim.reset(seed=1)
stop = time.time() + float(sys.argv[1])
reads = [0]
def reader():
    while time.time() < stop:
        try:
            c, w, d, e = sim.cavs, sim.waves, sim.density, sim.estimate
            assert len(d) == len(e) == 20 and (len(c) == 0 or c.y_km.max() < 2.0)
            reads[0] += 1
        except cavsim.CavsimError:
            pass
t = [threading.Thread(target=reader) for _ in range(3)]
[x.start() for x in t]
runs = 0
while time.time() < stop:
    sim.reset(seed=runs % 7)
    sim.step()
    runs += 1
[x.join() for x in t]
sim.close()
print("ok", runs, reads[0])
"""


def test_one_handle_in_four_threads_never_crashes():
    """Finding 5: readers in sim.cavs while another thread resets (rc 139
    in 3 of 12 runs on 20bdce4; without the package's lock this script
    crashes in about half of its runs)."""
    for _ in range(6):
        r = subprocess.run([sys.executable, "-c", THREADS, "1.5"], cwd=ROOT,
                           capture_output=True, text=True, timeout=120)
        assert r.returncode == 0, (r.returncode, r.stderr[-2000:])
        ok, runs, reads = r.stdout.split()
        assert ok == "ok" and int(runs) > 0 and int(reads) > 0


CTRL_C = r"""
import sys, time
sys.path.insert(0, "python")
import cavsim
sim = cavsim.Simulation("scenarios/short.ini", overrides={"duration_h": 600, "road_km": 40})
sim.reset(seed=1, case="none")
print("running", flush=True)
try:
    sim.run()
    print("finished")
except KeyboardInterrupt as e:
    print("interrupted:", e)
    print("at step", sim.step_index, "of", sim.n_steps)
    try:
        sim.step()
    except cavsim.CavsimError as e2:
        print("after:", e2)
"""


def test_ctrl_c_stops_run_at_the_next_step():
    """Finding 19: Ctrl-C in run() waited for the end of the run (then
    raised KeyboardInterrupt).  Here it stops the run where it is."""
    p = subprocess.Popen([sys.executable, "-c", CTRL_C], cwd=ROOT, stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, text=True)
    assert p.stdout.readline().strip() == "running"
    time.sleep(0.3)
    p.send_signal(signal.SIGINT)
    out, err = p.communicate(timeout=300)
    assert p.returncode == 0, err
    assert "interrupted: interrupted by signal 2" in out, out
    at, n = (int(v) for v in out.split("at step ")[1].split()[::2][:2])
    assert 0 < at < n // 2, out  # 600 h of 400 cells: 600 000 steps (about 4 s), stopped early
    assert "after: the run" in out  # the run is over

RSS = r"""
import sys, resource
sys.path.insert(0, "python")
import cavsim
def rss_kb():
    with open("/proc/self/status") as f:
        for line in f:
            if line.startswith("VmRSS:"):
                return int(line.split()[1])
for k in range(100):
    cavsim.run("scenarios/short.ini", seed=k, overrides={"duration_h": 0.05,
                                                         "wave_start_max_h": 0.05})
before = rss_kb()
for k in range(int(sys.argv[1])):
    cavsim.run("scenarios/short.ini", seed=k, overrides={"duration_h": 0.05,
                                                         "wave_start_max_h": 0.05})
print(before, rss_kb())
"""


def test_1000_runs_hold_no_memory():
    """Finding 15: each finished run left its result row (~53 KB)."""
    r = subprocess.run([sys.executable, "-c", RSS, "1000"], cwd=ROOT, capture_output=True,
                       text=True, timeout=600)
    assert r.returncode == 0, r.stderr
    before, after = map(int, r.stdout.split())
    print(f"RSS {before} kB after 100 runs, {after} kB after 1000 more")
    assert after - before < 4096, f"1000 runs grew RSS by {after - before} kB"


def test_strerror_of_every_code():
    lib = cavsim._lib.lib
    names = {c: lib.cavsim_strerror(c).decode() for c in (0, -1, -2, -3, -4, -5, -7, -8)}
    assert len(set(names.values())) == len(names)
    assert names[-8] == "interrupted"
    assert lib.cavsim_strerror(-6).decode() == "unknown code"
