"""The figures of studies, sweeps and comparisons, drawn from their data (tables, records,
recorded runs); nothing here runs an episode or reads a study spec (viz sits below studies:
:mod:`swarmhunt.studies` computes, these draw).

- :func:`plot_sweep` (with :func:`sweep_bounds`, its Section 4 bounds as numbers): capture
  period against Γ of a Γ × c_1 sweep (``swarmhunt check --sweep``'s ``sweep.png``);
- :func:`plot_summary`: capture period per group (``swarmhunt study summary``'s
  ``summary.png``);
- :func:`plot_box`, :func:`plot_success`, :func:`plot_trajectory_grid`: ``swarmhunt
  compare``'s ``capture_box.png``, ``enclosure_box.png``, ``success.png`` and
  ``trajectories-CASE.png``.

matplotlib is imported inside the functions only (no pyplot: a Figure on the Agg canvas).
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Mapping, Sequence

import numpy as np

#: The strategy every comparison figure puts first (``studies.compare.BASELINE``).
BASELINE = "svf"


def strategy_order(strategies, baseline: str = BASELINE) -> list:
    """The strategies in first-seen order, the baseline first."""
    names = list(dict.fromkeys(strategies))
    return sorted(names, key=lambda s: s != baseline)


# ---------------------------------------------------------------------------------------------
# the comparison (swarmhunt compare)


def _figure(*grid, figsize, **kw):
    """A Figure (no pyplot: importing or plotting leaves the pyplot state alone), laid out
    by constrained layout, and its axes grid."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=figsize, layout="constrained")
    return fig, fig.subplots(*grid, **kw)


#: Figures of the comparison: panels per row, dpi, font size (pt).
GRID_COLS, DPI, FONT = 3, 110, 9


def _panel_grid(n: int, cols: int = GRID_COLS) -> tuple[int, int]:
    """(rows, cols) of a grid holding n panels, at most ``cols`` wide."""
    cols = max(1, min(cols, n))
    return -(-n // cols), cols


def _box(ax, x, d, w=0.5):
    """One Tukey box at x (quartiles, median, whiskers to the furthest value within 1.5 IQR,
    the rest as points), drawn by hand: Axes.boxplot reads every rcParam, which imports
    pyplot."""
    if len(d) == 0:
        return
    q1, med, q3 = np.percentile(d, [25, 50, 75])
    iqr = q3 - q1
    inside = d[(d >= q1 - 1.5 * iqr) & (d <= q3 + 1.5 * iqr)]
    lo, hi = inside.min(), inside.max()
    ax.plot([x - w / 2, x + w / 2, x + w / 2, x - w / 2, x - w / 2], [q1, q1, q3, q3, q1],
            color="k", lw=0.8)
    ax.plot([x - w / 2, x + w / 2], [med, med], color="tab:orange", lw=1.2)
    ax.plot([x, x], [q3, hi], color="k", lw=0.8)
    ax.plot([x, x], [lo, q1], color="k", lw=0.8)
    ax.plot([x - w / 4, x + w / 4], [hi, hi], color="k", lw=0.8)
    ax.plot([x - w / 4, x + w / 4], [lo, lo], color="k", lw=0.8)
    out = d[(d < lo) | (d > hi)]
    ax.plot(np.full(len(out), x), out, "o", mfc="none", mec="k", ms=4)


def plot_box(df, path: Path, column: str = "capture_period", flag: str = "captured",
             baseline: str = BASELINE):
    """Box plots of ``column`` per strategy (successful episodes only; ``baseline`` first),
    one panel per case in a grid of :data:`GRID_COLS` columns; each tick says how many
    episodes succeeded. df: a study's rows (``load_study``)."""
    cases = list(dict.fromkeys(df["scenario"]))
    strats = strategy_order(df["strategy"], baseline)
    groups = df.groupby(["scenario", "strategy"], sort=False).indices   # rows, in df's order
    success = df[flag].fillna(False).to_numpy(dtype=bool)
    values = df[column].astype(float).to_numpy()
    rows, cols = _panel_grid(len(cases))
    fig, axes = _figure(rows, cols, figsize=(3.4 * cols, 0.45 + 3.3 * rows), squeeze=False)
    for i, ax in enumerate(axes.flat):
        if i >= len(cases):
            ax.set_visible(False)
            continue
        c = cases[i]
        labels = []
        for x, s in enumerate(strats, start=1):
            idx = groups.get((c, s), np.zeros(0, np.int64))
            ok = success[idx]
            _box(ax, x, values[idx][ok])
            labels.append(f"{s} ({int(ok.sum())}/{len(idx)})")
        ax.set_xlim(0.4, len(strats) + 0.6)
        ax.set_xticks(range(1, len(strats) + 1), labels, rotation=45, ha="right",
                      rotation_mode="anchor", fontsize=FONT - 1)
        ax.set_title(c, fontsize=FONT + 1)
        ax.tick_params(axis="y", labelsize=FONT - 1)
        ax.grid(True, axis="y", lw=0.3, color="0.88")
        if i % cols == 0:
            ax.set_ylabel(column.replace("_", " "), fontsize=FONT)
    fig.suptitle(f"{column.replace('_', ' ')} of the {flag} episodes (ticks: {flag} / all; "
                 "box: quartiles, whiskers 1.5 IQR)", fontsize=FONT + 1)
    fig.savefig(path, dpi=DPI)
    return fig


def plot_success(t, path: Path):
    """The capture and enclosure rates per case and strategy: one panel per case (a grid of
    :data:`GRID_COLS` columns), a horizontal bar per strategy and rate with its Wilson 95%
    interval and its value written beside it, so a rate of 0 still shows (a dot at 0).
    t: the table of ``studies.compare.comparison_table``."""
    cases = list(dict.fromkeys(t["case"]))
    strats = list(dict.fromkeys(t["strategy"]))
    rows, cols = _panel_grid(len(cases))
    h = 0.5 + 0.42 * len(strats)
    fig, axes = _figure(rows, cols, figsize=(3.6 * cols, 0.7 + h * rows), squeeze=False)
    styles = (("capture", "tab:blue"), ("enclosure", "tab:green"))
    w = 0.38
    for i, ax in enumerate(axes.flat):
        if i >= len(cases):
            ax.set_visible(False)
            continue
        r = t[t.case == cases[i]].set_index("strategy").reindex(strats)
        y0 = np.arange(len(strats))
        for j, (name, colour) in enumerate(styles):
            y = y0 + (j - 0.5) * w
            rate = r[f"{name}_rate"].to_numpy(float)
            lo, hi = r[f"{name}_lo"].to_numpy(float), r[f"{name}_hi"].to_numpy(float)
            ax.barh(y, rate, w, color=colour, alpha=0.8, label=f"{name} rate", gid=name)
            ax.errorbar(rate, y, xerr=np.vstack([rate - lo, hi - rate]).clip(0.0), fmt="o",
                        ms=2.5, color="black", lw=0.8, capsize=2)
            for yy, v, top in zip(y, rate, hi):
                if not np.isnan(v):
                    ax.text(min(top, 1.0) + 0.03, yy, f"{100 * v:.0f}%", va="center",
                            fontsize=FONT - 2, gid=f"{name}-value")
        ax.set_yticks(y0, strats, fontsize=FONT - 1)
        ax.invert_yaxis()
        ax.set_xlim(0, 1.3)
        ax.set_xticks([0, 0.25, 0.5, 0.75, 1.0], ["0", "25", "50", "75", "100%"])
        ax.tick_params(axis="x", labelsize=FONT - 1)
        ax.grid(True, axis="x", lw=0.3, color="0.88")
        ax.set_title(cases[i], fontsize=FONT + 1)
    handles = axes.flat[0].get_legend_handles_labels()
    fig.legend(*handles, loc="outside lower center", ncol=2, fontsize=FONT, frameon=False)
    fig.suptitle("capture and enclosure rates (whiskers: Wilson 95% interval)",
                 fontsize=FONT + 1)
    fig.savefig(path, dpi=DPI)
    return fig


def trajectory_figure_name(case: str) -> str:
    """The file of one case's trajectory figure: trajectories-<case>.png (the case's name
    with anything but letters, digits, '-' and '_' as '_')."""
    import re

    return "trajectories-" + re.sub(r"[^A-Za-z0-9_-]", "_", case) + ".png"


def plot_trajectory_grid(runs: Mapping[str, Sequence[tuple]], out: Path,
                         seed: int = 0) -> list[Path]:
    """Figure 5-style trajectory plots of recorded runs: one figure per case
    (:func:`trajectory_figure_name` in the folder ``out``), one panel per strategy in a grid
    of :data:`GRID_COLS` columns, with the arena legend once below. runs: ``{case:
    [(strategy, Run), ...]}`` (the runs of seed ``seed``, named in the titles; every case
    with the same strategies), as ``studies.compare.trajectory_runs`` gives them. Returns
    the files written."""
    from .plotting import plot_trajectory

    strategies = [s for s, _ in next(iter(runs.values()), [])]
    rows, cols = _panel_grid(len(strategies))
    files = []
    for c, case_runs in runs.items():
        fig, axes = _figure(rows, cols, figsize=(3.6 * cols, 0.9 + 3.7 * rows),
                            squeeze=False)
        handles = []
        for i, ax in enumerate(axes.flat):
            if i >= len(strategies):
                ax.set_visible(False)
                continue
            s, run = case_runs[i]
            plot_trajectory(run, ax=ax)
            leg = ax.get_legend()
            if leg is not None:
                if len(leg.legend_handles) > len(handles):     # the fullest legend
                    handles = list(zip(leg.legend_handles,
                                       [tx.get_text() for tx in leg.get_texts()]))
                leg.remove()
            m = run.metrics
            ax.set_title(f"{s}: " + (f"captured at {m['capture_period']}" if m["captured"]
                                     else f"not captured in {m['periods']}"),
                         fontsize=FONT)
            ax.tick_params(labelsize=FONT - 1.5)
            ax.xaxis.label.set_fontsize(FONT - 1)
            ax.yaxis.label.set_fontsize(FONT - 1)
        if handles:
            fig.legend([h for h, _ in handles], [t for _, t in handles],
                       loc="outside lower center", ncol=4, fontsize=FONT - 1, frameon=False)
        fig.suptitle(f"{c}, seed {seed}: trajectories per strategy", fontsize=FONT + 1.5)
        path = Path(out) / trajectory_figure_name(c)
        fig.savefig(path, dpi=DPI)
        files.append(path)
    return files


# ---------------------------------------------------------------------------------------------
# a study's summary (swarmhunt study summary)

#: plot_summary: boxes per panel at most, and the figure's width cap (inches).
MAX_BOXES, MAX_WIDTH = 20, 12.0


def _panels(groups: list, by: list) -> list:
    """The groups split into panels: by the first key's value when there are more groups
    than :data:`MAX_BOXES` and more than one key, each panel then cut to at most
    MAX_BOXES. Returns [(title, [(index, key, g), ...])]."""
    indexed = [(i, k if isinstance(k, tuple) else (k,), g) for i, (k, g) in enumerate(groups)]
    if len(by) > 1 and len(indexed) > MAX_BOXES:
        facets = {}
        for item in indexed:
            facets.setdefault(item[1][0], []).append(item)
        parts = [(f"{by[0]} = {v}", items) for v, items in facets.items()]
    else:
        parts = [("", indexed)]
    out = []
    for title, items in parts:
        for start in range(0, len(items), MAX_BOXES):
            out.append((title, items[start:start + MAX_BOXES]))
    return out


def plot_summary(df, by: Sequence[str] = ("scenario", "strategy"),
                 path: str | Path | None = None,
                 title: str | None = None, dpi: int = 120):
    """Capture period per group (box: quartiles over the captured episodes, whiskers 5-95 %)
    with the capture rate written above each box; a Figure (saved to ``path`` if given).

    Many groups wrap: with more than :data:`MAX_BOXES` groups and several keys, one panel
    per value of the first key (the others label the boxes), and every panel holds at most
    MAX_BOXES boxes, stacked one under the other in a figure at most :data:`MAX_WIDTH`
    inches wide. df: a study's rows (``load_study``); by: the columns to group by, as given
    (``studies.summary.plot_summary`` adds ``fault_set`` and ``safety`` to the default as
    its ``summarize`` does)."""
    from matplotlib.figure import Figure
    from matplotlib.patches import Rectangle

    by = list(by)
    panels = _panels(list(df.groupby(by, sort=True, dropna=False)), by)
    faceted = bool(panels[0][0])
    widest = max(len(items) for _, items in panels)
    dense = widest > 8
    width = min(MAX_WIDTH, max(5.0, (0.55 if dense else 1.1) * widest + 2))
    height = 3.6 if dense else 3.9
    fig = Figure(figsize=(width, height * len(panels) + 0.3), layout="constrained")
    axes = np.atleast_1d(fig.subplots(len(panels), 1, squeeze=False)[:, 0])
    for ax, (name, items) in zip(axes, panels):
        data = [g["capture_period"][g["captured"]].astype("float64").to_numpy()
                for _, _, g in items]
        shown = [k[1:] if faceted else k for _, k, _ in items]
        labels = [("\n" if not dense else ", ").join(str(v) for v in k) for k in shown]
        pos = list(range(1, len(items) + 1))
        for x, (i, _, _), d in zip(pos, items, data):  # drawn by hand: boxplot imports pyplot
            if not len(d):
                continue
            p5, q1, med, q3, p95 = np.percentile(d, [5, 25, 50, 75, 95])
            ax.add_patch(Rectangle((x - 0.25, q1), 0.5, q3 - q1, fill=False, lw=1.2,
                                   gid=f"box-{i + 1}"))
            ax.plot([x - 0.25, x + 0.25], [med, med], color="tab:orange", lw=1.6)
            ax.plot([x, x], [p5, q1], color="black", lw=1.0)
            ax.plot([x, x], [q3, p95], color="black", lw=1.0)
            ax.plot([x - 0.12, x + 0.12], [p5, p5], color="black", lw=1.0)
            ax.plot([x - 0.12, x + 0.12], [p95, p95], color="black", lw=1.0)
        top = max([float(np.percentile(d, 95)) for d in data if len(d)] or [1.0])
        for x, (_, _, g), d in zip(pos, items, data):
            rate = 100 * float(g["captured"].mean())
            text = (f"{rate:.0f}%\n{len(d)}/{len(g)}" if dense
                    else f"{rate:.0f} % captured\n({len(d)} of {len(g)})")
            ax.text(x, top * 1.04, text, ha="center", va="bottom", fontsize=7 if dense else 8)
        ax.set_xlim(0.4, len(pos) + 0.6)
        ax.set_xticks(pos, labels, fontsize=8, rotation=90 if dense else 0)
        ax.set_ylim(0, top * 1.25)
        ax.set_ylabel("capture period (captured episodes;\nbox: quartiles, whiskers: 5-95 %)",
                      fontsize=8)
        ax.set_xlabel(", ".join(by[1:] if faceted else by), fontsize=8)
        ax.tick_params(axis="y", labelsize=8)
        ax.grid(alpha=0.25, axis="y")
        if name:
            ax.set_title(name, fontsize=9)
    if title:
        fig.suptitle(title)
    if path is not None:
        fig.savefig(path, dpi=dpi)
    return fig


# ---------------------------------------------------------------------------------------------
# a Γ × c_1 sweep (swarmhunt check --sweep)


def sweep_bounds(params, gains: Sequence[float], records: Sequence[dict] = ()) -> dict:
    """The Section 4 bounds drawn by :func:`plot_sweep`, as numbers.

    Returns ``{"theorem4": max(t_mit, t_mahv), "gains": {c_1: {...}}}`` with, per c_1:
    ``theorem1`` = 2/c_1; ``mu`` = the largest μ measured in the records of that c_1 (None if
    none); ``theorem2`` = 2/(d_1 μ) (None without μ); ``eq26`` = (lower, upper) of eq (26)
    with Theorem 2 left out (upper = 2/c_1); ``eq26_mu`` = eq (26) with the measured μ
    (None without μ; lower >= upper means empty).
    """
    from ..model.stability import interval_26, theorem1_upper_bound, theorem4

    t4 = theorem4(params.robot_max_turn_rate, params.robot_max_turn_accel,
                  params.robot_max_speed, params.robot_max_accel, params.prey_walk_speed)
    out = {"theorem4": t4.lower_limit, "gains": {}}
    for c1 in gains:
        p = _with_gain(params, c1)
        mus = [r["mu"] for r in records
               if r.get("mu") is not None and math.isclose(r["attraction_gain"], c1)]
        mu = max(mus) if mus else None
        out["gains"][c1] = dict(
            theorem1=theorem1_upper_bound(c1), mu=mu,
            theorem2=None if mu is None else 2.0 / (params.repulsion_gain * mu),
            eq26=interval_26(p), eq26_mu=None if mu is None else interval_26(p, mu))
    return out


def _with_gain(params, c1):
    import dataclasses

    return dataclasses.replace(params, attraction_gain=float(c1))


def _blank(label: str):
    from matplotlib.lines import Line2D

    return Line2D([], [], ls="none", label=label)


def _median(values: list[float]) -> float:
    s = sorted(values)
    n = len(s)
    return s[n // 2] if n % 2 else 0.5 * (s[n // 2 - 1] + s[n // 2])


def plot_sweep(records: Sequence[dict], params, path: str | Path | None = None, *,
               title: str | None = None, period_limit: int | None = None,
               scenario_gamma: float | None = None, dpi: int = 150):
    """Capture period against Γ, one series per c_1, with the Section 4 bounds; a Figure.

    Each run is a small dot at its capture period (a hollow circle when two robots came
    closer than 2 ``robot_radius``, i.e. touched); runs not captured are crosses in a band
    above the period limit (one row per c_1). The line per c_1 is the median over the seeds (a
    run not captured counts as beyond the limit, so a median in the band means most seeds
    failed). Vertical lines: Theorem 4's lower limit max(t_mit, t_mahv) (black, dashed);
    Theorem 1's upper limit 2/c_1 per c_1 (dash-dot, in the series colour, labelled "off axis"
    when beyond the Γ range); Theorem 2's 2/(d_1 μ) with the largest μ measured for that c_1
    (dotted, visible only when on the axes). Eq (26) is one bar per c_1 under the data, from
    the Theorem 4 limit to 2/c_1 (Theorem 2 left out); the legend says what eq (26) becomes
    with the measured μ. Common entries are in a legend inside the axes, one column per c_1
    below them.
    Artists carry gids: ``theorem4``, ``theorem1-<c1>``, ``theorem2-<c1>``, ``eq26-<c1>``,
    ``median-<c1>``, ``runs-<c1>``, ``contact-<c1>``, ``not-captured-<c1>``, ``scenario`` (c1
    formatted with ``:g``).
    records: as from ``studies.sweep.iter_sweep`` or ``read_csv``. params: the scenario's ``Params``
    (d_1, robot_radius and the Theorem 4 fields). period_limit: the runs' period limit
    (default: the largest ``periods`` among the records). scenario_gamma: the scenario's own
    Γ, drawn as a thin grey line. path: also save a PNG there (``dpi``).
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure
    from matplotlib.patches import Rectangle

    if not records:
        raise ValueError("records: no runs to draw")
    gains = sorted({float(r["attraction_gain"]) for r in records})
    gammas = sorted({float(r["gamma"]) for r in records})
    limit = int(period_limit) if period_limit is not None else max(int(r["periods"])
                                                                   for r in records)
    b = sweep_bounds(params, gains, records)
    captured = [r["capture_period"] for r in records if r["captured"]]
    radius = getattr(params, "robot_radius", None)
    contact = 2.0 * radius if radius else None
    y_top = max([limit] + captured)
    bar_h = y_top * 0.035
    y_nc = [y_top + (1.2 + 0.9 * i) * bar_h for i in range(len(gains))]  # "not captured" rows
    y_bottom = -(len(gains) * 1.35 + 0.6) * bar_h

    span = (gammas[-1] - gammas[0]) or max(gammas[0], 0.1)
    step = min((b2 - a2 for a2, b2 in zip(gammas, gammas[1:])), default=span * 0.1)
    x_lo = min(gammas[0] - step, b["theorem4"] - step)
    x_hi = gammas[-1] + step
    for c1 in gains:                              # pull in 2/c_1 when it is just beyond the grid
        t1 = b["gains"][c1]["theorem1"]
        if gammas[-1] < t1 <= gammas[-1] + 0.3 * span:
            x_hi = max(x_hi, t1 + step)
    x_lo = max(x_lo, 0.0)

    fig = Figure(figsize=(12, 7.4), layout="constrained")
    FigureCanvasAgg(fig)
    ax = fig.add_subplot()
    colours = ["#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b", "#e377c2",
               "#17becf"]
    t4_line = ax.axvline(b["theorem4"], color="black", ls="--", lw=1.4, gid="theorem4",
                         label=f"Theorem 4: Γ > max(t_mit, t_mahv) = {b['theorem4']:.3f}")
    groups = []
    for i, c1 in enumerate(gains):
        col = colours[i % len(colours)]
        key = f"{c1:g}"
        rows = [r for r in records if math.isclose(r["attraction_gain"], c1)]
        hit = [r["captured"] and contact is not None and r["min_robot_distance"] is not None
               and r["min_robot_distance"] < contact for r in rows]
        xs = [r["gamma"] for r, h in zip(rows, hit) if r["captured"] and not h]
        ys = [r["capture_period"] for r, h in zip(rows, hit) if r["captured"] and not h]
        ax.scatter(xs, ys, s=14, color=col, alpha=0.35, lw=0, gid=f"runs-{key}")
        xs = [r["gamma"] for r, h in zip(rows, hit) if h]
        ys = [r["capture_period"] for r, h in zip(rows, hit) if h]
        ax.scatter(xs, ys, s=22, facecolors="none", edgecolors=col, alpha=0.6, lw=0.9,
                   gid=f"contact-{key}")
        xn = [r["gamma"] for r in rows if not r["captured"]]
        ax.scatter(xn, [y_nc[i]] * len(xn), marker="x", s=30, color=col, lw=1.2, zorder=3,
                   gid=f"not-captured-{key}")
        mx, my = [], []
        for g in gammas:
            vals = [r["capture_period"] if r["captured"] else math.inf
                    for r in rows if math.isclose(r["gamma"], g)]
            if vals:
                med = _median(vals)
                mx.append(g)
                my.append(y_nc[i] if math.isinf(med) else med)
        group = [ax.plot(mx, my, "-o", color=col, ms=3.5, lw=1.6, gid=f"median-{key}",
                         label=f"c_1 = {key}: median over the seeds")[0]]
        bb = b["gains"][c1]
        t1 = bb["theorem1"]
        off = "" if t1 <= x_hi else " (off axis →)"
        group.append(ax.axvline(t1, color=col, ls="-.", lw=1.4, gid=f"theorem1-{key}",
                                label=f"Theorem 1: Γ < 2/c_1 = {t1:.3g}{off}"))
        if bb["theorem2"] is not None:
            t2 = bb["theorem2"]
            lo2, hi2 = bb["eq26_mu"]
            off = " (off axis ←)" if t2 < x_lo else " (off axis →)" if t2 > x_hi else ""
            group.append(ax.axvline(t2, color=col, ls=":", lw=1.4, gid=f"theorem2-{key}",
                                    label=f"Theorem 2: Γ < 2/(d_1 μ) = {t2:.2g}{off}"))
            group.append(_blank(f"    μ = {bb['mu']:.3g}, the largest measured"))
            group.append(_blank("    (26) with it: " + (
                "empty" if lo2 >= hi2 else f"{lo2:.3g} < Γ < {hi2:.3g}")))
        groups.append(group)
        lo, hi = bb["eq26"]
        y0 = y_bottom + (0.6 + 1.35 * i) * bar_h
        ax.add_patch(Rectangle((lo, y0), max(hi - lo, 0.0), bar_h, color=col, alpha=0.55,
                               lw=0, gid=f"eq26-{key}"))
        ax.text(x_lo + 0.01 * (x_hi - x_lo), y0 + bar_h / 2, f"(26) c_1 = {key}",
                va="center", ha="left", fontsize=8, color=col)
    ax.axhline(limit, color="0.5", lw=0.8, ls=":")
    ax.text(x_lo + 0.01 * (x_hi - x_lo), y_nc[-1] + 0.7 * bar_h,
            f"not captured within {limit} periods (one row per c_1)", ha="left",
            va="bottom", fontsize=8, color="0.3")
    common = [t4_line]
    if scenario_gamma is not None:
        common.append(ax.axvline(scenario_gamma, color="0.55", lw=0.9, gid="scenario",
                                 label=f"the scenario's Γ = {scenario_gamma:g}"))
    common.append(ax.plot([], [], ls="none", marker="o", color="0.3", alpha=0.4, ms=4,
                          label="one run (seed)")[0])
    if contact is not None:
        common.append(ax.plot([], [], ls="none", marker="o", mfc="none", mec="0.3", ms=5,
                              label=f"captured, but two robots came closer than "
                                    f"2 robot_radius = {contact:g}")[0])
    common.append(ax.plot([], [], ls="none", marker="x", color="0.3",
                          label=f"not captured in {limit} periods")[0])
    common.append(Rectangle((0, 0), 0, 0, color="0.4", alpha=0.55, lw=0,
                            label="bars: eq (26), Theorem 2 left out"))
    ax.set_xlim(x_lo, x_hi)
    ax.set_ylim(y_bottom, y_nc[-1] + 2.2 * bar_h)
    ax.set_xlabel("control period Γ (T)")
    ax.set_ylabel("capture period (periods until the termination test passes)")
    ax.grid(alpha=0.25)
    # the common entries inside the axes, over the (usually empty) upper middle; one column
    # per c_1 below the axes
    ax.legend(handles=common, loc="upper left", bbox_to_anchor=(0.22, 0.93), fontsize=8,
              framealpha=0.92)
    if len(groups) <= 4:
        rows = max(len(g) for g in groups)
        handles = [h for g in groups for h in g + [_blank("") for _ in range(rows - len(g))]]
        ncols = len(groups)
    else:
        handles, ncols = [h for g in groups for h in g], 3
    fig.legend(handles, [h.get_label() for h in handles], loc="outside lower center",
               ncols=ncols, fontsize=8, frameon=False)
    if title:
        ax.set_title(title)
    if path is not None:
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        fig.savefig(path, dpi=dpi)
    return fig
