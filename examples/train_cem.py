#!/usr/bin/python3
"""train_cem.py - a controller trained on the CTM, carried to SUMO.

A small per-actuator policy with three parameters, trained by the
cross-entropy method (numpy only) on the CTM plant of scenarios/sumo_fit.ini
(the CTM fitted to the SUMO network) through cavsim.multi's per-actuator
view, then evaluated on fresh draws against the paper's law (the built-in
controller) and no control: on the CTM, and on SUMO (one SUMO at a time).

The policy: each actuator looks at the estimate over the WINDOW cells from
its own downstream (its local view, obs[5:]) and, where the densest of them
passes theta (veh/km), slows to V - gain * (rho_max - theta), no lower than
u_low (km/h); else it drives at V (released).  Parameters (theta, gain,
u_low).

    /usr/bin/python3 examples/train_cem.py [--iters 8] [--pop 16] [--train-draws 2]
        [--eval-ctm 30] [--eval-sumo 10] [--json FILE] [--params THETA GAIN U_LOW]
        [--set KEY=VALUE ...]

Seeds: the training draws are 6101, 6102, ... (--train-draws of them), the
method's own generator 6100, the evaluation draws 7301, 7302, ...: base
seeds used nowhere else in the repository, so the evaluation draws are
fresh for the policy and for the paper's law alike.  The paper's law runs
each draw in case adaptive (its sensing), as the policy does.
"""
from __future__ import annotations

import argparse
import json
import os
import sys
import time
from typing import Dict, List, Optional, Sequence

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "python"))
import cavsim  # noqa: E402
import cavsim.multi  # noqa: E402

SCENARIO = "sumo_fit"
WINDOW = 10  # cells ahead, 1 km on sumo_fit.ini
TRAIN_SEED, CEM_SEED, EVAL_SEED = 6101, 6100, 7301
LOW = np.array([0.0, 0.0, 0.0])  # theta veh/km, gain km/h per veh/km, u_low km/h
HIGH = np.array([120.0, 10.0, 100.0])


class ThresholdPolicy:
    """Slow down ahead of the densest cell of the window (see the module text)."""

    def __init__(self, params: Sequence[float], v_max: float, low: np.ndarray = LOW):
        self.theta, self.gain, self.u_low = (float(x) for x in np.clip(params, low, HIGH))
        self.v_max = v_max

    def __call__(self, obs: Dict[str, np.ndarray]) -> Dict[str, np.ndarray]:
        if not obs:
            return {}
        names = list(obs)
        rho = np.stack([obs[a][5:] for a in names]).max(axis=1)
        u = np.where(rho > self.theta,
                     np.maximum(self.v_max - self.gain * (rho - self.theta), self.u_low),
                     self.v_max)
        u = np.clip(u, 0.0, self.v_max)
        return {a: u[k:k + 1] for k, a in enumerate(names)}


def episode(env: cavsim.multi.CavsimParallelEnv, policy: ThresholdPolicy, seed: int) -> float:
    """One run of the draw of seed under policy; returns its TTS (veh*h)."""
    obs, _ = env.reset(seed=seed)
    total = 0.0
    while env.agents:
        obs, rewards, _, _, _ = env.step(policy({a: obs[a] for a in env.agents}))
        total += next(iter(rewards.values()))
    return -total  # the team return is -TTS


def train(iters: int = 8, pop: int = 16, draws: int = 2, elite: float = 0.25,
          log=print, overrides: Optional[dict] = None, low: np.ndarray = LOW) -> np.ndarray:
    """The cross-entropy method on the CTM: returns the mean of the last elite
    (parameters within [low, HIGH])."""
    env = cavsim.multi.CavsimParallelEnv(SCENARIO, window_cells=WINDOW, overrides=overrides)
    rng = np.random.default_rng(CEM_SEED)
    mu, sd = np.clip([40.0, 2.0, 30.0], low, HIGH), np.array([15.0, 1.5, 20.0])
    n_elite = max(2, int(round(elite * pop)))
    seeds = [TRAIN_SEED + k for k in range(draws)]
    for it in range(iters):
        cand = np.clip(rng.normal(mu, sd, size=(pop, 3)), low, HIGH)
        tts = np.array([np.mean([episode(env, ThresholdPolicy(c, env.v_max, low), s)
                                 for s in seeds]) for c in cand])
        best = cand[np.argsort(tts)[:n_elite]]
        mu, sd = best.mean(axis=0), np.maximum(best.std(axis=0), 0.005 * (HIGH - LOW))
        log(f"train_cem: iteration {it + 1}/{iters}: mean TTS {tts.mean():.3f}, best "
            f"{tts.min():.3f} veh*h; theta {mu[0]:.1f} veh/km, gain {mu[1]:.2f}, "
            f"u_low {mu[2]:.1f} km/h")
    env.close()
    return mu


def evaluate(params: np.ndarray, plant: str, n: int,
             overrides: Optional[dict] = None) -> List[dict]:
    """The draws EVAL_SEED .. EVAL_SEED + n - 1 on plant: the policy's run
    (its result record, with the references none and no waves), then the
    paper's law on the same handle (one SUMO at a time)."""
    env = cavsim.multi.CavsimParallelEnv(SCENARIO, plant=plant, window_cells=WINDOW,
                                         overrides=overrides)
    policy = ThresholdPolicy(params, env.v_max)
    rows = []
    for k in range(n):
        seed = EVAL_SEED + k
        t0 = time.perf_counter()
        episode(env, policy, seed)
        r = env.sim.result()
        paper = env.sim.reset(seed=seed, case="adaptive")  # the built-in controller
        while not paper.done:
            paper.step()
        tts_paper = paper.tts_veh_h  # the state at the end: no second set of references
        free, unc = r["tts_free_veh_h"], r["tts_unc_veh_h"]
        rows.append({"plant": plant, "seed": seed, "tts_none": unc, "tts_paper": tts_paper,
                     "tts_policy": r["tts_veh_h"], "tts_free": free,
                     "delay_paper": (tts_paper - free) / (unc - free),
                     "delay_policy": (r["tts_veh_h"] - free) / (unc - free),
                     "wall_s": time.perf_counter() - t0})
    env.close()
    return rows


def table(rows: List[dict]) -> str:
    def med(key: str) -> float:
        return float(np.median([r[key] for r in rows]))
    n = len(rows)
    wins = sum(r["tts_policy"] < r["tts_paper"] for r in rows)
    return (f"| {rows[0]['plant']} | {n} | {med('tts_none'):.2f} | {med('tts_paper'):.2f} | "
            f"{med('tts_policy'):.2f} | {med('delay_paper'):.3f} | {med('delay_policy'):.3f} | "
            f"{wins}/{n} |")


def main(argv: Optional[Sequence[str]] = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--iters", type=int, default=8)
    ap.add_argument("--pop", type=int, default=16)
    ap.add_argument("--train-draws", type=int, default=2)
    ap.add_argument("--eval-ctm", type=int, default=30)
    ap.add_argument("--eval-sumo", type=int, default=10)
    ap.add_argument("--params", type=float, nargs=3, help="skip training: theta gain u_low")
    ap.add_argument("--u-low-min", type=float, default=0.0,
                    help="the lowest speed the policy may command, km/h (default 0)")
    ap.add_argument("--json", help="write the parameters and every evaluation row here")
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                    help="a scenario override for every run (tests: duration_h=0.1)")
    a = ap.parse_args(argv)
    over = dict(kv.split("=", 1) for kv in a.set)
    t0 = time.perf_counter()
    low = np.array([LOW[0], LOW[1], max(LOW[2], a.u_low_min)])
    params = np.array(a.params) if a.params else train(a.iters, a.pop, a.train_draws,
                                                        overrides=over, low=low)
    params = np.clip(params, low, HIGH)
    t_train = time.perf_counter() - t0
    print(f"train_cem: trained in {t_train:.1f} s ({a.iters * a.pop * a.train_draws} CTM "
          f"episodes): theta {params[0]:.2f}, gain {params[1]:.3f}, u_low {params[2]:.2f}")
    rows = evaluate(params, "ctm", a.eval_ctm, over) if a.eval_ctm else []
    sumo = evaluate(params, "sumo", a.eval_sumo, over) if a.eval_sumo else []
    print("| plant | draws | TTS none | TTS paper's law | TTS policy | delay ratio paper | "
          "delay ratio policy | policy below paper |")
    print("|---|---|---|---|---|---|---|---|")
    for r in (rows, sumo):
        if r:
            print(table(r))
    if a.json:
        with open(a.json, "w") as f:
            json.dump({"params": params.tolist(), "train_s": t_train, "rows": rows + sumo}, f,
                      indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
