"""multi.py - the closed loop seen by each actuator: a multi-agent
environment in the shape of PettingZoo's parallel API (PettingZoo is not
needed).  One agent per actuator on the road, named "cav_<id>"; agents
appear as actuators enter the segment and leave as they leave it.

    env = cavsim.multi.CavsimParallelEnv("paper", window_cells=5)
    obs, infos = env.reset(seed=3)
    while env.agents:
        actions = {a: policy(obs[a]) for a in env.agents}    # km/h, shape (1,)
        obs, rewards, terminations, truncations, infos = env.step(actions)

An agent's observation (observation_space(agent): a Box of OBS_FIELDS then
the window) is its own local view at the step's t:
    v_kmh      its speed
    y_km       its position from the upstream end
    gap_m      the gap to the vehicle ahead, capped at gap_cap_m (SUMO; the
               CTM has no vehicles: gap_cap_m)
    leader_kmh that vehicle's speed (SUMO; the CTM: 0)
    has_leader 1 where the plant reads a leader (SUMO), else 0
    then the estimate rho_hat over window_cells cells from the actuator's
    own cell downstream (veh/km; beyond the segment's end: its last cell).
An action is Box(0, V, (1,)): the speed commanded for the next T (V
releases); an agent left out of the actions (or given NaN) is driven by the
built-in controller.  Actions for agents not on the road raise ValueError.

While no actuator is on the road the environment steps on by itself (the
built-in controller has nobody to command either), so env.agents is empty
only at the run's end; the rewards of those steps go to the next step's.

Rewards: every agent gets the same team reward, minus the step's increment
of the total time spent (veh*h), as CavsimEnv's "tts" (or reward= of
cavsim.env.REWARDS or a function).  An agent that leaves the segment gets
terminated=True in that step (its observation the last one it had); at the
run's end every agent on the road gets truncated=True and env.agents
empties.  possible_agents: the draw's actuators that arrive before the
end (an arrival held in the upstream queue past the end never appears).
"""
from __future__ import annotations

from typing import Any, Callable, Dict, List, Optional, Tuple, Union

import numpy as np

from . import Simulation, CavsimError
from ._lib import lib
from . import spaces
from .env import REWARDS, StepStats, _Reader, ACTUATOR, _episode_draw

__all__ = ["CavsimParallelEnv", "OBS_FIELDS"]

OBS_FIELDS = ("v_kmh", "y_km", "gap_m", "leader_kmh", "has_leader")


def agent_name(cav_id: int) -> str:
    return f"cav_{cav_id}"


class CavsimParallelEnv:
    metadata = {"name": "cavsim_parallel_v0", "render_modes": [], "is_parallelizable": True}
    render_mode = None

    def __init__(self, scenario: str = "short", case: str = "adaptive", plant: str = "ctm",
                 overrides: Optional[dict] = None, plant_options: Optional[dict] = None,
                 window_cells: int = 5, gap_cap_m: float = 500.0,
                 reward: Union[str, Callable] = "tts"):
        if isinstance(reward, str) and reward not in REWARDS:
            raise ValueError(f"reward: {reward!r} is not one of {sorted(REWARDS)} or a function")
        if reward == "fuel" and (plant or "ctm") == "ctm":
            raise ValueError("reward 'fuel': the CTM has no emission model (plant='sumo')")
        if int(window_cells) < 1:
            raise ValueError("window_cells must be at least 1")
        self.sim = Simulation(scenario, plant=plant, overrides=overrides,
                              plant_options=plant_options)
        self.sim.set_local_view(True)  # SUMO reads every actuator's gap and leader
        self.case = case
        self.window = int(window_cells)
        self.gap_cap_m = float(gap_cap_m)
        self.reward_fn = REWARDS[reward] if isinstance(reward, str) else reward
        self._needs_fuel = reward == "fuel" or callable(reward)
        self.n_cells = self.sim.n_cells
        self.v_max = self.sim.param("v_kmh")
        self.road_km = self.sim.param("road_km")
        self.cell_km = self.sim.param("cell_km")
        rho_max = self.sim.param("p_jam")
        self._high = np.concatenate([[2 * self.v_max, self.road_km, self.gap_cap_m,
                                      2 * self.v_max, 1.0], np.full(self.window, rho_max)])
        self._obs_space = spaces.Box(0.0, self._high, shape=self._high.shape, dtype=np.float64)
        self._act_space = spaces.Box(0.0, self.v_max, shape=(1,), dtype=np.float64)
        self._read = _Reader(self.sim, self.n_cells)
        self._offsets = np.arange(self.window)[None, :]
        self._np_random: Optional[np.random.Generator] = None
        self.possible_agents: List[str] = []
        self.agents: List[str] = []
        self._last_obs: Dict[str, np.ndarray] = {}
        self._stats: Optional[StepStats] = None
        self.draw_seed: Optional[int] = None
        self._pending = 0.0  # the reward of steps taken while no actuator was on the road

    # ---- PettingZoo's spaces ----
    def observation_space(self, agent: str) -> Any:
        return self._obs_space

    def action_space(self, agent: str) -> Any:
        return self._act_space

    @property
    def observation_spaces(self) -> Dict[str, Any]:
        return {a: self._obs_space for a in self.possible_agents}

    @property
    def action_spaces(self) -> Dict[str, Any]:
        return {a: self._act_space for a in self.possible_agents}

    @property
    def num_agents(self) -> int:
        return len(self.agents)

    @property
    def max_num_agents(self) -> int:
        return len(self.possible_agents)

    @property
    def np_random(self) -> np.random.Generator:
        if self._np_random is None:
            self._np_random = np.random.default_rng()
        return self._np_random

    # ---- the local views ----
    def _views(self, h: Any) -> Tuple[Dict[str, np.ndarray], StepStats]:
        r = self._read
        est = r.estimate(h)
        n = r.cavs(h, all_fields=True, gaps=True)
        act = np.flatnonzero(r.type[:n] == ACTUATOR)
        obs: Dict[str, np.ndarray] = {}
        if act.size:  # one array for all of them, a row each
            gap, lead = r.gap[act], r.lead[act]
            has = np.isfinite(gap) & np.isfinite(lead)
            cell = np.minimum((r.y[act] / self.cell_km).astype(np.int64), self.n_cells - 1)
            idx = np.minimum(cell[:, None] + self._offsets, self.n_cells - 1)
            m = np.empty((act.size, self._high.size))
            m[:, 0] = r.v[act]
            m[:, 1] = r.y[act]
            m[:, 2] = np.where(has, gap, self.gap_cap_m)
            m[:, 3] = np.where(has, lead, 0.0)
            m[:, 4] = has
            m[:, 5:] = est[idx]
            np.clip(m, 0.0, self._high, out=m)
            for row, cid in zip(m, r.id[act].tolist()):
                obs[agent_name(cid)] = row
        fuel = r.fuel_kg(h) if self._needs_fuel else float("nan")
        stats = StepStats(lib.cavsim_time_s(h), lib.cavsim_tts_veh_h(h), fuel, r.v[:n].copy())
        return obs, stats

    def _possible(self, h: Any) -> List[str]:
        n = self.sim._check(lib.cavsim_draw_cavs(h, None, None, 0))
        types, times = np.empty(max(n, 1), np.int32), np.empty(max(n, 1))
        self.sim._check(lib.cavsim_draw_cavs(h, types.ctypes.data, times.ctypes.data, n))
        end_s = self.sim.n_steps * self.sim.param("step_s")
        return [agent_name(k) for k in range(n) if types[k] == ACTUATOR and times[k] < end_s]

    # ---- the episode ----
    def reset(self, seed: Optional[int] = None, options: Optional[dict] = None):
        """As CavsimEnv.reset: seed s runs the draw of seed s and seeds the
        generator; None draws the next draw seed.  Returns obs, infos."""
        options = dict(options or {})
        rng = np.random.default_rng(seed) if seed is not None else self.np_random
        draw = _episode_draw(options, seed, rng)  # refuses bad options before any change
        self._np_random = rng
        self.draw_seed = draw
        self.sim.reset(seed=draw, case=options.get("case", self.case))
        with self.sim._lock:
            h = self.sim._handle()
            self.possible_agents = self._possible(h)
            obs, self._stats = self._views(h)
            self._pending = 0.0
            if not obs and lib.cavsim_done(h) == 0:  # nobody on the road yet: on to the first
                obs, self._pending, _ = self._advance(h)
        self.agents = list(obs)
        self._last_obs = obs
        return obs, {a: self._info(a) for a in obs}

    def _info(self, agent: str) -> dict:
        return {"t_s": self._stats.t_s, "cav_id": int(agent[4:]), "draw_seed": self.draw_seed}

    def _command(self, h: Any, actions: Dict[str, Any]) -> None:
        ids, u = [], []
        live = set(self.agents)
        for agent, a in actions.items():
            if agent not in live:
                raise ValueError(f"action for {agent!r}, which is not on the road (env.agents)")
            x = np.asarray(a, dtype=np.float64)
            if x.shape not in ((1,), ()):
                raise ValueError(f"action of {agent}: shape {x.shape}, expected (1,)")
            v = float(x.reshape(-1)[0])
            if np.isnan(v):
                continue
            if not 0.0 <= v <= self.v_max:
                raise ValueError(f"action of {agent}: speed {v} outside [0, {self.v_max}] km/h")
            ids.append(int(agent[4:]))
            u.append(v)
        if ids:  # ids of actuators on the road, speeds checked: straight to the library
            ids32, u64 = np.array(ids, np.int32), np.array(u, np.float64)
            self.sim._check(lib.cavsim_command(h, len(ids), ids32.ctypes.data, u64.ctypes.data))

    def _advance(self, h: Any) -> Tuple[Dict[str, np.ndarray], float, bool]:
        """One step, then on while no actuator is on the road (nobody to
        ask), the rewards of those steps summed; stops at the run's end."""
        reward, end, obs = 0.0, False, {}
        while True:
            self.sim._check(lib.cavsim_step(h))
            obs, stats = self._views(h)
            reward += float(self.reward_fn(self._stats, stats))
            self._stats = stats
            end = lib.cavsim_done(h) == 1
            if obs or end:
                return obs, reward, end

    def step(self, actions: Dict[str, Any]):
        """Apply the agents' speeds for one T; returns the five dicts."""
        with self.sim._lock:
            h = self.sim._handle()
            if self._stats is None or not self.agents:
                raise CavsimError("step: the episode is over (or never began): call reset")
            self._command(h, actions or {})
            obs, reward, end = self._advance(h)
            reward += self._pending
            self._pending = 0.0
        before = self.agents
        gone = [a for a in before if a not in obs]
        out_obs = dict(obs)
        for a in gone:  # it left the segment: its last view
            out_obs[a] = self._last_obs[a]
        keys = list(out_obs)
        rewards = {a: reward for a in keys}
        terminations = {a: a in gone for a in keys}
        truncations = {a: end and a not in gone for a in keys}
        infos = {a: self._info(a) for a in keys}
        self._last_obs = obs
        self.agents = [] if end else list(obs)
        return out_obs, rewards, terminations, truncations, infos

    def render(self) -> None:
        return None

    def close(self) -> None:
        self.sim.close()

    def state(self) -> np.ndarray:
        """The global state: the estimate per cell (veh/km)."""
        return self.sim.estimate
