"""Grouped statistics of a study folder: :func:`summarize` (a DataFrame), :func:`plot_summary`.

``swarmhunt study summary DIR [--by strategy,scenario]`` prints the table and writes
``DIR/summary.csv`` and ``DIR/summary.png`` (drawn by :mod:`swarmhunt.viz.studies`, which
imports matplotlib inside its functions only).
"""

from __future__ import annotations

from pathlib import Path
from typing import Sequence

from ..viz.studies import MAX_BOXES, MAX_WIDTH  # noqa: F401  (plot_summary's limits)

#: Default grouping.
DEFAULT_BY = ("scenario", "strategy")

#: The columns of :func:`summarize`, after the grouping keys.
STATS = ("episodes", "captured", "capture_rate", "capture_period_q1", "capture_period_median",
         "capture_period_q3", "ring_gap_deg_max_median", "ring_gap_deg_min_median",
         "collisions_mean", "episodes_with_collisions", "min_robot_distance_min")


def grouping(df, by: Sequence[str] = DEFAULT_BY) -> list:
    """The columns to group by: ``by``, plus ``fault_set`` and ``safety`` when ``by`` is the
    default and the study ran more than one of them (a summary pooling every fault set, the
    clean runs with the ones that lost half the robots, or runs with and without the safety
    stage, describes none of them). Any other ``by`` is kept as given, so ``["strategy"]``
    pools them."""
    by = list(by)
    if by == list(DEFAULT_BY):
        by += [c for c in ("fault_set", "safety")
               if c in df.columns and df[c].nunique(dropna=False) > 1]
    return by


def summarize(df, by: Sequence[str] = DEFAULT_BY):
    """Grouped statistics of a study's rows (as from ``load_study``), one row per group.

    capture_rate: captured / episodes; capture_period_*: quartiles and median over the captured
    episodes (missing when none captured); ring_gap_deg_*_median: the medians of the final
    ring's largest and smallest angular gaps (even ring: 360°/m both); collisions_mean: robot
    and obstacle collision events per episode; min_robot_distance_min: the closest two robots
    came in any episode of the group. by: column names (a ValueError names an unknown one);
    the default (also when named) adds ``fault_set`` where there are several (:func:`grouping`).
    """
    import pandas as pd

    by = grouping(df, by)
    missing = [b for b in by if b not in df.columns]
    if missing:
        raise ValueError(f"--by {','.join(by)}: no column {missing[0]!r}; columns: "
                         + ", ".join(df.columns))
    rows = []
    for key, g in df.groupby(by, sort=True, dropna=False):
        key = key if isinstance(key, tuple) else (key,)
        cap = g["capture_period"][g["captured"]].astype("float64")
        q = cap.quantile([0.25, 0.5, 0.75]) if len(cap) else None
        rows.append(dict(zip(by, key), episodes=len(g), captured=int(g["captured"].sum()),
                         capture_rate=float(g["captured"].mean()),
                         capture_period_q1=None if q is None else float(q[0.25]),
                         capture_period_median=None if q is None else float(q[0.5]),
                         capture_period_q3=None if q is None else float(q[0.75]),
                         ring_gap_deg_max_median=float(g["ring_gap_deg_max"].median()),
                         ring_gap_deg_min_median=float(g["ring_gap_deg_min"].median()),
                         collisions_mean=float(g["collisions"].mean()),
                         episodes_with_collisions=int((g["collisions"] > 0).sum()),
                         min_robot_distance_min=float(g["min_robot_distance"].min())))
    return pd.DataFrame(rows, columns=by + list(STATS))


def plot_summary(df, by: Sequence[str] = DEFAULT_BY, path: str | Path | None = None,
                 title: str | None = None, dpi: int = 120):
    """:func:`swarmhunt.viz.studies.plot_summary` of the groups :func:`summarize` makes
    (``by`` through :func:`grouping`): capture period per group, the capture rate above
    each box; a Figure (saved to ``path`` if given)."""
    from ..viz.studies import plot_summary as draw

    return draw(df, grouping(df, by), path, title, dpi)
