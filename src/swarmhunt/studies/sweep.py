"""Parameter sweeps that test the stability bounds of Section 4 against measured runs.

:func:`iter_sweep` / :func:`sweep` run a scenario over a grid of control periods Γ and
attraction gains c_1 (``attraction_gain``), a few seeds each, and return one record per run
(:data:`COLUMNS`); :func:`write_csv` writes records as they arrive (an interrupted sweep keeps
the rows it finished), :func:`read_csv` reads them back, and :func:`plot_sweep`
(:mod:`swarmhunt.viz.studies`, where it is drawn) draws capture period against Γ with the
theorem bounds on the same axes (:func:`sweep_bounds`, also there). ``swarmhunt check SCENARIO
--sweep`` is the command-line front end.
"""

from __future__ import annotations

import csv
import math
from pathlib import Path
from typing import Callable, Iterable, Iterator, Optional, Sequence

from ..viz.studies import plot_sweep, sweep_bounds  # noqa: F401  (this module's API too)
from .spec import MAX_VALUES, GridError, parse_values  # noqa: F401  (this module's API too)

#: CSV columns, one row per run. ``mu`` is Theorem 2's μ measured over the run
#: (:func:`swarmhunt.stability.mu_from_run`), empty when no robot-period is valid.
COLUMNS = ("gamma", "attraction_gain", "seed", "captured", "capture_period", "periods",
           "radius_error_max", "ring_gap_deg_min", "ring_gap_deg_max", "min_robot_distance",
           "mu")

#: Defaults of ``swarmhunt check --sweep``.
DEFAULT_GAMMAS = "0.2:2.6:0.1"
DEFAULT_GAINS = "0.4,0.8,1.2"
DEFAULT_SEEDS = 4

_INT_COLS = {"seed", "capture_period", "periods"}
_FLOAT_COLS = {"gamma", "attraction_gain", "radius_error_max", "ring_gap_deg_min",
               "ring_gap_deg_max", "min_robot_distance", "mu"}


# ---------------------------------------------------------------------------------------------
# grid specifications (parsed as a study's grid values are: one parser, spec.parse_values)


def seed_list(base: int, count: int, option: str = "--seeds") -> list[int]:
    """``count`` consecutive seeds from ``base`` (the scenario's seed): base, base+1, ..."""
    if isinstance(count, bool) or not isinstance(count, int) or count < 1:
        raise GridError(f"{option} {count!r}: must be a whole number >= 1")
    if count > MAX_VALUES:
        raise GridError(f"{option} {count!r}: more than {MAX_VALUES} seeds")
    return [int(base) + i for i in range(count)]


# ---------------------------------------------------------------------------------------------
# running the grid


def _values(name: str, values) -> list[float]:
    try:
        out = [float(v) for v in values]
    except (TypeError, ValueError):
        raise GridError(f"{name} = {values!r}: must be numbers") from None
    if not out:
        raise GridError(f"{name}: no values")
    if not all(math.isfinite(v) and v > 0 for v in out):
        raise GridError(f"{name} = {values!r}: every value must be finite and > 0")
    return out


def grid_size(gammas: Sequence[float], gains: Sequence[float], seeds: Sequence[int]) -> int:
    """Number of runs in the grid."""
    return len(gammas) * len(gains) * len(seeds)


def sweep_points(scenario, gammas: Sequence[float], gains: Sequence[float],
                 seeds: Sequence[int], periods: Optional[int] = None) -> list[tuple]:
    """The validated sweep: [(c_1, Γ, scenario with both set, seed), ...] in run order (the
    grid expanded by the study's own :func:`~.spec.grid_points`, then a scenario and the
    seeds per point).

    Raises :class:`GridError` (or ``ScenarioError``) before anything runs if a value is bad.
    """
    from ..world.scenario import Scenario, load_scenario
    from .spec import StudySpec, grid_points as study_grid

    if not isinstance(scenario, Scenario):
        scenario = load_scenario(scenario)
    gammas = _values("gammas", gammas)
    gains = _values("gains", gains)
    seeds = list(seeds)
    if not seeds or not all(isinstance(s, int) and not isinstance(s, bool) and s >= 0
                            for s in seeds):
        raise GridError(f"seeds = {seeds!r}: must be whole numbers >= 0")
    if periods is not None:
        scenario = scenario.with_changes(max_periods=periods)
    # the grid of the study that sweep_study builds (one grid expansion: spec.grid_points)
    grid = StudySpec.model_construct(grid=sweep_study("-", "-", gammas, gains, seeds)["grid"])
    points = [(p["attraction_gain"], p["control_period"]) for p in study_grid(grid)]
    points = [(c1, g, scenario.with_changes(control_period=g, params={"attraction_gain": c1}))
              for c1, g in points]
    return [(c1, g, sc, seed) for c1, g, sc in points for seed in seeds]


def iter_sweep(scenario, gammas: Sequence[float], gains: Sequence[float], seeds: Sequence[int],
               periods: Optional[int] = None,
               progress: Optional[Callable[[int, int, dict], None]] = None) -> Iterator[dict]:
    """Run ``scenario`` for every (c_1, Γ, seed) of the grid, yielding one record per run.

    scenario: a ``Scenario``, built-in name or path. gammas: control periods Γ (T, > 0).
    gains: attraction gains c_1 (1/T, > 0). seeds: prey seeds (>= 0). periods: the period
    limit of every run (default: the scenario's ``max_periods``); runs stop at capture.
    progress: called as ``progress(done, total, record)`` after each run, once the consumer
    has taken the record (so a progress callback that raises never loses a finished row).
    Records have the keys of :data:`COLUMNS`, in that order, and come c_1 by c_1, Γ by Γ,
    seed by seed. Every grid point is validated before the first run.
    """
    from ..engine.run import simulate
    from ..model.stability import mu_from_run

    points = sweep_points(scenario, gammas, gains, seeds, periods)
    total = len(points)
    for done, (c1, g, sc, seed) in enumerate(points, 1):
        run = simulate(sc, seed=seed)
        m = run.metrics
        rec = dict(gamma=g, attraction_gain=c1, seed=int(seed), captured=bool(m["captured"]),
                   capture_period=m["capture_period"], periods=int(m["periods"]),
                   radius_error_max=float(m["radius_error_max"]),
                   ring_gap_deg_min=float(m["ring_gap_deg_min"]),
                   ring_gap_deg_max=float(m["ring_gap_deg_max"]),
                   min_robot_distance=m["min_robot_distance"], mu=mu_from_run(run).mu)
        yield rec                 # the consumer (write_csv) stores the row before we go on
        if progress is not None:
            progress(done, total, rec)


def sweep(scenario, gammas, gains, seeds, periods=None, progress=None) -> list[dict]:
    """All records of :func:`iter_sweep` as a list (same arguments)."""
    return list(iter_sweep(scenario, gammas, gains, seeds, periods, progress))


# ---------------------------------------------------------------------------------------------
# CSV


def _cell(v) -> str:
    if v is None:
        return ""
    if isinstance(v, bool):
        return "True" if v else "False"
    if isinstance(v, float):
        return repr(v)
    return str(v)


def write_csv(records: Iterable[dict], path: str | Path) -> int:
    """Write records to ``path`` as they arrive, one flushed row each; return the row count.

    The header is :data:`COLUMNS`; missing values (``None``) are empty cells, booleans are
    ``True``/``False``, floats are written exactly (``repr``). If the records stop early (an
    exception such as KeyboardInterrupt inside the iterator), the rows written so far stay in
    the file and the exception propagates.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    n = 0
    with path.open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(COLUMNS)
        fh.flush()
        for rec in records:
            w.writerow([_cell(rec.get(c)) for c in COLUMNS])
            fh.flush()
            n += 1
    return n


def read_csv(path: str | Path) -> list[dict]:
    """Records from a CSV written by :func:`write_csv`, with the types of :func:`iter_sweep`."""
    out = []
    with Path(path).open(newline="") as fh:
        for row in csv.DictReader(fh):
            rec = {}
            for c in COLUMNS:
                v = row.get(c, "")
                if v == "" or v is None:
                    rec[c] = None
                elif c == "captured":
                    rec[c] = v == "True"
                elif c in _INT_COLS:
                    rec[c] = int(v)
                else:
                    rec[c] = float(v)
            out.append(rec)
    return out


# ---------------------------------------------------------------------------------------------
# CSV and figure together, on the study runner (the command line's sweep)


def sweep_study(scenario_file: str, name: str, gammas, gains, seeds, periods=None) -> dict:
    """The study (a spec mapping, see :mod:`.spec`) of a Γ × c_1 sweep: grid c_1 then Γ,
    the given seeds, Theorem 2's μ measured per episode. The built-in study
    ``paper-gamma-sweep`` is this grid with the defaults of ``check --sweep``."""
    import re

    spec = dict(name=re.sub(r"[^A-Za-z0-9._-]", "-", f"{name}-sweep").lstrip("-._") or "sweep",
                scenarios=[scenario_file], strategies=["svf"], seeds=[int(s) for s in seeds],
                measure_mu=True,
                grid=dict(mode="product", attraction_gain=[float(c) for c in gains],
                          control_period=[float(g) for g in gammas]))
    if periods is not None:
        spec["periods"] = int(periods)
    return spec


def record_from_row(row: dict) -> dict:
    """A sweep record (:data:`COLUMNS`) from a study row (``load_study`` / the runner)."""
    def num(v):
        return None if v is None or v != v else v

    cap = num(row["capture_period"])
    return dict(gamma=float(row["control_period"]), attraction_gain=float(row["attraction_gain"]),
                seed=int(row["seed"]), captured=bool(row["captured"]),
                capture_period=None if cap is None else int(cap), periods=int(row["periods"]),
                radius_error_max=float(row["radius_error_max"]),
                ring_gap_deg_min=float(row["ring_gap_deg_min"]),
                ring_gap_deg_max=float(row["ring_gap_deg_max"]),
                min_robot_distance=num(row["min_robot_distance"]), mu=num(row.get("mu")))


def sweep_to_files(scenario, gammas, gains, seeds, out_dir: str | Path, periods=None,
                   progress=None, workers: int = 0, scheduler=None) -> dict:
    """Run the grid on the study runner, then write ``out_dir/sweep.csv`` and ``sweep.png``.

    Same grid arguments as :func:`iter_sweep`. ``out_dir`` becomes a study folder
    (``scenario.toml``, ``study.json``, ``results/*.parquet``, see :mod:`.runner`): a rerun with
    the same grid and folder runs only what is missing. workers / scheduler: as
    :func:`~swarmhunt.studies.runner.run_study` (default: in this process). progress:
    ``progress(done, total, record)`` per run, called once the run's chunk is stored. A
    KeyboardInterrupt stops the sweep: the chunks finished are in the store, the CSV and the
    figure, and ``interrupted`` is True in the result (the interrupt is not re-raised). The CSV
    lists the runs c_1 by c_1, Γ by Γ, seed by seed. Returns dict(records, csv, png (None
    without records), interrupted, seconds (of the runs), total (runs in the grid), store (the
    results folder), failed (episodes in failed chunks)).
    """
    from ..world.scenario import Scenario, load_scenario
    from .runner import run_study
    from .store import read_table

    if not isinstance(scenario, Scenario):
        scenario = load_scenario(scenario)
    points = sweep_points(scenario, gammas, gains, seeds, periods)     # errors before files
    total = len(points)
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    sc_file = out_dir / "scenario.toml"
    text = scenario.to_toml()
    if not sc_file.is_file() or sc_file.read_text() != text:
        sc_file.write_text(text)
    spec = sweep_study(sc_file.name, scenario.name, gammas, gains, seeds, periods)
    csv_path, png_path = out_dir / "sweep.csv", out_dir / "sweep.png"
    count = [0]

    def each_chunk(state):
        if progress is None:
            return
        if not state["rows"] and count[0] == 0 and state["present"]:
            count[0] = state["present"]
        for row in state["rows"]:
            count[0] += 1
            progress(count[0], total, record_from_row(row))

    interrupted = False
    failed = 0
    seconds = 0.0
    try:
        res = run_study(spec, out_dir, workers=workers, scheduler=scheduler, folder=out_dir,
                        progress=each_chunk)
        seconds, failed = res.seconds, res.failed_episodes
    except KeyboardInterrupt:
        interrupted = True
    order = {(c1, g, sd): i for i, (c1, g, _, sd) in enumerate(points)}
    rows = read_table(out_dir).to_pylist()
    records = sorted((record_from_row(r) for r in rows),
                     key=lambda r: order.get((r["attraction_gain"], r["gamma"], r["seed"]),
                                             len(order)))
    write_csv(records, csv_path)
    if records:
        limit = periods if periods is not None else scenario.max_periods
        plot_sweep(records, scenario.model_params, png_path, period_limit=limit,
                   scenario_gamma=scenario.control_period,
                   title=f"{scenario.name}: capture period against Γ ({len(records)} runs, "
                         f"{len(set(r['seed'] for r in records))} seeds per point"
                         + (", interrupted" if interrupted else "") + ")")
    return dict(records=records, csv=csv_path, png=png_path if records else None,
                interrupted=interrupted, seconds=seconds, total=total,
                store=out_dir / "results", failed=failed)
