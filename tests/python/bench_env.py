#!/usr/bin/python3
"""bench_env.py - the environments' speed on the CTM (scenarios/paper.ini,
one hour of 3.6 s steps, seed 30), one process on one core:
  - cavsim.env.CavsimEnv, flat: steps per second with no action (the
    built-in controller) and with a sampled action every step;
  - cavsim.multi.CavsimParallelEnv, per actuator: steps per second with no
    actions and with a speed for every agent;
  - examples/train_cem.py: training episodes per second (one CTM hour of
    sumo_fit.ini under the threshold policy, every actuator commanded).
Best of the repetitions (wall clock; the machine is shared); the goal for
the flat environment: 50 000 steps per second."""
import os
import sys
import time

import numpy as np

ROOT = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", ".."))
sys.path.insert(0, os.path.join(ROOT, "python"))
sys.path.insert(0, os.path.join(ROOT, "examples"))
import cavsim.env  # noqa: E402
import cavsim.multi  # noqa: E402
import train_cem  # noqa: E402


def flat(env, sampled):
    env.reset(seed=30)
    env.action_space.seed(30)
    n, t0 = 0, time.perf_counter()
    while True:
        a = env.action_space.sample() if sampled else None
        if env.step(a)[3]:
            break
        n += 1
    return n + 1, time.perf_counter() - t0


def per_actuator(env, command):
    env.reset(seed=30)
    n, t0 = 0, time.perf_counter()
    while env.agents:
        env.step({a: np.array([90.0]) for a in env.agents} if command else {})
        n += 1
    return n, time.perf_counter() - t0


def best(fn, reps):
    runs = [fn() for _ in range(reps)]
    return max(n / t for n, t in runs), min(t for _, t in runs)


def main():
    reps = 21 if os.environ.get("BENCH_FULL") == "1" else 5
    env = cavsim.env.CavsimEnv("paper", max_actuators=64)
    for name, sampled in (("no action", False), ("sampled action", True)):
        rate, _ = best(lambda: flat(env, sampled), reps)
        print(f"bench_env.py: CavsimEnv (flat), {name:<22} {rate:9.0f} steps/s "
              f"(goal 50000; best of {reps})")
    multi = cavsim.multi.CavsimParallelEnv("paper")
    for name, command in (("no actions", False), ("every agent commanded", True)):
        rate, _ = best(lambda: per_actuator(multi, command), reps)
        print(f"bench_env.py: CavsimParallelEnv (per actuator), {name:<22} {rate:7.0f} steps/s "
              f"(best of {reps})")
    train_env = cavsim.multi.CavsimParallelEnv(train_cem.SCENARIO, window_cells=train_cem.WINDOW)
    policy = train_cem.ThresholdPolicy([58.0, 2.5, 3.0], train_env.v_max)
    seeds = iter(range(train_cem.TRAIN_SEED, train_cem.TRAIN_SEED + 10 * reps))

    def one():
        t0 = time.perf_counter()
        train_cem.episode(train_env, policy, next(seeds))
        return 1, time.perf_counter() - t0
    rate, t = best(one, reps)
    print(f"bench_env.py: train_cem.py, training episodes (1 CTM hour each) {rate:6.2f} "
          f"episodes/s ({1e3 * t:.0f} ms each; best of {reps})")


if __name__ == "__main__":
    main()
