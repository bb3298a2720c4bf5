"""The Gymnasium face: :class:`HuntGymEnv`, one policy for all robots (flattened spaces),
registered as ``swarmhunt/Hunt-v0``."""

from __future__ import annotations

from typing import Optional

import gymnasium
import numpy as np
from gymnasium import spaces

from ..engine.state import CLK_CAPTURE, CLK_PERIOD
from .render import History, render_env
from .spaces import obs_bounds
from .worlds import REWARD_DOC, SEED_LIMIT, HuntWorlds, check_seed

ENV_ID = "swarmhunt/Hunt-v0"


class HuntGymEnv(gymnasium.Env):
    __doc__ = f"""The hunt as a single-agent Gymnasium env: one policy moves every robot.

    Observation: the m agents' observations of :class:`~swarmhunt.env.HuntParallelEnv`
    concatenated, ``Box`` (m·D,) float32 (robot j's at ``[j·D, (j+1)·D)``). Action: ``Box(-1,
    1, (2m,), float32)``, robot j's (x', y') action at ``[2j, 2j+2)``. Reward: the mean of
    the agents' rewards (``team_reward="sum"`` for their sum). terminated at capture,
    truncated at max_periods; stepping after either (or before the first reset) is an error
    that says to call reset(). Options as the parallel env. {REWARD_DOC}"""

    metadata = {"render_modes": ["rgb_array"], "render_fps": 10}

    def __init__(self, scenario="paper-sim1", action: str = "velocity",
                 max_periods: Optional[int] = None, reward: Optional[dict] = None,
                 last_action: bool = False, params: Optional[dict] = None,
                 team_reward: str = "mean", render_mode: Optional[str] = None,
                 safety=None):
        if team_reward not in ("mean", "sum"):
            raise ValueError(f"team_reward = {team_reward!r}: allowed 'mean' or 'sum'")
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode = {render_mode!r}: allowed None or 'rgb_array'")
        self.worlds = HuntWorlds(scenario, 1, action, max_periods, reward, last_action, params,
                                 safety=safety)
        self.render_mode = render_mode
        self.team_reward = team_reward
        m = self.worlds.m
        lo, hi = obs_bounds(last_action)
        self.observation_space = spaces.Box(np.tile(lo, m), np.tile(hi, m), dtype=np.float32)
        self.action_space = spaces.Box(-1.0, 1.0, (2 * m,), dtype=np.float32)
        self._next_seed = self.worlds.scenario.seed
        self._history = None
        self._started = self._ended = False

    def reset(self, *, seed: Optional[int] = None, options: Optional[dict] = None):
        if seed is not None:
            seed = check_seed(seed)
        super().reset(seed=seed)
        if seed is None:
            seed = self._next_seed
        self.worlds.reset_worlds([0], [seed])
        self._next_seed = (seed + 1) % SEED_LIMIT
        self._started = True
        self._ended = False
        self._history = History() if self.render_mode else None
        if self._history is not None:
            self._history.add(self.worlds)
        return self.worlds.obs[0].reshape(-1).copy(), self._info()

    def step(self, action):
        if not self._started:
            raise RuntimeError("step() before reset(): call reset() first")
        if self._ended:
            raise RuntimeError("step() after the episode ended (terminated or truncated): "
                               "call reset() first")
        w = self.worlds
        try:
            a = np.asarray(action, dtype=np.float64)
        except (TypeError, ValueError):
            raise ValueError(f"action: must be {2 * w.m} numbers, got {action!r}") from None
        if a.shape != (2 * w.m,):
            raise ValueError(f"action: shape {a.shape}, expected ({2 * w.m},): robot j's "
                             "(x', y') at [2j, 2j+2) (the action_space)")
        w.step(a.reshape(1, w.m, 2))
        if self._history is not None:
            self._history.add(w)
        term, trunc = bool(w.buffers.term[0]), bool(w.buffers.trunc[0])
        self._ended = term or trunc
        r = np.add.reduce(w.rew[0])         # ndarray.sum; / m is ndarray.mean, bit for bit
        if self.team_reward == "mean":
            r = r / w.m
        return w.obs[0].reshape(-1).copy(), float(r), term, trunc, self._info()

    def _info(self) -> dict:
        w = self.worlds
        robot, obstacle = w.buffers.contacts[0].tolist()
        return {"period": int(w.state.clock[0, CLK_PERIOD]),
                "captured": bool(w.state.clock[0, CLK_CAPTURE] >= 0),
                "robot_contacts": robot, "obstacle_contacts": obstacle}

    render = render_env


def register() -> None:
    """Register ``swarmhunt/Hunt-v0`` with Gymnasium (once)."""
    if ENV_ID not in gymnasium.registry:
        gymnasium.register(id=ENV_ID, entry_point="swarmhunt.env.gym:HuntGymEnv")
