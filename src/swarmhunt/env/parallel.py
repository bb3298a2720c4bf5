"""The PettingZoo face: :class:`HuntParallelEnv`, one agent per robot (``robot_0`` ...)."""

from __future__ import annotations

from typing import Optional

import numpy as np
from gymnasium import spaces
from pettingzoo import ParallelEnv

from ..engine.state import CLK_CAPTURE, CLK_PERIOD
from .render import History, render_env
from .spaces import obs_bounds, state_bounds
from .worlds import REWARD_DOC, SEED_LIMIT, HuntWorlds, check_seed


class HuntParallelEnv(ParallelEnv):
    __doc__ = f"""Swarm robots hunting the paper's prey, as a PettingZoo ``ParallelEnv``.

    Every step is one control period Γ of the compiled engine (Fig 4: sense, decide, eqs 12-16
    motion, exact contacts, the prey's eqs 6-7, the termination test), the same code
    :func:`swarmhunt.simulate` runs. See docs/env.md.

    Agents: ``robot_0`` ... ``robot_{{m-1}}``, one per robot of the scenario.
    Action (per agent): ``Box(-1, 1, (2,), float32)``, the desired velocity v_je in the robot
    frame (x', y') (ŷ' from the robot to the target, x̂' = ŷ' rotated by -π/2) in units of
    v_m^H; values outside [-1, 1] are clipped. ``action="velocity"`` (default): v_je is the
    action alone; ``action="residual"``: v_je = SVF's decision (eqs 8-11, 14, following
    barriers) + the action (a zero action gives ``simulate``'s run bit for bit).
    Observation (per agent): ``Box`` float32 of the fields of
    :data:`swarmhunt.env.kernels.OBS_FIELDS` (``OBS_OFFSET`` gives each field's offset).
    {REWARD_DOC}
    Episode end: ``terminations`` at capture (Fig 4's test, clock ``CLK_CAPTURE``), for every
    agent at once; ``truncations`` at ``max_periods`` without capture. Robots disabled by a
    contact (``on_collision = "disable"``) stay agents; their actions are then ignored.

    Options: scenario (name, path or Scenario; default paper-sim1), action, max_periods,
    reward (weight overrides), last_action (append the previous action to the observation),
    params (model parameter overrides, Tables 1-3), render_mode ("rgb_array"), safety (the
    safety stage every action goes through: a shielded env, docs/safety.md).
    Seeding: ``reset(seed=s)`` runs the world of seed s, a whole number in [0, 2^63) (the
    scenario's seed before any; ``reset()`` then takes the previous seed + 1, modulo 2^63). No
    global random state is used.
    """

    metadata = {"render_modes": ["rgb_array"], "name": "swarmhunt_hunt_v0",
                "is_parallelizable": True, "render_fps": 10}

    def __init__(self, scenario="paper-sim1", action: str = "velocity",
                 max_periods: Optional[int] = None, reward: Optional[dict] = None,
                 last_action: bool = False, params: Optional[dict] = None,
                 render_mode: Optional[str] = None, safety=None):
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode = {render_mode!r}: allowed None or 'rgb_array'")
        self.worlds = HuntWorlds(scenario, 1, action, max_periods, reward, last_action, params,
                                 safety=safety)
        self.render_mode = render_mode
        m = self.worlds.m
        self.possible_agents = [f"robot_{j}" for j in range(m)]
        self._agent_set = set(self.possible_agents)
        self.agents = []
        lo, hi = obs_bounds(last_action)
        self._obs_space = {a: spaces.Box(lo, hi, dtype=np.float32) for a in self.possible_agents}
        self._act_space = {a: spaces.Box(-1.0, 1.0, (2,), dtype=np.float32)
                           for a in self.possible_agents}
        slo, shi = state_bounds(m)
        self.state_space = spaces.Box(slo, shi, dtype=np.float32)
        self._next_seed = self.worlds.scenario.seed
        self._history = None
        self._started = False
        self._actions = np.zeros((1, m, 2))

    def observation_space(self, agent):
        return self._obs_space[agent]

    def action_space(self, agent):
        return self._act_space[agent]

    @property
    def scenario(self):
        return self.worlds.scenario

    def reset(self, seed: Optional[int] = None, options: Optional[dict] = None):
        seed = self._next_seed if seed is None else check_seed(seed)
        self.worlds.reset_worlds([0], [seed])
        self._next_seed = (seed + 1) % SEED_LIMIT
        self._started = True
        self.agents = list(self.possible_agents)
        self._history = History() if self.render_mode else None
        if self._history is not None:
            self._history.add(self.worlds)
        return self._observations(), self._infos()

    def step(self, actions: dict):
        if not self._started:
            raise RuntimeError("step() before reset(): call reset() first")
        if not self.agents:
            raise RuntimeError("step() after the episode ended: call reset() first")
        if not (isinstance(actions, dict) and actions.keys() == self._agent_set):
            unknown = sorted(set(actions) - set(self.agents))
            missing = [a for a in self.agents if a not in actions]
            if unknown or missing:
                raise ValueError(f"actions: give one per agent of {self.agents[0]}.."
                                 f"{self.agents[-1]}; unknown {unknown}, missing {missing}")
        try:
            self._actions[0] = np.array([actions[a] for a in self.possible_agents],
                                        dtype=np.float64).reshape(len(self.possible_agents), 2)
        except ValueError as e:
            raise ValueError(f"actions: each agent's action must be 2 numbers ({e})") from None
        w = self.worlds
        w.step(self._actions)
        if self._history is not None:
            self._history.add(w)
        term, trunc = bool(w.buffers.term[0]), bool(w.buffers.trunc[0])
        obs = self._observations()
        rewards = dict(zip(self.agents, w.rew[0].tolist()))
        terminations = dict.fromkeys(self.agents, term)
        truncations = dict.fromkeys(self.agents, trunc)
        infos = self._infos()
        if term or trunc:
            self.agents = []
        return obs, rewards, terminations, truncations, infos

    def _observations(self) -> dict:
        obs = self.worlds.obs[0].copy()
        return dict(zip(self.possible_agents, obs))

    def _infos(self) -> dict:
        """Per agent: period, captured, radial_error ‖p_j1‖ - c_r, robot_contacts and
        obstacle_contacts of the last period."""
        w = self.worlds
        k, cap = int(w.state.clock[0, CLK_PERIOD]), bool(w.state.clock[0, CLK_CAPTURE] >= 0)
        return {a: {"period": k, "captured": cap, "radial_error": r, "robot_contacts": nr,
                    "obstacle_contacts": no}
                for a, r, nr, no in zip(self.agents, w.radial[0].tolist(),
                                        w.n_robot[0].tolist(), w.n_obstacle[0].tolist())}

    def state(self) -> np.ndarray:
        """The global state for centralised critics (see ``HuntWorlds.global_state``)."""
        return self.worlds.global_state()[0]

    render = render_env

    def close(self):
        pass
