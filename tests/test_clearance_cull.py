"""Robot clearances to obstacles over a period (world/collisions.py, world/geometry.py).

- The bounding-circle cull of robot_obstacle_clearance (swept bounding circles, the nearest
  static obstacle first) changes nothing: same clearance and obstacle as with no culling, and
  the clearance agrees with dense sampling of the exact distance over the period.
- The bracketed search of a moving obstacle's minimum distance is within its stated tolerance
  of a dense-sampling reference, both ways, on many configurations near contact with the
  moving cross; its contact times agree with bisection on dense sampling.
- A moving polygon (the sampled fallback inside it) agrees with dense sampling too.
- The static path clearance and the prey's clearance, computed with less work, equal the plain
  minimum of their terms bit for bit.
"""

import math

import numpy as np
import pytest
from numba import njit

from swarmhunt.model.motion import pose_at
from swarmhunt.world.collisions import (
    N_SAMPLES,
    TOL_ABS,
    TOL_REL,
    _min_over_period,
    _robot_obs_dist,
    prey_obstacle_clearance,
    robot_obstacle_clearance,
)
from swarmhunt.world.geometry import (
    body_to_world,
    obstacle_distance,
    part_distance,
    path_obstacle_clearance_static,
    point_segment_distance,
    segment_segment_distance,
)
from swarmhunt.world.obstacles import build_obstacles
from swarmhunt.world.scenario import load_scenario, validate_scenario


def _world(sc=None, obs=None):
    sc = sc or load_scenario("paper-sim2")
    p = sc.model_params
    obs = obs or sc.obstacle_set()
    geo = (obs.verts, obs.part_start, obs.part_closed, obs.obs_part_start, obs.motion)
    kin = (p.robot_max_accel, p.robot_max_turn_rate, p.robot_max_turn_accel)
    return obs, geo, kin, sc.control_period, p.robot_radius


def _dense_min(x0, y0, th0, plan, o, t0, gamma, geo, kin, n):
    """Minimum over [0, Γ] of the exact distance to obstacle o: n + 1 instants, then 80
    golden-section steps around the best (the reference; far finer than the search)."""
    return _min_over_period((x0, y0, th0, plan), o, t0, gamma, geo, kin, n, 80)[0]


@njit(cache=True)
def _dense_first_below(x0, y0, th0, plan, o, t0, gamma, geo, kin, n, level):
    """First instant the distance to obstacle o is below ``level``: the first of n + 1
    instants below it, then 60 bisection steps (-1 if none is)."""
    if _robot_obs_dist((x0, y0, th0, plan), o, 0.0, t0, geo, kin) < level:
        return 0.0
    prev = 0.0
    for i in range(1, n + 1):
        t = gamma * i / n
        if _robot_obs_dist((x0, y0, th0, plan), o, t, t0, geo, kin) < level:
            lo, hi = prev, t
            for _ in range(60):
                mid = 0.5 * (lo + hi)
                if _robot_obs_dist((x0, y0, th0, plan), o, mid, t0, geo, kin) < level:
                    hi = mid
                else:
                    lo = mid
            return hi
        prev = t
    return -1.0


def _near(rng, obs, o, gamma, radius, t_max=300.0):
    """A robot start and plan that pass close to obstacle o some time in the period: a point
    of one of its parts at a random instant, the robot's centre a random offset from it (about
    the contact distance, or up to 3 L), backed off along its travel."""
    t0 = rng.uniform(0.0, t_max)
    q = rng.integers(obs.obs_part_start[o], obs.obs_part_start[o + 1])
    i0, i1 = obs.part_start[q], obs.part_start[q + 1] - 1
    u = rng.uniform()
    b = obs.verts[i0] * (1 - u) + obs.verts[i1] * u
    tm = rng.uniform(0.0, gamma)
    wx, wy = body_to_world(b[0], b[1], obs.motion, o, t0 + tm)
    ang = rng.uniform(-math.pi, math.pi)
    dist = radius + rng.normal(0.0, 0.3) if rng.uniform() < 0.6 else rng.uniform(0.0, 3.0)
    th0 = rng.uniform(-math.pi, math.pi)
    plan = np.array([rng.uniform(-1.0, 1.0), rng.uniform(0.0, 0.3 * gamma),
                     0.0 if rng.uniform() < 0.2 else rng.uniform(0.0, 0.9)])
    back = plan[2] * max(tm - plan[1], 0.0)
    x0 = wx + dist * math.cos(ang) - back * math.cos(th0 + plan[0])
    y0 = wy + dist * math.sin(ang) - back * math.sin(th0 + plan[0])
    return x0, y0, th0, plan, t0


def test_cull_is_exact_and_matches_dense_sampling():
    obs, geo, kin, gamma, radius = _world()
    bounds = obs.bounds()
    never = bounds.copy()
    never[:, 2] = 1e12                        # every lower bound negative: nothing culled
    moving = [o for o in range(obs.count) if np.any(obs.motion[o, 2:5] != 0.0)]
    assert moving, "paper-sim2 has a moving cross"
    rng = np.random.default_rng(5)
    checked = 0
    for _ in range(150):
        x0, y0 = rng.uniform(-18.0, 22.0, 2)
        th0 = rng.uniform(-math.pi, math.pi)
        plan = np.array([rng.uniform(-1.0, 1.0), rng.uniform(0.0, 0.3 * gamma),
                         rng.uniform(0.0, 1.5)])
        t0 = rng.uniform(0.0, 100.0)
        got = robot_obstacle_clearance((x0, y0, th0, plan), t0, gamma, radius, geo, bounds, kin)
        ref = robot_obstacle_clearance((x0, y0, th0, plan), t0, gamma, radius, geo, never, kin)
        assert got == ref
        if got[0] > 3.0:
            continue
        checked += 1
        x1, y1, _ = pose_at((x0, y0, th0), (plan[0], plan[1], plan[2]), kin, gamma)
        best = math.inf
        for o in range(obs.count):
            if o in moving:
                d = _dense_min(x0, y0, th0, plan, o, t0, gamma, geo, kin, 2000)
            else:
                d = path_obstacle_clearance_static(x0, y0, x1, y1, o, geo)
            best = min(best, d)
        want = best - radius
        # the search is never below the true minimum; above it by at most its tolerance
        assert got[0] >= want - 1e-12, (got[0], want)
        assert got[0] <= want + max(TOL_ABS, TOL_REL * want) + 1e-12, (got[0], want)
    assert checked >= 10


def test_moving_search_within_tolerance_near_contact():
    """1,500 configurations about the moving cross (most within ±0.3 L of contact): the
    clearance is within max(1e-9 L, 1e-6 · clearance) of dense sampling both ways, contacts
    are found exactly when dense sampling finds one, at the same instant to 1e-12 T."""
    obs, geo, kin, gamma, radius = _world()
    bounds = obs.bounds()
    o = next(o for o in range(obs.count) if np.any(obs.motion[o, 2:5] != 0.0))
    # the cross alone: every other obstacle removed, so its own minimum is what is returned
    motion = obs.motion.copy()
    only = np.zeros(obs.count, bool)
    only[o] = True
    far = bounds.copy()
    far[~only, :2] = 1e9
    geo1 = geo[:4] + (motion,)
    rng = np.random.default_rng(7)
    near, contacts, worst = 0, 0, 0.0
    for _ in range(1500):
        x0, y0, th0, plan, t0 = _near(rng, obs, o, gamma, radius)
        cl, o_min, tc, o_hit = robot_obstacle_clearance((x0, y0, th0, plan), t0, gamma, radius,
                                                        geo1, far, kin)
        # the static obstacles are far from the cross in paper-sim2: the result is the cross's
        want = _dense_min(x0, y0, th0, plan, o, t0, gamma, geo, kin, 20000) - radius
        if want > 3.0:
            continue
        assert o_min == o
        tol = max(TOL_ABS, TOL_REL * want)
        assert want - 1e-12 <= cl <= want + tol + 1e-12, (cl, want)
        worst = max(worst, (cl - want) / tol)
        near += abs(want) < 0.05
        t_ref = _dense_first_below(x0, y0, th0, plan, o, t0, gamma, geo, kin, 20000, radius)
        if abs(want) > TOL_ABS:
            assert (tc >= 0.0) == (want < 0.0) == (t_ref >= 0.0), (cl, want, tc, t_ref)
        if tc >= 0.0 and t_ref >= 0.0:
            contacts += 1
            assert o_hit == o
            assert abs(tc - t_ref) <= 1e-12, (tc, t_ref)
    assert near >= 50 and contacts >= 300
    assert worst > 0.01          # the search does stop early where it may (the test can see)


def _moving_polygon_world():
    sc = validate_scenario({
        "name": "g", "control_period": 0.6, "prey": {"x": 30, "y": 30},
        "robots": [{"x": -30, "y": -30}],
        "obstacles": [{"kind": "polygon",
                       "vertices": [[-2, -1], [2, -1], [2, 1], [0, 2.5], [-2, 1]],
                       "motion": {"velocity": [0.3, -0.2], "angular_velocity": 0.4}}]})
    return _world(sc, build_obstacles(sc.obstacles, 0.25))


def test_moving_polygon_inside_and_across_matches_dense_sampling():
    obs, geo, kin, gamma, radius = _moving_polygon_world()
    bounds = obs.bounds()
    rng = np.random.default_rng(9)
    inside = 0
    for _ in range(300):
        x0, y0, th0, plan, t0 = _near(rng, obs, 0, gamma, radius, t_max=20.0)
        if rng.uniform() < 0.3:          # start inside: the signed distance is negative
            x0, y0 = body_to_world(rng.uniform(-1.5, 1.5), rng.uniform(-0.8, 0.8), obs.motion,
                                   0, t0)
        cl, _, tc, _ = robot_obstacle_clearance((x0, y0, th0, plan), t0, gamma, radius, geo,
                                                bounds, kin)
        want = _dense_min(x0, y0, th0, plan, 0, t0, gamma, geo, kin, 20000) - radius
        inside += want < -radius
        # the sampled search (fallback inside a polygon) and the bracketed one: both exact
        # distances at the instants they pick, so never below the true minimum
        assert cl >= want - 1e-12
        assert cl <= want + 1e-6, (cl, want)
        t_ref = _dense_first_below(x0, y0, th0, plan, 0, t0, gamma, geo, kin, 20000, radius)
        if abs(want) > 1e-6:
            assert (tc >= 0.0) == (t_ref >= 0.0)
        if tc >= 0.0 and t_ref >= 0.0:
            assert abs(tc - t_ref) <= 1e-9, (tc, t_ref)
    assert inside >= 50


def test_very_fast_obstacle_falls_back_to_the_sampled_search():
    """A cross turning at 1e3 rad/T: the bound is too loose for the split budget, and the
    obstacle's result is the lower of the sampled search's and what the search found: an exact
    distance at an instant (never below the true minimum), never above the sampled search."""
    from swarmhunt.world.collisions import _min_over_period
    sc = validate_scenario({
        "name": "g", "control_period": 0.6, "prey": {"x": 30, "y": 30},
        "robots": [{"x": -30, "y": -30}],
        "obstacles": [{"kind": "cross", "center": [0, 0], "arm_length": 3.0,
                       "motion": {"velocity": [40.0, 0.0], "angular_velocity": 1e3}}]})
    obs, geo, kin, gamma, radius = _world(sc, build_obstacles(sc.obstacles, 0.25))
    bounds = obs.bounds()
    rng = np.random.default_rng(13)
    for _ in range(40):
        x0, y0, th0, plan, t0 = _near(rng, obs, 0, gamma, radius, t_max=5.0)
        cl = robot_obstacle_clearance((x0, y0, th0, plan), t0, gamma, radius, geo, bounds, kin)[0]
        sampled = _min_over_period((x0, y0, th0, plan), 0, t0, gamma, geo, kin)[0] - radius
        want = _dense_min(x0, y0, th0, plan, 0, t0, gamma, geo, kin, 200000) - radius
        assert want - 1e-9 <= cl <= sampled


def _static_reference(x0, y0, x1, y1, o, geo):
    """path_obstacle_clearance_static as the plain minimum of all its terms."""
    verts, part_start, part_closed, obs_part_start, motion = geo
    best = math.inf
    for q in range(obs_part_start[o], obs_part_start[o + 1]):
        start, stop = part_start[q], part_start[q + 1]
        closed = part_closed[q] != 0
        n = stop - start
        w = [body_to_world(verts[i, 0], verts[i, 1], motion, o, 0.0) for i in range(start, stop)]
        if n == 1:
            best = min(best, point_segment_distance(*w[0], x0, y0, x1, y1)[0])
            continue
        last = n if closed and n >= 3 else n - 1
        for i in range(last):
            best = min(best, segment_segment_distance(x0, y0, x1, y1, *w[i], *w[(i + 1) % n]))
        if closed:
            for px, py in ((x0, y0), (x1, y1)):
                best = min(best, part_distance(px, py, verts, (start, stop, closed), motion, o,
                                               0.0)[0])
    return best


def test_static_path_clearance_equals_plain_minimum_bitwise():
    obs, geo, _, _, _ = _world()
    rng = np.random.default_rng(3)
    static = [o for o in range(obs.count) if not np.any(obs.motion[o, 2:5] != 0.0)]
    inside = 0
    for k in range(3000):
        o = static[k % len(static)]
        c = obs.bounds()[o]
        x0, y0 = c[:2] + obs.motion[o, :2] + rng.uniform(-1.3, 1.3, 2) * (c[2] + 0.5)
        step = rng.uniform(0.0, 0.6) if k % 3 else rng.uniform(0.0, 8.0)
        a = rng.uniform(-math.pi, math.pi)
        x1, y1 = x0 + step * math.cos(a), y0 + step * math.sin(a)
        got = path_obstacle_clearance_static(x0, y0, x1, y1, o, geo)
        assert got == _static_reference(x0, y0, x1, y1, o, geo), (o, x0, y0, x1, y1)
        inside += got < 0.0
    assert inside >= 100


def test_prey_clearance_equals_plain_minimum_over_samples_bitwise():
    obs, geo, _, gamma, _ = _world()
    rng = np.random.default_rng(4)
    o_cross = next(o for o in range(obs.count) if np.any(obs.motion[o, 2:5] != 0.0))
    for k in range(1000):
        t0 = rng.uniform(0.0, 300.0)
        if k % 2:                                    # beside the cross
            cx, cy = body_to_world(0.0, 0.0, obs.motion, o_cross, t0)
            x0, y0 = cx + rng.uniform(-8, 8), cy + rng.uniform(-8, 8)
        else:
            x0, y0 = rng.uniform(-18.0, 22.0, 2)
        heading = rng.uniform(-math.pi, math.pi)
        dist_at = np.cumsum(np.r_[0.0, rng.uniform(0.0, 0.05, N_SAMPLES)])
        got = prey_obstacle_clearance(x0, y0, heading, dist_at, t0, gamma, 0.3, geo)
        c, s = math.cos(heading), math.sin(heading)
        x1, y1 = x0 + dist_at[N_SAMPLES] * c, y0 + dist_at[N_SAMPLES] * s
        best = math.inf
        for o in range(obs.count):
            if o == o_cross:
                for i in range(N_SAMPLES + 1):
                    best = min(best, obstacle_distance(
                        x0 + dist_at[i] * c, y0 + dist_at[i] * s, o, geo,
                        t0 + gamma * i / N_SAMPLES)[0])
            else:
                best = min(best, path_obstacle_clearance_static(x0, y0, x1, y1, o, geo))
        assert got == best - 0.3


@pytest.mark.parametrize("seed", [0, 3])
def test_sim2_clearances_within_tolerance_of_the_sampled_search(seed):
    """paper-sim2's recorded obstacle clearances (400 periods) against those of the former
    sampled search (17 instants + 40 golden-section steps; tests/data), stored when this
    search replaced it: every other recorded array was bit-identical then."""
    from pathlib import Path

    import swarmhunt
    old = np.load(Path(__file__).parent / "data" / "sim2_sampled_clearance.npz")[f"seed{seed}"]
    run = swarmhunt.simulate("paper-sim2", seed=seed, periods=400, stop_on_capture=False)
    new = run.arrays["obstacle_clearance"]
    tol = np.maximum(TOL_ABS, TOL_REL * np.maximum(old, 0.0))
    assert np.all(np.abs(new - old) <= tol + 1e-12)
    assert np.all(new[old < 0.5] == old[old < 0.5])
