"""The hunting metrics of issue 11 against hand-built runs (engine/metrics.py)."""

import math

import numpy as np
import pytest

from swarmhunt.engine.metrics import (
    first_held, hunting_metrics, max_gap_rad, period_rotation, period_travel)
from swarmhunt.engine.run import make_world, simulate, world_metrics
from swarmhunt.model.motion import turned_angle
from swarmhunt.model.params import Params
from swarmhunt.world.scenario import load_scenario

P = Params()
C_R = P.hunting_radius


def ring_arrays(angles_deg, states=15, radial=0.0):
    """A still prey at the origin, robots still at c_r + radial at the given bearings."""
    a = np.radians(angles_deg)
    m = len(a)
    pose = np.zeros((states, m, 3))
    pose[:, :, 0] = (C_R + radial) * np.cos(a)
    pose[:, :, 1] = (C_R + radial) * np.sin(a)
    return dict(robot_pose=pose, prey_pose=np.zeros((states, 4)),
                radial_error=np.full((states, m), radial),
                plan=np.zeros((states - 1, m, 4)), control_mode=np.zeros((states - 1, m)))


def test_ring_encloses_and_counts():
    h = hunting_metrics(ring_arrays([0, 90, 180, 270]), P, 0.45)
    assert h["enclosed"] and h["enclosure_period"] == 0 and h["on_ring_max"] == 4
    assert h["path_length_mean"] == 0.0 and h["rotation_total"] == 0.0


def test_half_ring_does_not_enclose():
    # all robots within a half plane: the prey lies on/outside their hull
    h = hunting_metrics(ring_arrays([0, 60, 120, 180]), P, 0.45)
    assert not h["enclosed"] and h["enclosure_period"] is None and h["on_ring_max"] == 4


def test_off_band_robots_do_not_count():
    h = hunting_metrics(ring_arrays([0, 120, 240], radial=2 * P.radius_tolerance), P, 0.45)
    assert h["on_ring_max"] == 0 and not h["enclosed"]


def test_enclosure_needs_the_hold():
    arr = ring_arrays([0, 120, 240], states=30)
    arr["radial_error"][:5] = 1.0                  # off the band for states 0..4
    arr["radial_error"][12] = 1.0                  # and again at state 12
    h = hunting_metrics(arr, P, 0.45, enclosure_hold=10)
    assert h["enclosure_period"] == 13
    assert first_held([True, True, False, True], 2) == 0
    assert first_held([True, False, True], 2) is None
    assert max_gap_rad(np.radians([0, 120, 240])) == pytest.approx(2 * math.pi / 3)


def test_on_ring_and_gap_std_of_a_built_world():
    sc = load_scenario("paper-sim1")
    angles = [0.0, 90.0, 180.0, 200.0]             # gaps 90, 90, 20, 160
    robots = [dict(x=sc.prey.x + (C_R + (0.5 if i == 3 else 0.0)) * math.cos(math.radians(a)),
                   y=sc.prey.y + (C_R + (0.5 if i == 3 else 0.0)) * math.sin(math.radians(a)))
              for i, a in enumerate(angles)]
    sc = sc.with_changes(robots=robots)
    m = world_metrics(sc, make_world(sc, 1))
    assert m["on_ring"] == 3
    assert m["ring_gap_std_deg"] == pytest.approx(np.std([90.0, 90.0, 20.0, 160.0]))
    assert m["enclosed"] is None and m["path_length"] is None      # no records: None


def test_closed_form_path_and_rotation():
    g, a_m = 0.45, P.robot_max_accel
    # turn 0.5 rad in 0.1, then v_f = 2 (accelerate 0.05 at 40): 0.05 + 2 × 0.30 = 0.65
    plan = np.array([[[0.5, 0.1, 2.0, g]], [[0.5, 0.1, 2.0, 0.2]], [[-0.5, 0.1, 2.0, 0.05]]])
    travel = period_travel(plan, g, a_m)
    assert travel[:, 0] == pytest.approx([0.65, 0.15, 0.0], abs=1e-12)
    rot = period_rotation(plan, g, P.robot_max_turn_rate, P.robot_max_turn_accel)
    cut = turned_angle(0.05, P.robot_max_turn_rate, P.robot_max_turn_accel)
    assert rot[:, 0] == pytest.approx([0.5, 0.5, cut], abs=1e-12)


def test_path_length_equals_the_recorded_displacements():
    # within a period a robot turns on the spot, then translates straight: its travel is
    # exactly the distance between consecutive recorded states
    run = simulate("paper-sim1", seed=2, periods=60)
    pose = run.arrays["robot_pose"]
    steps = np.linalg.norm(np.diff(pose[:, :, :2], axis=0), axis=2).sum(axis=0)
    assert run.metrics["path_length"] == pytest.approx(list(steps), rel=1e-9, abs=1e-9)
    turn = np.abs(np.angle(np.exp(1j * np.diff(pose[:, :, 2], axis=0)))).sum()
    assert run.metrics["rotation_total"] == pytest.approx(turn, rel=1e-9)
    assert run.metrics["path_length_max"] == pytest.approx(steps.max())
    assert run.metrics["on_ring_max"] >= run.metrics["on_ring"]


def _enclosed_reference(pose, prey, radial, tol):
    """The per-state definition: bearings of the robots on the band, widest gap < π."""
    out = []
    for k in range(len(radial)):
        band = np.abs(radial[k]) < tol
        d = pose[k, band, :2] - prey[k, :2]
        out.append(band.sum() >= 3 and max_gap_rad(np.arctan2(d[:, 1], d[:, 0])) < math.pi)
    return np.array(out, dtype=bool)


@pytest.mark.parametrize("m", [1, 3, 5, 12])
def test_vectorised_metrics_equal_their_per_state_definitions(m):
    """enclosed_states and period_rotation (vectorised, issue 25) against the per-state and
    per-element definitions on random states: bands of 0..m robots, NaN rows of vanished
    robots, stops before and after the turn ends."""
    from swarmhunt.engine.metrics import enclosed_states

    rng = np.random.default_rng(m)
    T = 400
    pose = rng.normal(scale=3.0, size=(T, m, 3))
    prey = rng.normal(size=(T, 4))
    radial = rng.choice([0.0, 0.5 * P.radius_tolerance, 2.0 * P.radius_tolerance],
                        size=(T, m))
    radial[rng.random((T, m)) < 0.05] = np.nan
    got = enclosed_states(pose, prey, radial, P.radius_tolerance)
    want = _enclosed_reference(pose, prey, radial, P.radius_tolerance)
    assert got.dtype == bool and np.array_equal(got, want)
    assert want.any() or m < 3
    from swarmhunt.engine.metrics import _state_pass
    pose[rng.random((T, m)) < 0.02] = np.nan                 # vanished robots
    _, ring, lead, _ = _state_pass(pose, prey, radial, P.radius_tolerance)
    u = np.stack([np.cos(prey[:, 2]), np.sin(prey[:, 2])], axis=1)
    ahead = np.einsum("kmi,ki->km", pose[:, :, :2] - prey[:, None, :2], u)
    assert np.array_equal(lead, np.argmax(ahead, axis=1))
    assert np.array_equal(ring, np.sum(np.abs(radial) < P.radius_tolerance, axis=1))
    from swarmhunt.engine.metrics import bearing_steps
    walk = np.cumsum(rng.normal(scale=1.5, size=(T, m, 3)), axis=0)   # bearings wrap often
    walk[T // 2:, 0] = np.nan                                          # robot 0 vanishes
    d = walk[:, :, :2] - prey[:, None, :2]
    ref_steps = np.diff(np.unwrap(np.arctan2(d[..., 1], d[..., 0]), axis=0), axis=0)
    assert np.array_equal(bearing_steps(walk, prey), ref_steps, equal_nan=True)
    plan = np.column_stack([rng.normal(size=T * m), rng.uniform(0, 0.5, T * m),
                            rng.uniform(0, 1, T * m), rng.uniform(-0.1, 0.6, T * m)])
    plan = plan.reshape(T, m, 4)
    w_m, w_am = P.robot_max_turn_rate, P.robot_max_turn_accel
    rot = period_rotation(plan, 0.45, w_m, w_am)
    ref = np.abs(plan[..., 0])
    for idx in np.ndindex(T, m):
        t_end = min(0.45, plan[idx][3])
        if t_end < plan[idx][1]:
            ref[idx] = min(ref[idx], turned_angle(max(t_end, 0.0), w_m, w_am))
    assert np.array_equal(rot, ref)
    plan[rng.random((T, m)) < 0.05] = np.nan                  # removed robots' plans
    a_m = P.robot_max_accel
    t_turn, v_f = plan[..., 1], plan[..., 2]
    tau = np.clip(np.minimum(0.45, plan[..., 3]) - t_turn, 0.0, None)
    with np.errstate(divide="ignore", invalid="ignore"):
        ta = np.where(v_f > 0, v_f / a_m, 0.0)
    s = np.where(tau <= ta, 0.5 * a_m * tau * tau, 0.5 * v_f * ta + v_f * (tau - ta))
    assert np.array_equal(period_travel(plan, 0.45, a_m), np.where((v_f > 0) & (tau > 0), s, 0.0))
    nan_rows = np.isnan(plan[..., 0])
    rot_nan = period_rotation(plan, 0.45, w_m, w_am)
    assert np.isnan(rot_nan[nan_rows]).all() and np.array_equal(rot_nan[~nan_rows], rot[~nan_rows])
