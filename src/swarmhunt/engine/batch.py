"""Batches of independent worlds in one compiled call (see docs/architecture.md).

:func:`simulate_batch` runs many worlds of one scenario (different seeds, optionally different
parameters per world) through the same ``engine.run_world`` as :func:`~swarmhunt.simulate`,
looping over worlds with ``numba.prange`` (both cores) or serially. Each world's results equal
a lone ``simulate`` of it, bit for bit.
"""

from __future__ import annotations

from pathlib import Path
from typing import Callable, Optional, Sequence

import numpy as np

from .loop import (
    CLK_CAPTURE, CLK_CONTACTS, CLK_PERIOD, control, run_batch_parallel, run_batch_serial, step,
    call_kernel, world_switches,
)
from .state import STATE_RECORDS, Config, WorldState, new_records, stack
from .metrics import RECORDED_METRICS, assert_finite
from .loop import World
from .run import (
    make_world, resolve_scenario, seed_state, world_contacts, world_metrics, worlds_metrics,
)
from ..world.scenario import Scenario

# Periods per compiled call, so that a progress bar moves and Ctrl-C keeps finished worlds.
BATCH_CHUNK = 50
# Contact records of a lone run (``make_world``'s default): worlds of a batch whose smaller
# buffer overflowed are run again with this many (``_redo_overflowed``).
LONE_CONTACTS = 4096


class BatchResult:
    """What :func:`simulate_batch` returns.

    metrics: one dict per world (the fields of ``metrics.json``), in seed order;
    arrays: per world, the recorded arrays (empty dicts unless ``record``), thinned to one row
    every ``record_every`` periods; final_pose: (W, m, 3); interrupted: True when a
    KeyboardInterrupt stopped the batch (metrics then describe each world where it stopped;
    ``finished`` says which worlds had captured or reached the period limit).
    """

    def __init__(self, scenarios, metrics, arrays, final_pose, finished, interrupted):
        self.scenarios = scenarios
        self.metrics = metrics
        self.arrays = arrays
        self.final_pose = final_pose
        self.finished = finished
        self.interrupted = interrupted

    def __len__(self):
        return len(self.metrics)

    def table(self) -> list[dict]:
        """Tidy rows (one per world) of the scalar metrics, for pandas or polars."""
        rows = []
        for m in self.metrics:
            row = {k: v for k, v in m.items() if not isinstance(v, (dict, list))}
            row.update({f"prey_{k}_periods": v for k, v in m["prey_mode_periods"].items()})
            rows.append(row)
        return rows

    def to_csv(self, path: str | Path) -> Path:
        import csv

        rows = self.table()
        path = Path(path)
        with path.open("w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=list(rows[0]) if rows else [])
            w.writeheader()
            w.writerows(rows)
        return path


def _check_shared_geometry(scenarios) -> None:
    """Worlds of a batch share the obstacles' sampled boundary: refuse per-world values of
    ``boundary_resolution`` (the one parameter that changes it)."""
    first = scenarios[0].params.boundary_resolution
    for i, sc in enumerate(scenarios):
        if sc.params.boundary_resolution != first:
            raise ValueError(
                f"params[{i}].boundary_resolution = {sc.params.boundary_resolution:g}: every "
                f"world of a batch must use the same ({first:g} for world 0), since the worlds "
                "share the obstacles' sampled boundary; run one batch per value")


def _redo_overflowed(scenarios, worlds, metrics, arrays, stop_on_capture, record) -> list[int]:
    """Worlds whose contact buffer overflowed, run again alone with simulate's 4,096 records
    up to the period each reached (the engine is deterministic, so the state is the same and
    only the contact list grows): their metrics and contacts then equal a lone simulate.
    Returns the worlds redone."""
    redone = []
    for i, (sc, w) in enumerate(zip(scenarios, worlds)):
        if w.clock[CLK_CONTACTS] <= len(w.contacts) or len(w.contacts) >= LONE_CONTACTS:
            continue
        lone = make_world(sc, sc.seed, LONE_CONTACTS)
        step(lone, int(w.clock[CLK_PERIOD]), stop_on_capture, None,
             sc.on_collision == "disable")
        if not (np.array_equal(lone.pose, w.pose) and np.array_equal(lone.clock, w.clock)):
            raise RuntimeError(f"world {i} (seed {sc.seed}): the lone rerun differs from the "
                               "batch; please report this")
        metrics[i] = {**world_metrics(sc, lone),     # (the recorded metrics stay)
                      **{k: metrics[i][k] for k in RECORDED_METRICS}}
        if record:
            arrays[i]["contacts"] = world_contacts(lone).copy()
        redone.append(i)
    return redone


def simulate_batch(scenario: Scenario | str | Path, seeds: Sequence[int],
                   periods: Optional[int] = None, stop_on_capture: bool = True,
                   record: bool = False, record_every: int = 1,
                   params: Optional[Sequence[dict]] = None, parallel: bool = True,
                   progress: Optional[Callable[[int, int], None]] = None,
                   max_contacts: int = 64,
                   strategies: Optional[Sequence] = None,
                   faults: Optional[Sequence] = None,
                   safety: Optional[Sequence] = None) -> BatchResult:
    """Run one world per seed of ``scenario`` in one compiled call per chunk of periods.

    seeds: one per world (≥ 0). params: optional per-world parameter overrides (a list as
    long as seeds of dicts like ``{"attraction_gain": 1.0}``). record: keep the per-period
    arrays (memory: about 100 bytes × robots × periods per world), one row every
    ``record_every`` periods. parallel: use all cores (``numba.prange``); False for one.
    progress: called as ``progress(periods_done, periods_total)`` after each chunk of
    periods (None or False: nothing; :func:`swarmhunt.viz.progress.progress_bar` draws a
    bar: the engine reports, never draws). max_contacts: contact records kept
    per world during the batch (memory: 48 bytes each per world). A world whose contacts
    overflow it is run again alone afterwards with the 4,096 records of a lone
    :func:`~swarmhunt.simulate`, so every metric (collision counts included) and the
    ``contacts`` array equal a lone run's, bit for bit; ``contacts_truncated`` is then True
    only where the lone run overflows its 4,096 too (collision counts are then lower
    bounds, as for a lone run). Every world shares one ``boundary_resolution``.
    strategies: optional per-world
    strategies (a list as long as seeds of names or ``{"name": ..., **params}``; one batch may
    mix them); default the scenario's ``[strategy]``. faults: optional per-world fault lists
    (each a list of dicts as in :func:`~swarmhunt.simulate`); default the scenario's.
    safety: optional per-world safety stages (a list as long as seeds of kinds or
    ``{"kind": ..., **params}``, as in :func:`~swarmhunt.simulate`); default the scenario's.
    """
    seeds = [int(s) for s in seeds]
    if not seeds:
        raise ValueError("seeds: give at least one seed")
    if params is not None and len(params) != len(seeds):
        raise ValueError(f"params: {len(params)} entries for {len(seeds)} seeds; give one "
                         "dict per world or None")
    if int(record_every) < 1:
        raise ValueError(f"record_every = {record_every}: must be a whole number ≥ 1")
    if faults is not None and len(faults) != len(seeds):
        raise ValueError(f"faults: {len(faults)} entries for {len(seeds)} seeds; give one list "
                         "per world or None")
    if strategies is not None and len(strategies) != len(seeds):
        raise ValueError(f"strategies: {len(strategies)} entries for {len(seeds)} seeds; give "
                         "one per world or None")
    if progress is False:
        progress = None
    if progress is not None and not callable(progress):
        raise TypeError(f"progress = {progress!r}: give a callable progress(done, total) or "
                        "None; for a bar, use swarmhunt.viz.progress.progress_bar (the engine "
                        "does not draw)")
    if safety is not None and (isinstance(safety, (str, dict)) or len(safety) != len(seeds)):
        raise ValueError(f"safety = {safety!r}: give a list of one safety stage per world "
                         f"({len(seeds)}) or None")
    base = resolve_scenario(scenario, None, periods)
    seeds_only = params is None and strategies is None and faults is None and safety is None
    if seeds_only and min(seeds) >= 0:
        # only the seed differs (validated here): copies, not a validation per world
        scenarios = [base.model_copy(update={"seed": s}) for s in seeds]
    else:
        scenarios = [base.with_changes(seed=s, **({"params": params[i]} if params else {}),
                                       **({"strategy": strategies[i]} if strategies else {}),
                                       **({"faults": list(faults[i])} if faults else {}),
                                       **({"safety": safety[i]} if safety else {}))
                     for i, s in enumerate(seeds)]
    if int(max_contacts) < 1:
        raise ValueError(f"max_contacts = {max_contacts}: must be a whole number ≥ 1")
    _check_shared_geometry(scenarios)
    shared = base.model_params if params is None else None     # the same for every world
    obstacles = base.obstacle_set()                  # one boundary for all (checked above)
    if seeds_only and not base.faults:
        # seeds only: one world built, the others its copies with their own generators
        first = make_world(scenarios[0], seeds[0], int(max_contacts), shared, obstacles)
        st, cfg, worlds = World.reseeded(first, [seed_state(s) for s in seeds],
                                         base.prey.heading)
    else:
        worlds = [make_world(sc, sc.seed, int(max_contacts), shared, obstacles)
                  for sc in scenarios]
        # one batch array per bundle field; each world then views into it
        st = stack([w.state for w in worlds], WorldState)
        cfg = stack([w.config for w in worlds], Config)
        for i, w in enumerate(worlds):
            w.use(st, cfg, i)
    total = base.max_periods
    W, m = len(worlds), len(base.robots)
    rows = total // record_every + 1
    any_faults = any(w.has_faults for w in worlds)
    rec = new_records(m, rows, W, any_faults) if record else new_records(0, 0)
    kernel = run_batch_parallel if parallel else run_batch_serial
    sw = world_switches(worlds[0], any_faults, cfg.sid)
    disable = base.on_collision == "disable"
    k, interrupted = 0, False
    try:
        while k < total:
            k = min(k + BATCH_CHUNK, total)
            call_kernel(kernel, st, worlds[0].geometry, cfg, rec,
                        control(k, stop_on_capture, disable, record, record_every, any_faults),
                        *sw)
            if progress:
                progress(k, total)
            if stop_on_capture and np.all(st.clock[:, CLK_CAPTURE] >= 0):
                break
    except KeyboardInterrupt:
        interrupted = True
    arrays, finished = [], []
    for i, (sc, w) in enumerate(zip(scenarios, worlds)):
        done = int(w.clock[CLK_PERIOD])
        finished.append(done >= total or (stop_on_capture and w.clock[CLK_CAPTURE] >= 0))
        if record:
            n = done // record_every
            arrays.append({name: v[i][: n + 1] if name in STATE_RECORDS else v[i][:n]
                           for name, v in rec._asdict().items()
                           if name != "fault_applied" or w.has_faults})
            arrays[-1]["contacts"] = world_contacts(w).copy()
        else:
            arrays.append({})
        assert_finite({**arrays[-1], "final_pose": w.pose, "final_prey": w.prey},  # issue 23
                      f"world {i} of {base.name} (seed {sc.seed})", record_every)
    # the per-period hunting metrics from records of every period
    metrics = worlds_metrics(scenarios, worlds, arrays if record and record_every == 1 else None,
                             st, cfg)
    _redo_overflowed(scenarios, worlds, metrics, arrays, bool(stop_on_capture), record)
    return BatchResult(scenarios, metrics, arrays, st.pose.copy(), finished, interrupted)
