"""The state every face of the environment shares: N worlds of one scenario as the engine's
stacked bundles, their reset and their step (one compiled call for all N).

:class:`HuntWorlds` is used with N = 1 by the PettingZoo and Gymnasium faces and with N worlds
by :class:`~swarmhunt.env.batch.BatchHuntEnv`, so a batch world and a lone env take the same
code path.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Mapping, Optional, Sequence

import numpy as np

from ..engine.loop import EMPTY_RECORD, control
from ..engine.run import resolve_scenario, make_world, seed_state
from ..engine.state import CLK_CAPTURE, CLK_PERIOD, Config, WorldState
from ..model.barriers import FB_MODE
from ..model.status import control_modes
from ..model.prey import PREY_HEADING, PREY_WANDER, PREY_X, PREY_Y, next_uniform
from ..strategies.dispatch import EXTERNAL, RESIDUAL
from ..world.scenario import Scenario
from . import kernels as K

ACTIONS = {"velocity": EXTERNAL, "residual": RESIDUAL}

# Default reward weights (see :data:`REWARD_DOC`); ``reward={...}`` overrides any of them.
DEFAULT_REWARD = dict(radial=1.0, spacing=0.5, collision=1.0, obstacle=1.0, capture=10.0,
                      time=0.0)
REWARD_DOC = """Reward of agent j after each period (all terms at the new state):

    r_j = - radial    · |‖p_j1‖ - c_r| / c_r          (distance to the hunting circle, eq 2)
          - spacing   · |‖p_aj‖ - ‖p_bj‖| / c_r       (unequal distances to its two nearest
                                                       objects, Fig 4's spacing test; 0 when
                                                       fewer than two are sensed)
          - collision · (robot-robot contacts of j in the period, exact, centres < 2 r)
          - obstacle  · (robot-obstacle contacts of j in the period, exact geometry)
          + capture   · [the period ended in capture: Fig 4's termination test, with at
                         least one robot not disabled]
          - time

Default weights: radial 1.0, spacing 0.5, collision 1.0, obstacle 1.0, capture 10.0, time 0.0.
"""


#: Largest |weight| of a reward term: every term is at most about 1e6 in size (distances over
#: c_r, contact counts, 1), so rewards stay far below the float range (1e308 · a term is inf).
MAX_REWARD_WEIGHT = 1e6
#: Seeds are whole numbers in [0, 2^63) (the engine keeps them as int64).
SEED_LIMIT = 2 ** 63
#: Most bytes the worlds' arrays of one env may take (checked before anything is allocated).
MAX_WORLD_BYTES = 16 * 2 ** 30


def check_seed(seed, name: str = "seed") -> int:
    """``seed`` as an int, or a ValueError naming ``name``, the value and what is allowed:
    whole numbers (int or NumPy integer, not bool) in [0, 2^63)."""
    if isinstance(seed, (bool, np.bool_)) or not isinstance(seed, (int, np.integer)) \
            or not 0 <= int(seed) < SEED_LIMIT:
        raise ValueError(f"{name} = {seed!r}: must be a whole number in [0, 2^63) (an int; "
                         "a float, str or bool is refused, not rounded)")
    return int(seed)


def reward_weights(reward: Optional[dict]) -> np.ndarray:
    """The weight vector (``kernels.REWARD_TERMS`` order) of a dict of overrides; a reward
    that is not a mapping, unknown names and values that are not finite numbers in
    [-MAX_REWARD_WEIGHT, MAX_REWARD_WEIGHT] are errors naming the key."""
    w = dict(DEFAULT_REWARD)
    if reward is not None and not isinstance(reward, Mapping):
        raise ValueError(f"reward = {reward!r}: give a mapping of term to weight, e.g. "
                         f"{{'radial': 1.0}}; terms: {', '.join(w)}")
    for key, value in (reward or {}).items():
        if key not in w:
            raise ValueError(f"reward.{key}: unknown reward term; allowed: {', '.join(w)}")
        if isinstance(value, bool) or not isinstance(value, (int, float)) \
                or not abs(value) <= MAX_REWARD_WEIGHT:
            raise ValueError(f"reward.{key} = {value!r}: must be a finite number in "
                             f"[-{MAX_REWARD_WEIGHT:g}, {MAX_REWARD_WEIGHT:g}] (larger "
                             "weights could make a reward inf)")
        w[key] = float(value)
    return np.array([w[t] for t in K.REWARD_TERMS])


class HuntWorlds:
    """N worlds of ``scenario`` driven by external actions (see :mod:`swarmhunt.env`).

    scenario: a :class:`Scenario`, built-in name or path. num: worlds. action: "velocity"
    (v_je from the action alone, ``dispatch.EXTERNAL``) or "residual" (SVF's v_je + the
    action, ``dispatch.RESIDUAL``). max_periods: episode length limit (default the scenario's).
    reward: weight overrides (:data:`REWARD_DOC`). last_action: append the previous action to
    each observation. params: model parameter overrides (Tables 1-3, as in a scenario's
    ``[params]``). parallel: step the worlds on all cores (``prange``). safety: the safety
    stage every action goes through (a kind or ``{"kind": "bvc", ...}``; default the
    scenario's ``[safety]``, else none): a shielded env (docs/safety.md).
    """

    def __init__(self, scenario="paper-sim1", num: int = 1, action: str = "velocity",
                 max_periods: Optional[int] = None, reward: Optional[dict] = None,
                 last_action: bool = False, params: Optional[dict] = None,
                 parallel: bool = False, safety=None):
        if action not in ACTIONS:
            raise ValueError(f"action = {action!r}: allowed {', '.join(map(repr, ACTIONS))}")
        if isinstance(num, bool) or not isinstance(num, (int, np.integer)) or num < 1:
            raise ValueError(f"num_envs = {num!r}: must be a whole number ≥ 1")
        if max_periods is not None and (isinstance(max_periods, bool) or
                                        not isinstance(max_periods, (int, np.integer))
                                        or max_periods < 1):
            raise ValueError(f"max_periods = {max_periods!r}: must be a whole number ≥ 1")
        if not isinstance(scenario, (Scenario, str, Path)):
            raise ValueError(f"scenario = {scenario!r}: give a Scenario, a built-in name or a "
                             "path to a scenario file")
        sc = resolve_scenario(scenario, None, max_periods, safety=safety)
        if params:
            sc = sc.with_changes(params=dict(params)).resolved()
        self.scenario = sc
        self.action = action
        self.num = int(num)
        self.m = m = len(sc.robots)
        self.max_periods = sc.max_periods
        self.weights = reward_weights(reward)
        self.last_action = bool(last_action)
        self.obs_size = K.OBS_SIZE_FULL if last_action else K.OBS_SIZE_BASE
        # a period's contacts at most: every robot pair once, every robot once, the prey once
        cap = m * (m - 1) // 2 + m + 1
        self.template = make_world(sc, sc.seed, max_contacts=cap)
        self.geometry = self.template.geometry
        W = self.num
        one = K.new_buffers(1, m, m + self.geometry.pts_body.shape[0], self.obs_size,
                            self.weights, self.max_periods)
        per_world = sum(a.nbytes for a in (*self.template.state, *self.template.config, *one))
        if W * per_world > MAX_WORLD_BYTES:
            raise ValueError(f"num_envs = {W}: the worlds would take about "
                             f"{W * per_world / 2 ** 30:,.1f} GiB ({per_world:,} bytes each), "
                             f"more than the cap of {MAX_WORLD_BYTES / 2 ** 30:g} GiB; at most "
                             f"{MAX_WORLD_BYTES // per_world:,} worlds of this scenario")
        self.state = WorldState(*[np.repeat(a, W, axis=0) for a in self.template.state])
        self.config = Config(*[np.repeat(a, W, axis=0) for a in self.template.config])
        self.config.sid[:] = ACTIONS[action]
        self.faults = bool(sc.faults)
        self.ctl = control(0, True, sc.on_collision == "disable", False, 1, self.faults)
        self.kernel = K.step_parallel if parallel else K.step_serial
        _say_compiling(self.kernel)
        self.buffers = K.new_buffers(W, m, m + self.geometry.pts_body.shape[0], self.obs_size,
                                     self.weights, self.max_periods)
        b = self.buffers     # the arrays the faces read, by their names
        self.obs, self.rew, self.frame, self.last_act = b.obs, b.rew, b.frame, b.last_act
        self.radial, self.spacing, self.n_robot, self.n_obstacle = (
            b.radial, b.spacing, b.n_robot, b.n_obstacle)
        self._args = (self.state, self.geometry, self.config, EMPTY_RECORD, self.ctl, b)
        self._step = None    # the kernels' compiled entry points, once known (_entry)
        self._sense_entry = None
        self.seeds = np.zeros(W, dtype=np.int64)

    # --- reset ----------------------------------------------------------------------------
    def reset_worlds(self, idx: Sequence[int], seeds: Sequence[int]) -> None:
        """Put worlds ``idx`` at the start of an episode with the given seeds (each in
        [0, 2^63), :func:`check_seed`):
        exactly the state (and, with faults, the fault config) ``make_world(scenario, seed)``
        builds, then sensed. Without faults the state is copied from one template world and
        only the seed's streams are drawn (fast); with faults each world is built anew."""
        idx = np.ascontiguousarray(idx, dtype=np.int64)
        seeds = [check_seed(s) for s in seeds]
        st, tmpl = self.state, self.template.state
        if self.faults:                   # the loss draw and fault streams come from the seed
            cap = st.contacts.shape[1]
            for w, s in zip(idx, seeds):
                fresh = make_world(self.scenario, s, max_contacts=cap)
                for f in WorldState._fields:
                    getattr(st, f)[w] = getattr(fresh.state, f)[0]
                for f in Config._fields:
                    if f != "sid":
                        getattr(self.config, f)[w] = getattr(fresh.config, f)[0]
                self.seeds[w] = s
            return self._sense(idx)
        for f in WorldState._fields:
            getattr(st, f)[idx] = getattr(tmpl, f)[0]
        draw_heading = self.scenario.prey.heading is None
        for w, s in zip(idx, seeds):
            rng = np.array([seed_state(s)], dtype=np.uint64)
            if draw_heading:             # as engine.loop.World draws it from the world's stream
                h = -math.pi + 2.0 * math.pi * next_uniform(rng)
                st.prey[w, PREY_HEADING] = st.prey[w, PREY_WANDER] = h
            st.rng[w] = rng
            self.seeds[w] = s
        self._sense(idx)

    def _sense(self, idx) -> None:
        args = (idx, *self._args)
        if self._sense_entry is None:
            K.sense_some(*args)
            self._sense_entry = _entry(K.sense_some, args)
        else:
            self._sense_entry(*args)

    # --- step -----------------------------------------------------------------------------
    def step(self, actions) -> None:
        """One period of every world with ``actions`` (W, m, 2), robot frame, in [-1, 1]
        (clipped; non-finite values are an error)."""
        a = actions if isinstance(actions, np.ndarray) and actions.dtype.kind == "f" \
            else np.asarray(actions, dtype=np.float64)
        if a.shape != (self.num, self.m, 2):
            raise ValueError(f"actions: shape {a.shape}, expected {(self.num, self.m, 2)} "
                             "(worlds, robots, (x', y'))")
        np.copyto(self.buffers.actions, a)
        if self._step is None:
            ok, self._step = self.kernel(*self._args), _entry(self.kernel, self._args)
        else:
            ok = self._step(*self._args)
        if not ok:
            raise ValueError("actions: every component must be finite (NaN or inf given)")

    # --- views ----------------------------------------------------------------------------
    @property
    def period(self) -> np.ndarray:
        return self.state.clock[:, CLK_PERIOD]

    @property
    def captured(self) -> np.ndarray:
        return self.state.clock[:, CLK_CAPTURE] >= 0

    def done(self) -> tuple[np.ndarray, np.ndarray]:
        """(terminated, truncated) per world: capture (Fig 4's test, ``CLK_CAPTURE``), or the
        period limit reached without capture. The kernels' own arrays, rewritten by the next
        step or reset: copy them to keep them."""
        return self.buffers.term, self.buffers.trunc

    def global_state(self) -> np.ndarray:
        """(W, 5 m + 5) float32 per world, for centralised critics (world frame): per robot
        (x - x_t) / c_r, (y - y_t) / c_r, cos θ, sin θ, control mode (0-3,
        model.barriers.MODE_*); then the
        target's x / c_r, y / c_r, cos and sin of its heading, and k / max_periods."""
        st = self.state
        c_r = self.scenario.params.hunting_radius
        W, m = self.num, self.m
        tx, ty = st.prey[:, PREY_X, None], st.prey[:, PREY_Y, None]
        rob = np.stack([(st.pose[..., 0] - tx) / c_r, (st.pose[..., 1] - ty) / c_r,
                        np.cos(st.pose[..., 2]), np.sin(st.pose[..., 2]),
                        control_modes(st.fb[..., FB_MODE], st.status).astype(np.float64)], axis=-1).reshape(W, 5 * m)
        h = st.prey[:, PREY_HEADING]
        tail = np.stack([tx[:, 0] / c_r, ty[:, 0] / c_r, np.cos(h), np.sin(h),
                         self.period / self.max_periods], axis=-1)
        return np.concatenate([rob, tail], axis=1).astype(np.float32)


def _entry(kernel, args):
    """The compiled entry point of ``kernel`` for ``args`` (None if there is none): calling it
    skips the dispatcher's typing of the bundles' arrays on every step, which costs more than
    a 12-robot period (the arrays are the same objects each step, so the types are too)."""
    from numba import typeof

    compiled = kernel.overloads.get(tuple(typeof(a) for a in args))
    return None if compiled is None else compiled.entry_point


_SAID = []


def _say_compiling(kernel) -> None:
    """Once per process, on stderr: the environment's kernels are not in the disk cache yet,
    so the first reset() compiles them (issue 23: it was silent for 47-124 s)."""
    from .._cache import cold

    if not _SAID and cold(kernel):
        import sys

        _SAID.append(True)
        print("swarmhunt: compiling the environment's kernels, once (about 1-2 minutes on a "
              "2-core machine; later runs load them from the disk cache at once)",
              file=sys.stderr, flush=True)
