"""Engine behaviour: determinism, edge cases, recording, closed-form poses inside periods."""

import math

import numpy as np
import pytest

from swarmhunt import load_scenario, simulate
from swarmhunt.model.motion import pose_at

SIM1 = load_scenario("paper-sim1")


def _scenario(robots, prey=(0.0, 0.0), periods=200, params=None):
    return SIM1.with_changes(
        name="test", robots=[dict(x=x, y=y) for x, y in robots],
        prey=dict(x=prey[0], y=prey[1], heading=0.0), max_periods=periods, params=params or {})


def _all_finite(run):
    for name, a in run.arrays.items():
        if a.dtype.kind != "f":
            continue
        assert not np.any(np.isnan(a)), name
        if name not in ("neighbour_dist", "min_robot_distance", "obstacle_clearance",
                        "prey_clearance"):   # inf there means "nothing sensed / no obstacle"
            assert np.all(np.isfinite(a)), name


def test_same_seed_same_arrays_bit_for_bit():
    a = simulate("paper-sim1", seed=4, periods=150, stop_on_capture=False)
    b = simulate("paper-sim1", seed=4, periods=150, stop_on_capture=False)
    assert a.arrays.keys() == b.arrays.keys()
    for k in a.arrays:
        assert np.array_equal(a.arrays[k], b.arrays[k]), k
    assert a.metrics == b.metrics


def test_another_seed_gives_another_prey_path():
    a = simulate("paper-sim1", seed=4, periods=150, stop_on_capture=False)
    b = simulate("paper-sim1", seed=5, periods=150, stop_on_capture=False)
    assert not np.array_equal(a.prey_pose, b.prey_pose)
    assert np.max(np.abs(a.prey_pose[:, :2] - b.prey_pose[:, :2])) > 1.0


def test_recorded_end_pose_is_the_closed_form_pose_at_gamma():
    run = simulate("paper-sim1", seed=2, periods=30, stop_on_capture=False)
    gamma = SIM1.control_period
    for k in (0, 7, 29):
        end = run.poses_at(k, gamma)
        assert np.allclose(end[:, :2], run.robot_pose[k + 1, :, :2], atol=1e-12)
        # headings agree modulo 2π
        dth = np.angle(np.exp(1j * (end[:, 2] - run.robot_pose[k + 1, :, 2])))
        assert np.allclose(dth, 0.0, atol=1e-12)
    mid = run.poses_at(5, gamma / 2)
    p = run.plan[5, 3, :3]
    assert np.allclose(mid[3], pose_at(tuple(run.robot_pose[5, 3]), tuple(p), (40.0, 8.0, 180.0),
                                        gamma / 2))
    with pytest.raises(ValueError, match="t = "):
        run.poses_at(5, 2 * gamma)
    thin = simulate("paper-sim1", seed=2, periods=30, stop_on_capture=False, record_every=7)
    for k in (0, 14, 28):                 # a thinned run takes periods, not rows
        assert np.array_equal(thin.poses_at(k, gamma / 3), run.poses_at(k, gamma / 3))
    with pytest.raises(ValueError, match="multiples of record_every = 7 in 0..28"):
        thin.poses_at(15, 0.0)


def test_recorded_min_distance_not_above_any_sampled_instant():
    run = simulate("paper-sim1", seed=2, periods=40, stop_on_capture=False)
    for k in range(0, 40, 3):
        for t in np.linspace(0, SIM1.control_period, 23):
            xy = run.poses_at(k, t)[:, :2]
            d = np.hypot(*(xy[:, None, :] - xy[None, :, :]).transpose(2, 0, 1))
            d[np.diag_indices(len(xy))] = np.inf
            assert run.min_robot_distance[k] <= d.min() + 1e-12


def test_one_robot_reaches_the_circle():
    run = simulate(_scenario([(15.0, 0.0)], params=dict(wander_turn_probability=0.0)))
    _all_finite(run)
    m = run.metrics
    assert m["min_robot_distance"] is None
    assert m["radius_error_max"] < 0.05
    assert m["ring_gap_deg_min"] == 360.0


def test_two_robots_end_on_opposite_sides():
    run = simulate(_scenario([(12.0, 1.0), (12.0, -1.0)], periods=600), stop_on_capture=False)
    _all_finite(run)
    m = run.metrics
    assert m["radius_error_max"] < 0.05
    assert m["ring_gap_deg_min"] == pytest.approx(180.0, abs=5.0)


def test_two_robots_at_the_same_point_separate():
    run = simulate(_scenario([(12.0, 0.0), (12.0, 0.0)], periods=300), stop_on_capture=False)
    _all_finite(run)
    assert run.metrics["min_robot_distance"] == 0.0          # they start together
    end = run.robot_pose[-1, :, :2]
    assert math.dist(end[0], end[1]) > 5.0
    assert run.metrics["radius_error_max"] < 0.05


def test_robot_on_the_target_moves_out_to_the_circle():
    run = simulate(_scenario([(0.0, 0.0), (12.0, 0.0), (-12.0, 0.0)], periods=300),
                   stop_on_capture=False)
    _all_finite(run)
    assert abs(run.radial_error[0, 0] + 9.0) < 1e-12          # starts at distance 0
    assert run.metrics["radius_error_max"] < 0.05


def test_robot_beyond_sensing_radius_of_everything():
    run = simulate(_scenario([(80.0, 0.0), (-9.0, 0.0)], periods=400), stop_on_capture=False)
    _all_finite(run)
    assert np.all(run.neighbours[0] == -1)                     # sees nobody at first ...
    assert np.isinf(run.neighbour_dist[0, 0, 0])
    assert run.metrics["radius_error_max"] < 0.05              # ... but still joins the ring


def test_stop_on_capture_and_keep_going_agree_on_first_capture():
    a = simulate("paper-sim1", seed=3)
    b = simulate("paper-sim1", seed=3, periods=300, stop_on_capture=False)
    assert a.metrics["captured"] and a.metrics["periods"] == a.metrics["capture_period"]
    assert b.metrics["capture_period"] == a.metrics["capture_period"]
    assert b.metrics["periods"] == 300
    k = a.metrics["periods"]
    assert np.array_equal(a.robot_pose, b.robot_pose[: k + 1])


def test_capture_test_uses_absolute_values():
    run = simulate("paper-sim1", seed=3)
    k = run.metrics["capture_period"]
    assert np.all(np.abs(run.radial_error[k]) < 0.02)
    nd = run.neighbour_dist[k]
    assert np.all(np.abs(nd[:, 0] - nd[:, 1]) < 0.6)
    before = run.radial_error[k - 1]
    nd0 = run.neighbour_dist[k - 1]
    assert np.any(np.abs(before) >= 0.02) or np.any(np.abs(nd0[:, 0] - nd0[:, 1]) >= 0.6)


def test_stale_kernel_cache_is_cleared_when_the_source_changes():
    from numba.core import config

    from swarmhunt import _cache

    d = _cache.Path(config.CACHE_DIR) / "elsewhere" / "swarmhunt"
    d.mkdir(parents=True, exist_ok=True)
    (d / "old.nbi").write_text("stale")
    (d / "swarmhunt-kernels.sha1").write_text("a hash of older sources")
    _cache.guard()
    assert not (d / "old.nbi").exists()
    stamp = (d / "swarmhunt-kernels.sha1").read_text()
    (d / "kept.nbi").write_text("current")
    _cache.guard()                                   # same sources: nothing is cleared
    assert (d / "kept.nbi").exists() and (d / "swarmhunt-kernels.sha1").read_text() == stamp


def test_cache_guard_finds_numbas_own_folder_names():
    """With NUMBA_CACHE_DIR, Numba keeps a source folder's kernels in
    ``<name>_<sha1 of its path>``: the guard must look there (it once looked for "swarmhunt"
    only and served stale kernels)."""
    import hashlib

    from numba.core import config

    from swarmhunt import _cache

    model = _cache._PKG / "model"
    want = _cache.Path(config.CACHE_DIR) / f"model_{hashlib.sha1(str(model).encode()).hexdigest()}"
    assert want in _cache._cache_dirs()
