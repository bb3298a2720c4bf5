"""A recorded episode and its folder: :class:`Run` (what :func:`~.run.simulate` returns),
``Run.save`` (data only: run.npz, metrics.json, scenario.toml), :func:`load_run`, and the
list of files a run folder holds (``RUN_FILES``, :func:`clear_run_files`)."""

from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np

from ..world.scenario import Scenario, validate_scenario


class Run:
    """A recorded episode: the resolved ``scenario``, the ``arrays`` and the ``metrics``.

    Arrays (state rows 0..T, period rows 0..T-1): robot_pose (T+1, m, 3) x, y, θ;
    prey_pose (T+1, 4) x, y, heading, speed; radial_error (T+1, m) ‖p_j1‖ - c_r (Fig 6);
    f_ab (T+1, m) eq (9) (Fig 7); sigma (T+1, m, 2) deflection cosines; neighbours
    (T+1, m, 2) ids (robot index, or m + boundary point, -1 none); neighbour_dist (T+1, m, 2);
    neighbour_kind (T+1, m, 2) k' (0 none, 1 robot, 2 static, 3 dynamic obstacle);
    control_mode (T, m) 0 SVF / 1 following barriers / 2 disabled; plan (T, m, 4) turn,
    turning time, cruise speed, stop time (exact poses inside a period: :meth:`poses_at`);
    prey_mode (T,) 0 wander / 1 confront / 2 escape; min_robot_distance (T,) exact per period;
    obstacle_clearance (T, m) and prey_clearance (T,) minimum clearance per period (inf
    without obstacles); contacts (n, 6) period, time, robot (-1 prey), other kind (1 robot,
    2 obstacle), other index, clearance; fb_state (m, 6) final per-robot rows: SVF's
    following-barriers mode (the control mode), side, counter, latch, the robot status
    (model.status) and the barrier (model.status.saved_fb_state);
    obstacle_* the obstacles' flat arrays (``obstacles.ObstacleSet.from_arrays``).
    """

    def __init__(self, scenario: Scenario, arrays: dict, metrics: dict):
        self.scenario = scenario
        self.arrays = arrays
        self.metrics = metrics

    def __getattr__(self, name):
        arrays = self.__dict__.get("arrays", {})
        if name in arrays:
            return arrays[name]
        raise AttributeError(name)

    def __repr__(self):
        m = self.metrics
        return (f"Run({m['scenario']!r}, seed={m['seed']}, periods={m['periods']}, "
                f"captured={m['captured']}, capture_period={m['capture_period']})")

    @property
    def params(self):
        return self.scenario.model_params

    @property
    def obstacles(self):
        """The run's obstacles (``obstacles.ObstacleSet``): ``polylines_at(t)`` gives every
        part's world vertices at time t (period k starts at t = k·Γ)."""
        from ..world.obstacles import ObstacleSet

        return ObstacleSet.from_arrays(self.arrays, [o.name or f"{o.kind}{i + 1}" for i, o in
                                                     enumerate(self.scenario.obstacles)])

    def poses_at(self, period: int, t: float) -> np.ndarray:
        """Exact robot poses (m, 3) at time t ∈ [0, Γ] (T) into period ``period`` (closed form,
        eqs 8-11). A thinned run (``record_every`` N > 1) has the plans of every N-th period
        only: ``period`` must then be a multiple of N."""
        from ..model.motion import poses_at

        every, rows = self.record_every, self.arrays["plan"].shape[0]
        if not 0 <= period < rows * every or period % every:
            allowed = f"0..{rows - 1}" if every == 1 else \
                f"multiples of record_every = {every} in 0..{(rows - 1) * every}"
            raise ValueError(f"period = {period}: allowed {allowed}")
        if not 0.0 <= t <= self.scenario.control_period:
            raise ValueError(f"t = {t}: allowed [0, {self.scenario.control_period}]")
        plan = self.arrays["plan"][period // every]
        return poses_at(self.arrays["robot_pose"][period // every], plan[:, :3],
                        np.minimum(t, plan[:, 3]), self.params)

    @property
    def record_every(self) -> int:
        """Periods between recorded rows (row i holds state and period i·record_every)."""
        return int(self.metrics.get("record_every") or 1)

    def save(self, out_dir: str | Path) -> Path:
        """Write run.npz, scenario.toml and metrics.json into out_dir: data only (the figures
        are :func:`swarmhunt.viz.save_figures`'s, which ``swarmhunt run`` calls after it).
        Each file is written to a temporary name and renamed (``os.replace``), so a file of
        the folder is either complete or absent; metrics.json comes after the data it
        describes."""
        out = Path(out_dir)
        out.mkdir(parents=True, exist_ok=True)
        with atomic_file(out / "run.npz") as tmp:
            with open(tmp, "wb") as f:
                np.savez_compressed(f, **self.arrays)
        with atomic_file(out / "scenario.toml") as tmp:
            tmp.write_text(
                f"# Fully resolved scenario of this run: `swarmhunt run {out / 'scenario.toml'}`"
                " repeats it.\n" + self.scenario.to_toml(), encoding="utf-8")
        with atomic_file(out / "metrics.json") as tmp:
            tmp.write_text(json.dumps(self.metrics, indent=2) + "\n", encoding="utf-8")
        return out


# The files a run folder holds: what ``Run.save`` writes (data, metrics, scenario, figures) and
# what ``swarmhunt animate`` / ``report`` add. ``clear_run_files`` removes only these.
FIGURES = ("trajectory", "radial_error", "f_ab", "snapshots", "ring_quality")  # plotting.PLOTS
RUN_FILES = ("run.npz", "metrics.json", "scenario.toml", "report.html", "animation.gif",
             "animation.mp4") + tuple(f"{f}.{x}" for f in FIGURES for x in ("png", "svg", "pdf"))
RUN_FILE_GLOBS = (".*.tmp", ".*.tmp.*", ".figures-*")   # what an interrupted save leaves


class atomic_file:
    """``with atomic_file(path) as tmp:`` write ``tmp`` (``.NAME.PID.tmp`` beside ``path``,
    ending in ``path``'s own suffix when ``keep_suffix``: for writers that pick the format
    from it), renamed onto ``path`` when the block succeeds and removed when it fails: the
    file is complete or absent."""

    def __init__(self, path: Path, keep_suffix: bool = False):
        self.path = Path(path)
        end = self.path.suffix if keep_suffix else ""
        self.tmp = self.path.with_name(f".{self.path.name}.{os.getpid()}.tmp{end}")

    def __enter__(self) -> Path:
        return self.tmp

    def __exit__(self, kind, value, tb):
        if kind is None:
            os.replace(self.tmp, self.path)
        else:
            self.tmp.unlink(missing_ok=True)
        return False


def run_files(run_dir: str | Path) -> list[Path]:
    """The files (and leftover temporary folders) in run_dir that a run writes."""
    d = Path(run_dir)
    found = {d / n for n in RUN_FILES if (d / n).exists()}
    for pattern in RUN_FILE_GLOBS:
        found.update(d.glob(pattern))
    return sorted(found)


def clear_run_files(run_dir: str | Path) -> tuple[list[Path], list[Path]]:
    """Remove the files of an old run from run_dir (only those :func:`run_files` names);
    returns (removed, kept): anything else in the folder is left alone."""
    import shutil

    d = Path(run_dir)
    removed = run_files(d)
    for p in removed:
        shutil.rmtree(p) if p.is_dir() else p.unlink()
    return removed, sorted(set(d.iterdir()) - set(removed))


class RunFolderError(FileNotFoundError):
    """A folder that is not a complete run folder; the message says what is wrong."""


def load_run(run_dir: str | Path) -> Run:
    """Load a run written by :meth:`Run.save` (or ``swarmhunt run``); a folder that is not
    one, or is incomplete or damaged, raises :class:`RunFolderError` saying what it lacks."""
    import tomllib
    import zipfile
    import zlib

    d = Path(run_dir)
    if not d.is_dir():
        raise RunFolderError(f"{d}: not a run folder (no such folder)" if not d.exists()
                             else f"{d}: not a run folder (a file)")
    need = ("run.npz", "metrics.json", "scenario.toml")
    missing = [n for n in need if not (d / n).is_file()]
    if len(missing) == len(need):
        raise RunFolderError(f"{d}: not a run folder (none of {', '.join(need)})")
    if missing:
        partial = [p.name for p in d.glob(".*.tmp")]
        why = (f"a save was interrupted (temporary files left: {', '.join(partial)})"
               if partial else "the run was stopped while saving, or files were removed")
        raise RunFolderError(f"{d}: incomplete run folder: missing {', '.join(missing)} "
                             f"({why}); run the scenario again")
    try:
        with np.load(d / "run.npz") as z:
            arrays = {k: z[k] for k in z.files}
    except (zipfile.BadZipFile, zlib.error, ValueError, OSError, EOFError) as err:
        raise RunFolderError(f"{d}: run.npz is damaged ({type(err).__name__}: {err}); run the "
                             "scenario again") from None
    try:
        metrics = json.loads((d / "metrics.json").read_text(encoding="utf-8"))
    except (ValueError, UnicodeDecodeError) as err:
        raise RunFolderError(f"{d}: metrics.json is damaged ({err})") from None
    scenario = validate_scenario(tomllib.loads((d / "scenario.toml").read_text(encoding="utf-8")),
                                 str(d / "scenario.toml"))
    return Run(scenario, arrays, metrics)
