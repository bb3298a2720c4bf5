"""Batches of worlds equal single runs bit for bit; the grid search equals brute force."""

import math

import numpy as np
import pytest

from swarmhunt import load_scenario, simulate, simulate_batch
from swarmhunt.model.motion import min_distance_in_period
from swarmhunt.model.sensing import GRID_MIN_OBJECTS, build_grid, nearest_two, nearest_two_grid

SEEDS = [0, 3, 5, 11]


def _same(a, b):
    assert a.keys() == b.keys()
    for k in a:
        assert np.array_equal(a[k], b[k]), k


@pytest.mark.parametrize("parallel", [False, True])
def test_batch_equals_single_runs_without_obstacles(parallel):
    batch = simulate_batch("paper-sim1", SEEDS, periods=250, parallel=parallel, record=True)
    for i, s in enumerate(SEEDS):
        run = simulate("paper-sim1", seed=s, periods=250)
        assert batch.metrics[i] == run.metrics
        assert np.array_equal(batch.final_pose[i], run.final_pose)
        rec = {k: run.arrays[k] for k in batch.arrays[i]}
        _same(batch.arrays[i], rec)


def test_batch_equals_single_runs_with_moving_obstacles():
    batch = simulate_batch("paper-sim2", SEEDS, periods=300, stop_on_capture=False)
    for i, s in enumerate(SEEDS):
        run = simulate("paper-sim2", seed=s, periods=300, stop_on_capture=False, record=False)
        assert batch.metrics[i] == run.metrics
        assert np.array_equal(batch.final_pose[i], run.final_pose)


def test_per_world_parameters_and_early_and_never_captured_worlds():
    # without the perceived prey velocity the robots lag the walking prey and the termination
    # test never passes (READING-NOTES, eq 14); with it the world is captured early
    params = [{}, {"perceive_prey_velocity": False}, {}]
    batch = simulate_batch("paper-sim1", [1, 1, 2], periods=300, params=params)
    m = batch.metrics
    assert m[0]["captured"] and m[2]["captured"] and not m[1]["captured"]
    assert m[0]["periods"] == m[0]["capture_period"] < 300
    assert m[1]["periods"] == 300 and m[1]["capture_period"] is None
    # (record=False on both sides: the recorded hunting metrics are None without records)
    assert m[0] == simulate("paper-sim1", seed=1, periods=300, record=False).metrics
    alone = load_scenario("paper-sim1").with_changes(params={"perceive_prey_velocity": False})
    assert m[1] == simulate(alone, seed=1, periods=300, record=False).metrics
    assert all(batch.finished) and not batch.interrupted
    rows = batch.table()
    assert len(rows) == 3 and rows[1]["captured"] is False and "prey_escape_periods" in rows[0]


def test_thinned_recording_keeps_every_nth_state():
    full = simulate("paper-sim1", seed=2, periods=120, stop_on_capture=False)
    thin = simulate_batch("paper-sim1", [2], periods=120, stop_on_capture=False, record=True,
                          record_every=10)
    assert np.array_equal(thin.arrays[0]["robot_pose"], full.robot_pose[::10])
    assert np.array_equal(thin.arrays[0]["plan"], full.plan[::10])


def test_bad_batch_arguments_are_named():
    with pytest.raises(ValueError, match="seeds"):
        simulate_batch("paper-sim1", [])
    with pytest.raises(ValueError, match="params"):
        simulate_batch("paper-sim1", [1, 2], params=[{}])
    with pytest.raises(ValueError, match="record_every"):
        simulate_batch("paper-sim1", [1], record_every=0)


def _grid_vs_brute(pose, pts, s_r):
    m, n = len(pose), len(pose) + len(pts)
    kinds = np.full(len(pts), 2, np.int64)
    cs, items, cell_of = np.empty(4 * n + 17, np.int64), np.empty(n, np.int64), np.empty(n, np.int64)
    cell_xy = np.empty((n, 2))
    grid = build_grid(pose, pts, cs, items, cell_of, cell_xy)
    a_i, a_d = np.empty((m, 2), np.int64), np.empty((m, 2))
    b_i, b_d = np.empty((m, 2), np.int64), np.empty((m, 2))
    for j in range(m):
        nearest_two(j, pose, pts, kinds, s_r, a_i, a_d)
        nearest_two_grid(j, pose, s_r, grid, (cs, items, cell_xy), (b_i, b_d))
    assert np.array_equal(a_i, b_i)
    assert np.array_equal(a_d, b_d)
    ref_i, ref_d = _reference_two(pose, pts, s_r)
    assert np.array_equal(a_i, ref_i)
    assert np.array_equal(a_d, ref_d)


def _reference_two(pose, pts, s_r):
    """Sec 3.1 the plain way: every distance's square root, the two nearest within s_r, ties
    to the lower id (the searches skip roots of squares that are certainly too far)."""
    xy = np.vstack([pose[:, :2], pts])
    ids, dist = np.full((len(pose), 2), -1), np.full((len(pose), 2), np.inf)
    for j in range(len(pose)):
        dx, dy = xy[:, 0] - pose[j, 0], xy[:, 1] - pose[j, 1]
        d = np.sqrt(dx * dx + dy * dy)
        d[j] = np.inf
        order = [i for i in np.lexsort((np.arange(len(d)), d)) if d[i] <= s_r][:2]
        ids[j, :len(order)], dist[j, :len(order)] = order, d[order]
    return ids, dist


def test_sensing_is_exact_at_near_ties_and_the_sensing_radius():
    # points a few ulps apart around the second-nearest distance and at s_r, at every scale
    # from 1e-160 L to 1e150 L: skipping a square root must never change the pick
    eps = np.finfo(float).eps
    for r in (1e-160, 1e-20, 1.0, 3.7, 1e150):
        k = np.arange(6, -7, -1)              # each next point an ulp or two nearer
        a = np.linspace(0, 2 * np.pi, len(k), endpoint=False)
        rad = r * (1 + k * eps)
        ring = np.column_stack([rad * np.cos(a), rad * np.sin(a)])
        pts = np.vstack([ring, ring[::-1], [[r, 0.0], [0.0, -r]]])   # duplicates: id ties
        pose = np.array([[0.0, 0.0, 0.0], [100 * r, 0.0, 0.0]])
        for s_r in (r, r * (1 + eps), r * (1 - eps), float(np.hypot(*ring[9])), 10 * r):
            _grid_vs_brute(pose, pts, s_r)


@pytest.mark.parametrize("seed", range(6))
def test_grid_search_equals_brute_force_on_random_worlds(seed):
    rng = np.random.default_rng(seed)
    m = int(rng.integers(2, 400))
    pose = np.column_stack([rng.uniform(-30, 30, (m, 2)), rng.uniform(-3, 3, m)])
    pts = rng.uniform(-40, 40, (int(rng.integers(0, 300)), 2))
    _grid_vs_brute(pose, pts, s_r=float(rng.choice([2.0, 7.5, 50.0])))


def test_grid_search_equals_brute_force_with_ties_and_cell_borders():
    # integer lattice: many equal distances, and objects exactly on cell borders
    xs, ys = np.meshgrid(np.arange(-10, 11, 1.0), np.arange(-6, 7, 2.0))
    pose = np.column_stack([xs.ravel(), ys.ravel(), np.zeros(xs.size)])
    px = np.arange(-10, 11, 0.5)
    pts = np.column_stack([px, np.ones_like(px)])
    pose = np.vstack([pose, pose[:5]])            # coincident robots too
    for s_r in (0.5, 1.0, 2.0, 50.0):
        _grid_vs_brute(pose, pts, s_r)


def test_large_world_uses_the_grid_and_its_minimum_distance_is_exact():
    rng = np.random.default_rng(4)
    n = GRID_MIN_OBJECTS + 44
    r = 12 + 25 * np.sqrt(rng.uniform(0, 1, n))
    a = rng.uniform(-math.pi, math.pi, n)
    sc = load_scenario("paper-sim1").with_changes(
        name="big", robots=[dict(x=float(x), y=float(y)) for x, y in zip(r * np.cos(a), r * np.sin(a))],
        prey=dict(x=0.0, y=0.0))
    run = simulate(sc, periods=6, stop_on_capture=False)
    assert not np.isnan(run.robot_pose).any()
    for k in range(6):
        p, pl = run.robot_pose[k], run.plan[k]
        d0 = np.hypot(*(p[:, None, :2] - p[None, :, :2]).transpose(2, 0, 1))
        i, j = np.unravel_index(np.argmin(d0 + np.diag(np.full(n, np.inf))), d0.shape)
        brute = min(min_distance_in_period((*p[a], pl[a]), (*p[b], pl[b]), 0.45, 40.0)
                    for a in range(n) for b in range(a + 1, n) if d0[a, b] < d0[i, j] + 2.0)
        assert run.min_robot_distance[k] == brute


@pytest.mark.parametrize("seed", range(4))
def test_pair_search_equals_solving_every_pair(seed):
    # the engine's culled pair search (eq 12-16 minimum over the period, robot contacts)
    # against every pair solved without a cutoff, on crowded worlds with random plans
    from swarmhunt.engine.loop import _period_min_distance
    from swarmhunt.engine.run import make_world
    from swarmhunt.engine.state import (CLK_CONTACTS, C_OTHER, C_ROBOT, Limits, Scratch,
                                        WorldState)
    from swarmhunt.model.motion import plan_period
    from swarmhunt.model.params import (P_GAMMA, P_ROBOT_MAX_ACCEL, P_ROBOT_MAX_SPEED,
                                        P_ROBOT_MAX_TURN_ACCEL, P_ROBOT_MAX_TURN_RATE,
                                        P_ROBOT_RADIUS, P_ZERO_SPEED)
    rng = np.random.default_rng(seed)
    P = make_world(load_scenario("paper-sim1"), 0).config.P[0]
    g, a_m, w_m, w_am = P[P_GAMMA], P[P_ROBOT_MAX_ACCEL], P[P_ROBOT_MAX_TURN_RATE], \
        P[P_ROBOT_MAX_TURN_ACCEL]
    radius = P[P_ROBOT_RADIUS]
    for trial in range(25):
        m = int(rng.integers(2, 40))
        pose = np.column_stack([rng.normal(0, rng.choice([0.5, 2.0, 6.0]), (m, 2)),
                                rng.uniform(-np.pi, np.pi, m)])
        plan = np.zeros((m, 4))
        plan[:, 3] = g
        for j in range(m):
            plan[j, :3] = plan_period(pose[j, 2], rng.uniform(-np.pi, np.pi),
                                      rng.uniform(0, 1.5) * P[P_ROBOT_MAX_SPEED], g,
                                      (a_m, w_m, w_am), P[P_ROBOT_MAX_SPEED], P[P_ZERO_SPEED])
        nbr, nd = np.empty((m, 2), np.int64), np.empty((m, 2))
        for j in range(m):
            nearest_two(j, pose, np.empty((0, 2)), np.empty(0, np.int64), 50.0, nbr, nd)
        contacts, clock = np.zeros((4096, 6)), np.zeros(8, np.int64)
        s = WorldState(*[None] * len(WorldState._fields))._replace(
            pose=pose, status=np.zeros(m, np.int64), contacts=contacts, clock=clock)
        x = Scratch(*[None] * len(Scratch._fields))._replace(
            plan=plan, nbr=nbr, nbr_dist=nd, t_contact=np.full(m, -1.0), trav=np.empty(m),
            hcs=np.empty((m, 2)), gone=np.zeros(m, np.int64), cand=np.empty(0, np.int64),
            cell_start=np.empty(17, np.int64), items=np.empty(0, np.int64))
        lim = Limits(g, a_m, w_m, w_am, P[P_ROBOT_MAX_SPEED], P[P_ZERO_SPEED], radius, 0.0,
                     50.0)
        best = _period_min_distance(s, x, lim, 0, False, None, (0.0, 0.0, 1.0, 1, 1), False)
        want, touching = math.inf, set()
        for i in range(m):
            for j in range(i + 1, m):
                d0 = math.sqrt((pose[i, 0] - pose[j, 0]) ** 2 + (pose[i, 1] - pose[j, 1]) ** 2)
                d = min_distance_in_period((*pose[i], plan[i, :3]), (*pose[j], plan[j, :3]), g,
                                           a_m)
                want = min(want, d0, d)
                if d < 2 * radius:
                    touching.add((i, j))
        assert best == want
        got = {(int(c[C_ROBOT]), int(c[C_OTHER])) for c in contacts[:clock[CLK_CONTACTS]]}
        assert got == touching
