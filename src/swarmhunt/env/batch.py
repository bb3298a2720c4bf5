"""The throughput face: :class:`BatchHuntEnv`, N worlds stepped in one compiled call."""

from __future__ import annotations

from typing import Optional

import numpy as np

from .spaces import batch_spaces, obs_bounds
from .worlds import REWARD_DOC, SEED_LIMIT, HuntWorlds, check_seed


class BatchHuntEnv:
    __doc__ = f"""N independent worlds of one scenario, stepped together (NumPy arrays in and
    out, no dicts): the path for training and evaluation at scale. Needs neither PettingZoo nor
    Gymnasium.

    ``reset(seed=s)`` → obs (N, m, D) float32, and starts world i's first episode with seed
    s + i (default s: the scenario's seed). ``step(actions)`` with actions (N, m, 2) in the
    robot frame (as :class:`~swarmhunt.env.HuntParallelEnv`) → (obs, rewards (N, m),
    terminated (N,), truncated (N,), info). Autoreset (same step): a world whose episode ended
    is reset at once; ``obs`` then holds its new episode's first observation, and
    ``info["final_obs"]`` (N, m, D) the last observation of the ended episode (rows of the
    worlds that did not end are copies of ``obs``). World i's e-th episode (e = 0, 1, ...) has
    seed s + i + e·N, so every world's episodes are those of a lone env reset with those seeds
    (``info["seed"]``: each world's current seed). info also has ``period`` (N,) and
    ``captured`` (N,) of the step's end state (before the reset), ``episode_return`` (N,) the
    team return (sum over agents and periods) of episodes that ended this step (NaN
    elsewhere) and ``episode_length`` (N,) (0 elsewhere).

    ``action_space`` / ``observation_space``: ``Box`` of shape (N, m, 2) in [-1, 1] / (N, m, D),
    float32 (``gymnasium.spaces.Box`` when Gymnasium is installed, else
    :class:`~swarmhunt.env.spaces.ArrayBox`).

    Options as the parallel env, plus num_envs (refused before anything is allocated when the
    worlds would take more than ``worlds.MAX_WORLD_BYTES``) and parallel (step the worlds on
    all cores with ``numba.prange``; default one core). {REWARD_DOC}"""

    def __init__(self, scenario="paper-sim1", num_envs: int = 1, action: str = "velocity",
                 max_periods: Optional[int] = None, reward: Optional[dict] = None,
                 last_action: bool = False, params: Optional[dict] = None,
                 parallel: bool = False, safety=None):
        self.worlds = HuntWorlds(scenario, num_envs, action, max_periods, reward, last_action,
                                 params, parallel, safety)
        self.num_envs = self.worlds.num
        self.num_agents = self.worlds.m
        self.obs_size = self.worlds.obs_size
        self.obs_low, self.obs_high = obs_bounds(last_action)
        self.action_space, self.observation_space = batch_spaces(
            self.num_envs, self.num_agents, last_action)
        self._base = self.worlds.scenario.seed
        self._episode = np.zeros(self.num_envs, dtype=np.int64)
        self._return = np.zeros(self.num_envs)
        self._started = False

    @property
    def scenario(self):
        return self.worlds.scenario

    def reset(self, seed: Optional[int] = None) -> np.ndarray:
        n = self.num_envs
        if seed is not None:
            base = check_seed(seed)
            if base + n > SEED_LIMIT:
                raise ValueError(f"seed = {seed!r}: world i starts with seed + i, so for "
                                 f"{n} worlds seed must be a whole number in "
                                 f"[0, 2^63 - {n}]")
            self._base = base
        self._episode[:] = 0
        self._return[:] = 0.0
        self.worlds.reset_worlds(np.arange(n), self._base + np.arange(n))
        self._started = True
        return self.worlds.obs.copy()

    def step(self, actions):
        if not self._started:
            raise RuntimeError("step() before reset(): call reset() first")
        w = self.worlds
        w.step(actions)
        rewards = w.rew.copy()
        self._return += rewards.sum(axis=1)
        term, trunc = (x.copy() for x in w.done())     # before the resets below rewrite them
        period = w.period.copy()
        info = dict(period=period, captured=term.copy(),
                    episode_return=np.full(self.num_envs, np.nan),
                    episode_length=np.zeros(self.num_envs, dtype=np.int64),
                    final_obs=w.obs.copy())
        ended = np.flatnonzero(term | trunc)
        if len(ended):
            info["episode_return"][ended] = self._return[ended]
            info["episode_length"][ended] = period[ended]
            self._return[ended] = 0.0
            self._episode[ended] += 1
            # exact (Python ints): a seed past 2^63 is an error, never a wrapped one
            w.reset_worlds(ended, [self._base + int(i) + int(e) * self.num_envs
                                   for i, e in zip(ended, self._episode[ended])])
        info["seed"] = w.seeds.copy()
        return w.obs.copy(), rewards, term, trunc, info

    def state(self) -> np.ndarray:
        """(N, 5 m + 5) global states (see ``HuntWorlds.global_state``)."""
        return self.worlds.global_state()
