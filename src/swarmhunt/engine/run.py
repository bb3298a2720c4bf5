"""Running an episode: :func:`simulate` and the world it builds (:func:`make_world`,
:func:`resolve_scenario`, :func:`world_metrics`). The :class:`~.runfolder.Run` it returns and
its folder format live in :mod:`.runfolder` (re-exported here)."""

from __future__ import annotations

import dataclasses
import math
import time
from pathlib import Path
from typing import Callable, Optional

import numpy as np

from ..model.status import ACTIVE, DISABLED, saved_fb_state
from ..safety import DEADLOCK_PERIODS
from .loop import (
    C_OTHER, C_OTHER_KIND, C_PERIOD, C_ROBOT, CLK_CAPTURE, CLK_CONTACTS, CLK_FB_ENTRIES,
    CLK_PERIOD, CLK_SAFETY_CUTS, CLK_WANDER, CONTACT_OBSTACLE, CONTACT_ROBOT, MIN_PREY_OBSTACLE,
    MIN_ROBOT_OBSTACLE, MIN_ROBOT_ROBOT, World, new_record, step,
)
from .metrics import assert_finite
from .runfolder import (  # noqa: F401  (re-exported: the names users import from here)
    FIGURES, RUN_FILE_GLOBS, RUN_FILES, Run, RunFolderError, clear_run_files, load_run,
    run_files,
)
from .state import STATE_RECORDS, Config, Records, WorldState, stack
from ..world.faults import fault_config, fault_streams
from ..model.prey import PREY_MODE_NAMES, PREY_X, PREY_Y
from ..world.scenario import Scenario, load_scenario

# The first compiled call runs FIRST_CHUNK_PAIRS / (robots × objects) periods, at least one:
# robot-object pairs cost 1-30 ns each (a 12-robot world ~30 ns: its per-robot work
# dominates), so that call takes at most about 0.03 s after compiling, and a short run of a
# small world is one call. Each later call runs as many periods as the last one's rate says
# fit in CHUNK_SECONDS, so a progress bar moves and Ctrl-C (``stop``) is answered within
# about that, and a run is not split into many calls (each costs ~25-60 µs of Python).
FIRST_CHUNK_PAIRS = 1_000_000
CHUNK_SECONDS = 0.2
# Record rows allocated at first; the record arrays double when the run needs more
# (amortised), and are trimmed at the end: memory follows the periods run, not max_periods.
# A run that goes to its period limit (stop_on_capture=False) gets all its rows at once when
# they hold at most WHOLE_RECORD_ROBOT_ROWS robot-rows (about 130 bytes each): no doubling
# copies (issue 25).
FIRST_RECORD_ROWS = 1024
WHOLE_RECORD_ROBOT_ROWS = 2_000_000


def seed_state(seed: int) -> int:
    """The world's 64-bit SplitMix64 start state, derived from the seed by NumPy's SeedSequence."""
    return int(np.random.SeedSequence(int(seed)).generate_state(1, dtype=np.uint64)[0])


def make_world(scenario: Scenario, seed: int, max_contacts: int = 4096, model_params=None,
               obstacles=None) -> World:
    """The engine's :class:`~.loop.World` of a resolved scenario (its strategy and faults
    included; a prey_speed_factor fault scales the prey's speeds in the parameters).
    model_params, obstacles: the scenario's :attr:`~Scenario.model_params` and
    :meth:`~Scenario.obstacle_set` when the caller already holds them (a batch builds them
    once for all its worlds)."""
    pose = scenario.robot_poses()
    params, faults = model_params or scenario.model_params, None
    if scenario.faults:
        F, loss_at, loss_mode, factor = fault_config(scenario.faults, len(pose), seed)
        faults = (F, loss_at, loss_mode, fault_streams(seed))
        if factor != 1.0:
            params = dataclasses.replace(params, prey_walk_speed=params.prey_walk_speed * factor,
                                         prey_max_speed=params.prey_max_speed * factor)
    return World(pose, (scenario.prey.x, scenario.prey.y), scenario.prey.heading,
                 params, scenario.control_period, seed_state(seed),
                 obstacles or scenario.obstacle_set(), max_contacts=max_contacts,
                 strategy=scenario.strategy, faults=faults, safety=scenario.safety)


def resolve_scenario(scenario, seed=None, periods=None, strategy=None, faults=None,
             safety=None) -> Scenario:
    if not isinstance(scenario, Scenario):
        scenario = load_scenario(scenario)
    changes = {}
    if safety is not None:
        changes["safety"] = safety
    if faults is not None:
        changes["faults"] = list(faults)
    if strategy is not None:
        changes["strategy"] = strategy
    if seed is not None:
        changes["seed"] = seed
    if periods is not None:
        changes["max_periods"] = periods
    if changes:
        scenario = scenario.with_changes(**changes)
    return scenario.resolved()


def _grow(rec: Records, rows: int) -> Records:
    """One world's records with room for ``rows`` period rows (rows + 1 state rows), the rows
    already written copied over."""
    new = new_record(rec.robot_pose.shape[2], rows, rec.fault_applied.shape[2] > 0)
    for a, b in zip(rec, new):
        b[:, : a.shape[1]] = a
    return new


def _trim(rec: Records, k: int, every: int) -> dict:
    """The rows of one world recorded up to period k: states 0, every, ... ≤ k and periods
    < k, by name."""
    n_state, n_period = k // every + 1, -(-k // every)
    out = {}
    for name, a in rec._asdict().items():
        n = n_state if name in STATE_RECORDS else n_period
        a = a[0]
        out[name] = a[:n] if 2 * n >= len(a) else a[:n].copy()   # a view wastes < half
    return out


def simulate(scenario: Scenario | str | Path, seed: Optional[int] = None,
             periods: Optional[int] = None, stop_on_capture: bool = True,
             progress: Optional[Callable[[int, int], None]] = None,
             record: bool = True, record_every: int = 1,
             stop: Optional[Callable[[], bool]] = None, strategy=None, faults=None,
             safety=None) -> "Run":
    """Run one episode of ``scenario`` (a :class:`Scenario`, built-in name or path).

    seed: overrides the scenario's seed (≥ 0). periods: the period limit (default the
    scenario's ``max_periods``). stop_on_capture: stop at the first period that passes the
    termination test (Fig 4); otherwise run all periods and still record the first capture.
    progress: called as ``progress(periods_done, periods_total)``. record: keep the
    per-period arrays (False: metrics and the final state only, for large worlds).
    record_every: keep one row every this many periods (states 0, N, 2N, ...; the plans of
    those periods); the arrays grow as the run goes, so memory follows the periods run.
    stop: called between compiled chunks (about every 0.2 s); a true value stops the run
    there (a string is kept as the reason). A
    KeyboardInterrupt between chunks, a ``stop`` or running out of memory for the records
    ends the run early with what it has: ``metrics["interrupted"]`` is then True (the key
    is absent otherwise; ``record_every`` too when 1), and
    ``metrics["stopped_by"]`` says why ("stop" or stop's string, "KeyboardInterrupt" or
    "MemoryError"), ``metrics["last_period"]`` where.
    strategy: overrides the scenario's ``[strategy]``: a name (``swarmhunt strategies``) or
    ``{"name": ..., **params}``. faults: overrides the scenario's ``[[faults]]``: a list of
    dicts like ``{"kind": "robot_loss", "fraction": 0.33, "period": 50}`` (world.faults).
    safety: overrides the scenario's ``[safety]``: a kind (``"none"``, ``"bvc"``) or
    ``{"kind": "bvc", "margin": 0.05}`` (:mod:`swarmhunt.safety`, docs/safety.md).
    """
    every = int(record_every)
    if every < 1 or every != record_every:
        raise ValueError(f"record_every = {record_every!r}: must be a whole number ≥ 1")
    scenario = resolve_scenario(scenario, seed, periods, strategy, faults, safety)
    total = scenario.max_periods
    world = make_world(scenario, scenario.seed)
    need = -(-total // every)                       # period rows for the whole run
    first = min(need, FIRST_RECORD_ROWS)
    if not stop_on_capture and need * len(scenario.robots) <= WHOLE_RECORD_ROBOT_ROWS:
        first = need
    rec = new_record(len(scenario.robots), first, world.has_faults) if record else None
    disable = scenario.on_collision == "disable"
    m = len(scenario.robots)
    chunk = max(1, FIRST_CHUNK_PAIRS // max(1, m * (m + len(world.geometry.pts_body))))
    stopped_by = None
    try:
        while True:
            k = int(world.clock[CLK_PERIOD])
            if k >= total or (stop_on_capture and world.clock[CLK_CAPTURE] >= 0):
                break
            why = stop() if stop is not None else None
            if why:
                stopped_by = why if isinstance(why, str) else "stop"
                break
            k_stop = min(k + chunk, total)
            if record:        # records grow by doubling once full: memory follows the run
                cap = rec.plan.shape[1]
                k_stop = min(k_stop, (cap if k < cap * every else 2 * cap) * every)
            rows = -(-k_stop // every)
            if record and rows > rec.plan.shape[1]:
                try:
                    rec = _grow(rec, min(need, max(rows, 2 * rec.plan.shape[1])))
                except MemoryError:
                    stopped_by = "MemoryError"
                    break
            t0 = time.perf_counter()
            ran = step(world, k_stop, stop_on_capture, rec, disable, every) - k
            chunk = max(1, int(ran * CHUNK_SECONDS / max(time.perf_counter() - t0, 1e-6)))
            if progress:
                progress(int(world.clock[CLK_PERIOD]), total)
    except KeyboardInterrupt:
        stopped_by = "KeyboardInterrupt"
    k = int(world.clock[CLK_PERIOD])     # the kernel's own counter: exact after any stop
    if stopped_by is not None and record:
        step(world, k, stop_on_capture, rec, disable, every)   # records state k (sensing only)
    arrays = {}
    if record:
        arrays = _trim(rec, k, every)
        if not world.has_faults:
            del arrays["fault_applied"]
        # each neighbour's kind: 1 robot, an obstacle's k', 0 none (id -1: the last entry)
        kind_of = np.concatenate([np.ones(len(scenario.robots)), world.obs_kind[world.pts_obs],
                                  [0]]).astype(np.int8)
        arrays["neighbour_kind"] = kind_of[arrays["neighbours"]]
    arrays["final_pose"] = world.pose.copy()
    arrays["fb_state"] = saved_fb_state(world.fb, world.status)
    arrays["contacts"] = world_contacts(world).copy()
    arrays.update(world.obstacles.arrays())
    assert_finite({**arrays, "final_prey": world.prey},           # never a capture (issue 23)
                  f"{scenario.name} (seed {scenario.seed})", every)
    metrics = world_metrics(scenario, world,           # the same dict a batch world gets, plus:
                            arrays if record and every == 1 else None)
    if record and every > 1:
        metrics["record_every"] = every
    if stopped_by is not None:
        metrics.update(interrupted=True, stopped_by=stopped_by, last_period=k)
    return Run(scenario, arrays, metrics)


def world_contacts(world) -> np.ndarray:
    """The contact records a world kept (the buffer may have overflowed: see metrics)."""
    return world.contacts[:min(int(world.clock[CLK_CONTACTS]), len(world.contacts))]


def _finite(x):
    return float(x) if math.isfinite(x) else None


def contact_events(contacts: np.ndarray) -> list[tuple]:
    """Collisions as events: a contact record starts an event unless the same pair (robot,
    other) was already in contact in the previous period. Returns (period, robot, other kind,
    other) per event; robot -1 is the prey."""
    last = {}
    events = []
    for row in contacts[np.argsort(contacts[:, C_PERIOD], kind="stable")]:
        key = (int(row[C_ROBOT]), int(row[C_OTHER_KIND]), int(row[C_OTHER]))
        k = int(row[C_PERIOD])
        if last.get(key) not in (k, k - 1):
            events.append((k, *key))
        last[key] = k
    return events


def world_metrics(scenario: Scenario, world, arrays: Optional[dict] = None) -> dict:
    """The metrics of a world in its current state (``metrics.json``; batches use the same).

    arrays: the world's records of every period (``record_every = 1``); with them the
    per-period hunting metrics of :mod:`.metrics` are filled, without them they are None.
    """
    return worlds_metrics([scenario], [world], [arrays])[0]


def _ring(pose, prey, c_r, tol):
    """Per world (rows of ``pose`` (W, m, 3), ``prey`` (W, ≥ 2)): the robots' radial errors
    ‖p_j - p_h‖ - c_r, their largest |error|, how many lie within ε_1 (``tol``) of the ring
    and the angular gaps (deg) between consecutive robots around the prey
    (sorted by bearing, the last to the first across 2π)."""
    tx, ty = prey[:, PREY_X, None], prey[:, PREY_Y, None]
    x, y = pose[:, :, 0], pose[:, :, 1]
    radial = np.sqrt((tx - x) ** 2 + (ty - y) ** 2) - c_r
    if pose.shape[1] == 1:
        gaps = np.full((len(pose), 1), 360.0)
    else:
        ang = np.sort(np.arctan2(y - ty, x - tx), axis=1)
        gaps = np.degrees(np.diff(np.concatenate([ang, ang[:, :1] + 2 * np.pi], axis=1),
                                  axis=1))
    return (np.max(np.abs(radial), axis=1), np.sum(np.abs(radial) < tol, axis=1), gaps)


def worlds_metrics(scenarios, worlds, arrays=None, state=None, config=None) -> list[dict]:
    """:func:`world_metrics` of many worlds at once (a batch's: ``state`` and ``config``, the
    stacked bundles its worlds view into, default stacked here): the ring of every world
    whose robots are all active in one pass over the stacked poses, the rest row by row (the
    robots still active, or all when none is). arrays: per world, its records of every
    period or None."""
    from .. import __version__
    from .metrics import empty_hunting_metrics, hunting_metrics

    if state is None:
        state = stack([w.state for w in worlds], WorldState)
        config = stack([w.config for w in worlds], Config)
    arrays = arrays or [None] * len(worlds)
    c_r = scenarios[0].params.hunting_radius
    tol = scenarios[0].params.radius_tolerance
    status = state.status
    all_active = np.all(status == ACTIVE, axis=1)
    if all(sc.params.hunting_radius == c_r and sc.params.radius_tolerance == tol
           for sc in scenarios):
        rad_max, on_ring, gaps = _ring(state.pose, state.prey, c_r, tol)
    else:
        all_active[:] = False                    # per-world parameters: row by row
    clocks, minima = state.clock.tolist(), state.minima.tolist()
    lost = np.sum((config.loss_at >= 0) & (config.loss_at <= state.clock[:, CLK_PERIOD, None]),
                  axis=1).tolist()
    disabled = np.sum(status == DISABLED, axis=1).tolist()
    deadlocked = np.sum(state.blocked[:, :, 1] >= DEADLOCK_PERIODS, axis=1).tolist()
    out = []
    for i, (scenario, world) in enumerate(zip(scenarios, worlds)):
        p = scenario.params
        if all_active[i]:
            r_max, ring, g = float(rad_max[i]), int(on_ring[i]), gaps[i]
        else:
            active = status[i] == ACTIVE
            if not active.any():
                active = np.ones_like(active)     # all disabled: describe where they stopped
            r, n, gg = _ring(state.pose[i:i + 1, active], state.prey[i:i + 1],
                             p.hunting_radius, p.radius_tolerance)
            r_max, ring, g = float(r[0]), int(n[0]), gg[0]
        clock, kept = clocks[i], state.contacts[i]
        contacts = kept[:min(clock[CLK_CONTACTS], len(kept))]
        events = contact_events(contacts) if len(contacts) else []
        robot_events = sum(1 for e in events if e[1] >= 0 and e[2] == CONTACT_ROBOT)
        obstacle_events = sum(1 for e in events if e[1] >= 0 and e[2] == CONTACT_OBSTACLE)
        capture = clock[CLK_CAPTURE]
        hunting = (hunting_metrics(arrays[i], scenario.model_params, scenario.control_period,
                                   capture if capture >= 0 else None)
                   if arrays[i] else empty_hunting_metrics())
        out.append(dict(
            scenario=scenario.name,
            strategy=scenario.strategy["name"],
            faults=[f.kind for f in scenario.faults],
            lost_robots=lost[i],
            captured=capture >= 0,
            capture_period=capture if capture >= 0 else None,
            periods=clock[CLK_PERIOD],
            robots=len(scenario.robots),
            radius_error_max=r_max,
            ring_gap_deg_min=float(g.min()),
            ring_gap_deg_max=float(g.max()),
            ring_gap_std_deg=float(np.std(g)),
            on_ring=ring,
            **hunting,
            min_robot_distance=_finite(minima[i][MIN_ROBOT_ROBOT]),
            following_barriers_entries=clock[CLK_FB_ENTRIES],
            collisions=robot_events + obstacle_events,
            robot_collisions=robot_events,
            obstacle_collisions=obstacle_events,
            prey_obstacle_collisions=sum(1 for e in events if e[1] < 0),
            disabled_robots=disabled[i],
            safety=(scenario.safety or {"kind": "none"})["kind"],
            safety_cuts=clock[CLK_SAFETY_CUTS],
            deadlocked_robots=deadlocked[i],
            min_obstacle_clearance=_finite(minima[i][MIN_ROBOT_OBSTACLE]),
            prey_min_obstacle_clearance=_finite(minima[i][MIN_PREY_OBSTACLE]),
            obstacle_max_boundary_speed=world.obstacles.max_boundary_speed().tolist(),
            contacts_recorded=len(contacts),
            contacts_truncated=clock[CLK_CONTACTS] > len(kept),
            prey_mode_periods={name: clock[CLK_WANDER + k]
                               for k, name in enumerate(PREY_MODE_NAMES)},
            seed=scenario.seed,
            control_period=scenario.control_period,
            version=__version__,
        ))
    return out
