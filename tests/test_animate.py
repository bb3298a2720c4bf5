"""Animations: frame count, exact in-period poses, GIF and MP4 output, the command."""

import numpy as np
import pytest
from typer.testing import CliRunner

import swarmhunt
from swarmhunt.viz.animate import (
    animate, count_frames, frame_states, prey_at, render_frames,
)

PERIODS = 6


@pytest.fixture(scope="module")
def run():
    return swarmhunt.simulate("paper-sim1", seed=1, periods=PERIODS)


def test_frames_are_exact_closed_form_poses(run):
    sub = 4
    st = frame_states(run, sub)
    n = run.arrays["plan"].shape[0]
    assert n == PERIODS
    assert len(st["t"]) == count_frames(run, sub) == n * sub + 1
    gamma = run.scenario.control_period
    # Whole periods are the recorded states, in between the closed form of Run.poses_at.
    np.testing.assert_array_equal(st["robots"][::sub], run.arrays["robot_pose"])
    np.testing.assert_array_equal(st["prey"][::sub], run.arrays["prey_pose"][:, :2])
    f = 2 * sub + 3
    assert st["period"][f] == 2 and st["t"][f] == pytest.approx(3 * gamma / sub)
    np.testing.assert_allclose(st["robots"][f], run.poses_at(2, 3 * gamma / sub), atol=1e-12)
    # The prey's closed form ends where the next state starts.
    for k in range(n):
        np.testing.assert_allclose(prey_at(run, k, gamma), run.arrays["prey_pose"][k + 1, :2],
                                   atol=1e-12)
    with pytest.raises(ValueError, match="period"):
        prey_at(run, n, 0.0)


def test_turns_happen_on_the_spot_inside_a_period(run):
    """Stop-rotate-translate: while turning, a robot's position stays put."""
    plan = run.arrays["plan"][0]
    j = int(np.argmax(np.abs(plan[:, 0])))         # the robot that turns most in period 0
    t_turn = plan[j, 1]
    assert abs(plan[j, 0]) > 0.3 and t_turn > 0
    mid = run.poses_at(0, 0.5 * t_turn)[j]
    start = run.arrays["robot_pose"][0, j]
    np.testing.assert_allclose(mid[:2], start[:2])
    assert abs(mid[2] - start[2]) > 0.05                # ... but its heading changed


def test_frames_differ_while_turning(run):
    frames = render_frames(run, substeps=3, dpi=40)
    a, b = next(frames), next(frames)
    assert a.shape == b.shape and a.shape[2] == 3 and a.dtype == np.uint8
    assert np.any(a != b)


def test_gif_frame_count(run, tmp_path):
    from PIL import Image

    out = tmp_path / "a.gif"
    seen = []
    n = animate(run, out, substeps=3, fps=10, progress=lambda k, t: seen.append((k, t)))
    assert n == PERIODS * 3 + 1
    assert seen[-1] == (n, n) and len(seen) == n
    with Image.open(out) as im:
        assert im.n_frames == n
        assert im.size == (480, 480)
        assert im.info["duration"] == 100


def test_gif_is_written_while_the_frames_are_drawn(run, tmp_path):
    """Issue 25: memory does not grow with the frames. Each frame goes to the file before
    the next is drawn (the partial file grows at every frame), and the Pillow images alive
    stay as many at the last frame as at the third."""
    import gc

    from PIL import Image

    out = tmp_path / "a.gif"
    sizes, alive = [], []

    def progress(k, total):
        sizes.append(sum(p.stat().st_size for p in tmp_path.iterdir()))
        alive.append(sum(isinstance(o, Image.Image) for o in gc.get_objects()))

    n = animate(run, out, substeps=4, dpi=30, progress=progress)
    assert n == len(sizes) == PERIODS * 4 + 1
    half = n // 2          # (the file is buffered: it grows every few frames)
    assert all(a <= b for a, b in zip(sizes, sizes[1:]))
    assert 0 < sizes[half] < sizes[-1]
    assert alive[-1] == alive[2] <= 4
    assert [p.name for p in tmp_path.iterdir()] == ["a.gif"]     # the partial file renamed


def test_gif_frames_are_the_drawn_frames(run, tmp_path):
    """Frame k of the GIF (the rectangle that changed, over the frames before it) shows
    frame k as drawn and quantized alone (128 colours), but for a few pixels left from an
    earlier frame's quantization of the same colour."""
    from PIL import Image, ImageSequence

    out = tmp_path / "a.gif"
    animate(run, out, substeps=2, dpi=40)
    drawn = list(render_frames(run, substeps=2, dpi=40))
    with Image.open(out) as im:
        shown = [np.asarray(f.convert("RGB"), dtype=int) for f in ImageSequence.Iterator(im)]
    assert len(shown) == len(drawn) == PERIODS * 2 + 1
    for a, b in zip(drawn, shown):
        alone = Image.fromarray(a).quantize(colors=128, method=Image.Quantize.FASTOCTREE)
        alone = np.asarray(alone.convert("RGB"), dtype=int)
        assert np.mean(np.any(b != alone, axis=2)) < 0.05
        assert np.abs(b - alone).max() < 64


def test_failed_animation_leaves_no_file(run, tmp_path):
    def stop(k, total):
        if k == 3:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        animate(run, tmp_path / "a.gif", substeps=2, dpi=30, progress=stop)
    assert list(tmp_path.iterdir()) == []


def test_mp4_frame_count(run, tmp_path):
    imageio_ffmpeg = pytest.importorskip("imageio_ffmpeg",
                                         reason="MP4 needs imageio-ffmpeg (extra 'anim')")
    out = tmp_path / "a.mp4"
    n = animate(run, out, substeps=2, fps=10)
    assert n == PERIODS * 2 + 1
    frames, secs = imageio_ffmpeg.count_frames_and_secs(str(out))
    assert frames == n
    assert secs == pytest.approx(n / 10, abs=0.15)


def test_bad_arguments(run, tmp_path):
    with pytest.raises(ValueError, match="fmt"):
        animate(run, tmp_path / "a.avi")
    with pytest.raises(ValueError, match="substeps"):
        frame_states(run, 0)


def test_animate_command(run, tmp_path):
    from swarmhunt.cli.main import app

    run.save(tmp_path / "r")
    res = CliRunner().invoke(app, ["animate", str(tmp_path / "r"), "--substeps", "2",
                                   "--fps", "8"])
    assert res.exit_code == 0, res.output
    from PIL import Image

    with Image.open(tmp_path / "r" / "animation.gif") as im:
        assert im.n_frames == PERIODS * 2 + 1
    assert f"{PERIODS * 2 + 1} frames" in res.output
    res = CliRunner().invoke(app, ["animate", str(tmp_path / "r"), "--format", "webm"])
    assert res.exit_code == 2 and "allowed" in res.output


def test_obstacles_move_in_the_animation(tmp_path):
    """paper-sim2: the rotating cross is drawn at each frame's own time."""
    from swarmhunt.viz.animate import animation_figure
    from swarmhunt.viz.plotting import obstacle_moves

    r = swarmhunt.simulate("paper-sim2", periods=4)
    moving = np.flatnonzero(obstacle_moves(r))
    assert moving.size >= 1
    st = frame_states(r, 2)
    _, view, _ = animation_figure(r, st, 40)
    arts = view.obstacles
    assert len(arts) >= r.arrays["obstacle_kind"].size
    before = [np.array(a.get_xydata() if hasattr(a, "get_xydata") else a.get_xy()).copy()
              for a in arts]
    view.update(4, 0.0, st["robots"][-1], st["prey"][-1])
    after = [np.array(a.get_xydata() if hasattr(a, "get_xydata") else a.get_xy())
             for a in arts]
    changed = [not np.allclose(b, a) for b, a in zip(before, after)]
    assert any(changed) and not all(changed)   # the cross moved, the still obstacles did not


# --- thinned records (record_every > 1): one frame per recorded row -----------------------

EVERY = 5


@pytest.fixture(scope="module")
def thin():
    """paper-sim1 seed 1 captures at period 97 (not a multiple of 5); run on to 120."""
    r = swarmhunt.simulate("paper-sim1", seed=1, periods=120, stop_on_capture=False,
                           record_every=EVERY)
    assert r.record_every == EVERY and r.metrics["capture_period"] == 97
    return r


def test_thinned_frames_are_the_recorded_rows(thin):
    from swarmhunt.viz.animate import frame_labels

    pose = thin.arrays["robot_pose"]
    rows = pose.shape[0]
    assert rows == 120 // EVERY + 1
    # substeps does not matter: no plans exist for the periods between records
    assert count_frames(thin, 3) == count_frames(thin) == rows
    st = frame_states(thin, 3)
    np.testing.assert_array_equal(st["row"], np.arange(rows))
    np.testing.assert_array_equal(st["period"], np.arange(rows) * EVERY)
    assert np.all(st["t"] == 0)
    np.testing.assert_array_equal(st["robots"], pose)
    np.testing.assert_array_equal(st["prey"], thin.arrays["prey_pose"][:, :2])
    labels = frame_labels(thin, st)
    assert labels[9].startswith("period  45/120  (time 20.25 T)")   # Γ = 0.45
    assert "recorded every 5 periods" in labels[9]
    assert labels[-1].startswith("period 120/120")
    # the capture (period 97) shows from the first recorded period at or after it: 100
    shown = [i for i, s in enumerate(labels) if "captured at period 97" in s]
    assert shown == list(range(20, rows))
    assert "after the last record" not in labels[20]
    with pytest.raises(ValueError, match="record_every"):
        prey_at(thin, 1, 0.1)


def test_thinned_capture_after_the_last_record():
    """Stopped at the capture (97): the last record is period 95, and its frame says so."""
    from swarmhunt.viz.animate import frame_labels

    r = swarmhunt.simulate("paper-sim1", seed=1, periods=400, record_every=EVERY)
    st = frame_states(r)
    assert st["period"][-1] == 95 and r.metrics["capture_period"] == 97
    labels = frame_labels(r, st)
    assert labels[-1].startswith("period 95/97")
    assert "captured at period 97 (after the last record)" in labels[-1]
    assert not any("captured" in s for s in labels[:-1])


def test_thinned_trails_join_recorded_poses(thin):
    """The trail of a frame is made of the recorded poses of the last trail_periods rows."""
    from swarmhunt.viz import animate as anim
    from swarmhunt.viz.plotting import ArenaView

    seen = []
    orig = ArenaView.update

    def spy(self, period, t, robots, prey_xy, trails=None, **kw):
        seen.append((period, [np.array(tr) for tr in trails]))
        return orig(self, period, t, robots, prey_xy, trails=trails, **kw)

    ArenaView.update = spy
    try:
        frames = list(anim.render_frames(thin, substeps=4, trail_periods=3, dpi=30))
    finally:
        ArenaView.update = orig
    assert len(frames) == len(seen) == thin.arrays["robot_pose"].shape[0]
    period, trails = seen[10]
    assert period == 50                                  # obstacles at time 50 Γ
    np.testing.assert_array_equal(trails[4], thin.arrays["robot_pose"][7:11, 4, :2])


def test_thinned_gif_and_command(thin, tmp_path):
    from PIL import Image

    from swarmhunt.cli.main import app

    thin.save(tmp_path / "r")
    res = CliRunner().invoke(app, ["animate", str(tmp_path / "r"), "--substeps", "4"])
    assert res.exit_code == 0, res.output
    rows = thin.arrays["robot_pose"].shape[0]
    with Image.open(tmp_path / "r" / "animation.gif") as im:
        assert im.n_frames == rows
    out = " ".join(res.output.split())                  # rich wraps at the terminal width
    assert f"{rows} frames, one per recorded period (every {EVERY})" in out
    res = CliRunner().invoke(app, ["animate", "--help"])
    assert "--record-every" in res.output
