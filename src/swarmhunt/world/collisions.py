"""Clearances and contacts inside a period, from the closed-form motion (Numba).

Robot against a static obstacle: the robot's path in a period is the straight segment from
its start to its end point (it turns on the spot, then translates), so the minimum distance is
the exact segment-to-edge distance (``geometry.path_obstacle_clearance_static``); a contact's
time is found by bisection on the exact distance.

Robot against a moving obstacle (eqs 12-13 for the robot, rigid motion for the obstacle):
a bracketed search with a guarantee, edge by edge (``_edge_min``). Seen from the obstacle's
body frame the robot's centre follows q(t) and every edge is fixed; the distance f(t) to one
edge is a convex function of q, so with M ≥ |q''| (robot acceleration a_m while it speeds
up, the frame's turning terms 2|ω|(|r'| + |v|) + ω²|q|; ``_edge_phases``) and the exact
derivative f'(s) = (q - n)·q'/f, f(t) ≥ f(s) + f'(s)(t - s) - M/2 (t - s)² on each phase of
the motion. Intervals of the period whose lower bound from both ends leaves nothing below the
best distance known (of this or any other obstacle), and nothing below contact, are dropped;
the others are split (at the bound's minimiser, within the middle half). The distance
returned is an exact distance at some instant, so never below the true minimum, and above it
by at most max(TOL_ABS, TOL_REL · clearance): **1e-9 L at and below contact (clearance ≤
1e-3 L), 1e-6 of the clearance above**; an edge farther than the best known is left after its
first bound. A contact's time is the first instant the distance is below the contact distance
(``_edge_first_below``: intervals visited in time order, dropped by the same bound, bisected
down to Γ/(N_SAMPLES·2^BISECT_ITERS), the resolution of the former sampled search), so a
contact is found whenever the true minimum is below contact by more than 1e-9 L, at its first
instant. The bound holds for the unsigned distance; a robot whose centre is inside a moving
polygon at the period start, or reaches one's boundary, falls back to the sampled search of
the signed distance (``_min_over_period``: N_SAMPLES + 1 instants, golden-section around the
best; ``_first_below``): a deep contact, rare, and then without the guarantee. So does an
obstacle for which MAX_SPLITS splits of an edge are not enough (the bound is too loose when
it turns or moves very fast; none of 5,000 configurations near contact with paper-sim2's
cross needed more than 60), and then the lower of the two results is kept. Clearance is the
distance from the body's centre to the geometry minus the body radius.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ..model.motion import pose_at, travel
from .geometry import (
    M_OMEGA,
    M_PX,
    M_PY,
    M_VX,
    M_VY,
    body_frame,
    obstacle_distance,
    path_obstacle_clearance_static,
)

N_SAMPLES = 16
GOLDEN_ITERS = 40
BISECT_ITERS = 40
INV_PHI = (math.sqrt(5.0) - 1.0) / 2.0
TOL_ABS = 1e-9      # L: the moving-obstacle search's tolerance at and below contact
TOL_REL = 1e-6      # above it the tolerance is max(TOL_ABS, TOL_REL · clearance)
CONTACT_STEP = 1.0 / (N_SAMPLES * 2.0 ** BISECT_ITERS)  # contact-time resolution (× Γ)
MIN_SPLIT = 1e-12   # (× Γ) intervals this short are not split again
STACK = 128         # intervals held at once; splits shrink by ≥ 1/4, so depth ≤ 97
MAX_SPLITS = 200    # per edge and search; beyond it (the bound too loose: an obstacle turning
#                     or moving very fast) the obstacle falls back to the sampled search


@njit(cache=True)
def is_moving(motion, o):
    return motion[o, M_VX] != 0.0 or motion[o, M_VY] != 0.0 or motion[o, M_OMEGA] != 0.0


@njit(cache=True)
def _robot_obs_dist(robot, o, t, t0, geo, kin):
    """Signed distance (L) of the robot's centre to obstacle o at time t of the period that
    starts at t0; ``robot`` = (x0, y0, θ0, plan row)."""
    x0, y0, th0, plan = robot
    x, y, _ = pose_at((x0, y0, th0), (plan[0], plan[1], plan[2]), kin, t)
    return obstacle_distance(x, y, o, geo, t0 + t)[0]


@njit(cache=True)
def _min_over_period(robot, o, t0, gamma, geo, kin, n=N_SAMPLES, iters=GOLDEN_ITERS):
    """(min distance, time of the minimum) of the centre of ``robot`` = (x0, y0, θ0, plan
    row) to obstacle o over [0, Γ]: n + 1 instants, then ``iters`` golden-section steps
    around the best (the fallback search; the tests' dense reference with a large n)."""
    best, bi = math.inf, 0
    for i in range(n + 1):
        d = _robot_obs_dist(robot, o, gamma * i / n, t0, geo, kin)
        if d < best:
            best, bi = d, i
    lo = gamma * max(bi - 1, 0) / n
    hi = gamma * min(bi + 1, n) / n
    best_t = gamma * bi / n
    a, b = lo, hi
    c = b - INV_PHI * (b - a)
    d = a + INV_PHI * (b - a)
    fc = _robot_obs_dist(robot, o, c, t0, geo, kin)
    fd = _robot_obs_dist(robot, o, d, t0, geo, kin)
    for _ in range(iters):
        if fc < fd:
            b, d, fd = d, c, fc
            c = b - INV_PHI * (b - a)
            fc = _robot_obs_dist(robot, o, c, t0, geo, kin)
        else:
            a, c, fc = c, d, fd
            d = a + INV_PHI * (b - a)
            fd = _robot_obs_dist(robot, o, d, t0, geo, kin)
    for t, f in ((c, fc), (d, fd)):
        if f < best:
            best, best_t = f, t
    return best, best_t


@njit(cache=True)
def _first_below(robot, o, t0, t_star, level, gamma, geo, kin):
    """Earliest time ≤ t_star at which the distance of ``robot`` = (x0, y0, θ0, plan row) to
    obstacle o is below ``level``."""
    if _robot_obs_dist(robot, o, 0.0, t0, geo, kin) < level:
        return 0.0
    prev, hit = 0.0, t_star
    for i in range(1, N_SAMPLES + 1):
        t = gamma * i / N_SAMPLES
        if t >= t_star:
            break
        if _robot_obs_dist(robot, o, t, t0, geo, kin) < level:
            hit = t
            break
        prev = t
    lo, hi = prev, hit
    for _ in range(BISECT_ITERS):
        mid = 0.5 * (lo + hi)
        if _robot_obs_dist(robot, o, mid, t0, geo, kin) < level:
            hi = mid
        else:
            lo = mid
    return hi


@njit(cache=True)
def _edge_eval(t, rob, ob, e):
    """Distance (L) at time t ∈ [0, Γ] from the robot's centre to one edge of a moving
    obstacle, and its time derivative (L/T).

    Computed in the obstacle's body frame: q(t) = R(-ω T)(r(t) - pivot(T)), T = t0 + t, is
    the robot's centre seen from the obstacle, and the edge is fixed there. ``rob`` = (x0,
    y0, cos θ, sin θ of the translation, t_turn, v_f, a_m) (the closed-form period motion,
    eqs 12-13: at rest until t_turn, then from rest at a_m up to v_f along θ = θ0 + turn);
    ``ob`` = (pivot x, y at T = 0, velocity x, y, ω, t0); ``e`` = edge (ax, ay, bx, by) in
    body coordinates (a = b for a point). The derivative is (q - n)·q'/|q - n| with n the
    nearest point (envelope theorem); 0 on the edge.
    """
    x0, y0, ux, uy, t_turn, v_f, a_m = rob
    px, py, vx, vy, w, t0 = ob
    ax, ay, bx, by = e
    rx, ry, sp = x0, y0, 0.0
    if t > t_turn and v_f > 0.0:
        tau = t - t_turn
        s = travel(tau, v_f, a_m)
        rx, ry = x0 + s * ux, y0 + s * uy
        sp = min(a_m * tau, v_f)
    tt = t0 + t
    c, sn = math.cos(w * tt), math.sin(w * tt)
    wx, wy = rx - (px + vx * tt), ry - (py + vy * tt)
    qx, qy = c * wx + sn * wy, c * wy - sn * wx
    dvx, dvy = sp * ux - vx, sp * uy - vy
    gx, gy = c * dvx + sn * dvy + w * qy, c * dvy - sn * dvx - w * qx
    dx, dy = bx - ax, by - ay
    den = dx * dx + dy * dy
    u = 0.0
    if den > 0.0:
        u = min(1.0, max(0.0, ((qx - ax) * dx + (qy - ay) * dy) / den))
    ex, ey = qx - (ax + u * dx), qy - (ay + u * dy)
    f = math.sqrt(ex * ex + ey * ey)
    g = (ex * gx + ey * gy) / f if f > 0.0 else 0.0
    return f, g


@njit(cache=True)
def _interval_bound(a, b, fa, ga, fb, gb, m):
    """Lower bound of an edge distance f over [a, b] and where it is attained.

    With M ≥ |q''| on [a, b], f(t) ≥ f(s) + f'(s)(t - s) - M/2 (t - s)² for all s, t (f is
    a convex function of q: the distance to a segment; q has |q''| ≤ M), so f ≥ max(Qa, Qb),
    the two concave quadratics from the ends. Qa - Qb is linear in t: the bound is the
    smallest of max(Qa, Qb) at a, at b and where Qa = Qb; and f ≥ 0.
    """
    h = b - a
    hm = 0.5 * m * h * h
    qb_a = fb - gb * h - hm             # Qb(a)
    qa_b = fa + ga * h - hm             # Qa(b)
    lo, at = max(fa, qb_a), a
    if max(qa_b, fb) < lo:
        lo, at = max(qa_b, fb), b
    da, db = fa - qb_a, qa_b - fb       # (Qa - Qb) at a and at b
    if (da < 0.0) != (db < 0.0):
        x = h * da / (da - db)
        v = fa + ga * x - 0.5 * m * x * x
        if v < lo:
            lo, at = v, a + x
    return max(lo, 0.0), at


@njit(cache=True)
def _edge_phases(rob, ob, gamma, q_max):
    """Phase ends (0, t1, t2, Γ) of the period motion and a bound M of |q''| in each phase.

    At rest until t1 = t_turn, accelerating at a_m until t2 = t_turn + v_f/a_m, then cruising:
    q'' = R(r'' - 2ω J(r' - v) - ω² (r - pivot)) in the body frame, so
    |q''| ≤ |r''| + 2|ω| (|r'| + |v|) + ω² q_max with q_max ≥ |r - pivot| over the period.
    """
    _, _, _, _, t_turn, v_f, a_m = rob
    _, _, vx, vy, w, _ = ob
    t1 = min(max(t_turn, 0.0), gamma)
    t2 = min(t1 + v_f / a_m, gamma) if v_f > 0.0 else t1   # v_f = 0: no acceleration
    vo = math.sqrt(vx * vx + vy * vy)
    rot = w * w * q_max
    m0 = 2.0 * abs(w) * vo + rot
    m2 = 2.0 * abs(w) * (v_f + vo) + rot
    return (0.0, t1, t2, gamma), (m0, a_m + m2, m2)


@njit(cache=True)
def _push(st, n, iv):
    """Put the interval ``iv`` = (a, b, fa, ga, fb, gb, m), [a, b] with distances fa, fb and
    slopes ga, gb at its ends and curvature bound m, on the search stack ``st`` at row n;
    returns n + 1."""
    a, b, fa, ga, fb, gb, m = iv
    st[n, 0], st[n, 1], st[n, 2], st[n, 3] = a, b, fa, ga
    st[n, 4], st[n, 5], st[n, 6] = fb, gb, m
    return n + 1


@njit(cache=True)
def _edge_start(rob, ob, e, ph, st, own, own_t):
    """Evaluate the phase ends of one edge, push the phase intervals on ``st``."""
    ts, ms = ph
    n = 0
    ta = ts[0]
    fa, ga = _edge_eval(ta, rob, ob, e)
    if fa < own:
        own, own_t = fa, ta
    for k in range(3):
        tb = ts[k + 1]
        if tb > ta:
            fb, gb = _edge_eval(tb, rob, ob, e)
            if fb < own:
                own, own_t = fb, tb
            n = _push(st, n, (ta, tb, fa, ga, fb, gb, ms[k]))
            ta, fa, ga = tb, fb, gb
    return n, own, own_t


@njit(cache=True)
def _edge_min(rob, ob, e, ph, best, radius, found, st):
    """Branch and bound for the minimum over [0, Γ] of one edge's distance.

    ``best`` (L): the lowest distance already known (other obstacles); ``found`` = (own,
    own_t): the lowest found on this obstacle so far and when. An interval is dropped when its lower
    bound (``_interval_bound``) leaves no value below the cut by more than the tolerance,
    where the cut is min(best, own) and, until a value below ``radius`` (contact) is found,
    at least ``radius``; else it is split at the bound's minimiser, kept within its middle
    half. Returns the new (own, own_t): own is an exact distance at own_t, and no instant of
    the edge is closer than own - max(TOL_ABS, TOL_REL·(cut - radius)) unless it is above
    the cut; the last value is False when MAX_SPLITS were not enough (no guarantee then).
    """
    own, own_t = found
    n, own, own_t = _edge_start(rob, ob, e, ph, st, own, own_t)
    h_min = MIN_SPLIT * ph[0][3]
    splits = 0
    while n > 0:
        n -= 1
        a, b, fa, ga, fb, gb, m = st[n, 0], st[n, 1], st[n, 2], st[n, 3], st[n, 4], \
            st[n, 5], st[n, 6]
        cut = min(best, own)
        if own >= radius and cut < radius:
            cut = radius
        tol = max(TOL_ABS, TOL_REL * (cut - radius))
        lb, at = _interval_bound(a, b, fa, ga, fb, gb, m)
        h = b - a
        if lb >= cut - tol or h <= h_min:
            continue
        splits += 1
        if splits > MAX_SPLITS:
            return own, own_t, False
        tm = min(max(at, a + 0.25 * h), b - 0.25 * h)
        fm, gm = _edge_eval(tm, rob, ob, e)
        if fm < own:
            own, own_t = fm, tm
        if fa <= fb:       # the half with the lower end is searched first (pushed last)
            n = _push(st, _push(st, n, (tm, b, fm, gm, fb, gb, m)), (a, tm, fa, ga, fm, gm, m))
        else:
            n = _push(st, _push(st, n, (a, tm, fa, ga, fm, gm, m)), (tm, b, fm, gm, fb, gb, m))
    return own, own_t, True


@njit(cache=True)
def _edge_first_below(rob, ob, e, ph, level, t_first, st):
    """Earliest time before ``t_first`` at which one edge's distance is below ``level``,
    else ``t_first``: intervals are visited in time order, dropped when their lower bound is
    at least ``level``, and bisected down to CONTACT_STEP·Γ (the resolution of the sampled
    search's bisection); the time returned is the right end of the first such interval whose
    right end is below ``level`` (as the bisection returned its upper end). -1 when
    MAX_SPLITS were not enough."""
    n, _, _ = _edge_start(rob, ob, e, ph, st, math.inf, -1.0)
    if st[0, 2] < level:
        return 0.0
    for i in range(n // 2):                # earliest interval on top of the stack
        for c in range(7):
            st[i, c], st[n - 1 - i, c] = st[n - 1 - i, c], st[i, c]
    step = CONTACT_STEP * ph[0][3]
    splits = 0
    while n > 0:
        n -= 1
        a, b, fa, ga, fb, gb, m = st[n, 0], st[n, 1], st[n, 2], st[n, 3], st[n, 4], \
            st[n, 5], st[n, 6]
        if a >= t_first:
            continue
        if _interval_bound(a, b, fa, ga, fb, gb, m)[0] >= level:
            continue
        if b - a <= step:
            if fb < level:
                t_first = b
            continue
        splits += 1
        if splits > MAX_SPLITS:
            return -1.0
        tm = 0.5 * (a + b)
        fm, gm = _edge_eval(tm, rob, ob, e)
        n = _push(st, _push(st, n, (tm, b, fm, gm, fb, gb, m)), (a, tm, fa, ga, fm, gm, m))
    return t_first


@njit(cache=True)
def _moving_search(rob, ob, o, gamma, radius, best, q_max, geo):
    """(min distance, its time, contact time or -1, fall back) of the robot's centre to
    moving obstacle o over the period, edge by edge (see the module docstring). The minimum
    is searched only below ``best`` and ``radius`` (see _edge_min). Fall back (to the sampled
    search; the distance and its time are still exact values at an instant) when a polygon's
    boundary comes within contact (its inside is signed) or MAX_SPLITS were not enough.
    ``geo``: the obstacles (module geometry)."""
    verts, part_start, part_closed, obs_part_start, _ = geo
    st = np.empty((STACK, 7))
    ph = _edge_phases(rob, ob, gamma, q_max)
    own, own_t = math.inf, -1.0
    closed_any = False
    for q in range(obs_part_start[o], obs_part_start[o + 1]):
        closed_any = closed_any or part_closed[q] != 0
    for q in range(obs_part_start[o], obs_part_start[o + 1]):
        start, stop = part_start[q], part_start[q + 1]
        closed = part_closed[q] != 0 and stop - start >= 3
        last = stop if closed else max(stop - 1, start + 1)
        for i in range(start, last):
            j = i + 1 if i + 1 < stop else start
            e = (verts[i, 0], verts[i, 1], verts[j, 0], verts[j, 1])
            own, own_t, ok = _edge_min(rob, ob, e, ph, best, radius, (own, own_t), st)
            if not ok:                    # unsigned: not a polygon's (signed) distance
                return (math.inf if closed_any else own), own_t, -1.0, True
    if own >= radius:
        return own, own_t, -1.0, False
    if closed_any:
        return math.inf, -1.0, -1.0, True
    t_first = own_t
    for q in range(obs_part_start[o], obs_part_start[o + 1]):
        start, stop = part_start[q], part_start[q + 1]
        last = max(stop - 1, start + 1)
        for i in range(start, last):
            j = i + 1 if i + 1 < stop else start
            e = (verts[i, 0], verts[i, 1], verts[j, 0], verts[j, 1])
            t_first = _edge_first_below(rob, ob, e, ph, radius, t_first, st)
            if t_first < 0.0:
                return own, own_t, -1.0, True
    return own, own_t, t_first, False


@njit(cache=True)
def _bound_gap(x0, y0, reach, gamma, o, bounds, motion, t0):
    """Lower bound (L) of the distance between the robot's path in a period (a disc of radius
    ``reach`` about its start) and obstacle o: its bounding circle (``bounds``: body centre,
    radius, centre speed) at t0, grown by the centre's travel over Γ."""
    ox, oy, c, sn = body_frame(motion, o, t0)      # = body_to_world, no trig if static
    cx = ox + c * bounds[o, 0] - sn * bounds[o, 1]
    cy = oy + sn * bounds[o, 0] + c * bounds[o, 1]
    return math.sqrt((cx - x0) ** 2 + (cy - y0) ** 2) - bounds[o, 2] - reach - \
        bounds[o, 3] * gamma


@njit(cache=True)
def robot_obstacle_clearance(robot, t0, gamma, radius, geo, bounds, kin):
    """The minimum clearance (L) of ``robot`` = (x0, y0, θ0, plan row) to every obstacle of
    ``geo`` over one period starting at time t0 (Γ = gamma; r = radius; ``kin`` = (a_m^H,
    ω_m^H, ω_am^H)).

    Returns (clearance, obstacle index of the minimum, contact time or -1, contact obstacle):
    the contact is the earliest instant the clearance drops below 0, if it does. Obstacles
    whose bounding circle (``bounds``: centre, radius, centre speed) keeps them farther than
    both the best so far and the contact distance are skipped: the result is unchanged. The
    static obstacle nearest by that bound is visited first, then the other static ones (one
    exact segment test each), the moving ones (a bracketed search each, within the module's
    tolerance) last, so that a low best culls more; the minimum is the same in any order.
    """
    x0, y0, th0, plan = robot
    part_closed, obs_part_start, motion = geo[2], geo[3], geo[4]
    a_m = kin[0]
    turn, t_turn, v_f = plan[0], plan[1], plan[2]
    x1, y1, _ = pose_at((x0, y0, th0), (turn, t_turn, v_f), kin, gamma)
    reach = math.sqrt((x1 - x0) ** 2 + (y1 - y0) ** 2)
    rob = (x0, y0, math.cos(th0 + turn), math.sin(th0 + turn), t_turn, v_f, a_m)
    best, best_o = math.inf, -1
    t_hit, o_hit = -1.0, -1
    n_obs = motion.shape[0]
    o_first, lb_first = -1, math.inf           # the static obstacle nearest by its bound
    for o in range(n_obs):
        if not is_moving(motion, o):
            lb = _bound_gap(x0, y0, reach, gamma, o, bounds, motion, t0)
            if lb < lb_first:
                o_first, lb_first = o, lb
    for i in range(2 * n_obs + 1):     # the nearest static one, the other static, the moving
        if i == 0:
            o = o_first
            if o < 0:
                continue
        else:
            o = (i - 1) % n_obs
            if o == o_first or is_moving(motion, o) != (i > n_obs):
                continue
        lb = _bound_gap(x0, y0, reach, gamma, o, bounds, motion, t0)
        if lb >= best and lb >= radius:
            continue
        t = -1.0
        if is_moving(motion, o):
            inside = False                # a polygon's inside: the sampled signed search
            for q in range(obs_part_start[o], obs_part_start[o + 1]):
                inside = inside or part_closed[q] != 0
            if inside:
                inside = obstacle_distance(x0, y0, o, geo, t0)[0] < 0.0
            d, d_t = math.inf, -1.0
            if not inside:
                px, py = motion[o, M_PX], motion[o, M_PY]
                vx, vy = motion[o, M_VX], motion[o, M_VY]
                q_max = math.sqrt((x0 - px - vx * t0) ** 2 + (y0 - py - vy * t0) ** 2) + \
                    reach + math.sqrt(vx * vx + vy * vy) * gamma
                d, d_t, t, inside = _moving_search(
                    rob, (px, py, vx, vy, motion[o, M_OMEGA], t0), o, gamma, radius, best,
                    q_max, geo)
            if inside:                    # the sampled search (and what was found)
                d_s, t_star = _min_over_period(robot, o, t0, gamma, geo, kin)
                if d_s <= d:
                    d = d_s
                else:
                    t_star = d_t
                t = -1.0
                if d < radius:
                    t = _first_below(robot, o, t0, t_star, radius, gamma, geo, kin)
        else:
            d = path_obstacle_clearance_static(x0, y0, x1, y1, o, geo)
            if d < radius:
                t_star = _min_over_period(robot, o, t0, gamma, geo, kin)[1]
                t = _first_below(robot, o, t0, t_star, radius, gamma, geo, kin)
        if d < best:
            best, best_o = d, o
        if t >= 0.0 and (t_hit < 0.0 or t < t_hit):
            t_hit, o_hit = t, o
    return best - radius, best_o, t_hit, o_hit


@njit(cache=True)
def _pair_dist(ri, rj, t, kin):
    """Distance (L) between two robots at time t of the period; ``ri``, ``rj``: (x0, y0, θ0,
    turn, t_turn, v_f) each, scalars (no array views to count references of)."""
    xi, yi, _ = pose_at((ri[0], ri[1], ri[2]), (ri[3], ri[4], ri[5]), kin, t)
    xj, yj, _ = pose_at((rj[0], rj[1], rj[2]), (rj[3], rj[4], rj[5]), kin, t)
    return math.sqrt((xi - xj) ** 2 + (yi - yj) ** 2)


@njit(cache=True)
def pair_contact_time(pi, pj, plan_i, plan_j, level, gamma, kin):
    """Earliest time in [0, Γ] at which two robots are closer than ``level`` (-1 if never;
    callers know from the exact minimum that they are): the first of 4·N_SAMPLES + 1 instants
    below it, then BISECT_ITERS bisection steps."""
    ri = (pi[0], pi[1], pi[2], plan_i[0], plan_i[1], plan_i[2])
    rj = (pj[0], pj[1], pj[2], plan_j[0], plan_j[1], plan_j[2])
    if _pair_dist(ri, rj, 0.0, kin) < level:
        return 0.0
    n = 4 * N_SAMPLES
    prev = 0.0
    for i in range(1, n + 1):
        t = gamma * i / n
        if _pair_dist(ri, rj, t, kin) < level:
            lo, hi = prev, t
            for _ in range(BISECT_ITERS):
                mid = 0.5 * (lo + hi)
                if _pair_dist(ri, rj, mid, kin) < level:
                    hi = mid
                else:
                    lo = mid
            return hi
        prev = t
    return -1.0


@njit(cache=True)
def prey_obstacle_clearance(x0, y0, heading, dist_at, t0, gamma, radius, geo):
    """The prey's minimum clearance (L) to every obstacle over a period: its path is straight
    (constant heading); ``dist_at`` (N_SAMPLES + 1,) holds the distance travelled at each
    sample instant. Static obstacles: exact on the straight path; moving ones: at the samples.
    The static ones are visited first; a sample of a moving one is skipped when the last
    sample computed, less the prey's advance and the obstacle's fastest point's travel since
    (a bound), is not below the best so far: the result is the same.
    """
    verts, part_start, _, obs_part_start, motion = geo
    c, s = math.cos(heading), math.sin(heading)
    x1, y1 = x0 + dist_at[N_SAMPLES] * c, y0 + dist_at[N_SAMPLES] * s
    best = math.inf
    n_obs = motion.shape[0]
    for o in range(n_obs):
        if not is_moving(motion, o):
            best = min(best, path_obstacle_clearance_static(x0, y0, x1, y1, o, geo))
    for o in range(n_obs):
        if not is_moving(motion, o):
            continue
        r_max = 0.0
        for k in range(part_start[obs_part_start[o]], part_start[obs_part_start[o + 1]]):
            r_max = max(r_max, math.sqrt(verts[k, 0] ** 2 + verts[k, 1] ** 2))
        v_max = math.sqrt(motion[o, M_VX] ** 2 + motion[o, M_VY] ** 2) + \
            abs(motion[o, M_OMEGA]) * r_max
        d_last, i_last = math.inf, 0
        for i in range(N_SAMPLES + 1):
            t = gamma * i / N_SAMPLES
            lb = d_last - abs(dist_at[i] - dist_at[i_last]) - v_max * (t - gamma * i_last /
                                                                   N_SAMPLES)
            if lb - 1e-9 * (1.0 + abs(lb)) >= best:
                continue
            d = obstacle_distance(x0 + dist_at[i] * c, y0 + dist_at[i] * s, o, geo, t0 + t)[0]
            best = min(best, d)
            d_last, i_last = d, i
    return best - radius


def empty_geometry():
    """Obstacle arrays of a world without obstacles."""
    return (np.zeros((0, 2)), np.zeros(1, np.int64), np.zeros(0, np.int64),
            np.zeros(1, np.int64), np.zeros((0, 5)))
