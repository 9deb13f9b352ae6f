"""test_plugin.py - a controller plug-in (the one-file fixture
tests/plugins/hold.c, built as build/tests/plugins/hold.so) loaded from
Python with cavsim.load_plugin: its name and key are then the scenario's,
a run holds every actuator at hold_kmh, reset takes its variants, and a bad
value is refused with the line.  By hand: on a road without waves the CTM
lets a CAV drive at V = 100 km/h, so an actuator commanded hold_kmh < V
drives at exactly hold_kmh once the command has reached it (from the step
after it is first seen)."""
import os

import pytest

import cavsim
from conftest import ROOT, BUILD

HOLD = os.path.join(ROOT, BUILD, "tests", "plugins", "hold.so")
TEXT = """[scenario]
name = pyhold
[road]
road_km = 2
cell_km = 0.1
step_s = 3.6
duration_h = 0.1
[waves]
waves_min = 0
waves_max = 0
wave_start_max_h = 0.05
[control]
controller = hold
[hold]
hold_kmh = 30
"""


@pytest.fixture(scope="module", autouse=True)
def hold_loaded():
    cavsim.load_plugin(HOLD)  # once per process: the registry keeps it
    # a second load: its name is taken, said in one message
    with pytest.raises(cavsim.CavsimError, match="'hold' is already registered"):
        cavsim.load_plugin(HOLD)


def held_speeds(sim):
    """(u_kmh, v_kmh) of every actuator at every step after its first."""
    seen, pairs = set(), []
    while not sim.done:
        sim.step()
        for c in sim.cavs:
            if c["type"] != 2:
                continue
            if c["id"] in seen:
                pairs.append((c["u_kmh"], c["v_kmh"]))
            seen.add(int(c["id"]))
    return pairs


def test_a_run_holds_every_actuator():
    with cavsim.Simulation(TEXT) as sim:
        assert sim.param("hold_kmh") == 30.0
        sim.reset(seed=7, case="full")
        pairs = held_speeds(sim)
        assert len(pairs) > 50
        assert all(u == 30.0 and abs(v - 30.0) < 1e-9 for u, v in pairs)
        # a variant, as a sweep lists it
        sim.reset(seed=7, case="full", controller="hold+hold_kmh=20")
        assert sim.param("hold_kmh") == 20.0
        assert all(u == 20.0 and abs(v - 20.0) < 1e-9 for u, v in held_speeds(sim))


def test_bad_values_are_refused():
    with pytest.raises(cavsim.CavsimError, match=r"<text>:15: hold_kmh: hold_kmh \(-2\) must be in \(0, 250\]"):
        cavsim.Simulation(TEXT.replace("hold_kmh = 30", "hold_kmh = -2"))
    with pytest.raises(cavsim.CavsimError, match="hold_kmh must be below|must be below v_kmh"):
        cavsim.Simulation(TEXT, overrides={"hold_kmh": 100})
    with pytest.raises(cavsim.CavsimError, match="cannot load"):
        cavsim.load_plugin(os.path.join(ROOT, BUILD, "no-such-plugin.so"))
    with pytest.raises(cavsim.CavsimError, match="NUL"):
        cavsim.load_plugin(HOLD + "\0x")
