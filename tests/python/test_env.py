"""test_env.py - the Gymnasium environment (cavsim.env) and the per-actuator
view (cavsim.multi): the conformance checks of cavsim.check (what
gymnasium's check_env and PettingZoo's parallel_api_test do) with and
without gymnasium on the path (a stub: gymnasium is not installable here),
seeding, fixed action slots, checked actions, the rewards, the last
observation, and each actuator's local view on the CTM and on SUMO."""
import json
import os
import subprocess
import sys

import numpy as np
import pytest

from conftest import ROOT
import cavsim
import cavsim.env
import cavsim.multi
from cavsim.check import check_env, check_parallel_env

STUB = os.path.join(ROOT, "tests", "python", "stub_gymnasium")
SUMO_SHORT = {"duration_h": 0.1, "wave_start_max_h": 0.05}

CONFORMANCE = r"""
import json, sys
if sys.argv[1] == "without":
    sys.modules["gymnasium"] = None  # import gymnasium fails, as on Debian 12
import cavsim.env, cavsim.multi, cavsim.spaces
from cavsim.check import check_env, check_parallel_env
out = {"have": cavsim.spaces.HAVE_GYMNASIUM}
env = cavsim.env.CavsimEnv("short", max_actuators=16)
out["box"] = type(env.action_space).__module__ + "." + type(env.action_space).__name__
out["base"] = [c.__module__ + "." + c.__name__ for c in type(env).__mro__]
out["steps"] = check_env(env)
out["slots_steps"] = check_env(cavsim.env.CavsimEnv("short", max_actuators=16,
                                                     observation="slots"))
out["dict"] = type(cavsim.env.CavsimEnv("short", observation="slots").observation_space).__module__
out["parallel_steps"] = check_parallel_env(cavsim.multi.CavsimParallelEnv("short"))
if out["have"]:
    import gymnasium
    out["registered"] = "cavsim/Cavsim-v0" in gymnasium.registry
    out["made"] = type(gymnasium.make("cavsim/Cavsim-v0", scenario="short")).__name__
print(json.dumps(out))
"""


def conformance(mode):
    env = dict(os.environ)
    if mode == "with":
        env["PYTHONPATH"] = os.pathsep.join([STUB, os.path.join(ROOT, "python")])
    else:
        env["PYTHONPATH"] = os.path.join(ROOT, "python")
    r = subprocess.run([sys.executable, "-c", CONFORMANCE, mode], cwd=ROOT, env=env,
                       capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr
    return json.loads(r.stdout.strip().splitlines()[-1])


def test_conformance_without_gymnasium():
    got = conformance("without")
    assert got["have"] is False
    assert got["box"] == "cavsim.spaces.Box" and got["dict"] == "cavsim.spaces"
    assert "cavsim.spaces.Env" in got["base"]
    assert got["steps"] == got["slots_steps"] == 200  # short.ini: 0.2 h of 3.6 s
    assert got["parallel_steps"] > 0


def test_conformance_with_gymnasium_stub():
    got = conformance("with")
    assert got["have"] is True
    assert got["box"] == "gymnasium.spaces.Box" and got["dict"] == "gymnasium.spaces"
    assert "gymnasium.Env" in got["base"]
    assert got["registered"] and got["made"] == "CavsimEnv"
    assert got["steps"] == got["slots_steps"] == 200
    assert got["parallel_steps"] > 0


def episode(env, action=None, **reset):
    obs, info = env.reset(**reset)
    total, n = 0.0, 0
    while True:
        obs, r, term, trunc, info = env.step(action)
        total, n = total + r, n + 1
        assert not term
        if getattr(env, "reward_fn", None) is cavsim.env.REWARDS["tts"]:
            assert r <= 0.0  # -dTTS: a step never lowers the TTS so far
        if trunc:
            return obs, info, total, n


def test_return_is_minus_tts_and_the_last_observation_is_real():
    env = cavsim.env.CavsimEnv("scenarios/short.ini")
    obs, info = env.reset(seed=3)
    assert obs.shape == (20,) and info["t_s"] == 0.0  # one density a cell, at t = 0
    obs, info, total, n = episode(env, seed=3)
    assert n == 200 and info["t_s"] == pytest.approx(720.0)  # t = duration_h, not the step before
    assert np.array_equal(obs, np.clip(env.sim.estimate, 0, env.rho_max))
    assert info["slots"].shape == (64,) and info["draw_seed"] == 3
    built_in = cavsim.run("scenarios/short.ini", seed=3, case="adaptive")["tts_veh_h"]
    assert env.sim.result()["tts_veh_h"] == built_in  # no action: the built-in controller
    assert total == pytest.approx(-built_in, rel=1e-12)  # the return telescopes to -TTS
    with pytest.raises(cavsim.CavsimError, match="episode is over"):
        env.step(None)
    env.close()


def test_reset_without_seed_draws_fresh_episodes():
    env = cavsim.env.CavsimEnv("short")
    env.reset(seed=5)
    seeds = [env.reset()[1]["draw_seed"] for _ in range(4)]
    assert len(set(seeds)) == 4 and 5 not in seeds
    returns = {round(episode(env)[2], 9) for _ in range(3)}
    assert len(returns) == 3  # three different draws, not one episode replayed
    twin = cavsim.env.CavsimEnv("short")
    twin.reset(seed=5)
    assert [twin.reset()[1]["draw_seed"] for _ in range(4)] == seeds  # the env's own generator
    a, b = cavsim.env.CavsimEnv("short"), cavsim.env.CavsimEnv("short")
    assert a.reset()[1]["draw_seed"] != b.reset()[1]["draw_seed"]  # unseeded: entropy
    assert env.reset(options={"draw_seed": 3})[1]["draw_seed"] == 3


def test_slots_are_fixed_while_an_actuator_is_on_the_road():
    env = cavsim.env.CavsimEnv("paper", max_actuators=32)
    obs, info = env.reset(seed=30)
    holder, changes, left = {}, 0, 0
    while True:
        slots, mask = info["slots"], info["action_mask"]
        assert np.array_equal(mask, slots >= 0)
        assert sorted(slots[mask].tolist()) == sorted(info["actuators"])
        for k in np.flatnonzero(mask):
            cid = int(slots[k])
            if cid in holder:
                assert holder[cid] == k, f"actuator {cid} moved from slot {holder[cid]} to {k}"
            holder[cid] = int(k)
        for cid in [c for c in holder if c not in info["actuators"]]:
            del holder[cid]
            left += 1
        # the lowest free slot on entry: the occupied slots never leave a gap below a new one
        obs, r, term, trunc, info = env.step(None)
        changes += int(not np.array_equal(slots, info["slots"]))
        if trunc:
            break
    assert changes > 10 and left > 10  # actuators came and went, so the check had work


def test_actions_are_checked_and_a_refused_one_changes_nothing():
    over = {"p_probe": 0, "p_actuator": 1}
    env = cavsim.env.CavsimEnv("short", overrides=over, max_actuators=16)
    twin = cavsim.env.CavsimEnv("short", overrides=over, max_actuators=16)
    env.reset(seed=3)
    twin.reset(seed=3)
    for _ in range(5):
        env.step(None)
        twin.step(None)
    for bad, msg in ((np.full((2, 2), 50.0), r"shape \(2, 2\)"),
                     (np.full(17, 50.0), r"shape \(17,\)"),
                     (np.full(16, -1.0), "slot 0: speed -1.0 outside"),
                     (np.full(16, 101.0), "outside \\[0, 100"),
                     (["fast"] * 16, "dtype"),
                     ({123456: 50.0}, "CAV 123456 is not an actuator on the road")):
        with pytest.raises(ValueError, match=msg):
            env.step(bad)
    a, _, _, _, ia = env.step(None)
    b, _, _, _, ib = twin.step(None)
    assert np.array_equal(a, b) and ia["t_s"] == ib["t_s"]  # nothing was applied


def test_actions_slow_the_actuators_by_slot_and_by_id():
    env = cavsim.env.CavsimEnv("short", overrides={"p_probe": 0, "p_actuator": 1},
                               max_actuators=16, full_info=True)
    obs, info = env.reset(seed=3)
    for _ in range(20):
        obs, r, term, trunc, info = env.step(np.full(16, 40.0))
    acts = info["cavs"][info["cavs"].type == 2]
    assert len(acts) > 0
    assert np.all(acts.u_kmh == 40.0) and np.all(acts.v_kmh <= 40.0 + 1e-9)
    a = np.full(16, np.nan)  # NaN: the built-in controller for the others
    first = int(np.flatnonzero(info["action_mask"])[0])
    a[first] = 30.0
    obs, r, term, trunc, info = env.step(a)
    cavs = info["cavs"]
    assert cavs.u_kmh[cavs.id == info["slots"][first]][0] == 30.0
    cid = info["actuators"][-1]
    obs, r, term, trunc, info = env.step({cid: 25.0})
    assert info["cavs"].u_kmh[info["cavs"].id == cid][0] == 25.0


def test_observation_slots_hold_each_actuator():
    env = cavsim.env.CavsimEnv("paper", max_actuators=32, observation="slots")
    obs, info = env.reset(seed=30)
    for _ in range(300):
        obs, r, term, trunc, info = env.step(None)
    cavs = env.sim.cavs
    for k in np.flatnonzero(obs["mask"]):
        c = cavs[cavs.id == info["slots"][k]][0]
        assert np.allclose(obs["actuators"][k], [c.y_km, c.v_kmh, c.u_kmh])
    assert np.all(obs["actuators"][obs["mask"] == 0] == 0.0)
    assert obs in env.observation_space


def test_rewards_speed_variance_and_a_function():
    env = cavsim.env.CavsimEnv("short", reward="speed_variance")
    env.reset(seed=3)
    for _ in range(30):
        obs, r, term, trunc, info = env.step(None)
    v = env.sim.cavs.v_kmh
    assert r == pytest.approx(-np.var(v) * 3.6 / 3600.0, rel=1e-12) and r < 0
    seen = []
    env = cavsim.env.CavsimEnv("short", reward=lambda prev, now: seen.append((prev, now)) or 1.5)
    env.reset(seed=3)
    obs, r, *_ = env.step(None)
    assert r == 1.5 and seen[0][0].t_s == 0.0 and seen[0][1].t_s == pytest.approx(3.6)
    with pytest.raises(ValueError, match="the CTM has no emission model"):
        cavsim.env.CavsimEnv("short", reward="fuel")
    with pytest.raises(ValueError, match="is not one of"):
        cavsim.env.CavsimEnv("short", reward="happiness")


SUMO_FUEL = r"""
import json, sys
import cavsim.env
env = cavsim.env.CavsimEnv("short", plant="sumo", reward="fuel",
                           overrides=json.loads(sys.argv[1]))
obs, info = env.reset(seed=3)
total = 0.0
while True:
    obs, r, term, trunc, info = env.step(None)
    assert r <= 0.0
    total += r
    if trunc:
        break
print(json.dumps({"total": total, "fuel": env.sim.result()["fuel_kg"]}))
"""


def test_fuel_reward_on_sumo_sums_to_the_runs_fuel():
    env = dict(os.environ, PYTHONPATH=os.path.join(ROOT, "python"))
    r = subprocess.run([sys.executable, "-c", SUMO_FUEL, json.dumps(SUMO_SHORT)], cwd=ROOT,
                       env=env, capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr
    got = json.loads(r.stdout.strip().splitlines()[-1])
    assert got["fuel"] > 0 and got["total"] == pytest.approx(-got["fuel"], rel=1e-9)


def test_per_actuator_view_on_the_ctm():
    env = cavsim.multi.CavsimParallelEnv("paper", window_cells=4)
    obs, infos = env.reset(seed=30)
    cell_km, n_cells = env.cell_km, env.n_cells
    seen, gone, total, steps = set(), set(), 0.0, 0
    while env.agents:
        seen |= set(env.agents)
        obs, rew, term, trunc, infos = env.step({})
        total += next(iter(rew.values()))
        steps += 1
        gone |= {a for a, t in term.items() if t}
        assert not (gone & set(env.agents)), "a departed actuator came back"
        if steps == 400:  # every live agent's view against the state, derived here
            cavs, est = env.sim.cavs, env.sim.estimate
            for a in env.agents:
                c = cavs[cavs.id == int(a[4:])][0]
                assert c.type == 2
                i = min(int(c.y_km / cell_km), n_cells - 1)
                window = [est[min(i + k, n_cells - 1)] for k in range(4)]
                assert np.allclose(obs[a], [c.v_kmh, c.y_km, 500.0, 0.0, 0.0] + window)
    assert len(seen) > 20 and len(gone) > 10  # actuators entered and left during the hour
    assert seen <= set(env.possible_agents)
    assert total == pytest.approx(-cavsim.run("paper", seed=30)["tts_veh_h"], rel=1e-12)


SUMO_MULTI = r"""
import json, sys
import numpy as np
import cavsim.multi
from cavsim.check import check_parallel_env
env = cavsim.multi.CavsimParallelEnv("short", plant="sumo", overrides=json.loads(sys.argv[1]))
obs, infos = env.reset(seed=3)
leaders, checked, seen = 0, 0, set()
while env.agents:
    seen |= set(env.agents)
    cavs = env.sim.cavs
    gap, lead = env.sim.cav_gaps
    for a in env.agents:
        k = int(np.flatnonzero(cavs.id == int(a[4:]))[0])
        o = obs[a]
        assert o[0] == cavs.v_kmh[k] and o[1] == cavs.y_km[k]
        if np.isfinite(gap[k]):
            leaders += 1
            assert o[4] == 1.0 and o[2] == min(gap[k], 500.0) and o[3] == lead[k]
        checked += 1
    obs, rew, term, trunc, infos = env.step({a: np.array([60.0]) for a in env.agents})
print(json.dumps({"leaders": leaders, "checked": checked, "seen": len(seen),
                  "parallel": check_parallel_env(env, resets=1)}))
"""


def test_per_actuator_view_on_sumo():
    env = dict(os.environ, PYTHONPATH=os.path.join(ROOT, "python"))
    r = subprocess.run([sys.executable, "-c", SUMO_MULTI, json.dumps(SUMO_SHORT)], cwd=ROOT,
                       env=env, capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr
    got = json.loads(r.stdout.strip().splitlines()[-1])
    assert got["seen"] >= 2 and got["checked"] > 50
    assert got["leaders"] > 0.5 * got["checked"]  # SUMO reads the gaps of actuators with a leader
    assert got["parallel"] > 0


def test_multi_refuses_actions_for_absent_agents():
    env = cavsim.multi.CavsimParallelEnv("short")
    env.reset(seed=3)
    with pytest.raises(ValueError, match="not on the road"):
        env.step({"cav_99999": np.array([50.0])})
    a = env.agents[0]
    with pytest.raises(ValueError, match=r"shape \(2, 2\)"):
        env.step({a: np.zeros((2, 2))})
    with pytest.raises(ValueError, match="outside"):
        env.step({a: np.array([-3.0])})
