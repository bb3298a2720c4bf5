"""The Figure-5 arena plot: what it draws, where it writes, and what it imports."""

import subprocess
import sys

import numpy as np
import pytest

import swarmhunt
from swarmhunt.plotting import plot_trajectory, robot_colors


@pytest.fixture(scope="module")
def run():
    r = swarmhunt.simulate("paper-sim1", seed=1)
    assert r.metrics["captured"]
    return r


@pytest.fixture(scope="module")
def fig(run):
    return plot_trajectory(run)


def by_gid(items, prefix):
    return [i for i in items if (i.get_gid() or "").startswith(prefix)]


def test_one_line_per_robot_and_one_prey_line(run, fig):
    ax = fig.axes[0]
    m = run.arrays["robot_pose"].shape[1]
    paths = by_gid(ax.lines, "robot-path-")
    assert len(paths) == m == 12
    assert sorted(p.get_gid() for p in paths) == sorted(f"robot-path-h{j}" for j in range(1, 13))
    assert len(by_gid(ax.lines, "prey-path")) == 1
    # The lines are the recorded poses (run stopped at the capture: whole path).
    h3 = next(p for p in paths if p.get_gid() == "robot-path-h3")
    np.testing.assert_allclose(h3.get_xydata(), run.arrays["robot_pose"][:, 2, :2])
    prey = by_gid(ax.lines, "prey-path")[0]
    np.testing.assert_allclose(prey.get_xydata(), run.arrays["prey_pose"][:, :2])
    assert len({tuple(p.get_color()) for p in paths}) == m  # one colour per robot


def test_labels_h1_to_hm(run, fig):
    labels = by_gid(fig.axes[0].texts, "robot-label-h")
    assert sorted(t.get_text() for t in labels) == sorted(f"h{j}" for j in range(1, 13))
    starts = run.arrays["robot_pose"][0, :, :2]
    for t in labels:  # each label sits near its robot's start
        j = int(t.get_text()[1:]) - 1
        assert np.linalg.norm(np.array(t.get_position()) - starts[j]) < 3.0


def test_equal_aspect_and_axis_labels(fig):
    ax = fig.axes[0]
    assert ax.get_aspect() in (1.0, "equal")
    assert ax.get_xlabel() == "x (L)"
    assert ax.get_ylabel() == "y (L)"


def test_circles_radii_and_centre(run, fig):
    ax = fig.axes[0]
    centre = run.arrays["prey_pose"][-1, :2]
    (hunt,) = by_gid(ax.patches, "hunting-circle")
    (dom,) = by_gid(ax.patches, "prey-domain")
    assert hunt.radius == pytest.approx(9.0)
    assert dom.radius == pytest.approx(6.4)
    assert hunt.radius == run.scenario.model_params.hunting_radius
    assert dom.radius == run.scenario.model_params.prey_domain_radius
    np.testing.assert_allclose(hunt.center, centre)
    np.testing.assert_allclose(dom.center, centre)
    assert hunt.get_linestyle() != "-" and dom.get_linestyle() == "-"  # dotted vs solid
    # Both circles lie inside the view.
    (x0, x1), (y0, y1) = ax.get_xlim(), ax.get_ylim()
    assert x0 < centre[0] - 9 and centre[0] + 9 < x1
    assert y0 < centre[1] - 9 and centre[1] + 9 < y1


def test_title_and_following_barriers_overlay(run, fig):
    ax = fig.axes[0]
    title = ax.get_title()
    assert "paper-sim1" in title and "seed 1" in title
    assert f"captured at period {run.metrics['capture_period']}" in title
    (fb,) = by_gid(ax.collections, "following-barriers")
    assert len(fb.get_segments()) == int(run.arrays["control_mode"].sum())
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert "following barriers" in labels


def test_not_captured_title_and_after_capture_fading():
    short = swarmhunt.simulate("paper-sim1", seed=1, periods=20)
    assert not short.metrics["captured"]
    assert "not captured after 20 periods" in plot_trajectory(short).axes[0].get_title()

    long = swarmhunt.simulate("paper-sim1", seed=3, periods=160, stop_on_capture=False)
    cap = long.metrics["capture_period"]
    assert cap is not None and cap < 160
    ax = plot_trajectory(long).axes[0]
    assert f"captured at period {cap}" in ax.get_title()
    paths = by_gid(ax.lines, "robot-path-")
    assert len(paths) == 12 and len(by_gid(ax.lines, "prey-path")) == 1
    assert all(len(p.get_xydata()) == cap + 1 for p in paths)
    assert len(by_gid(ax.lines, "robot-after-capture-")) == 12


def test_png_written_and_readable(run, fig, tmp_path):
    from matplotlib.image import imread

    out = tmp_path / "trajectory.png"
    f = plot_trajectory(run, out)
    assert out.stat().st_size > 10_000
    img = imread(out)
    w, h = np.round(f.get_size_inches() * 150).astype(int)
    assert img.shape[:2] == (h, w)
    assert img.shape[2] in (3, 4)
    assert img[..., :3].std() > 0.05  # not blank


def test_svg_and_given_axes(run, tmp_path):
    from matplotlib.figure import Figure

    out = tmp_path / "trajectory.svg"
    plot_trajectory(run, out)
    assert out.read_text().lstrip().startswith("<?xml") and "<svg" in out.read_text()

    host = Figure()
    ax = host.add_subplot()
    assert plot_trajectory(run, ax=ax) is host
    assert len(by_gid(ax.lines, "robot-path-")) == 12


def test_run_save_writes_trajectory_png(run, tmp_path):
    run.save(tmp_path / "r")
    assert (tmp_path / "r" / "trajectory.png").stat().st_size > 10_000


def test_colours_distinct_for_many_robots():
    for m in (1, 12, 20, 33):
        cols = robot_colors(m)
        assert len(cols) == m and len(set(map(tuple, cols))) == m


def test_import_is_lazy_and_pyplot_untouched():
    code = ("import sys, swarmhunt.plotting; assert 'matplotlib' not in sys.modules; "
            "import swarmhunt; r = swarmhunt.simulate('paper-sim1', seed=1, periods=5); "
            "swarmhunt.plotting.plot_trajectory(r); "
            "assert 'matplotlib.pyplot' not in sys.modules, 'pyplot imported'")
    subprocess.run([sys.executable, "-c", code], check=True)
