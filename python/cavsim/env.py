"""env.py - cavsim's closed loop as a Gymnasium environment (the API of
gymnasium.Env, with gymnasium's spaces when it imports and the stand-ins of
cavsim.spaces when not).

    env = cavsim.env.CavsimEnv("paper", max_actuators=16)
    obs, info = env.reset(seed=3)              # the draw of `cavsim run --seed 3`
    while True:
        action = policy(obs, info["action_mask"])     # km/h per actuator slot
        obs, reward, terminated, truncated, info = env.step(action)
        if terminated or truncated:
            break

Observation (observation="estimate", the default): the observer's estimate
rho_hat per cell at the step's t, veh/km, float64 (n_cells,), in
Box(0, p_jam) (clipped there: a noisy channel may report above).  With
observation="slots" a Dict: "estimate" as above, "actuators" per slot
[position y_km, speed v_kmh, speed last commanded u_kmh] (zeros in an empty
slot) in Box(0, [L, 2V, 2V]), "mask" 1 where a slot holds an actuator.

Action: Box(0, V, (max_actuators,)) km/h, one speed per actuator *slot*.
An actuator takes the lowest free slot when it enters and keeps it until it
leaves (info["slots"]: the CAV id in each slot, -1 empty;
info["action_mask"]: which slots act).  Values of empty slots are ignored;
NaN leaves that actuator to the built-in controller; None leaves them all.
Or a dict {cav_id: speed} for actuators on the road.  An action of another
shape, a speed outside [0, V], or an id that is not an actuator on the road
raises ValueError naming it; nothing is applied.  V releases it.

Reward (reward=): "tts" (default): minus the step's increment of the total
time spent, segment and queue (veh*h), so an episode's return is -TTS;
"fuel": minus the fuel burnt in the step (kg; SUMO only, the CTM has no
emission model); "speed_variance": minus the variance of the CAVs' speeds
at the new t ((km/h)^2) times T in hours (the return: its time integral);
or a function reward(prev, now) -> float of two StepStats.

reset(seed=s) runs the draw of seed s (as `cavsim run --seed s`) and seeds
the environment's generator with s; reset() draws the next draw seed from
that generator (entropy if never seeded): each episode a fresh draw.
options: {"case": ..., "draw_seed": n} (replay one draw without reseeding).
info["draw_seed"] names the draw of the episode.

The run's end (duration_h) is a time limit: truncated=True, terminated
False (traffic has no terminal state; sumo-rl does the same).  The last
observation and info are those of t = duration_h.  Registered as
"cavsim/Cavsim-v0" when gymnasium imports.
"""
from __future__ import annotations

import ctypes
from typing import Any, Callable, Dict, NamedTuple, Optional, Tuple, Union

import numpy as np

from . import Simulation, CavsimError
from ._lib import lib
from . import spaces

__all__ = ["CavsimEnv", "StepStats", "REWARDS"]


class StepStats(NamedTuple):
    """What a reward function sees of the run at one t."""
    t_s: float
    tts_veh_h: float      # total time spent so far, veh*h
    fuel_kg: float        # fuel so far (NaN on the CTM)
    cav_v_kmh: np.ndarray  # the speeds of the CAVs on the road


def _episode_draw(options: dict, seed: Optional[int], rng: np.random.Generator) -> int:
    """The draw an episode runs on: options["draw_seed"] (a replay), else the
    seed given to reset, else one from the environment's own generator."""
    unknown = set(options) - {"case", "draw_seed"}
    if unknown:
        raise ValueError(f"reset: unknown options {sorted(unknown)} (case, draw_seed)")
    if "draw_seed" in options:
        return int(options["draw_seed"])
    if seed is not None:
        return int(seed)
    return int(rng.integers(0, 2**63 - 1))


def _reward_tts(prev: StepStats, now: StepStats) -> float:
    return -(now.tts_veh_h - prev.tts_veh_h)


def _reward_fuel(prev: StepStats, now: StepStats) -> float:
    return -(now.fuel_kg - prev.fuel_kg)


def _reward_speed_variance(prev: StepStats, now: StepStats) -> float:
    v = now.cav_v_kmh
    dt_h = (now.t_s - prev.t_s) / 3600.0
    return -float(np.var(v)) * dt_h if v.size else 0.0


REWARDS: Dict[str, Callable[[StepStats, StepStats], float]] = {
    "tts": _reward_tts, "fuel": _reward_fuel, "speed_variance": _reward_speed_variance}

ACTUATOR = 2  # cavsim_cavs' type of an actuator
_NAN = float("nan")
_clip = np.core.umath.clip  # the ufunc: np.clip's checks cost more than the clip


class _Reader:
    """The per-step reads through the library into buffers allocated once,
    their addresses kept (the fast path of step(): a few C calls, no record
    arrays, no ctypes objects made per call)."""

    def __init__(self, sim: Simulation, n_cells: int):
        self.sim = sim
        self.n_cells = n_cells
        self.est = np.empty(n_cells)
        self.est_addr = self.est.ctypes.data
        self.cap = 0
        self._grow(256)
        self.fuel, self.co2 = ctypes.c_double(), ctypes.c_double()
        self._fuel_ref, self._co2_ref = ctypes.byref(self.fuel), ctypes.byref(self.co2)

    def _grow(self, n: int) -> None:
        self.cap = max(n, 2 * self.cap)
        self.id = np.empty(self.cap, np.int32)
        self.type = np.empty(self.cap, np.int32)
        self.y = np.empty(self.cap)
        self.v = np.empty(self.cap)
        self.u = np.empty(self.cap)
        self.gap = np.empty(self.cap)
        self.lead = np.empty(self.cap)
        self.addr = {k: getattr(self, k).ctypes.data
                     for k in ("id", "type", "y", "v", "u", "gap", "lead")}

    def estimate(self, h: Any) -> np.ndarray:
        rc = lib.cavsim_estimate(h, self.est_addr, self.n_cells)
        if rc < 0:
            self.sim._check(rc)
        return self.est

    def cavs(self, h: Any, all_fields: bool = False, gaps: bool = False) -> int:
        """Fill id, type, v (and y, u with all_fields; gap, lead with gaps)."""
        a = self.addr
        yu = (a["y"], a["u"]) if all_fields else (None, None)
        n = lib.cavsim_cavs(h, a["id"], a["type"], yu[0], a["v"], yu[1], None, None, self.cap)
        if n < 0:
            count = self.sim._check(lib.cavsim_cav_count(h))
            if count <= self.cap:
                self.sim._check(n)
            self._grow(count)
            return self.cavs(h, all_fields, gaps)
        if gaps:
            self.sim._check(lib.cavsim_cav_gaps(h, a["gap"], a["lead"], self.cap))
        return n

    def fuel_kg(self, h: Any) -> float:
        self.sim._check(lib.cavsim_emissions(h, self._fuel_ref, self._co2_ref))
        return self.fuel.value


class _Slots:
    """Fixed slots for the actuators: the lowest free one on entry, kept
    until the actuator leaves."""

    def __init__(self, n: int):
        self.n = n
        self.ids = np.full(n, -1, np.int64)
        self.mask = np.zeros(n, bool)
        self.of: Dict[int, int] = {}
        self._last: Optional[tuple] = None
        self.occupied = np.zeros(0, np.int64)
        self.occupied_ids = np.zeros(0, np.int32)

    def clear(self) -> None:
        self.ids[:] = -1
        self.mask[:] = False
        self.of.clear()
        self._last = None
        self.occupied = np.zeros(0, np.int64)
        self.occupied_ids = np.zeros(0, np.int32)

    def update(self, act_ids: list) -> None:
        key = tuple(act_ids)
        if key == self._last:  # the usual step: the same actuators
            return
        self._last = key
        here = set(act_ids)
        for cid in [c for c in self.of if c not in here]:
            self.ids[self.of.pop(cid)] = -1
        for cid in act_ids:  # downstream first: the first to enter
            if cid not in self.of:
                free = np.flatnonzero(self.ids < 0)
                if free.size == 0:
                    raise CavsimError(f"more than max_actuators = {self.n} actuators on the "
                                      "road: make the environment with a larger one")
                self.ids[free[0]] = cid
                self.of[cid] = int(free[0])
        np.greater_equal(self.ids, 0, out=self.mask)
        self.occupied = np.flatnonzero(self.mask)  # for step(): the slots that act
        self.occupied_ids = self.ids[self.occupied].astype(np.int32)


class CavsimEnv(spaces.Env):
    metadata = {"render_modes": []}

    def __init__(self, scenario: str = "short", case: str = "adaptive", plant: str = "ctm",
                 overrides: Optional[dict] = None, plant_options: Optional[dict] = None,
                 max_actuators: int = 64, reward: Union[str, Callable] = "tts",
                 observation: str = "estimate", full_info: bool = False):
        """scenario: a path, a shipped scenario's name or INI text (as
        Simulation); case, plant, overrides, plant_options: as Simulation
        and reset; max_actuators: the action slots (more actuators on the
        road at once is an error); reward: a name of REWARDS or a function;
        observation: "estimate" or "slots"; full_info: info also holds the
        record arrays "cavs", "waves" and "measured" (slower)."""
        if observation not in ("estimate", "slots"):
            raise ValueError(f"observation: {observation!r} is not 'estimate' or 'slots'")
        if isinstance(reward, str):
            if reward not in REWARDS:
                raise ValueError(f"reward: {reward!r} is not one of {sorted(REWARDS)} "
                                 "or a function")
            if reward == "fuel" and (plant or "ctm") == "ctm":
                raise ValueError("reward 'fuel': the CTM has no emission model (plant='sumo')")
        self.sim = Simulation(scenario, plant=plant, overrides=overrides,
                              plant_options=plant_options)
        self.case = case
        self.max_actuators = int(max_actuators)
        self.reward_fn = REWARDS[reward] if isinstance(reward, str) else reward
        self.observation = observation
        self.full_info = full_info
        self.n_cells = self.sim.n_cells
        self.v_max = self.sim.param("v_kmh")
        self.rho_max = self.sim.param("p_jam")
        self.road_km = self.sim.param("road_km")
        self._read = _Reader(self.sim, self.n_cells)
        self._slots = _Slots(self.max_actuators)
        self._stats: Optional[StepStats] = None
        self._needs_fuel = reward == "fuel" or callable(reward)
        self._needs_speeds = reward == "speed_variance" or callable(reward)
        self._no_speeds = np.empty(0)
        self.draw_seed: Optional[int] = None
        self._over = True
        self.action_space = spaces.Box(0.0, self.v_max, shape=(self.max_actuators,),
                                       dtype=np.float64)
        est = spaces.Box(0.0, self.rho_max, shape=(self.n_cells,), dtype=np.float64)
        self._obs_lo, self._obs_hi = np.zeros(self.n_cells), np.full(self.n_cells, self.rho_max)
        if observation == "estimate":
            self.observation_space = est
        else:
            high = np.tile([self.road_km, 2 * self.v_max, 2 * self.v_max],
                           (self.max_actuators, 1))
            self.observation_space = spaces.Dict({
                "estimate": est,
                "actuators": spaces.Box(0.0, high, shape=high.shape, dtype=np.float64),
                "mask": spaces.Box(0, 1, shape=(self.max_actuators,), dtype=np.int8)})

    # ---- what the agent sees ----
    def _observe(self, h: Any) -> Tuple[Any, dict, StepStats]:
        r = self._read
        obs = r.estimate(h).copy()  # a fresh array: the agent's to keep
        _clip(obs, self._obs_lo, self._obs_hi, out=obs)
        slots = self.observation == "slots"
        n = r.cavs(h, all_fields=slots)
        act = [c for c, t in zip(r.id[:n].tolist(), r.type[:n].tolist()) if t == ACTUATOR]
        self._slots.update(act)
        t_s = lib.cavsim_time_s(h)
        fuel = r.fuel_kg(h) if self._needs_fuel else _NAN
        stats = StepStats(t_s, lib.cavsim_tts_veh_h(h), fuel,
                          r.v[:n].copy() if self._needs_speeds else self._no_speeds)
        mask = self._slots.mask.copy()
        if slots:
            a = np.zeros((self.max_actuators, 3))
            if n:
                where = {int(c): k for k, c in enumerate(r.id[:n].tolist())}
                for slot in np.flatnonzero(mask):
                    k = where[int(self._slots.ids[slot])]
                    a[slot] = (r.y[k], r.v[k], r.u[k])
            hi = self.observation_space["actuators"].high
            obs = {"estimate": obs, "actuators": _clip(a, 0.0, hi),
                   "mask": mask.astype(np.int8)}
        info = {"t_s": t_s, "draw_seed": self.draw_seed, "actuators": act,
                "slots": self._slots.ids.copy(), "action_mask": mask}
        if self.full_info:
            info.update(cavs=self.sim.cavs, waves=self.sim.waves, measured=self.sim.measured)
        return obs, info, stats

    # ---- the episode ----
    def reset(self, *, seed: Optional[int] = None, options: Optional[dict] = None):
        """Start an episode (see the module's text); returns obs, info."""
        super().reset(seed=seed)
        options = dict(options or {})
        draw = _episode_draw(options, seed, self.np_random)
        self.draw_seed = draw
        self.sim.reset(seed=draw, case=options.get("case", self.case))
        self._slots.clear()
        self._over = False
        with self.sim._lock:
            obs, info, self._stats = self._observe(self.sim._handle())
        return obs, info

    def _command(self, h: Any, action: Any) -> None:
        if action is None:
            return
        if isinstance(action, dict):
            ids = np.array(list(action.keys()), dtype=np.int64)
            u = np.array([float(x) for x in action.values()], dtype=np.float64)
            act = set(self._slots.of)
            bad = [int(c) for c in ids.tolist() if int(c) not in act]
            if bad:
                raise ValueError(f"action: CAV {bad[0]} is not an actuator on the road "
                                 f"(info['actuators'])")
            out = ~((u >= 0.0) & (u <= self.v_max))  # NaN too: a dict names whom to command
            if np.any(out):
                k = int(np.flatnonzero(out)[0])
                raise ValueError(f"action: CAV {int(ids[k])}: speed {u[k]} outside "
                                 f"[0, {self.v_max}] km/h")
        else:
            a = np.asarray(action)
            if a.shape != (self.max_actuators,) or not np.issubdtype(a.dtype, np.number):
                raise ValueError(f"action of shape {a.shape} and dtype {a.dtype}: expected "
                                 f"speeds of shape ({self.max_actuators},) (action_space)")
            a = a.astype(np.float64, copy=False)
            if a.min() >= 0.0 and a.max() <= self.v_max:  # the usual action: in range, no NaN
                ids, u = self._slots.occupied_ids, a[self._slots.occupied]
            else:
                out = (a < 0.0) | (a > self.v_max)  # every slot, empty ones too (NaN passes)
                if np.any(out):
                    k = int(np.flatnonzero(out)[0])
                    raise ValueError(f"action: slot {k}: speed {a[k]} outside "
                                     f"[0, {self.v_max}] km/h")
                keep = self._slots.mask & ~np.isnan(a)
                ids, u = self._slots.ids[keep], a[keep]
        if ids.size:
            ids32 = ids if ids.dtype == np.int32 else ids.astype(np.int32)
            u = np.ascontiguousarray(u, dtype=np.float64)
            rc = lib.cavsim_command(h, int(ids32.size), ids32.ctypes.data, u.ctypes.data)
            if rc < 0:
                self.sim._check(rc)

    def step(self, action: Any = None):
        """Apply action for one T; returns obs, reward, terminated, truncated, info."""
        with self.sim._lock:
            h = self.sim._handle()
            if self._stats is None or self._over:
                raise CavsimError("step: the episode is over (or never began): call reset")
            if action is not None:
                self._command(h, action)
            rc = lib.cavsim_step(h)
            if rc < 0:
                self.sim._check(rc)
            obs, info, stats = self._observe(h)
            reward = float(self.reward_fn(self._stats, stats))
            self._stats = stats
            truncated = self._over = lib.cavsim_done(h) == 1
        return obs, reward, False, truncated, info

    def close(self) -> None:
        self.sim.close()


if spaces.HAVE_GYMNASIUM:
    try:
        spaces._gym.register(id="cavsim/Cavsim-v0", entry_point="cavsim.env:CavsimEnv")
    except Exception:  # registered already (a reload), or a stub without a registry
        pass
