"""Obstacles: geometry against shapely, following barriers among walls and cups, the prey
among obstacles, contacts and disabling, Simulation 2 over 8 seeds (issue 3)."""

import math

import numpy as np
import pytest

shapely = pytest.importorskip("shapely")
from shapely.geometry import LineString, Point, Polygon  # noqa: E402

from swarmhunt import load_scenario, simulate  # noqa: E402
from swarmhunt.model.barriers import (  # noqa: E402
    BARRIER_NONE, BARRIER_ROBOT, EXIT_CLEAR, EXIT_COUNTER, EXIT_INSIDE, FB_BARRIER, FB_COUNT,
    FB_DIR, FB_LATCH,
    FB_MODE, MODE_FOLLOW, MODE_SVF, N_FB, STAY, following_step,
)
from swarmhunt.world.geometry import obstacle_distance, segment_segment_distance  # noqa: E402
from swarmhunt.world.obstacles import build_obstacles, sample_chain  # noqa: E402
from swarmhunt.model.params import P_FOLLOWING_SIDE_MEMORY, Params  # noqa: E402
from swarmhunt.model.prey import ESCAPE, N_PREY, PREY_HEADING, PREY_SPEED, prey_decide  # noqa: E402
from swarmhunt.world.scenario import validate_scenario  # noqa: E402
from swarmhunt.model.sensing import KIND_STATIC  # noqa: E402
from swarmhunt.model.svf import robot_decide, svf_terms  # noqa: E402


def _random_polygon(rng, convex):
    """A random simple polygon: star-shaped about its centre (convex: the hull of points)."""
    n = rng.integers(3, 12)
    ang = np.sort(rng.uniform(0, 2 * np.pi, n))
    r = np.full(n, 3.0) if convex else rng.uniform(1.0, 4.0, n)
    pts = np.column_stack([r * np.cos(ang), r * np.sin(ang)]) + rng.uniform(-5, 5, 2)
    if rng.uniform() < 0.5:
        pts = pts[::-1]  # either winding
    return pts


def _specs(*obstacles):
    sc = validate_scenario(dict(name="g", control_period=0.5, prey=dict(x=0, y=0),
                                robots=[dict(x=30, y=30)], obstacles=list(obstacles)))
    return sc.obstacles


@pytest.mark.parametrize("convex", [True, False])
def test_polygon_distance_inside_and_samples_agree_with_shapely(convex):
    rng = np.random.default_rng(11 if convex else 12)
    for _ in range(25):
        v = _random_polygon(rng, convex)
        poly = Polygon(v)
        if not poly.is_valid:
            continue
        obs = build_obstacles(_specs(dict(kind="polygon", vertices=v.tolist())), 0.25)
        geo = (obs.verts, obs.part_start, obs.part_closed, obs.obs_part_start, obs.motion)
        for p in rng.uniform(-10, 10, (40, 2)):
            d, qx, qy = obstacle_distance(p[0], p[1], 0, geo, 0.0)
            want = poly.exterior.distance(Point(p))
            assert abs(d) == pytest.approx(want, abs=1e-9)
            assert (d < 0) == poly.contains(Point(p))
            assert poly.exterior.distance(Point(qx, qy)) < 1e-9    # nearest point on boundary
        s = obs.pts_body
        assert np.max([poly.exterior.distance(Point(q)) for q in s]) < 1e-9
        gaps = np.hypot(*np.diff(np.vstack([s, s[:1]]), axis=0).T)
        assert gaps.max() <= 0.25 + 1e-9
        assert len(s) >= poly.exterior.length / 0.25 - 1e-9


def test_segment_distance_agrees_with_shapely():
    rng = np.random.default_rng(3)
    for _ in range(300):
        a, b, c, d = rng.uniform(-3, 3, (4, 2))
        want = LineString([a, b]).distance(LineString([c, d]))
        assert segment_segment_distance(*a, *b, *c, *d) == pytest.approx(want, abs=1e-12)


def test_polyline_samples_keep_both_ends():
    s = sample_chain(np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 0.6]]), False, 0.25)
    assert np.allclose(s[0], [0, 0]) and np.allclose(s[-1], [1.0, 0.6])
    assert len(s) == 4 + 3 + 1


def test_cross_boundary_speed_is_omega_r_plus_v():
    sc = load_scenario("paper-sim2")
    obs = sc.obstacle_set()
    i = [o.kind for o in sc.obstacles].index("cross")
    assert obs.max_boundary_speed()[i] == pytest.approx(0.0462 * 6 + 0.05, abs=1e-6)
    assert obs.max_boundary_speed()[i] == pytest.approx(0.3272, abs=1e-4)
    assert obs.kind[i] == 3                                   # moving, so dynamic
    # the tip's position follows the exact motion: after t it turned by ω t about the pivot
    t = 37.0
    (_, a0, _), = [p for p in obs.polylines_at(0.0) if p[0] == i][:1]
    (_, a1, _), = [p for p in obs.polylines_at(t) if p[0] == i][:1]
    piv0 = np.asarray(sc.obstacles[i].center)
    piv1 = piv0 + t * np.array([-0.0353553, -0.0353553])
    ang0 = math.atan2(*(a0[1] - piv0)[::-1])
    ang1 = math.atan2(*(a1[1] - piv1)[::-1])
    assert math.remainder(ang1 - ang0 - 0.0462 * t, 2 * math.pi) == pytest.approx(0, abs=1e-9)


def _hunt(robots, obstacles, periods=600, prey=(0.0, 0.0)):
    sim = load_scenario("paper-sim2")     # Γ = 0.6, the paper's obstacle simulation
    sc = sim.with_changes(name="obst", robots=[dict(x=x, y=y) for x, y in robots],
                          prey=dict(x=prey[0], y=prey[1], heading=0.0), obstacles=obstacles,
                          max_periods=periods,
                          params=dict(prey_walk_speed=0.0, wander_turn_probability=0.0))
    return simulate(sc, stop_on_capture=False)


def test_robot_goes_round_a_wall_to_the_circle():
    wall = dict(kind="polyline", vertices=[[-6.0, -12.0], [6.0, -12.0]])
    run = _hunt([(0.0, -22.0)], [wall])
    m = run.metrics
    assert m["obstacle_collisions"] == 0 and m["min_obstacle_clearance"] > 0
    assert m["radius_error_max"] < 0.05
    assert m["following_barriers_entries"] >= 1
    x_when_passing = run.robot_pose[np.argmax(run.robot_pose[:, 0, 1] > -12.0), 0, 0]
    assert abs(x_when_passing) > 6.0                # it went round an end, not through


def test_robot_gets_out_of_a_cup_opening_toward_it():
    cup = dict(kind="polygon", vertices=[[-4, -14], [-3.4, -14], [-3.4, -10.6], [3.4, -10.6],
                                         [3.4, -14], [4, -14], [4, -10], [-4, -10]])
    run = _hunt([(0.0, -18.0)], [cup], periods=900)
    m = run.metrics
    assert m["obstacle_collisions"] == 0 and m["min_obstacle_clearance"] > 0
    assert m["radius_error_max"] < 0.05


def test_robot_goes_through_a_corridor_entered_from_the_side():
    # a wall at y = -12 with a corridor 5.5 L wide (just over 2 f_dis) running down to y = -20;
    # the robot starts below and to the side of the corridor's mouth
    corridor = [dict(kind="polyline", vertices=[[-16.0, -12.0], [-2.75, -12.0], [-2.75, -20.0]]),
                dict(kind="polyline", vertices=[[16.0, -12.0], [2.75, -12.0], [2.75, -20.0]])]
    run = _hunt([(6.0, -24.0)], corridor, periods=900)
    m = run.metrics
    assert m["obstacle_collisions"] == 0 and m["min_obstacle_clearance"] > 0
    assert m["radius_error_max"] < 0.05
    assert m["following_barriers_entries"] >= 1
    x_when_passing = run.robot_pose[np.argmax(run.robot_pose[:, 0, 1] > -12.0), 0, 0]
    assert abs(x_when_passing) < 2.75               # through the corridor, not round an end
    assert m["captured"] and m["capture_period"] <= 150, m["capture_period"]


def _fb_case(robot, others, pts=None, target=(0.0, 10.0)):
    """Robot 0 at ``robot`` with robots ``others`` and static boundary points ``pts``."""
    pose = np.array([[*robot, 0.0]] + [[*o, 0.0] for o in others])
    pts = np.zeros((0, 2)) if pts is None else np.asarray(pts, float)
    kinds = np.full(len(pts), KIND_STATIC, np.int64)
    P = Params().to_array(0.6)
    from swarmhunt.model.sensing import nearest_two

    m = len(pose)
    nbr = np.empty((m, 2), np.int64)
    nd = np.empty((m, 2))
    for j in range(m):
        nearest_two(j, pose, pts, kinds, 50.0, nbr, nd)
    terms = np.array(svf_terms(0, pose, (nbr, nd), (pts, kinds), tuple(target), 20, P))
    return P, nbr, nd, terms, np.zeros(len(pts), np.int64)


def test_following_entry_and_side_toward_the_target():
    # a wall of points 1.5 below... to the right of the robot, target straight up
    pts = [[1.5, y] for y in np.arange(-3, 3.01, 0.25)]
    P, nbr, nd, terms, pobs = _fb_case((0.0, 0.0), [], pts, target=(0.0, 20.0))
    fb = np.zeros((1, N_FB), np.int64)
    fb[0, FB_BARRIER] = BARRIER_NONE
    vx, vy, entered = robot_decide(0, fb, terms, (nbr, nd), pobs, (0.0, 0.0), P)
    assert entered == 1 and fb[0, FB_MODE] == MODE_FOLLOW and fb[0, FB_COUNT] == 0
    # tangent to the wall, on the side facing the target (up), tilted away (closer than f_dis)
    assert vy > 0 and vx < 0
    assert math.hypot(vx, vy) == pytest.approx(0.9)
    assert math.degrees(math.atan2(-vx, vy)) == pytest.approx(45.0)   # tilt clipped at 45°


@pytest.mark.parametrize("memory, before, want", [
    (0, BARRIER_ROBOT, +1),   # per episode: the side chosen at the first entry stays
    (1, BARRIER_ROBOT, -1),   # per barrier: a different barrier, chosen anew
    (1, 0, +1),               # per barrier: the same obstacle, kept
    (2, 0, -1),               # per entry: always chosen anew
])
def test_side_memory(memory, before, want):
    # the wall of the test above (obstacle 0): going up toward the target is side -1
    # (t̂ = n̂ = (-1, 0) rotated by -90°); the robot went round something earlier on side +1
    pts = [[1.5, y] for y in np.arange(-3, 3.01, 0.25)]
    P, nbr, nd, terms, pobs = _fb_case((0.0, 0.0), [], pts, target=(0.0, 20.0))
    P[P_FOLLOWING_SIDE_MEMORY] = memory
    fb = np.zeros((1, N_FB), np.int64)
    fb[0, FB_DIR], fb[0, FB_BARRIER] = 1, before
    robot_decide(0, fb, terms, (nbr, nd), pobs, (0.0, 0.0), P)
    assert fb[0, FB_MODE] == MODE_FOLLOW and fb[0, FB_DIR] == want
    assert fb[0, FB_BARRIER] == (before if memory == 0 else 0)


def test_no_entry_when_far_or_inside_the_circle():
    pts = [[1.5, y] for y in np.arange(-3, 3.01, 0.25)]
    fb = np.zeros((1, N_FB), np.int64)
    P, nbr, nd, terms, pobs = _fb_case((0.0, 0.0), [], pts, target=(0.0, 5.0))  # radial -4
    robot_decide(0, fb, terms, (nbr, nd), pobs, (0.0, 0.0), P)
    assert fb[0, FB_MODE] == MODE_SVF
    far = [[4.0, y] for y in np.arange(-3, 3.01, 0.25)]                         # > f_dis
    P, nbr, nd, terms, pobs = _fb_case((0.0, 0.0), [], far, target=(0.0, 20.0))
    robot_decide(0, fb, terms, (nbr, nd), pobs, (0.0, 0.0), P)
    assert fb[0, FB_MODE] == MODE_SVF


def test_each_exit_condition_and_the_latch():
    f_dis = 2.5
    fb = np.zeros((1, N_FB), np.int64)
    fb[0, FB_MODE] = MODE_FOLLOW
    # counter: grows each period the barrier is behind; exit when > 2, then latched
    assert following_step(fb, 0, True, 1.0, 0.25, 5.0, f_dis, 1.0) == STAY
    assert following_step(fb, 0, False, 1.0, 0.25, 5.0, f_dis, 1.0) == STAY
    assert following_step(fb, 0, True, 1.0, 0.25, 5.0, f_dis, 1.0) == STAY
    assert fb[0, FB_COUNT] == 2
    assert following_step(fb, 0, True, 1.0, 0.25, 5.0, f_dis, 1.0) == EXIT_COUNTER
    assert fb[0, FB_LATCH] == 1
    fb[:] = 0
    assert following_step(fb, 0, False, 1.0, 0.25, -1.5, f_dis, 1.0) == EXIT_INSIDE
    assert following_step(fb, 0, False, 2.6, 5.1, 5.0, f_dis, 1.0) == EXIT_CLEAR
    assert following_step(fb, 0, False, 2.6, 4.9, 5.0, f_dis, 1.0) == STAY   # p_ab still short
    # the latch blocks re-entry while the barrier is still behind and the geometry holds ...
    pts = [[y, -1.5] for y in np.arange(-3, 3.01, 0.25)]     # wall below, target above
    P, nbr, nd, terms, pobs = _fb_case((0.0, 0.0), [], pts, target=(0.0, 20.0))
    fb = np.zeros((1, N_FB), np.int64)
    fb[0, FB_LATCH] = 1
    robot_decide(0, fb, terms, (nbr, nd), pobs, (0.0, 0.0), P)
    assert fb[0, FB_MODE] == MODE_SVF and fb[0, FB_LATCH] == 1
    # ... and is released once the barrier is in front again
    P, nbr, nd, terms, pobs = _fb_case((0.0, 0.0), [], [[x, 1.5] for x, _ in pts],
                                       target=(0.0, 20.0))
    robot_decide(0, fb, terms, (nbr, nd), pobs, (0.0, 0.0), P)
    assert fb[0, FB_LATCH] == 0 and fb[0, FB_MODE] == MODE_FOLLOW


def test_prey_escapes_away_from_a_near_static_obstacle():
    prey = np.zeros(N_PREY)
    prey[PREY_SPEED] = 0.25
    P = Params(wander_turn_probability=0.0).to_array(0.6)
    near = np.array([[1.0, 0.0]])                      # 1.0 < a_t^s = 1.8, to the east
    mode = prey_decide(prey, np.zeros((0, 3)), near, np.array([KIND_STATIC]), P,
                       np.array([1], np.uint64))
    assert mode == ESCAPE                              # ρ_s = 8.5 > ρ_t = 8
    assert abs(math.remainder(prey[PREY_HEADING] - math.pi, 2 * math.pi)) < 1e-12  # west
    far = np.array([[2.0, 0.0]])
    assert prey_decide(prey, np.zeros((0, 3)), far, np.array([KIND_STATIC]), P,
                       np.array([1], np.uint64)) == 0


def _sweeper(on_collision):
    """A bar sweeping fast (2 L/T) across two robots parked far from the prey."""
    sim = load_scenario("paper-sim1")
    bar = dict(kind="polyline", vertices=[[-30.0, 2.0], [-30.0, -8.0]],
               motion=dict(velocity=[2.0, 0.0]))
    return simulate(sim.with_changes(
        name="sweep", robots=[dict(x=-20.0, y=-3.0), dict(x=20.0, y=-3.0)],
        prey=dict(x=0.0, y=25.0, heading=0.0), obstacles=[bar], on_collision=on_collision,
        max_periods=60, params=dict(prey_walk_speed=0.0)), stop_on_capture=False)


def test_fast_obstacle_is_a_recorded_collision():
    run = _sweeper("record")
    m = run.metrics
    assert m["obstacle_collisions"] >= 1 and m["min_obstacle_clearance"] < 0
    assert m["disabled_robots"] == 0
    first = run.contacts[0]
    assert first[2] == 0 and first[3] == 2 and first[4] == 0   # robot h1 hit obstacle 0


def test_disable_stops_the_robot_and_the_swarm_goes_on():
    run = _sweeper("disable")
    m = run.metrics
    assert m["disabled_robots"] >= 1 and m["obstacle_collisions"] >= 1
    k = int(run.contacts[0, 0])
    hit = int(run.contacts[0, 2])
    assert np.all(run.control_mode[k:, hit] == 2)
    assert np.allclose(run.robot_pose[k + 1:, hit], run.robot_pose[k + 1, hit])   # stays put
    other = 1 - hit
    assert np.hypot(*(run.robot_pose[-1, other, :2] - run.robot_pose[k + 1, other, :2])) > 1.0


@pytest.fixture(scope="module")
def sim2_runs():
    # a limit past the scenario's 1,500 periods, so that the bound below can fail
    return [simulate("paper-sim2", seed=s, periods=2000) for s in range(8)]


def test_simulation_2_over_8_seeds(sim2_runs):
    captured = [r for r in sim2_runs if r.metrics["captured"]]
    periods = [r.metrics["capture_period"] for r in captured]
    assert len(captured) == 8, periods                         # all within 2,000 periods
    assert sum(p <= 1500 for p in periods) >= 7, periods       # 7 of 8 within 1,500
    for r in sim2_runs:
        assert r.metrics["obstacle_collisions"] == 0, r.metrics
        assert r.metrics["min_obstacle_clearance"] > 0, r.metrics
    for r in captured:          # capture ring uniformity: ideal 45° for 8 robots
        assert 38.0 <= r.metrics["ring_gap_deg_min"] and r.metrics["ring_gap_deg_max"] <= 52.0
        assert r.metrics["radius_error_max"] < 0.02


def test_simulation_2_obstacles_are_sensed(sim2_runs):
    r = sim2_runs[0]
    kinds = r.neighbour_kind
    assert (kinds == 2).any() and (kinds == 3).any()          # static and the moving cross
    assert r.metrics["following_barriers_entries"] > 0
