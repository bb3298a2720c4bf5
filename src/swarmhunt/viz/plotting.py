"""Figures of a recorded :class:`~swarmhunt.run.Run`, after the paper's Figures 5-8.

- :func:`plot_trajectory`: the arena view of Figure 5 (robots h1..hm hunting the prey t1);
- :func:`plot_radial_error`: Figure 6, ‖p_j1‖ - c_r per robot against the period;
- :func:`plot_f_ab`: Figure 7, f_ab per robot against the period;
- :func:`plot_snapshots`: Figure 8 style panels, the arena at a set of periods;
- :func:`plot_ring_quality`: the formation at the end, its angular gaps and radii against the
  ideal 360°/m and c_r;
- :func:`plot_all`: all of them into a run folder (what ``swarmhunt plot`` and
  ``swarmhunt run`` write).

Arena views of one instant (snapshots, the ring panel, the animation) are drawn by
:class:`ArenaView`; obstacles are drawn in one place, :func:`draw_obstacles`.

matplotlib is imported inside the functions only, so importing this module (or the package)
stays cheap; figures are drawn with the Agg canvas, headless, and never touch pyplot's global
state or open a window.
"""

from __future__ import annotations

from pathlib import Path
from typing import Optional

import numpy as np

DPI = 150
FIG_WIDTH = 5.6  # inches; the height follows the arena's aspect (legend below)
FIG_WIDTH_WIDE = 7.0  # inches: multi-panel figures, printed across the page
FONT = 8.5  # pt; readable when the figure is printed at about column width
FORMATS = ("png", "svg", "pdf")
# The rings around the prey: the effective hunting circle c_r dotted, the potential domain
# p_r^T solid (the paper's Figure 5 convention).
HUNT_STYLE = dict(fill=False, ls=(0, (1.0, 1.6)), lw=1.2, ec="0.15")
DOMAIN_STYLE = dict(fill=False, ls="-", lw=0.9, ec="0.35")
TRAJECTORY_OBSTACLE_POSES = 4  # moving obstacles in the trajectory plot: poses drawn
RING_TRAIL = 8  # the ring quality panel (a): periods of trail drawn behind each robot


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


def robot_linestyles(m: int) -> list:
    """m line styles that pair with :func:`robot_colors`: solid for h1..h10, dashed for
    h11..h20 (tab20's light shade of h1..h10's hue would otherwise read as the same robot),
    then solid, dashed and dotted in turn (the ``turbo`` hues of more than 20 robots are
    close neighbours)."""
    if m <= 20:
        return ["-" if j < 10 else "--" for j in range(m)]
    return [("-", "--", ":")[j % 3] for j in range(m)]


def lost_rows(run) -> np.ndarray:
    """(m,) int: for each robot, the first recorded period whose control mode is 3 (lost by
    a vanish fault: gone from the world), or -1 if it never was. Its values (radial error,
    f_ab) after that row describe nothing."""
    mode = np.asarray(run.arrays["control_mode"])
    m = run.arrays["robot_pose"].shape[1]
    if mode.ndim != 2 or mode.shape[0] == 0:
        return np.full(m, -1)
    gone = mode == 3
    return np.where(gone.any(axis=0), np.argmax(gone, axis=0), -1)


def run_title(run) -> str:
    """The line every figure of ``run`` carries: scenario, strategy, seed and outcome."""
    m = run.metrics
    strategy = m.get("strategy", "svf")
    head = f"{run.scenario.name}, seed {m['seed']}, m = {m['robots']}"
    head += ": " if strategy == "svf" else f", {strategy}: "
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
    spot, then translates. Obstacles (:func:`draw_obstacles` styles): still ones as they are,
    moving ones at the end (solid) and at earlier evenly spaced times (faded, gid
    ``obstacle-earlier``).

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

    # Obstacles: still ones once, moving ones at a few times (the last solid).
    gamma = run.scenario.control_period
    obs_times = np.unique(np.round(np.linspace(0, len(pose) - 1, TRAJECTORY_OBSTACLE_POSES)))
    obs_times = obs_times * gamma * run.record_every

    # Extent of everything drawn; tick length and label size scale with it.
    pts_all = np.concatenate([pose[..., :2].reshape(-1, 2), prey[:, :2],
                              centre + [[-c_r, -c_r], [c_r, c_r]],
                              obstacle_points(run, obs_times)])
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

    moves = obstacle_moves(run)
    for i, time in enumerate(obs_times):
        final = i == len(obs_times) - 1
        for o, xy, closed, moving in obstacle_parts(run, time):
            if moving or final:
                fade = 1.0 if final or not moves[o] else 0.2 + 0.4 * i / len(obs_times)
                _obstacle_artist(ax, xy, closed, moving, alpha=fade,
                                 zorder=1.6 if final else 1.55,
                                 gid="obstacle" if final else "obstacle-earlier")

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
    if cap is not None:                  # the recorded row of the capture (thinned records)
        cap = -(-int(cap) // run.record_every)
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
    # Robots lost to a fault (control_mode 2 stop, 3 vanish) or disabled: a cross where and
    # when it happened (grey: stays as an inert obstacle; red: gone).
    lost_kinds = set()
    for j in range(m):
        hit = np.flatnonzero(mode[:, j] >= 2)
        if len(hit):
            k, kind = int(hit[0]), int(mode[hit[0], j])
            lost_kinds.add(kind)
            ax.plot(*pose[min(k, len(pose) - 1), j, :2], "X", ms=8, mec="black", mew=0.5,
                    color="0.6" if kind == 2 else "red", zorder=3.7, gid=f"robot-lost-h{j + 1}")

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
    ax.add_patch(Circle(centre, c_r, **HUNT_STYLE, zorder=1.8, gid="hunting-circle"))
    ax.add_patch(Circle(centre, p_r, **DOMAIN_STYLE, zorder=1.8, gid="prey-domain"))

    arena_axes(ax, lo, hi)
    ax.set_title(run_title(run), fontsize=FONT + 0.5)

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
        *_circle_handles(c_r, p_r),
        *obstacle_legend_handles(run),
    ]
    if split < len(pose) - 1:
        handles.insert(3, Line2D([], [], color=grey, lw=0.8, alpha=0.4,
                                 label="robot path after capture"))
    for kind, colour, text in ((2, "0.6", "stopped (contact or loss)"), (3, "red", "lost (gone)")):
        if kind in lost_kinds:
            handles.append(Line2D([], [], ls="none", marker="X", ms=8, mec="black", mew=0.5,
                                  color=colour, label=text))
    ax.legend(handles=handles, loc="upper center", bbox_to_anchor=(0.5, -0.09), ncol=3,
              fontsize=FONT - 1, frameon=False, handlelength=2.4, columnspacing=1.2)

    _save(fig, path)
    return fig


# ---------------------------------------------------------------------------------------------
# Shared pieces


def arena_axes(ax, lo, hi, labelsize: float = FONT - 1, adjustable: str = "box") -> None:
    """Equal-aspect arena axes over [lo, hi], labelled x and y in L, with a light grid."""
    ax.set_aspect("equal", adjustable=adjustable)
    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(lo[1], hi[1])
    ax.set_xlabel("x (L)", fontsize=FONT)
    ax.set_ylabel("y (L)", fontsize=FONT)
    ax.tick_params(labelsize=labelsize)
    ax.grid(True, lw=0.3, color="0.9", zorder=0)


def _save(fig, path) -> None:
    """Write ``fig`` to ``path`` if given; the suffix picks the format (PNG at DPI dpi)."""
    if path is None:
        return
    path = Path(path)
    fmt = path.suffix.lstrip(".").lower() or "png"
    fig.savefig(path, dpi=DPI, format=fmt)


def _new_figure(width: float, height: float):
    """A headless Figure on an Agg canvas (never pyplot), constrained layout."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(width, height), layout="constrained")
    FigureCanvasAgg(fig)
    return fig


def _circle_handles(c_r: float, p_r: float) -> list:
    """Legend entries of the two rings, in their drawn styles."""
    from matplotlib.lines import Line2D

    return [Line2D([], [], color=HUNT_STYLE["ec"], lw=HUNT_STYLE["lw"], ls=HUNT_STYLE["ls"],
                   label=f"hunting circle $c_r$ = {c_r:g}"),
            Line2D([], [], color=DOMAIN_STYLE["ec"], lw=DOMAIN_STYLE["lw"],
                   label=f"prey domain $p_r^T$ = {p_r:g}")]


def _capture(run) -> Optional[int]:
    cap = run.metrics.get("capture_period")
    return None if cap is None else int(cap)


def capture_row(run) -> Optional[int]:
    """The record row that shows the capture: the first recorded state at or after the
    capture period (row ⌈c / record_every⌉), or the last row when the capture came after the
    last recorded state (thinned records). None without a capture."""
    cap = _capture(run)
    if cap is None:
        return None
    return min(-(-cap // run.record_every), run.arrays["robot_pose"].shape[0] - 1)


def _letter(i: int) -> str:
    return "abcdefghijklmnopqrstuvwxyz"[i] if i < 26 else str(i + 1)


def robot_triangles(pose: np.ndarray, size: float) -> np.ndarray:
    """Vertices (m, 3, 2) of triangles pointing along each robot's heading.

    pose: (m, 3) x, y, θ. size: the triangle's length (L); the nose is 0.62 size ahead of the
    robot's position, the two tail corners 0.38 size behind it and 0.34 size to either side.
    """
    pose = np.asarray(pose, dtype=float).reshape(-1, 3)
    local = np.array([[0.62, 0.0], [-0.38, 0.34], [-0.38, -0.34]]) * size
    c, s = np.cos(pose[:, 2])[:, None], np.sin(pose[:, 2])[:, None]
    x = pose[:, 0:1] + c * local[:, 0] - s * local[:, 1]
    y = pose[:, 1:2] + s * local[:, 0] + c * local[:, 1]
    return np.stack([x, y], axis=-1)


# Obstacles: still ones grey, moving ones brown; closed parts filled.
OBSTACLE_STYLE = {False: dict(face="0.72", edge="0.3"), True: dict(face="#d9b38c", edge="#7f4f24")}


def obstacle_parts(run, time: float) -> list:
    """Every obstacle part at absolute time ``time`` (T; period k starts at k·Γ):
    (obstacle index, vertices (n, 2), closed, moving) each. Empty for runs without obstacles."""
    a = run.arrays
    if "obstacle_kind" not in a or len(a["obstacle_kind"]) == 0:
        return []
    from ..world.obstacles import ObstacleSet

    moves = obstacle_moves(run)
    return [(o, xy, closed, bool(moves[o]))
            for o, xy, closed in ObstacleSet.from_arrays(a).polylines_at(float(time))]


def obstacle_moves(run) -> np.ndarray:
    """(O,) bool: which obstacles move (nonzero velocity or angular velocity)."""
    a = run.arrays
    if "obstacle_motion" not in a:
        return np.zeros(0, dtype=bool)
    return np.any(np.asarray(a["obstacle_motion"])[:, 2:5] != 0.0, axis=1)


def _obstacle_artist(ax, xy, closed, moving, alpha=1.0, zorder=1.6, gid="obstacle"):
    from matplotlib.patches import Polygon

    st = OBSTACLE_STYLE[moving]
    if closed:
        art = Polygon(xy, closed=True, fc=st["face"], ec=st["edge"], lw=0.8, alpha=alpha,
                      zorder=zorder, gid=gid)
        ax.add_patch(art)
        return art
    if len(xy) == 1:
        (art,) = ax.plot(xy[:, 0], xy[:, 1], "o", ms=4.5, mfc=st["face"], mec=st["edge"],
                         mew=0.8, alpha=alpha, zorder=zorder, gid=gid)
        return art
    (art,) = ax.plot(xy[:, 0], xy[:, 1], "-", color=st["edge"], lw=2.2, alpha=alpha,
                     solid_capstyle="round", zorder=zorder, gid=gid)
    return art


def draw_obstacles(ax, run, period: int, t: float = 0.0, artists: Optional[list] = None) -> list:
    """Draw (or, given ``artists`` from an earlier call, move) the obstacles at an instant.

    This is the one place obstacles are drawn at an instant: every arena view
    (:class:`ArenaView`, so the snapshot panels, the ring panel and the animation) calls it
    with the instant it shows, ``t`` ∈ [0, Γ] into ``period``. Static obstacles are grey,
    moving ones brown; polygons filled, walls and the cross's arms as thick lines, points as
    dots. Returns the artists, one per part (gid ``obstacle``); passing them back moves the
    moving ones in place.
    """
    time = period * run.scenario.control_period + t
    parts = obstacle_parts(run, time)
    if artists is None:
        return [_obstacle_artist(ax, xy, closed, mv) for _, xy, closed, mv in parts]
    moves = obstacle_moves(run)
    for art, (o, xy, closed, _) in zip(artists, parts):
        if not moves[o]:
            continue
        if closed:
            art.set_xy(xy)
        else:
            art.set_data(xy[:, 0], xy[:, 1])
    return artists


def obstacle_points(run, times) -> np.ndarray:
    """All obstacle vertices at the given absolute times (T), as (n, 2), for view limits."""
    pts = [xy for time in np.atleast_1d(times) for _, xy, _, _ in obstacle_parts(run, time)]
    return np.vstack(pts) if pts else np.zeros((0, 2))


def obstacle_legend_handles(run) -> list:
    """Legend entries for the obstacles of a run (none without obstacles)."""
    from matplotlib.patches import Patch

    a = run.arrays
    if "obstacle_kind" not in a or len(a["obstacle_kind"]) == 0:
        return []
    from matplotlib.lines import Line2D

    moves = obstacle_moves(run)
    closed = np.asarray(a["obstacle_part_closed"]).astype(bool)
    ops = np.asarray(a["obstacle_obs_part_start"])
    out = []
    for moving, label in ((False, "still obstacle"), (True, "moving obstacle")):
        which = np.flatnonzero(moves == moving)
        if not which.size:
            continue
        st = OBSTACLE_STYLE[moving]
        if any(closed[ops[o]:ops[o + 1]].any() for o in which):
            out.append(Patch(fc=st["face"], ec=st["edge"], label=label))
        else:
            out.append(Line2D([], [], color=st["edge"], lw=2.2, label=label))
    return out


def arena_limits(points: np.ndarray, ring_centres: np.ndarray, radius: float,
                 margin: float = 0.05):
    """(lo, hi) corners of a view holding ``points`` and circles of ``radius`` around each
    of ``ring_centres``, with ``margin`` of the larger span on every side."""
    pts = np.concatenate([np.asarray(points, dtype=float).reshape(-1, 2),
                          np.asarray(ring_centres, dtype=float).reshape(-1, 2) - radius,
                          np.asarray(ring_centres, dtype=float).reshape(-1, 2) + radius])
    pts = pts[np.all(np.isfinite(pts), axis=1)]
    span = float(np.ptp(pts, axis=0).max()) or 1.0
    return pts.min(axis=0) - margin * span, pts.max(axis=0) + margin * span


class ArenaView:
    """One instant of the arena drawn into an Axes, movable to another instant.

    Draws each robot as a triangle along its heading (outlined thick while it is following
    barriers, faded once disabled by a collision), its trail, the prey (black square) and
    its trail, and around the prey the hunting circle c_r (dotted) and the prey domain p_r^T
    (solid), plus the labels h1..hm and the obstacles (:func:`draw_obstacles`). Create it
    once, then call :meth:`update` for every instant: the snapshot panels, the ring panel
    and each animation frame use it.

    ax: the Axes (limits, aspect and labels are the caller's). size: robot triangle length
    (L). labels: draw h1..hm. font: label size (pt).
    """

    def __init__(self, ax, run, size: float, labels: bool = True, font: float = FONT - 1.5,
                 trail_width: float = 0.9):
        from matplotlib.collections import LineCollection, PolyCollection
        from matplotlib.patches import Circle

        self.ax, self.run, self.size = ax, run, float(size)
        params = run.scenario.model_params
        self.m = m = run.arrays["robot_pose"].shape[1]
        self.colors = robot_colors(m)
        self.trails = LineCollection([], colors=self.colors, linewidths=trail_width, alpha=0.8,
                                     zorder=2, capstyle="round", gid="robot-trails")
        ax.add_collection(self.trails)
        (self.prey_trail,) = ax.plot([], [], color="black", lw=trail_width + 0.2, zorder=2.5,
                                     gid="prey-trail")
        self.hunt = Circle((0.0, 0.0), params.hunting_radius, **HUNT_STYLE, zorder=1.8,
                           gid="hunting-circle")
        self.domain = Circle((0.0, 0.0), params.prey_domain_radius, **DOMAIN_STYLE,
                             zorder=1.8, gid="prey-domain")
        ax.add_patch(self.hunt)
        ax.add_patch(self.domain)
        self.robots = PolyCollection(np.zeros((m, 3, 2)), facecolors=self.colors,
                                     edgecolors="black", linewidths=0.4, zorder=4,
                                     gid="robots")
        ax.add_collection(self.robots)
        (self.prey,) = ax.plot([], [], "s", color="black", ms=5.0, zorder=4.5, gid="prey")
        self.labels = [ax.text(0.0, 0.0, f"h{j + 1}", ha="center", va="center", fontsize=font,
                               color=self.colors[j], fontweight="bold", zorder=5,
                               clip_on=True, gid=f"robot-label-h{j + 1}")
                       for j in range(m)] if labels else []
        self.obstacles = draw_obstacles(ax, run, 0, 0.0)

    def update(self, period: int, t: float, robots: np.ndarray, prey_xy, trails=None,
               prey_trail=None, mode=None, label_xy=None) -> None:
        """Show the instant t (T) into ``period``: robots (m, 3) x, y, θ; prey_xy (2,).

        trails: m arrays (n, 2) of each robot's recent path (None: none); prey_trail: (n, 2).
        mode: (m,) control modes of the period (``control_mode`` row: 1 following barriers,
        outlined thick; 2 disabled, faded; 3 lost by a vanish fault, not drawn). label_xy: (m, 2) label centres (default: just
        outside each robot, away from the prey).
        """
        robots = np.asarray(robots, dtype=float)
        prey_xy = np.asarray(prey_xy, dtype=float)
        self.robots.set_verts(robot_triangles(robots, self.size))
        if mode is not None:
            mode = np.asarray(mode)
            self.robots.set_linewidths(np.where(mode == 1, 1.6, 0.4))
            face = np.array(self.colors, dtype=float)
            face[:, 3] = np.where(mode == 2, 0.3, np.where(mode == 3, 0.0, 1.0))
            self.robots.set_facecolors(face)
        self.trails.set_segments([] if trails is None else [np.asarray(tr) for tr in trails])
        if prey_trail is None:
            self.prey_trail.set_data([], [])
        else:
            self.prey_trail.set_data(np.asarray(prey_trail)[:, 0], np.asarray(prey_trail)[:, 1])
        self.prey.set_data([prey_xy[0]], [prey_xy[1]])
        self.hunt.set_center(prey_xy)
        self.domain.set_center(prey_xy)
        if self.labels:
            if label_xy is None:
                d = robots[:, :2] - prey_xy
                n = np.linalg.norm(d, axis=1, keepdims=True)
                d = np.where(n > 1e-9, d / np.maximum(n, 1e-9), [0.0, 1.0])
                label_xy = robots[:, :2] + 1.05 * self.size * d
            for txt, xy in zip(self.labels, label_xy):
                txt.set_position(xy)
        self.obstacles = draw_obstacles(self.ax, self.run, period, t, self.obstacles)


def mode_at(control_mode: np.ndarray, k: int):
    """The control modes (m,) to show at state k: period k's row; at the last state (no
    period follows) 2 or 3 for the robots disabled or lost in the last period, else 0. None if
    no period was run."""
    control_mode = np.asarray(control_mode)
    if k < control_mode.shape[0]:
        return control_mode[k]
    if control_mode.shape[0] == 0:
        return None
    return np.where(control_mode[-1] >= 2, control_mode[-1], 0)


def arena_legend_handles(run) -> list:
    """Legend entries of an :class:`ArenaView`."""
    from matplotlib.lines import Line2D

    p = run.scenario.model_params
    grey = "0.55"
    return [
        Line2D([], [], ls="none", marker=(3, 0, -90), ms=7, mfc=grey, mec="black", mew=0.4,
               label="robot (points along heading)"),
        Line2D([], [], ls="none", marker=(3, 0, -90), ms=7, mfc=grey, mec="black", mew=1.6,
               label="following barriers"),
        Line2D([], [], color=grey, lw=0.9, label="robot path"),
        Line2D([], [], color="black", lw=1.1, marker="s", ms=4.5, markevery=[-1],
               label="prey and its path"),
        *_circle_handles(p.hunting_radius, p.prey_domain_radius),
        *obstacle_legend_handles(run),
    ] + ([Line2D([], [], ls="none", marker=(3, 0, -90), ms=7, mfc=(0.55, 0.55, 0.55, 0.3),
                 mec="black", mew=0.4, label="disabled (collision or loss)")]
         if np.any(np.asarray(run.arrays["control_mode"]) == 2) else []) \
      + ([Line2D([], [], ls="none", marker=(3, 0, -90), ms=7, mfc="none", mec="black",
                 mew=0.4, label="lost (gone): outline where it was lost")]
         if np.any(np.asarray(run.arrays["control_mode"]) == 3) else [])


# ---------------------------------------------------------------------------------------------
# Figures 6 and 7: one line per robot against the period


def _per_robot_series(run, values: np.ndarray, ylabel: str, title: str, gid: str,
                      band: Optional[float] = None, band_label: str = "", path=None):
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    values = np.array(values, dtype=float)
    k = np.arange(values.shape[0]) * run.record_every    # row i is period i·record_every
    m = values.shape[1]
    colors, styles = robot_colors(m), robot_linestyles(m)
    lost = lost_rows(run)
    for j in np.flatnonzero(lost >= 0):                  # gone: the line ends where it was lost
        values[lost[j] + 1:, j] = np.nan
    fig = _new_figure(FIG_WIDTH, 3.9)
    start = _tail_start(values)
    if start is None:
        ax, zx = fig.add_subplot(), None
    else:
        gs = fig.add_gridspec(1, 2, width_ratios=[2.7, 1.0])
        ax, zx = fig.add_subplot(gs[0]), fig.add_subplot(gs[1])
    for j in range(m):
        ax.plot(k, values[:, j], color=colors[j], ls=styles[j], lw=0.9, zorder=2,
                gid=f"{gid}-h{j + 1}", label=f"h{j + 1}")
    extra = []
    if np.any(lost >= 0):
        which = np.flatnonzero(lost >= 0)
        ax.plot(k[lost[which]], values[lost[which], which], "X", ls="none", ms=6, color="red",
                mec="black", mew=0.4, zorder=3, gid="robot-lost")
        extra.append(Line2D([], [], ls="none", marker="X", ms=6, color="red", mec="black",
                            mew=0.4, label="lost (gone): line ends"))
    if band is not None:
        extra.append(Patch(color="0.82", label=band_label))
    cap = _capture(run)
    if cap is not None:
        extra.append(Line2D([], [], color="0.3", ls="--", lw=0.8,
                            label=f"capture (period {cap})"))
    last = max(int(k[-1]), 1)
    ax.set_xlim(-0.01 * last, 1.01 * last)
    ax.set_ylabel(ylabel, fontsize=FONT)
    axes = [ax] if zx is None else [ax, zx]
    for a in axes:
        a.axhline(0.0, color="0.25", lw=0.6, zorder=1.5, gid="zero-line")
        if band is not None:
            a.axhspan(-band, band, color="0.82", lw=0, zorder=1, gid="tolerance-band")
        if cap is not None:
            a.axvline(cap, color="0.3", ls="--", lw=0.8, zorder=1.5, gid="capture-line")
        a.set_xlabel("period k", fontsize=FONT)
        a.tick_params(labelsize=FONT - 1)
        a.grid(True, lw=0.3, color="0.88", zorder=0)
    if zx is not None:
        _tail_zoom(zx, k, values, colors, band, start, last)
    fig.suptitle(title + "\n" + run_title(run), fontsize=FONT + 0.5)
    handles = ax.get_legend_handles_labels()[0] + extra
    rows = -(-len(handles) // 8)                         # rows of at most 8, evened out
    fig.legend(handles=handles, loc="outside lower center", ncol=-(-len(handles) // rows),
               fontsize=FONT - 1.5, frameon=False, handlelength=1.6, columnspacing=1.0)
    _save(fig, path)
    return fig


def _tail_start(values: np.ndarray) -> Optional[int]:
    """The period after which every value stays within 5% of the largest |value|, when that
    settled tail is at least 8 periods long (else None)."""
    n = len(values)
    size = np.where(np.isfinite(values), np.abs(values), 0.0)   # lost robots' rows are NaN
    full = float(size.max()) if values.size else 0.0
    if n < 20 or not full > 0:
        return None
    big = np.flatnonzero(size.max(axis=1) >= 0.05 * full)
    start = int(big[-1]) + 1 if big.size else 0
    if n - start < 8:
        return None
    return start


def _tail_zoom(zx, k, values, colors, band, start: int, last: int) -> None:
    """Beside the main panel: the settled tail from ``start``, its own y scale."""
    zx.set_gid("tail-zoom")
    tail = values[start:]
    styles = robot_linestyles(values.shape[1])
    for j in range(values.shape[1]):
        zx.plot(k[start:], tail[:, j], color=colors[j], ls=styles[j], lw=0.9, zorder=2)
    finite = np.abs(tail[np.isfinite(tail)])
    lim = 1.15 * max(float(finite.max()) if finite.size else 0.0, band or 0.0, 1e-12)
    zx.set_xlim(k[start], 1.01 * last)
    zx.set_ylim(-lim, lim)
    zx.yaxis.get_offset_text().set_fontsize(FONT - 2)
    zx.set_title(f"zoom: periods {k[start]}-{k[-1]}", fontsize=FONT - 0.5)


def plot_radial_error(run, path: Optional[str | Path] = None):
    """The paper's Figure 6: the distance deviation ‖p_j1‖ - c_r of each robot against the
    period (``run.arrays['radial_error']``), the termination band ±ε_1 shaded, the capture
    period dashed; a panel beside it zooms on the settled tail when there is one.
    Returns the Figure (written to ``path`` if given)."""
    eps = run.scenario.model_params.radius_tolerance
    return _per_robot_series(
        run, run.arrays["radial_error"], r"$\|p_{j1}\| - c_r$ (L)",
        "Distance deviation of the robots toward the target (Fig. 6)", "radial-error",
        band=eps, band_label=rf"$\pm\epsilon_1$ = {eps:g}", path=path)


def plot_f_ab(run, path: Optional[str | Path] = None):
    """The paper's Figure 7: the resultant deviation of the neighbouring objects f_ab (eq 9)
    of each robot against the period (``run.arrays['f_ab']``), the capture period dashed; a
    panel beside it zooms on the settled tail. Returns the Figure (written to ``path`` if
    given)."""
    return _per_robot_series(
        run, run.arrays["f_ab"], r"$f_{ab}$ (L/T)",
        "Resultant deviation of the neighbouring objects (Fig. 7)", "f-ab", path=path)


# ---------------------------------------------------------------------------------------------
# Figure 8 style snapshots


def snapshot_periods(run, n: int = 6) -> list[int]:
    """The default snapshot rows: ``n`` evenly spaced from 0 to the last recorded state, plus
    the capture's row when it is not one of them (rows are periods unless the run recorded
    one period in ``record_every``)."""
    last = run.arrays["robot_pose"].shape[0] - 1
    ks = sorted({int(v) for v in np.round(np.linspace(0, last, n))})
    cap = _capture(run)
    if cap is not None:                  # as a recorded row (thinned records)
        cap = -(-cap // run.record_every)
    if cap is not None and cap not in ks and 0 <= cap <= last:
        ks = sorted(ks + [cap])
    return ks


def _grid(n: int) -> tuple[int, int]:
    cols = n if n <= 3 else 2 if n == 4 else 3 if n in (5, 6, 9) else 4
    return -(-n // cols), cols


def plot_snapshots(run, path: Optional[str | Path] = None, periods: Optional[list] = None):
    """Figure 8 style panels: the arena at a set of periods (default :func:`snapshot_periods`:
    6 evenly spaced plus the capture), each panel titled with its letter and period.

    Each panel shows the paths so far, the robots as triangles along their headings
    (outlined thick while following barriers in that period), the prey, and the rings around
    its position then. All panels share one view. Returns the Figure.
    """
    pose = np.asarray(run.arrays["robot_pose"], dtype=float)
    prey = np.asarray(run.arrays["prey_pose"], dtype=float)
    mode = np.asarray(run.arrays["control_mode"])
    last = pose.shape[0] - 1
    ks = snapshot_periods(run) if periods is None else [int(k) for k in periods]
    if not ks or any(not 0 <= k <= last for k in ks):
        raise ValueError(f"periods = {periods}: each must be in 0..{last}")
    p = run.scenario.model_params
    m = pose.shape[1]
    kmax = max(ks)
    gamma = run.scenario.control_period
    lo, hi = arena_limits(np.concatenate([pose[:kmax + 1, :, :2].reshape(-1, 2),
                                          prey[:kmax + 1, :2],
                                          obstacle_points(run, np.array(ks) * gamma
                                                          * run.record_every)]),
                          prey[ks, :2], p.hunting_radius)
    span = float(np.max(hi - lo))
    rows, cols = _grid(len(ks))
    ratio = float((hi[1] - lo[1]) / (hi[0] - lo[0]))
    panel_w = (FIG_WIDTH_WIDE - 0.55) / cols
    fig = _new_figure(FIG_WIDTH_WIDE, rows * (panel_w * ratio + 0.32) + 0.95)
    axes = fig.subplots(rows, cols, sharex=True, sharey=True, squeeze=False)
    cap = _capture(run)
    label_font = FONT - 2.5
    ax_in = np.array([panel_w - 0.1, panel_w * ratio])
    per_in = float(np.max((hi - lo) / ax_in))
    box = np.array([0.6 * 3, 1.25]) * label_font / 72 * per_in
    for i, ax in enumerate(axes.flat):
        if i >= len(ks):
            ax.set_visible(False)
            continue
        k = ks[i]
        view = ArenaView(ax, run, size=0.045 * span, font=label_font, trail_width=0.8)
        trails = [pose[:k + 1, j, :2] for j in range(m)]
        clutter = np.concatenate([pose[:k + 1, :, :2].reshape(-1, 2), prey[:k + 1, :2]])
        where = _label_positions(pose[k, :, :2], clutter, box, lo, hi)
        view.update(k * run.record_every, 0.0, pose[k], prey[k, :2], trails=trails,
                    prey_trail=prey[:k + 1, :2],
                    mode=mode_at(mode, k), label_xy=where)
        ax.set_aspect("equal")
        ax.set_xlim(lo[0], hi[0])
        ax.set_ylim(lo[1], hi[1])
        ax.grid(True, lw=0.3, color="0.9", zorder=0)
        ax.tick_params(labelsize=FONT - 1.5)
        title = f"({_letter(i)}) period {k * run.record_every}"
        if cap is not None and k == -(-cap // run.record_every):
            title += " (capture)"
        ax.set_title(title, fontsize=FONT)
        ax.set_gid(f"snapshot-{k}")
        if i // cols == rows - 1 or i + cols >= len(ks):
            ax.set_xlabel("x (L)", fontsize=FONT)
            ax.xaxis.set_tick_params(labelbottom=True)
        if i % cols == 0:
            ax.set_ylabel("y (L)", fontsize=FONT)
    fig.suptitle(run_title(run), fontsize=FONT + 0.5)
    fig.legend(handles=arena_legend_handles(run), loc="outside lower center", ncol=3,
               fontsize=FONT - 1, frameon=False, handlelength=2.2, columnspacing=1.2)
    _save(fig, path)
    return fig


# ---------------------------------------------------------------------------------------------
# Ring quality


def active_robots(run) -> np.ndarray:
    """(m,) bool: robots not disabled by a collision (all of them if every one is), the
    robots the ring metrics describe."""
    fb = np.asarray(run.arrays.get("fb_state", np.zeros((0, 0))))
    m = run.arrays["robot_pose"].shape[1]
    if fb.ndim != 2 or fb.shape[0] != m or fb.shape[1] <= 4:
        return np.ones(m, dtype=bool)
    from ..model.status import ACTIVE

    active = fb[:, 4] == ACTIVE          # the status column of fb_state (model.status)
    return active if active.any() else np.ones(m, dtype=bool)


def ring_quality(run, state: Optional[int] = None) -> dict:
    """The formation at a recorded state (default: the last): the active robots (see
    :func:`active_robots`; the ones the metrics describe) in angular order around the prey,
    the gaps between angular neighbours (deg), each robot's radius ‖p_j1‖ and its deviation
    from c_r, with the ideal gap 360/m_active.

    Returns dict(order (n,) active robot indices by angle, gaps_deg (n,) gap from order[i] to
    order[i+1] (wrapping), radius (m,), radial_error (m,) per robot, active (m,) bool,
    angle (m,) rad around the prey, ideal_gap_deg, c_r, state).
    """
    pose = np.asarray(run.arrays["robot_pose"], dtype=float)
    k = pose.shape[0] - 1 if state is None else int(state)
    xy = pose[k, :, :2]
    prey = np.asarray(run.arrays["prey_pose"], dtype=float)[k, :2]
    ang = np.arctan2(xy[:, 1] - prey[1], xy[:, 0] - prey[0])
    active = active_robots(run)
    idx = np.flatnonzero(active)
    order = idx[np.argsort(ang[idx], kind="stable")]
    a = ang[order]
    gaps = np.degrees(np.diff(np.concatenate([a, a[:1] + 2 * np.pi]))) if len(a) > 1 \
        else np.array([360.0])
    c_r = run.scenario.model_params.hunting_radius
    err = np.asarray(run.arrays["radial_error"], dtype=float)[k]
    return dict(order=order, gaps_deg=gaps, radius=err + c_r, radial_error=err, active=active,
                ideal_gap_deg=360.0 / len(idx), c_r=c_r, state=k, angle=ang)


def plot_ring_quality(run, path: Optional[str | Path] = None):
    """The ring at the end against the ideal: (a) the formation around the prey with each
    angular gap written outside the ring, (b) the gaps between angular neighbours against
    360°/m, (c) each robot's ‖p_j1‖ - c_r against the termination band ±ε_1. Panel (a)
    draws each robot's trail over the last :data:`RING_TRAIL` periods only (its title says
    so). Robots out of the ring (disabled by a collision, stopped or lost to a fault) are
    left out of the gaps and named "out" (or "lost", gone by a vanish fault) at zero in (c),
    with no radius drawn, as the metrics leave them out. Returns the Figure."""
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    q = ring_quality(run)
    k = q["state"]
    pose = np.asarray(run.arrays["robot_pose"], dtype=float)
    prey = np.asarray(run.arrays["prey_pose"], dtype=float)
    p = run.scenario.model_params
    m = pose.shape[1]
    colors = robot_colors(m)
    c_r, eps = q["c_r"], p.radius_tolerance
    centre = prey[k, :2]

    fig = _new_figure(FIG_WIDTH_WIDE, 3.5)
    gs = fig.add_gridspec(1, 3, width_ratios=[1.4, 1.0, 0.95])
    ax = fig.add_subplot(gs[0])
    active = q["active"]
    dist = np.linalg.norm(pose[k, :, :2] - centre, axis=1)
    reach = max(c_r, float(np.max(dist[active]))) * 1.32
    lo, hi = centre - reach, centre + reach
    size = 0.1 * reach
    view = ArenaView(ax, run, size=size, font=FONT - 2)
    recent = max(0, k - RING_TRAIL)
    d = pose[k, :, :2] - centre
    n = np.maximum(np.linalg.norm(d, axis=1, keepdims=True), 1e-9)
    view.update(k * run.record_every, 0.0, pose[k], centre,     # row k: period k·N
                trails=[pose[recent:k + 1, j, :2] for j in range(m)],
                prey_trail=prey[recent:k + 1, :2], mode=mode_at(run.arrays["control_mode"], k),
                label_xy=pose[k, :, :2] - 1.1 * size * d / n)
    for i, (j, g) in enumerate(zip(q["order"], q["gaps_deg"])):
        a0 = q["angle"][j]
        mid = a0 + np.radians(g) / 2
        r_txt = 1.17 * max(c_r, float(n[j, 0]))
        ax.text(*(centre + r_txt * np.array([np.cos(mid), np.sin(mid)])), f"{g:.0f}°",
                ha="center", va="center", fontsize=FONT - 2.5, color="0.25", gid="gap-label")
    arena_axes(ax, lo, hi, labelsize=FONT - 1.5)
    ax.set_title(f"(a) formation at period {k}\ntrails: the last {RING_TRAIL} periods",
                 fontsize=FONT)

    bx = fig.add_subplot(gs[1])
    order = q["order"]
    n_act = len(order)
    names = [f"h{order[i] + 1}-h{order[(i + 1) % n_act] + 1}" for i in range(n_act)]
    bx.bar(np.arange(n_act), q["gaps_deg"], color="0.6", width=0.7, zorder=2, gid="gap-bars")
    ideal = q["ideal_gap_deg"]
    bx.axhline(ideal, color="tab:red", ls="--", lw=1.0, zorder=3, gid="ideal-gap")
    bx.set_xticks(np.arange(n_act), names, rotation=90, fontsize=FONT - 2.5)
    bx.tick_params(axis="y", labelsize=FONT - 1.5)
    bx.set_xlabel("angular neighbours, counter-clockwise", fontsize=FONT)
    bx.set_ylabel("angular gap (deg)", fontsize=FONT)
    bx.set_ylim(0, max(float(q["gaps_deg"].max()), ideal) * 1.25)
    bx.grid(True, axis="y", lw=0.3, color="0.88", zorder=0)
    bx.legend(handles=[Line2D([], [], color="tab:red", ls="--", lw=1.0,
                              label=f"ideal 360°/{n_act} = {ideal:.4g}°")],
              loc="upper center", fontsize=FONT - 1.5, frameon=False)
    bx.set_title(f"(b) gaps {q['gaps_deg'].min():.1f}°-{q['gaps_deg'].max():.1f}°",
                 fontsize=FONT)

    cx = fig.add_subplot(gs[2])
    err = q["radial_error"]
    x = np.arange(m)
    cx.axhspan(-eps, eps, color="0.85", lw=0, zorder=0.5, gid="tolerance-band")
    cx.axhline(0.0, color="0.25", lw=0.7, zorder=1, gid="zero-line")
    on = np.flatnonzero(active)
    cx.vlines(x[on], 0.0, err[on], colors=[colors[j] for j in on], lw=1.2, zorder=2)
    cx.scatter(x[on], err[on], c=[colors[j] for j in on], s=16, zorder=3, edgecolors="black",
               linewidths=0.3, gid="radius-points")
    # Robots out of the ring (lost, stopped or disabled): named at zero, no radius drawn
    # (a lost robot's distance to the prey says nothing about the ring).
    gone = set(np.flatnonzero(lost_rows(run) >= 0))
    for j in np.flatnonzero(~active):
        cx.text(x[j], 0.0, "lost" if j in gone else "out", rotation=90, ha="center",
                va="center", fontsize=FONT - 2, color="0.3", zorder=3,
                bbox=dict(fc="white", ec="none", pad=0.6), gid="robot-out")
    cx.set_xticks(x, [f"h{j + 1}" for j in range(m)], rotation=90, fontsize=FONT - 2.5)
    cx.set_xlim(-0.7, m - 0.3)
    cx.tick_params(axis="y", labelsize=FONT - 1.5)
    cx.yaxis.get_offset_text().set_fontsize(FONT - 2)
    lim = 1.25 * max(float(np.max(np.abs(err[active]))), eps)
    cx.set_ylim(-lim, lim)
    cx.set_xlabel("robot", fontsize=FONT)
    cx.set_ylabel(rf"$\|p_{{j1}}\| - c_r$ (L), $c_r$ = {c_r:g}", fontsize=FONT)
    cx.grid(True, axis="y", lw=0.3, color="0.88", zorder=0)
    cx.legend(handles=[Patch(color="0.85", label=rf"$\pm\epsilon_1$ = {eps:g}")],
              loc="upper center", fontsize=FONT - 1.5, frameon=False)
    cx.set_title(f"(c) radius deviations\nlargest {np.max(np.abs(err[active])):.2g} L",
                 fontsize=FONT)

    fig.suptitle("Ring quality at the end: " + run_title(run), fontsize=FONT + 0.5)
    _save(fig, path)
    return fig


# ---------------------------------------------------------------------------------------------
# All figures of a run

PLOTS = {
    "trajectory": plot_trajectory,
    "radial_error": plot_radial_error,
    "f_ab": plot_f_ab,
    "snapshots": plot_snapshots,
    "ring_quality": plot_ring_quality,
}


def plot_all(run, out_dir: str | Path, fmt="png") -> dict:
    """Write every figure of :data:`PLOTS` into ``out_dir`` as ``NAME.FMT``.

    fmt: "png", "svg" or "pdf", or a sequence of them (each figure is drawn once and written
    in each). Returns {name: [paths]}.
    """
    fmts = (fmt,) if isinstance(fmt, str) else tuple(fmt)
    for f in fmts:
        if f not in FORMATS:
            raise ValueError(f"fmt = {f!r}: allowed {', '.join(FORMATS)}")
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    written = {}
    for name, plot in PLOTS.items():
        fig = plot(run)
        written[name] = []
        for f in fmts:
            path = out / f"{name}.{f}"
            _save(fig, path)
            written[name].append(path)
    return written
