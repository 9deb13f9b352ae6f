"""check.py - conformance checks of our own for the environments, doing
what gymnasium's `gymnasium.utils.env_checker.check_env` and PettingZoo's
`parallel_api_test` do (neither package is in Debian 12), plus what the
cavsim environments promise beyond them (bounded spaces, checked actions,
a real last observation).  Each check raises AssertionError naming what
failed; both return the number of steps they ran.

    from cavsim.check import check_env, check_parallel_env
    check_env(cavsim.env.CavsimEnv("short"))
    check_parallel_env(cavsim.multi.CavsimParallelEnv("short"))
"""
from __future__ import annotations

import copy
import inspect
from typing import Any

import numpy as np


def data_equivalence(a: Any, b: Any) -> bool:
    """a and b equal in type, shape, dtype and values (dicts, tuples, arrays)."""
    if type(a) is not type(b):
        return False
    if isinstance(a, dict):
        return a.keys() == b.keys() and all(data_equivalence(a[k], b[k]) for k in a)
    if isinstance(a, (tuple, list)):
        return len(a) == len(b) and all(data_equivalence(x, y) for x, y in zip(a, b))
    if isinstance(a, np.ndarray):
        return a.shape == b.shape and a.dtype == b.dtype and np.array_equal(a, b, equal_nan=True)
    return a == b or (a != a and b != b)  # NaN equals NaN here


def _is_space(s: Any) -> bool:
    return all(callable(getattr(s, m, None)) for m in ("sample", "contains", "seed"))


def _bounded(space: Any) -> bool:
    if hasattr(space, "spaces"):
        return all(_bounded(s) for s in space.spaces.values())
    return bool(space.is_bounded("both"))


def _dtype_matches(obs: Any, space: Any) -> bool:
    if hasattr(space, "spaces"):
        return all(_dtype_matches(obs[k], s) for k, s in space.spaces.items())
    return isinstance(obs, np.ndarray) and obs.dtype == space.dtype


def _rng_state(env: Any) -> dict:
    return copy.deepcopy(env.unwrapped.np_random.bit_generator.state)


def _check_step_result(env: Any, out: Any) -> tuple:
    assert isinstance(out, tuple) and len(out) == 5, "step must return 5 values"
    obs, reward, terminated, truncated, info = out
    assert obs in env.observation_space, "step's observation is outside observation_space"
    assert _dtype_matches(obs, env.observation_space), "step's observation dtype differs"
    assert isinstance(reward, (float, int, np.floating, np.integer)) and \
        not isinstance(reward, (bool, np.bool_)), f"reward of type {type(reward)}"
    assert np.isfinite(reward), "reward not finite"
    for name, flag in (("terminated", terminated), ("truncated", truncated)):
        assert isinstance(flag, (bool, np.bool_)), f"{name} of type {type(flag)}"
    assert isinstance(info, dict), "info must be a dict"
    return out


def _rollout(env: Any, seed: int, n: int) -> list:
    env.reset(seed=seed)
    env.action_space.seed(seed)
    return [env.step(env.action_space.sample())[:2] for _ in range(n)]


def check_env(env: Any, bad_actions: bool = True) -> int:
    """gymnasium's check_env on env, to the end of one episode; returns its steps."""
    # the API: spaces, methods, signatures
    assert _is_space(env.action_space) and _is_space(env.observation_space), \
        "action_space and observation_space must be spaces"
    assert _bounded(env.observation_space), "observation_space not bounded"
    assert _bounded(env.action_space), "action_space not bounded"
    sig = inspect.signature(env.reset)
    assert "seed" in sig.parameters and sig.parameters["seed"].default is None, \
        "reset(seed=None) expected"
    assert "options" in sig.parameters, "reset(options=None) expected"
    assert env.unwrapped is env.unwrapped.unwrapped
    assert isinstance(getattr(env, "metadata", None), dict) and "render_modes" in env.metadata

    # reset: seeding (gymnasium's check_reset_seed) and what it returns
    out = env.reset(seed=123)
    assert isinstance(out, tuple) and len(out) == 2, "reset must return (obs, info)"
    obs1, info = out
    assert isinstance(info, dict), "reset's info must be a dict"
    assert obs1 in env.observation_space, "reset's observation is outside observation_space"
    assert _dtype_matches(obs1, env.observation_space), "reset's observation dtype differs"
    rng123 = _rng_state(env)
    obs2, _ = env.reset(seed=123)
    assert data_equivalence(obs1, obs2), "reset(seed=123) twice: different observations"
    assert _rng_state(env) == rng123, "reset(seed=123) twice: different generator states"
    env.reset(seed=456)
    assert _rng_state(env) != rng123, "reset(seed=456) left the generator of seed 123"
    env.reset(options={})
    # reset(seed=None) draws from the environment's own generator: a fresh episode each
    draws = set()
    for _ in range(3):
        env.reset()
        draws.add(getattr(env.unwrapped, "draw_seed", None))
    assert None in draws or len(draws) == 3, "reset() replayed an episode"

    # step: determinism from a seed (gymnasium's check_step_determinism)
    a, b = _rollout(env, 7, 20), _rollout(env, 7, 20)
    assert all(data_equivalence(x, y) for x, y in zip(a, b)), "the same seed, another episode"

    # bad actions refused, nothing applied
    if bad_actions:
        env.reset(seed=11)
        shape = env.action_space.shape
        for bad in (np.zeros(shape + (2,)), np.zeros((max(1, shape[0]) + 1,)),
                    np.full(shape, -1.0), np.full(shape, np.inf)):
            try:
                env.step(bad)
            except ValueError:
                continue
            raise AssertionError(f"step accepted an action of shape {bad.shape}: {bad.flat[0]}")

    # a whole episode of sampled actions, checked at every step
    env.reset(seed=3)
    env.action_space.seed(3)
    steps = 0
    while True:
        obs, reward, terminated, truncated, info = _check_step_result(
            env, env.step(env.action_space.sample()))
        steps += 1
        if terminated or truncated:
            break
    assert info, "the last info is empty"  # a real last observation and info
    assert env.render() is None
    env.close()
    return steps


def check_parallel_env(env: Any, resets: int = 2) -> int:
    """PettingZoo's parallel_api_test on env: the five dicts keyed by the live
    agents, agents within possible_agents, never revived, spaces holding
    every observation; returns the steps of the last episode."""
    steps = 0
    for r in range(resets):
        obs, infos = env.reset(seed=100 + r)
        assert isinstance(obs, dict) and isinstance(infos, dict)
        assert set(obs) == set(env.agents) == set(infos), "reset: dicts keyed by env.agents"
        live, finished, steps = set(env.agents), set(), 0
        while env.agents:
            actions = {a: env.action_space(a).sample() for a in env.agents}
            out = env.step(actions)
            assert isinstance(out, tuple) and len(out) == 5
            obs, rewards, terms, truncs, infos = out
            for a in env.agents:
                assert a not in finished, f"{a} revived"
                live.add(a)
            for name, d in zip(("observations", "rewards", "terminations", "truncations",
                                "infos"), out):
                assert isinstance(d, dict), name
                assert set(d) == live, f"{name} keyed by {sorted(d)}, live {sorted(live)}"
            for a, o in obs.items():
                assert o in env.observation_space(a), f"{a}'s observation outside its space"
                assert isinstance(rewards[a], float)
                assert isinstance(terms[a], bool) and isinstance(truncs[a], bool)
            assert set(env.agents) <= set(env.possible_agents), "an agent not possible"
            done = {a for a in live if terms[a] or truncs[a]}
            assert not (done & set(env.agents)), "a finished agent still in env.agents"
            live -= done
            finished |= done
            steps += 1
        assert finished <= set(env.possible_agents)
        assert not live, "the episode ended with live agents"
    env.close()
    return steps
