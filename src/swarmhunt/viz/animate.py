"""Animations of a recorded :class:`~swarmhunt.run.Run`: GIF (Pillow) or MP4 (ffmpeg).

Each period is drawn as ``substeps`` frames at t = 0, Γ/substeps, ..., from the exact closed
form (:meth:`Run.poses_at` for the robots, the prey's speed law for the prey), then one frame
for the last recorded state: ``periods * substeps + 1`` frames in all. So the
stop-rotate-translate motion shows: a robot first turns on the spot, then drives straight.

A run with thinned records (``record_every`` = N > 1: row i holds state and period i·N) has
no plans for the periods between its rows, and the prey's heading in period k is recorded
only in state k + 1; so such a run is drawn as one frame per recorded state row (``substeps``
is not used), labelled with its true period i·N and time i·N·Γ, trails joining the recorded
poses.

GIF needs only Pillow (a matplotlib dependency). MP4 uses the ffmpeg binary that the PyPI
package ``imageio-ffmpeg`` ships (``pip install 'swarmhunt[anim]'``). matplotlib is imported
inside the functions and drawn on the Agg canvas, never pyplot. Both formats are written while
the frames are drawn, one frame at a time (memory does not grow with the number of frames),
into a temporary ``.NAME.PID.tmp.SUFFIX`` beside it, renamed onto the file asked for at the
end (removed if drawing fails: ``engine.runfolder.atomic_file``): an animation file is
complete or absent.
"""

from __future__ import annotations

from collections import deque
from pathlib import Path
from typing import Callable, Optional

import numpy as np

FORMATS = ("gif", "mp4")
FPS = 20
SUBSTEPS = 5
TRAIL_PERIODS = 6
SIZE_IN = 4.8  # inches, square: 480 x 480 pixels for GIF, 768 x 768 (a multiple of 16) for MP4
DPI = {"gif": 100, "mp4": 160}
AXES_BOX = (0.115, 0.2, 0.865, 0.72)  # left, bottom, width, height (figure fractions)
GIF_HOLD_MS = 1500  # the last GIF frame stays this long before the loop restarts


def prey_at(run, period: int, t: float) -> np.ndarray:
    """Exact prey position (2,) at time t ∈ [0, Γ] into ``period`` (eq (7) in closed form).

    Within a period the prey runs straight along the heading it chose at the period start
    (recorded in the next state) with its speed law from the period's start speed and mode.
    """
    from ..model.prey import prey_advance

    if run.record_every > 1:
        raise ValueError(f"prey_at needs the records of every period: this run kept one in "
                         f"{run.record_every} (record_every), and period k's prey heading is "
                         f"in state k + 1")
    prey = run.arrays["prey_pose"]
    n = run.arrays["prey_mode"].shape[0]
    if not 0 <= period < n:
        raise ValueError(f"period = {period}: allowed 0..{n - 1}")
    gamma = run.scenario.control_period
    if not 0.0 <= t <= gamma:
        raise ValueError(f"t = {t}: allowed [0, {gamma}]")
    P = run.scenario.model_params.to_array(gamma)
    s, _ = prey_advance(float(prey[period, 3]), int(run.arrays["prey_mode"][period]), float(t), P)
    h = float(prey[period + 1, 2])
    return np.array([prey[period, 0] + s * np.cos(h), prey[period, 1] + s * np.sin(h)])


def count_frames(run, substeps: int = SUBSTEPS) -> int:
    """Frames of an animation: ``substeps`` per period plus the last state; with thinned
    records (``record_every`` > 1) one per recorded state row."""
    if run.record_every > 1:
        return run.arrays["robot_pose"].shape[0]
    return run.arrays["plan"].shape[0] * int(substeps) + 1


def frame_states(run, substeps: int = SUBSTEPS) -> dict:
    """The instants of every frame and what is drawn there.

    Returns dict(row (F,) record row, period (F,) int true period k, t (F,) time into the
    period (T), robots (F, m, 3) exact poses, prey (F, 2) exact positions),
    F = :func:`count_frames`. With thinned records (``record_every`` = N > 1) frame i is
    record row i: period i·N, t = 0, the recorded poses. (:func:`iter_frame_states` gives
    the same one frame at a time; the animation draws from it.)
    """
    frames = list(iter_frame_states(run, substeps))
    row, period, t, robots, prey = zip(*frames)
    return dict(row=np.array(row, dtype=np.int64), period=np.array(period, dtype=np.int64),
                t=np.array(t, dtype=float), robots=np.array(robots, dtype=float),
                prey=np.array(prey, dtype=float))


def iter_frame_states(run, substeps: int = SUBSTEPS):
    """Yield (row, period, t, robots (m, 3), prey (2,)) of every frame in order: the frames
    of :func:`frame_states`, one at a time (memory does not grow with the frames)."""
    substeps = int(substeps)
    if substeps < 1:
        raise ValueError(f"substeps = {substeps}: must be >= 1")
    pose, prey = run.arrays["robot_pose"], run.arrays["prey_pose"]
    every = run.record_every
    if every > 1:
        for i in range(pose.shape[0]):
            yield i, i * every, 0.0, np.asarray(pose[i], dtype=float), \
                np.asarray(prey[i, :2], dtype=float)
        return
    gamma = run.scenario.control_period
    n = run.arrays["plan"].shape[0]
    for k in range(n):
        for i in range(substeps):
            ti = gamma * i / substeps
            if i:
                yield k, k, ti, run.poses_at(k, ti), prey_at(run, k, ti)
            else:
                yield k, k, ti, np.asarray(pose[k], dtype=float), \
                    np.asarray(prey[k, :2], dtype=float)
    yield n, n, 0.0, np.asarray(pose[n], dtype=float), np.asarray(prey[n, :2], dtype=float)


def _view_extent(run, substeps: int) -> dict:
    """What :func:`animation_figure` reads of :func:`frame_states`, from one pass over the
    frames without keeping them: the extreme corners of the robots' and the prey's finite
    positions (``robots`` (2, 1, 2), ``prey`` (2, 2)) and the last frame's ``period``."""
    lo, hi, last = np.full(2, np.inf), np.full(2, -np.inf), 0
    for _, k, _, robots, prey in iter_frame_states(run, substeps):
        pts = np.vstack([robots[:, :2], prey[None, :2]])
        pts = pts[np.all(np.isfinite(pts), axis=1)]
        if len(pts):
            lo, hi = np.minimum(lo, pts.min(axis=0)), np.maximum(hi, pts.max(axis=0))
        last = k
    corners = np.array([lo, hi])
    return dict(robots=corners[:, None, :], prey=corners, period=np.array([last]))


def animation_figure(run, states: dict, dpi: int):
    """The animation's figure (fixed layout, so every frame has the same pixels), the arena
    view and the period counter. ``states``: :func:`frame_states` (only the extent of its
    robots and prey and its last period are read)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    from .plotting import (
        FONT,
        ArenaView,
        run_title,
        arena_axes,
        arena_legend_handles,
        arena_limits,
        obstacle_points,
    )

    fig = Figure(figsize=(SIZE_IN, SIZE_IN), dpi=dpi)
    FigureCanvasAgg(fig)
    ax = fig.add_axes(AXES_BOX)
    p = run.scenario.model_params
    gamma = run.scenario.control_period
    times = np.unique(np.round(np.linspace(0, states["period"][-1], 25))) * gamma
    lo, hi = arena_limits(np.concatenate([states["robots"][..., :2].reshape(-1, 2),
                                          states["prey"], obstacle_points(run, times)]),
                          run.arrays["prey_pose"][:, :2], p.hunting_radius, margin=0.03)
    # Widen the shorter side so that the equal-aspect view fills the fixed axes box.
    box = AXES_BOX[3] / AXES_BOX[2]
    size = hi - lo
    if size[1] / size[0] < box:
        grow = size[0] * box - size[1]
        lo, hi = lo - [0.0, grow / 2], hi + [0.0, grow / 2]
    else:
        grow = size[1] / box - size[0]
        lo, hi = lo - [grow / 2, 0.0], hi + [grow / 2, 0.0]
    span = float(np.max(hi - lo))
    arena_axes(ax, lo, hi, adjustable="box")
    fig.suptitle(run_title(run), fontsize=FONT, y=0.99)
    view = ArenaView(ax, run, size=0.035 * span, font=FONT - 2)
    counter = ax.text(0.015, 0.985, "", transform=ax.transAxes, ha="left", va="top",
                      fontsize=FONT - 1.5, family="monospace", zorder=6, gid="period-counter",
                      bbox=dict(boxstyle="round,pad=0.3", fc="white", ec="0.7", alpha=0.9))
    fig.legend(handles=arena_legend_handles(run), loc="lower center", ncol=3,
               fontsize=FONT - 1.5, frameon=False, handlelength=2.0, columnspacing=1.0,
               bbox_to_anchor=(0.5, 0.0))
    return fig, view, counter


def periods_run(run) -> int:
    """Periods the run simulated (with thinned records more than the recorded rows)."""
    if run.record_every == 1:
        return int(run.arrays["plan"].shape[0])
    return int(run.metrics.get("periods", (run.arrays["robot_pose"].shape[0] - 1)
                               * run.record_every))


def counter_text(run, k: int, t: float, row: int, last: int) -> str:
    """The counter of the frame at true period k, t into it (record row ``row``); ``last``:
    the true period of the last frame (the capture is named there at the latest)."""
    from ..model.prey import PREY_MODE_NAMES

    n = periods_run(run)
    every = run.record_every
    gamma = run.scenario.control_period
    if every == 1:
        line = f"period {k:>{len(str(n))}d}/{n}  t = {t:.2f} T  (time {k * gamma + t:.2f} T)"
    else:
        line = (f"period {k:>{len(str(n))}d}/{n}  (time {k * gamma:.2f} T)\n"
                f"recorded every {every} periods")
    more = []
    if row < run.arrays["plan"].shape[0]:            # a period row: its prey mode
        more.append(f"prey: {PREY_MODE_NAMES[int(run.arrays['prey_mode'][row])]}")
    cap = run.metrics.get("capture_period")
    if cap is not None and (k >= cap or k == last):
        more.append(f"captured at period {cap}"
                    + ("" if k >= cap else " (after the last record)"))
    return "\n".join([line, ", ".join(more)] if more else [line])


def frame_labels(run, states: dict) -> list[str]:
    """The counter text of every frame of ``states`` (:func:`frame_states`): the true
    period, time, the prey's mode and, from the first frame at or after it (at the latest the
    last frame), the capture."""
    last = int(states["period"][-1])
    return [counter_text(run, int(k), float(t), int(row), last)
            for k, t, row in zip(states["period"], states["t"], states["row"])]


def render_frames(run, substeps: int = SUBSTEPS, trail_periods: int = TRAIL_PERIODS,
                  dpi: int = 100):
    """Yield every frame as an (H, W, 3) uint8 RGB array, in order.

    One figure for all frames; what does not change (axes, ticks, grid, title, legend) is
    drawn once into a background, and each frame restores it and draws only the artists that
    move (robots, trails, prey, rings, labels, obstacles, the period counter), in z-order.
    """
    from .plotting import mode_at

    extent = _view_extent(run, substeps)
    fig, view, counter = animation_figure(run, extent, dpi)
    moving = sorted([view.trails, view.prey_trail, view.hunt, view.domain, view.robots,
                     view.prey, *view.labels, *view.obstacles, counter],
                    key=lambda a: a.get_zorder())
    for a in moving:
        a.set_animated(True)              # left out of fig.canvas.draw(): the background
    fig.canvas.draw()
    background = fig.canvas.copy_from_bbox(fig.bbox)
    ax = view.ax
    mode = np.asarray(run.arrays["control_mode"])
    # The trail: the last trail_periods periods, or recorded rows with thinned records.
    back = max(int(trail_periods), 0) * (int(substeps) if run.record_every == 1 else 1)
    recent = deque(maxlen=back + 1)       # (robot positions (m, 2), prey (2,)) of the trail
    last = int(extent["period"][-1])
    for row, k, t, robots, prey in iter_frame_states(run, substeps):
        recent.append((robots[:, :2], prey))
        trail = np.array([r for r, _ in recent])
        view.update(k, t, robots, prey, trails=list(trail.transpose(1, 0, 2)),
                    prey_trail=np.array([p for _, p in recent]), mode=mode_at(mode, row))
        counter.set_text(counter_text(run, k, t, row, last))
        fig.canvas.restore_region(background)
        for a in moving:
            ax.draw_artist(a)
        yield np.asarray(fig.canvas.buffer_rgba())[..., :3].copy()


def animate(run, path: str | Path, fmt: Optional[str] = None, fps: int = FPS,
            substeps: int = SUBSTEPS, trail_periods: int = TRAIL_PERIODS,
            dpi: Optional[int] = None,
            progress: Optional[Callable[[int, int], None]] = None) -> int:
    """Write an animation of ``run`` to ``path``; returns the number of frames.

    fmt: "gif" or "mp4" (default: from the suffix of ``path``). fps: frames per second.
    substeps: frames per period (with thinned records, one frame per recorded row and
    substeps unused). trail_periods: trail length, in periods (recorded rows with thinned
    records). dpi: pixels per inch of the 4.8-inch square frame (default 100 for GIF, 160
    for MP4).
    progress: called as ``progress(frames_done, frames_total)``.
    """
    path = Path(path)
    fmt = (fmt or path.suffix.lstrip(".") or "gif").lower()
    if fmt not in FORMATS:
        raise ValueError(f"fmt = {fmt!r}: allowed {', '.join(FORMATS)}")
    if int(fps) < 1:
        raise ValueError(f"fps = {fps}: must be >= 1")
    dpi = int(dpi or DPI[fmt])
    total = count_frames(run, substeps)
    frames = render_frames(run, substeps, trail_periods, dpi)
    if fmt == "gif":
        _write_gif(frames, path, fps, total, progress)
    else:
        _write_mp4(frames, path, fps, total, progress)
    return total


def _write_gif(frames, path: Path, fps: int, total: int, progress) -> None:
    """Write the frames to a GIF as they come: each is quantized (128 colours), encoded by
    Pillow's GIF encoder and written before the next one is drawn, so memory does not grow
    with the number of frames. The first frame is whole, with the global palette; each later
    one is the rectangle where it differs from the frame before, with its own palette
    (disposal 1 keeps the rest on screen); a frame identical to the one before lengthens
    that one instead. The last frame is held ``GIF_HOLD_MS``."""
    from PIL import GifImagePlugin, Image

    from ..engine.runfolder import atomic_file

    step = max(20, round(1000 / fps))
    prev = None        # the previous frame's RGB, to find what changed
    pending = None     # [image, offset, duration, own palette]: written when the next comes
    with atomic_file(path, keep_suffix=True) as tmp, open(tmp, "wb") as fp:
        for i, rgb in enumerate(frames, 1):
            im = Image.fromarray(rgb).quantize(colors=128, method=Image.Quantize.FASTOCTREE)
            if prev is None:
                header, _ = GifImagePlugin.getheader(im, info={"loop": 0, "duration": step})
                fp.write(b"".join(header))
                pending = [im, (0, 0), step, False]
            else:
                box = _changed_box(prev, rgb)
                if box is None:
                    pending[2] += step
                else:
                    _write_gif_frame(fp, *pending)
                    pending = [im.crop(box), box[:2], step, True]
            prev = rgb
            if progress:
                progress(i, total)
        if pending is not None:
            pending[2] = max(pending[2], GIF_HOLD_MS)
            _write_gif_frame(fp, *pending)
        fp.write(b";")   # the GIF trailer


def _write_gif_frame(fp, im, offset, duration: int, own_palette: bool) -> None:
    """One GIF frame (graphic control extension, image descriptor, LZW data), through
    Pillow's ``GifImagePlugin.getdata``."""
    from PIL import GifImagePlugin

    for chunk in GifImagePlugin.getdata(im, offset, duration=duration, disposal=1,
                                        include_color_table=own_palette):
        fp.write(chunk)


def _changed_box(a: np.ndarray, b: np.ndarray):
    """(left, upper, right, lower) of the pixels where the (H, W, 3) images a and b differ,
    None where they are equal."""
    h, w = a.shape[:2]
    diff = (a != b).reshape(h, -1)
    rows = np.flatnonzero(diff.any(axis=1))
    if rows.size == 0:
        return None
    cols = np.flatnonzero(diff[rows[0]:rows[-1] + 1].any(axis=0).reshape(w, -1).any(axis=1))
    return int(cols[0]), int(rows[0]), int(cols[-1]) + 1, int(rows[-1]) + 1


def ffmpeg_exe() -> str:
    """The ffmpeg binary shipped by ``imageio-ffmpeg``; RuntimeError if not installed."""
    try:
        import imageio_ffmpeg
    except ImportError:
        raise RuntimeError("MP4 needs the ffmpeg that the package imageio-ffmpeg ships: "
                           "pip install 'swarmhunt[anim]' (GIF works without it)") from None
    return imageio_ffmpeg.get_ffmpeg_exe()


def _write_mp4(frames, path: Path, fps: int, total: int, progress) -> None:
    ffmpeg_exe()
    import imageio_ffmpeg

    from ..engine.runfolder import atomic_file

    writer = None
    with atomic_file(path, keep_suffix=True) as tmp:
        try:
            for i, rgb in enumerate(frames, 1):
                if writer is None:
                    h, w = rgb.shape[:2]
                    writer = imageio_ffmpeg.write_frames(
                        str(tmp), (w, h), fps=fps, codec="libx264", pix_fmt_in="rgb24",
                        pix_fmt_out="yuv420p", macro_block_size=16, quality=7,
                        ffmpeg_log_level="error")
                    writer.send(None)
                writer.send(np.ascontiguousarray(rgb).tobytes())
                if progress:
                    progress(i, total)
        finally:
            if writer is not None:
                writer.close()
