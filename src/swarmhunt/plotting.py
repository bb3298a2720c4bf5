"""Figures of a recorded :class:`~swarmhunt.run.Run`.

:func:`plot_trajectory` draws the arena view of the paper's Figure 5 (swarm robots
h1..hm hunting the prey t1). matplotlib is imported inside the functions only, so importing
this module (or the package) stays cheap; figures are drawn with the Agg canvas, headless,
and never touch pyplot's global state or open a window.
"""

from __future__ import annotations

from pathlib import Path
from typing import Optional

import numpy as np

DPI = 150
FIG_WIDTH = 5.6  # inches; the height follows the arena's aspect (legend below)
FONT = 8.5  # pt; readable when the figure is printed at about column width


def robot_colors(m: int) -> list:
    """m distinct RGBA colours, neighbours in index order far apart in hue.

    tab20's dark shades come first, then its light ones (so 1..10 robots get the tab10
    hues, 11..20 add the light variants); beyond 20 the hues are spread over ``turbo``.
    """
    from matplotlib import colormaps

    if m <= 20:
        tab = colormaps["tab20"].colors
        order = list(range(0, 20, 2)) + list(range(1, 20, 2))
        return [(*tab[i], 1.0) for i in order[:m]]
    return [colormaps["turbo"](v) for v in np.linspace(0.05, 0.95, m)]


def _title(run) -> str:
    m = run.metrics
    head = f"{run.scenario.name}, seed {m['seed']}, m = {m['robots']}: "
    if m.get("captured"):
        tail = f"captured at period {m['capture_period']}"
        if m["periods"] > m["capture_period"]:
            tail += f" (run to {m['periods']})"
        return head + tail
    return head + f"not captured after {m['periods']} periods"


def _label_positions(starts: np.ndarray, clutter: np.ndarray, box: tuple, lo, hi):
    """Centres for the labels h1..hm: for each start (in robot order), the spot of 32 around
    it (two rings, the near one preferred) that keeps the label box (w, h, data units) inside
    [lo, hi], off the start markers and the labels placed before it, and least crowded by
    the drawn points ``clutter``."""
    w, h = box
    ang = np.linspace(0.0, 2.0 * np.pi, 16, endpoint=False)
    ring = np.stack([np.cos(ang) * (0.5 * w + 0.35 * h), np.sin(ang) * 1.1 * h], axis=1)
    ring = np.concatenate([ring, 1.8 * ring])
    far = np.repeat([0.0, 4.0], len(ang))
    placed = np.empty((0, 2))
    for s in starts:
        cand = s + ring

        def hits(pts, bw, bh):  # boxes of size (bw, bh) around pts that each candidate touches
            d = np.abs(cand[:, None, :] - pts[None, :, :])
            return ((d[..., 0] < bw) & (d[..., 1] < bh)).sum(1)

        d2 = ((cand[:, None, :] - clutter[None, :, :]) ** 2).sum(-1)
        score = np.exp(-d2 / (0.5 * h * h)).sum(1) + far
        score += 50.0 * hits(starts, 0.5 * w + 0.2 * h, 0.7 * h)
        score += 1000.0 * hits(placed, 1.05 * w, 1.05 * h)
        inside = np.all((cand - [0.5 * w, 0.5 * h] >= lo) & (cand + [0.5 * w, 0.5 * h] <= hi), 1)
        score += 1000.0 * ~inside
        placed = np.vstack([placed, cand[int(np.argmin(score))]])
    return placed


def plot_trajectory(run, path: Optional[str | Path] = None, ax=None):
    """Arena plot of a run, after the paper's Figure 5 (Section 5.1.1).

    Shows each robot's path (one colour per robot, labelled h1..hm at its start; hollow
    circle = start, filled circle with a heading tick = end), stretches where the robot was
    following barriers (``control_mode == 1``) as a wide translucent band, the prey's path in
    black (hollow square = start, filled square = end), and, centred on the prey's final
    position, the effective hunting circle c_r (dotted) and the prey's potential domain
    p_r^T (solid). Where the run went on past the capture, the robots' paths after it are
    drawn faded (the formed ring then just escorts the prey). Robot paths are the state poses
    joined by straight segments, which is exact: within a period a robot first turns on the
    spot, then translates.

    path: write the figure there (PNG at 150 dpi; the suffix picks the format, e.g. .svg).
    ax: draw into this Axes instead of a new figure. Returns the Figure.
    """
    from matplotlib.collections import LineCollection
    from matplotlib.lines import Line2D
    from matplotlib.patches import Circle

    a = run.arrays
    pose = np.asarray(a["robot_pose"], dtype=float)  # (T+1, m, 3)
    prey = np.asarray(a["prey_pose"], dtype=float)  # (T+1, 4)
    mode = np.asarray(a["control_mode"])  # (T, m)
    params = run.scenario.model_params
    m = pose.shape[1]
    colors = robot_colors(m)
    centre = prey[-1, :2]
    c_r, p_r = params.hunting_radius, params.prey_domain_radius

    # Extent of everything drawn; tick length and label size scale with it.
    pts_all = np.concatenate([pose[..., :2].reshape(-1, 2), prey[:, :2],
                              centre + [[-c_r, -c_r], [c_r, c_r]]])
    span = float(np.ptp(pts_all, axis=0).max()) or 1.0
    lo = pts_all.min(axis=0) - 0.05 * span
    hi = pts_all.max(axis=0) + 0.05 * span

    ax_given = ax is not None
    if not ax_given:
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure

        # Fit the figure's height to the arena's shape, plus room for title and legend.
        ratio = float(np.clip((hi[1] - lo[1]) / (hi[0] - lo[0]), 0.6, 1.6))
        fig = Figure(figsize=(FIG_WIDTH, (FIG_WIDTH - 0.6) * ratio + 1.3), layout="constrained")
        FigureCanvasAgg(fig)
        ax = fig.add_subplot()
    fig = ax.figure
    # Data units per inch in the (equal-aspect) axes, to size the labels' boxes.
    if ax_given:
        ax_in = ax.get_position().size * fig.get_size_inches()
    else:
        ax_in = np.array([FIG_WIDTH - 0.6, fig.get_figheight() - 1.3])
    per_in = float(np.max((hi - lo) / ax_in))

    # Following-barriers stretches under the paths (period k joins states k and k+1).
    segs, seg_colors = [], []
    for j in range(m):
        for k in np.flatnonzero(mode[:, j] == 1):
            segs.append(pose[k:k + 2, j, :2])
            seg_colors.append(colors[j])
    if segs:
        ax.add_collection(LineCollection(segs, colors=seg_colors, linewidths=5.0, alpha=0.3,
                                         capstyle="round", zorder=1.5,
                                         gid="following-barriers"))

    # Robot paths (full opacity up to the capture, faded after it: the ring then escorts
    # the prey and each path is a copy of the prey's), start and end markers, heading ticks.
    cap = run.metrics.get("capture_period")
    split = cap if cap is not None and 0 < cap < len(pose) - 1 else len(pose) - 1
    tick = 0.03 * span
    ticks = []
    for j in range(m):
        xy = pose[:, j, :2]
        ax.plot(xy[:split + 1, 0], xy[:split + 1, 1], color=colors[j], lw=1.1, zorder=2,
                gid=f"robot-path-h{j + 1}", label=f"_h{j + 1}")
        if split < len(pose) - 1:
            ax.plot(xy[split:, 0], xy[split:, 1], color=colors[j], lw=0.8, alpha=0.4,
                    zorder=1.9, gid=f"robot-after-capture-h{j + 1}")
        ax.plot(*xy[0], "o", mfc="white", mec=colors[j], mew=1.2, ms=5, zorder=3,
                gid=f"robot-start-h{j + 1}")
        ax.plot(*xy[-1], "o", color=colors[j], mec="black", mew=0.4, ms=5, zorder=3.5,
                gid=f"robot-end-h{j + 1}")
        th = pose[-1, j, 2]
        ticks.append([xy[-1], xy[-1] + tick * np.array([np.cos(th), np.sin(th)])])
    ax.add_collection(LineCollection(ticks, colors=colors, linewidths=1.4, zorder=3.4,
                                     gid="robot-heading"))

    # Labels h1..hm next to each start, in the least crowded spot.
    clutter = np.concatenate([pose[:split + 1, :, :2].reshape(-1, 2), prey[:, :2]])
    box = (np.array([0.6 * 3, 1.25]) * (FONT - 1) / 72 * per_in)  # "h10" at FONT - 1 pt
    where = _label_positions(pose[0, :, :2], clutter, box, lo, hi)
    for j in range(m):
        ax.text(*where[j], f"h{j + 1}", ha="center", va="center", fontsize=FONT - 1,
                color=colors[j], fontweight="bold", zorder=4, gid=f"robot-label-h{j + 1}")

    # The prey.
    ax.plot(prey[:, 0], prey[:, 1], color="black", lw=1.3, zorder=2.5, gid="prey-path",
            label="prey path")
    ax.plot(*prey[0, :2], "s", mfc="white", mec="black", mew=1.2, ms=5.5, zorder=3.6,
            gid="prey-start")
    ax.plot(*centre, "s", color="black", ms=5.5, zorder=3.6, gid="prey-end")

    # Circles at the prey's final position.
    ax.add_patch(Circle(centre, c_r, fill=False, ls=(0, (1.0, 1.6)), lw=1.2, ec="0.15",
                        zorder=1.8, gid="hunting-circle"))
    ax.add_patch(Circle(centre, p_r, fill=False, ls="-", lw=0.9, ec="0.35", zorder=1.8,
                        gid="prey-domain"))

    ax.set_aspect("equal")
    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(lo[1], hi[1])
    ax.set_xlabel("x (L)", fontsize=FONT)
    ax.set_ylabel("y (L)", fontsize=FONT)
    ax.tick_params(labelsize=FONT - 1)
    ax.grid(True, lw=0.3, color="0.88", zorder=0)
    ax.set_title(_title(run), fontsize=FONT + 0.5)

    grey = "0.45"
    handles = [
        Line2D([], [], color=grey, lw=1.1, marker="o", mfc="white", mec=grey, ms=5,
               markevery=[0], label="robot path (start)"),
        Line2D([], [], color=grey, lw=1.1, marker="o", mfc=grey, mec="black", mew=0.4, ms=5,
               markevery=[-1], label="robot end + heading"),
        Line2D([], [], color=grey, lw=5.0, alpha=0.3, solid_capstyle="round",
               label="following barriers"),
        Line2D([], [], color="black", lw=1.3, marker="s", mfc="white", mec="black", ms=5,
               markevery=[0], label="prey path (start)"),
        Line2D([], [], color="0.15", lw=1.2, ls=(0, (1.0, 1.6)),
               label=f"hunting circle $c_r$ = {c_r:g}"),
        Line2D([], [], color="0.35", lw=0.9, label=f"prey domain $p_r^T$ = {p_r:g}"),
    ]
    if split < len(pose) - 1:
        handles.insert(3, Line2D([], [], color=grey, lw=0.8, alpha=0.4,
                                 label="robot path after capture"))
    ax.legend(handles=handles, loc="upper center", bbox_to_anchor=(0.5, -0.09), ncol=3,
              fontsize=FONT - 1, frameon=False, handlelength=2.4, columnspacing=1.2)

    if path is not None:
        path = Path(path)
        fmt = path.suffix.lstrip(".").lower() or "png"
        fig.savefig(path, dpi=DPI, format=fmt)
    return fig
