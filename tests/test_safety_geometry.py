"""The safety stage's geometry (issue 21, model/safety.py) against shapely and the exact
in-period distance: buffered Voronoi cells, the ray's admissible length, the speed cap, the
sampling bound, and the two guarantees (robots stay apart, robots keep off obstacle points)."""

import math
from decimal import Decimal, getcontext

import numpy as np
import pytest
import shapely
from shapely.geometry import LineString, Point, Polygon

from swarmhunt.model.motion import min_distance_cs, plan_period, travel
from swarmhunt.model.safety import (
    COINCIDENT, cap_cruise_speed, cell_polygon, noise_margin, sampling_pad, segment_limit,
)
from swarmhunt.world.obstacles import sample_chain

W_M, W_AM, V_M, A_M = 8.0, 180.0, 0.9, 40.0  # Table 1
NO_PTS, NO_PAD = np.zeros((0, 2)), np.zeros(0)
NO_POINTS = (NO_PTS, NO_PAD)                  # segment_limit's points: none
BIG = 1e4      # half-planes as squares this big (L)
RAY = 1e3      # rays this long stand for "unbounded"


def _halfplane(c, n):
    """The square of side 2·BIG on the side x·n ≤ c (shapely)."""
    n = np.asarray(n, float)
    t = np.array([-n[1], n[0]])
    o = c * n
    return Polygon([o + BIG * t, o - BIG * t, o - BIG * t - 2 * BIG * n, o + BIG * t - 2 * BIG * n])


def _shapely_cell(j, pose, present, s_r, beta):
    """Robot j's buffered cell built in shapely straight from the definition (offset β)."""
    cell = shapely.box(-BIG / 2, -BIG / 2, BIG / 2, BIG / 2)
    for i in range(len(pose)):
        if i == j or not present[i]:
            continue
        delta = pose[i, :2] - pose[j, :2]
        d = math.hypot(*delta)
        if d > s_r:
            continue
        n = delta / d
        mid = 0.5 * (pose[i, :2] + pose[j, :2])
        cell = cell.intersection(_halfplane(float(mid @ n) - beta, n))
    return cell


def _ray_length_inside(cell, p, u):
    """Length of the part of the ray p + s u (s ∈ [0, RAY]) inside convex ``cell``."""
    seg = cell.intersection(LineString([p, p + RAY * u]))
    return 0.0 if seg.is_empty else seg.length


def _random_world(rng, m):
    pose = np.column_stack([rng.uniform(-5, 5, (m, 2)), rng.uniform(-math.pi, math.pi, m)])
    present = (rng.random(m) < 0.8).astype(np.int64)
    present[0] = 1
    return pose, present, rng.uniform(2.0, 15.0), rng.uniform(0.05, 0.5), rng.uniform(0, 0.3)


def _outside_buffers(pose, present, s_r, beta):
    d = np.hypot(*(pose[1:, :2] - pose[0, :2]).T)
    return not np.any((present[1:] != 0) & (d <= s_r) & (d < 2 * beta + 1e-6))


def test_segment_limit_is_the_rays_part_inside_the_shapely_cell():
    rng = np.random.default_rng(21)
    n_finite = n_inf = 0
    for _ in range(300):
        pose, present, s_r, r, margin = _random_world(rng, int(rng.integers(2, 9)))
        beta = r + margin / 2
        if not _outside_buffers(pose, present, s_r, beta):
            continue
        a = rng.uniform(-math.pi, math.pi)
        u = np.array([math.cos(a), math.sin(a)])
        D = segment_limit(0, (pose, present), (u[0], u[1]), NO_POINTS, (s_r, r, margin))
        cell = _shapely_cell(0, pose, present, s_r, beta)
        length = _ray_length_inside(cell, pose[0, :2], u)
        if math.isinf(D):
            n_inf += 1
            assert length == pytest.approx(RAY, rel=1e-12)
            continue
        n_finite += 1
        assert D == pytest.approx(length, rel=1e-9, abs=1e-12)
        end = pose[0, :2] + D * u
        seg = LineString([pose[0, :2], end])
        assert cell.buffer(1e-9).covers(seg)                     # the shortened segment is in
        assert cell.exterior.distance(Point(end)) < 1e-9         # and ends on the cell's edge
    assert n_finite > 100 and n_inf > 10                         # both kinds were exercised


def test_cell_polygon_is_the_shapely_cell():
    rng = np.random.default_rng(7)
    box = (-20.0, -20.0, 20.0, 20.0)
    checked = 0
    for _ in range(200):
        pose, present, s_r, r, margin = _random_world(rng, int(rng.integers(1, 9)))
        if not _outside_buffers(pose, present, s_r, r + margin / 2):
            continue
        mine = Polygon(cell_polygon(0, pose, present, s_r, r, margin, box))
        ref = _shapely_cell(0, pose, present, s_r, r + margin / 2).intersection(shapely.box(*box))
        assert mine.is_valid and mine.exterior.is_ccw
        assert mine.symmetric_difference(ref).area < 1e-9 * max(ref.area, 1.0)
        assert mine.covers(Point(pose[0, :2]))
        checked += 1
    assert checked > 100


def _disc_entry_decimal(p, u, q, big_r):
    """First s ≥ 0 where p + s u enters the disc |x - q| < big_r, in 40-digit decimals
    (None: never; the start is outside the disc)."""
    getcontext().prec = 40
    wx, wy = Decimal(p[0]) - Decimal(q[0]), Decimal(p[1]) - Decimal(q[1])
    ux, uy = Decimal(u[0]), Decimal(u[1])
    b = ux * wx + uy * wy
    c = wx * wx + wy * wy - Decimal(big_r) ** 2
    disc = b * b - c
    if b >= 0 or disc < 0:
        return None
    return -b - disc.sqrt()


def test_segment_limit_stops_at_the_first_buffered_disc():
    rng = np.random.default_rng(5)
    finite = 0
    for _ in range(300):
        n = int(rng.integers(1, 30))
        pts = rng.uniform(-6, 6, (n, 2))
        pad = rng.uniform(0, 0.3, n)
        p = rng.uniform(-2, 2, 2)
        pose = np.array([[p[0], p[1], 0.0]])
        s_r, r, margin = rng.uniform(2, 10), rng.uniform(0.05, 0.5), rng.uniform(0, 0.3)
        big_r = r + margin + pad
        dist = np.hypot(*(pts - p).T)
        sensed = dist <= s_r
        if np.any(sensed & (dist <= big_r)):
            continue                                             # starts inside: see below
        a = rng.uniform(-math.pi, math.pi)
        u = np.array([math.cos(a), math.sin(a)])
        D = segment_limit(0, (pose, np.ones(1, np.int64)), (u[0], u[1]), (pts, pad),
                          (s_r, r, margin))
        entries = [_disc_entry_decimal(p, u, pts[k], big_r[k]) for k in np.flatnonzero(sensed)]
        entries = [e for e in entries if e is not None]
        if not entries:
            assert math.isinf(D)
            continue
        finite += 1
        assert D == pytest.approx(float(min(entries)), rel=1e-9, abs=1e-12)
        seg = LineString([p, p + D * u])                         # shapely: exact distances
        for k in np.flatnonzero(sensed):
            assert seg.distance(Point(pts[k])) >= big_r[k] * (1 - 1e-9)
    assert finite > 100


def test_reach_skips_only_what_cannot_bind_within_it():
    """With ``reach`` the limit is the same bit for bit when below reach, and ≥ reach
    otherwise; so the capped speed is the same whether the plan's travel is passed or not."""
    rng = np.random.default_rng(17)
    below = 0
    for _ in range(2000):
        pose, present, s_r, r, margin = _random_world(rng, int(rng.integers(1, 9)))
        pose[:, :2] *= rng.uniform(0.05, 1.0)                    # crowded too: inside buffers
        n = int(rng.integers(0, 40))
        pts = rng.uniform(-5, 5, (n, 2))
        pad = rng.uniform(0, 0.3, n)
        a = rng.uniform(-math.pi, math.pi)
        hx, hy = math.cos(a), math.sin(a)
        full = segment_limit(0, (pose, present), (hx, hy), (pts, pad), (s_r, r, margin))
        v_f, tau = rng.uniform(0, V_M), rng.uniform(0, 1.0)
        reach = travel(tau, v_f, A_M)
        cut = segment_limit(0, (pose, present), (hx, hy), (pts, pad), (s_r, r, margin), reach)
        if full < reach:
            below += 1
            assert cut == full
        else:
            assert cut >= reach
        assert cap_cruise_speed(v_f, tau, A_M, cut) == cap_cruise_speed(v_f, tau, A_M, full)
    assert below > 300


def test_degenerate_cells():
    one = np.ones(4, np.int64)
    r, margin, s_r = 0.25, 0.1, 10.0
    beta = r + margin / 2
    # coincident robots: no direction separates them, the robot stops whatever its heading
    pose = np.array([[1.0, 1.0, 0.0], [1.0, 1.0, 2.0]])
    for a in (0.0, 1.0, math.pi):
        assert segment_limit(0, (pose, one), (math.cos(a), math.sin(a)), NO_POINTS,
                             (s_r, r, margin)) == 0.0
    assert cell_polygon(0, pose, one, s_r, r, margin, (-5, -5, 5, 5)).tolist() == [[1.0, 1.0]]
    pose[1, 0] += 0.5 * COINCIDENT
    assert segment_limit(0, (pose, one), (1.0, 0.0), NO_POINTS, (s_r, r, margin)) == 0.0
    # collinear robots: the cell is a strip between the nearest ones on either side
    pose = np.array([[0.0, 0.0, 0.0], [2.0, 0.0, 0.0], [4.0, 0.0, 0.0], [-3.0, 0.0, 0.0]])
    lim = lambda hx, hy: segment_limit(0, (pose, one), (hx, hy), NO_POINTS, (s_r, r, margin))
    assert lim(1.0, 0.0) == pytest.approx(1.0 - beta)
    assert lim(-1.0, 0.0) == pytest.approx(1.5 - beta)
    assert math.isinf(lim(0.0, 1.0)) and math.isinf(lim(0.0, -1.0))
    c = math.sqrt(0.5)
    assert lim(c, c) == pytest.approx((1.0 - beta) / c)
    strip = Polygon(cell_polygon(0, pose, one, s_r, r, margin, (-5, -5, 5, 5)))
    assert strip.symmetric_difference(shapely.box(-1.5 + beta, -5, 1 - beta, 5)).area < 1e-12
    # one robot, and robots that are not sensed (too far, or vanished): nothing constrains
    assert math.isinf(segment_limit(0, (pose[:1], one), (1.0, 0.0), NO_POINTS,
                                    (s_r, r, margin)))
    assert cell_polygon(0, pose[:1], one, s_r, r, margin, (-5, -5, 5, 5)).tolist() == \
        [[-5, -5], [5, -5], [5, 5], [-5, 5]]
    assert math.isinf(segment_limit(0, (pose, one), (1.0, 0.0), NO_POINTS, (1.99, r, margin)))
    gone = np.array([1, 0, 0, 1])
    assert math.isinf(segment_limit(0, (pose, gone), (1.0, 0.0), NO_POINTS, (s_r, r, margin)))
    assert segment_limit(0, (pose, gone), (-1.0, 0.0), NO_POINTS,
                         (s_r, r, margin)) == pytest.approx(1.5 - beta)
    # exactly at the sensing range counts as sensed (as sensing.nearest_two)
    assert segment_limit(0, (pose, one), (1.0, 0.0), NO_POINTS,
                         (2.0, r, margin)) == pytest.approx(1.0 - beta)


def test_a_robot_inside_a_buffer_may_only_move_out_of_it():
    r, margin, s_r = 0.25, 0.1, 10.0
    one = np.ones(2, np.int64)
    pose = np.array([[0.0, 0.0, 0.0], [0.4, 0.0, 0.0]])        # 0.4 < 2β = 0.6
    lim = lambda hx, hy, pts=NO_PTS, pad=NO_PAD: segment_limit(0, (pose, one), (hx, hy),
                                                               (pts, pad), (s_r, r, margin))
    assert lim(1.0, 0.0) == 0.0                                  # deeper: stop
    assert lim(math.cos(1.5), math.sin(1.5)) == 0.0              # a little deeper: stop
    assert math.isinf(lim(0.0, 1.0))                            # along the plane
    assert math.isinf(lim(-1.0, 0.0))                           # away
    assert cell_polygon(0, pose, one, s_r, r, margin, (-5, -5, 5, 5))[:, 0].max() == 0.0
    # a disc about an obstacle point the robot is already inside
    pts, pad = np.array([[0.0, -0.3]]), np.array([0.05])        # 0.3 < 0.25 + 0.1 + 0.05
    far = np.array([[0.0, 0.0, 0.0], [9.0, 9.0, 0.0]])
    lim2 = lambda hx, hy: segment_limit(0, (far, one), (hx, hy), (pts, pad), (s_r, r, margin))
    assert lim2(0.0, -1.0) == 0.0                                # toward the point
    assert lim2(1.0, -1e-9) == 0.0                               # a hair toward it
    assert math.isinf(lim2(1.0, 0.0))                            # tangent: not deeper
    assert math.isinf(lim2(0.0, 1.0))                            # away
    # and a point beyond the sensing range is not seen at all
    assert math.isinf(segment_limit(0, (far, one), (0.0, -1.0), (pts, pad), (0.29, r, margin)))


def test_segment_limit_is_never_nan():
    rng = np.random.default_rng(3)
    for _ in range(300):
        m = int(rng.integers(1, 6))
        pose = np.round(rng.uniform(-1, 1, (m, 3)), 1)            # many coincident and inside
        pts = np.round(rng.uniform(-1, 1, (int(rng.integers(0, 5)), 2)), 1)
        pad = rng.uniform(0, 0.2, len(pts))
        a = rng.uniform(-math.pi, math.pi)
        D = segment_limit(0, (pose, np.ones(m, np.int64)), (math.cos(a), math.sin(a)),
                          (pts, pad), (rng.uniform(0, 3), rng.uniform(0, 0.3),
                                       rng.uniform(0, 0.2)))
        assert not math.isnan(D) and D >= 0.0


def test_cap_cruise_speed_fits_the_limit_and_changes_nothing_when_not_binding():
    rng = np.random.default_rng(13)
    binding = 0
    for _ in range(5000):
        v_f, tau, a_m = rng.uniform(0, 2), rng.uniform(0, 1), rng.uniform(1, 100)
        full = travel(tau, v_f, a_m)
        d_max = rng.choice([rng.uniform(0, 1.2 * full + 1e-9), 0.0, math.inf, full,
                            np.nextafter(full, 0.0)])
        v = cap_cruise_speed(v_f, tau, a_m, d_max)
        assert 0.0 <= v <= v_f
        assert travel(tau, v, a_m) <= d_max
        if full <= d_max:
            assert v == v_f                                       # bit for bit unchanged
        else:
            binding += 1                                          # and no slower than needed
            assert travel(tau, v, a_m) >= d_max * (1 - 1e-9) - 1e-15
    assert binding > 1000
    # the flat top: v_f past a_m τ (the translation never cruises) and d_max an ulp below its
    # travel a_m τ²/2, where the closed form rounds to a speed that still travels too far
    v_f, tau, a_m = 1.0, 0.44015594685369885, 1.225546412853328
    d_max = np.nextafter(travel(tau, v_f, a_m), 0.0)
    v = cap_cruise_speed(v_f, tau, a_m, d_max)
    assert travel(tau, v, a_m) <= d_max < travel(tau, np.nextafter(v, 2.0), a_m)
    assert v == pytest.approx(a_m * tau, rel=1e-7)


def _plan(rng, gamma):
    th = rng.uniform(-math.pi, math.pi)
    turn, t_turn, v_f = plan_period(th, rng.uniform(-math.pi, math.pi), rng.uniform(0, 2.0),
                                    gamma, (A_M, W_M, W_AM), V_M, 1e-12)
    return math.cos(th + turn), math.sin(th + turn), t_turn, v_f


def _limited(j, pose, plan, gamma, s_r, r, margin, pts=NO_PTS, pad=NO_PAD):
    c, s, t_turn, v_f = plan
    D = segment_limit(j, (pose, np.ones(len(pose), np.int64)), (c, s), (pts, pad), (s_r, r, margin))
    return c, s, t_turn, cap_cruise_speed(v_f, gamma - t_turn, A_M, D)


def _pair_min(pose, i, j, pi, pj, gamma):
    return min_distance_cs((pose[i, 0], pose[i, 1], *pi), (pose[j, 0], pose[j, 1], *pj), gamma,
                           A_M, math.inf)


@pytest.mark.parametrize("buffered", [True, False])
def test_two_robots_that_both_obey_their_cells_never_come_closer(buffered):
    """Random pairs at ≥ 2r + margin, random headings and speeds (eqs 15-16), both limited:
    the exact in-period minimum distance is ≥ 2r + margin. Limited with the buffer set to zero
    (radius = margin = 0) the same pairs come closer than 2r: the test can fail."""
    rng = np.random.default_rng(2017)
    violations = 0
    for _ in range(2000):
        gamma, r, margin = rng.uniform(0.3, 1.0), rng.uniform(0.05, 0.5), rng.uniform(0, 0.3)
        d0 = 2 * r + margin + rng.uniform(0, 2 * V_M * gamma)
        a = rng.uniform(-math.pi, math.pi)
        pose = np.array([[0.0, 0.0, 0.0], [d0 * math.cos(a), d0 * math.sin(a), 0.0]])
        pose[:, :2] += rng.uniform(-3, 3, 2)
        plans = [_plan(rng, gamma), _plan(rng, gamma)]
        rr, mm = (r, margin) if buffered else (0.0, 0.0)
        lim = [_limited(j, pose, plans[j], gamma, 50.0, rr, mm) for j in (0, 1)]
        dmin = _pair_min(pose, 0, 1, lim[0], lim[1], gamma)
        if buffered:
            assert dmin >= 2 * r + margin - 1e-9
        violations += dmin < 2 * r
    if not buffered:
        assert violations > 20


@pytest.mark.parametrize("covered", [True, False])
def test_noise_margin_covers_bounded_sensing_noise(covered):
    """Each robot sees the other displaced by ε (random direction): with the margin
    noise_margin(ε, v_m Γ, r) the pair stays ≥ 2r apart; with margin 0 it does not."""
    rng = np.random.default_rng(23)
    violations = 0
    for _ in range(2000):
        gamma, r, eps = rng.uniform(0.3, 1.0), rng.uniform(0.05, 0.5), rng.uniform(0, 0.05)
        margin = noise_margin(eps, V_M * gamma, r) if covered else 0.0
        d0 = 2 * r + margin + rng.uniform(0, 2 * V_M * gamma)
        pose = np.array([[0.0, 0.0, 0.0], [d0, 0.0, 0.0]])
        plans = [_plan(rng, gamma), _plan(rng, gamma)]
        lim = []
        for j in (0, 1):
            seen = pose.copy()                                    # j's view: the other moved
            b = rng.uniform(-math.pi, math.pi)
            seen[1 - j, :2] += eps * np.array([math.cos(b), math.sin(b)])
            lim.append(_limited(j, seen, plans[j], gamma, 50.0, r, margin))
        dmin = _pair_min(pose, 0, 1, lim[0], lim[1], gamma)
        if covered:
            assert dmin >= 2 * r - 1e-9
        violations += dmin < 2 * r - 1e-9
    if not covered:
        assert violations > 20


def test_robots_already_inside_each_others_buffer_do_not_come_closer():
    rng = np.random.default_rng(11)
    for _ in range(1000):
        gamma, r, margin = rng.uniform(0.3, 1.0), rng.uniform(0.05, 0.5), rng.uniform(0, 0.3)
        d0 = rng.uniform(1e-6, 2 * r + margin)
        pose = np.array([[0.0, 0.0, 0.0], [d0, 0.0, 0.0]])
        lim = [_limited(j, pose, _plan(rng, gamma), gamma, 50.0, r, margin) for j in (0, 1)]
        assert _pair_min(pose, 0, 1, lim[0], lim[1], gamma) >= d0 * (1 - 1e-12) - 1e-12


def test_crowds_that_all_obey_their_cells_stay_apart():
    rng = np.random.default_rng(99)
    gamma, r, margin = 0.45, 0.25, 0.05
    gap = 2 * r + margin
    for _ in range(150):
        pts = []
        while len(pts) < 7:                                       # dense: ≥ the minimum gap
            p = rng.uniform(-1.6, 1.6, 2)
            if all(math.hypot(*(p - q)) >= gap for q in pts):
                pts.append(p)
        pose = np.column_stack([np.array(pts), np.zeros(len(pts))])
        lim = [_limited(j, pose, _plan(rng, gamma), gamma, 50.0, r, margin)
               for j in range(len(pts))]
        for i in range(len(pts)):
            for j in range(i + 1, len(pts)):
                assert _pair_min(pose, i, j, lim[i], lim[j], gamma) >= gap - 1e-9


@pytest.mark.parametrize("padded", [True, False])
def test_robots_keep_off_moving_points_grown_by_their_travel(padded):
    """Points moving straight (from rest at a_m^H up to a speed, the motion min_distance_cs
    models), each padded by its travel in the period: the robot's exact distance to every
    point stays ≥ radius + margin. Without the pad the same worlds find contacts."""
    rng = np.random.default_rng(4)
    violations = 0
    for _ in range(600):
        gamma, r, margin = rng.uniform(0.3, 1.0), rng.uniform(0.05, 0.5), rng.uniform(0, 0.3)
        n = int(rng.integers(1, 8))
        speed = rng.uniform(0, 0.5, n)
        move = np.array([travel(gamma, v, A_M) for v in speed])
        pad = move if padded else np.zeros(n)
        d = r + margin + move + rng.uniform(0, 1.0, n)            # the robot starts clear
        b = rng.uniform(-math.pi, math.pi, n)
        pts = np.column_stack([d * np.cos(b), d * np.sin(b)])
        pose = np.zeros((1, 3))
        lim = _limited(0, pose, _plan(rng, gamma), gamma, 50.0, r, margin, pts, pad)
        for k in range(n):
            b = rng.uniform(-math.pi, math.pi)
            dk = min_distance_cs((0.0, 0.0, *lim), (pts[k, 0], pts[k, 1], math.cos(b),
                                                    math.sin(b), 0.0, speed[k]), gamma, A_M,
                                 math.inf)
            if padded:
                assert dk >= r + margin - 1e-9
            violations += dk < r + margin - 1e-9
    if not padded:
        assert violations > 20


def _dense_gap(chain, closed, samples):
    """Largest distance from a point of the chain (dense, 400 per edge) to its nearest sample."""
    ends = np.vstack([chain, chain[:1]]) if closed else chain
    u = np.linspace(0, 1, 401)[:, None]
    dense = np.vstack([a + u * (b - a) for a, b in zip(ends[:-1], ends[1:])])
    d = np.hypot(*(dense[:, None, :] - samples[None, :, :]).transpose(2, 0, 1))
    return d.min(axis=1).max()


def test_the_sampling_bound_is_half_the_resolution_corners_included():
    rng = np.random.default_rng(8)
    worst = 0.0
    for _ in range(60):
        h = rng.uniform(0.05, 1.0)
        closed = bool(rng.integers(0, 2))
        chain = rng.uniform(-2, 2, (int(rng.integers(2 + closed, 6)), 2))
        s = sample_chain(chain, closed, h)
        assert all(np.any(np.all(s == v, axis=1)) for v in chain)    # corners are samples
        g = _dense_gap(chain, closed, s)
        assert g <= sampling_pad(h)
        worst = max(worst, g / h)
    assert worst > 0.45                                             # and the bound is tight
    # an edge a hair (< 1e-9 h) longer than h keeps one interval: why the bound has the slack
    h = 0.25
    edge = np.array([[0.0, 0.0], [h * (1 + 5e-10), 0.0]])
    s = sample_chain(edge, False, h)
    assert len(s) == 2 and 0.5 * h < _dense_gap(edge, False, s) <= sampling_pad(h)
