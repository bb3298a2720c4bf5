"""Drawing recorded runs: figures, animations, the HTML report. Drawing reads a run; it never
steps a world, and running never draws (``Run.save`` writes data only).

``save_figures(run, out_dir)`` writes every figure of a run (what ``swarmhunt run`` and
``swarmhunt plot`` write); the modules: :mod:`.plotting` (the figures), :mod:`.animate`,
:mod:`.report`, and :mod:`.studies`: the figures of studies, sweeps and comparisons, drawn from
their tables and recorded runs (``plot_sweep``, ``plot_summary``, ``plot_box``,
``plot_success``, ``plot_trajectory_grid``, also importable from here; they load on first use).
"""

from __future__ import annotations

import os
import shutil
import tempfile
from pathlib import Path


def save_figures(run, out_dir, fmt="png") -> list[Path]:
    """Every figure of ``run`` (:data:`.plotting.PLOTS`: trajectory, Figures 6-8, ring quality)
    into ``out_dir`` as ``NAME.FMT`` (fmt: "png", "svg", "pdf" or a sequence of them). Each
    file is drawn under a scratch folder and renamed into place, so a figure in the folder is
    complete or absent. Returns the paths written."""
    from .plotting import plot_all

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    scratch = Path(tempfile.mkdtemp(prefix=".figures-", dir=out))
    written = []
    try:
        for paths in plot_all(run, scratch, fmt).values():
            for path in paths:
                os.replace(path, out / path.name)
                written.append(out / path.name)
    finally:
        shutil.rmtree(scratch, ignore_errors=True)
    return written


#: Names of :mod:`.studies` importable from here, loaded on first use.
_STUDIES = ("plot_box", "plot_success", "plot_summary", "plot_sweep", "plot_trajectory_grid",
            "sweep_bounds")


def __getattr__(name):
    if name in _STUDIES:
        from . import studies

        return getattr(studies, name)
    raise AttributeError(f"module 'swarmhunt.viz' has no attribute {name!r}")
