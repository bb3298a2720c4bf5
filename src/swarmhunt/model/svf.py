"""The simplified virtual-force (SVF) model, eqs (8)-(11) and (14), and each robot's decision.

Robot frame (READING-NOTES): ŷ' points from the robot h_j to the target (p_j1 = t_1 - h_j) and
x̂' is ŷ' rotated by -π/2. The target force f_t (eq 2) acts along ŷ', the neighbour repulsion
f_ab (eq 9) along x̂'; (8) and (10) only flip an axis when the scalar is negative, so
v_x'y' = f_t ŷ' + f_ab x̂' (eq 11) and v_je = v_h + v_x'y' (eq 14).
"""

from __future__ import annotations

import math

from numba import njit

from .barriers import (
    BARRIER_ROBOT, FB_BARRIER, FB_COUNT, FB_DIR, FB_LATCH, FB_MODE, MODE_FOLLOW, MODE_SVF, STAY,
    choose_side, entry_geometry, following_step, following_velocity,
)
from .forces import obstacle_force, phi, target_force
from .params import (
    P_APPROACH_BOOST, P_APPROACH_PERIODS, P_ATTRACTION_GAIN, P_AVOID_DISTANCE_DYNAMIC,
    P_AVOID_DISTANCE_ROBOT, P_AVOID_DISTANCE_STATIC, P_DISTANCE_CLAMP, P_FOLLOWING_DISTANCE,
    P_FOLLOWING_BEHIND_COSINE, P_FOLLOWING_EXIT_DEPTH, P_FOLLOWING_MAX_TILT,
    P_FOLLOWING_TILT_GAIN, P_HUNTING_RADIUS, P_REPULSION_EXPONENT_DYNAMIC,
    P_REPULSION_EXPONENT_ROBOT, P_REPULSION_EXPONENT_STATIC, P_REPULSION_GAIN,
    P_FOLLOWING_SIDE_MEMORY, P_PHI_ZERO_TOLERANCE, P_ROBOT_MAX_SPEED, P_SIDE_TIE_TOLERANCE,
)
from .sensing import KIND_DYNAMIC, KIND_ROBOT, KIND_STATIC, object_kind, object_position


@njit(cache=True)
def neighbour_force(kind, dist, P):
    """Eq (3) with the Table 2 parameters of kind k' (1 robot, 2 static, 3 dynamic)."""
    if kind == KIND_ROBOT:
        a, e = P[P_AVOID_DISTANCE_ROBOT], P[P_REPULSION_EXPONENT_ROBOT]
    elif kind == KIND_STATIC:
        a, e = P[P_AVOID_DISTANCE_STATIC], P[P_REPULSION_EXPONENT_STATIC]
    elif kind == KIND_DYNAMIC:
        a, e = P[P_AVOID_DISTANCE_DYNAMIC], P[P_REPULSION_EXPONENT_DYNAMIC]
    else:
        return 0.0
    return obstacle_force(dist, P[P_REPULSION_GAIN], a, e, P[P_DISTANCE_CLAMP])


@njit(cache=True)
def _away(j, i, dist, hj, obj, zmin, x_axis):
    """unit(p_ij) = unit(h_j - object i at ``obj`` = (ox, oy)), robot j at ``hj`` = (xj, yj).
    For an object closer than the clamp the direction is undefined: take +x̂' (``x_axis`` =
    (x̂'x, x̂'y)) for the lower id and -x̂' for the higher, so that twins separate."""
    xj, yj = hj
    ox, oy = obj
    xx, xy = x_axis
    if dist < zmin:
        return (xx, xy) if j < i else (-xx, -xy)
    return (xj - ox) / dist, (yj - oy) / dist


@njit(cache=True)
def svf_terms(j, pose, near, objects, target, n_c, P):
    """Eqs (2), (3), (4), (9) for robot j at ``target`` = (tx, ty) and period counter n_c, from
    the true positions of its two nearest objects (:func:`svf_terms_at` does the arithmetic).
    ``near`` = (nbr, nbr_dist), the sensed two nearest objects of every robot
    (:func:`~swarmhunt.model.sensing.sense_all`'s ``out``); ``objects`` = (pts, pts_kind),
    the boundary points and their kinds k'."""
    nbr, nbr_dist = near
    pts, pts_kind = objects
    m = pose.shape[0]
    ia, ib = nbr[j, 0], nbr[j, 1]
    ax, ay = object_position(ia, pose, pts) if ia >= 0 else (0.0, 0.0)
    bx, by = object_position(ib, pose, pts) if ib >= 0 else (0.0, 0.0)
    return svf_terms_at(j, (pose[j, 0], pose[j, 1], pose[j, 2]),
                        (ia, object_kind(ia, m, pts_kind), ax, ay, nbr_dist[j, 0]),
                        (ib, object_kind(ib, m, pts_kind), bx, by, nbr_dist[j, 1]), target,
                        n_c, P)


@njit(cache=True)
def target_frame(xj, yj, thj, tx, ty, zmin):
    """Eq (2)'s frame of robot j at (x_j, y_j, θ_j) (L, L, rad) for a target perceived at
    (x_h, y_h) (L): ŷ' = p_j1 / ‖p_j1‖ (the robot's own heading when ‖p_j1‖ is below the
    distance clamp ``zmin``, L, Table 1's guard) and ‖p_j1‖ (L); x̂' = (ŷ'_y, -ŷ'_x).
    Returns (ŷ'_x, ŷ'_y, ‖p_j1‖)."""
    px, py = tx - xj, ty - yj
    d1 = math.sqrt(px * px + py * py)
    if d1 < zmin:
        return math.cos(thj), math.sin(thj), d1
    return px / d1, py / d1, d1


@njit(cache=True)
def svf_terms_at(j, robot, a, b, target, n_c, P):
    """Eqs (2), (3), (4), (9) for robot j at pose ``robot`` = (x_j, y_j, θ_j) (L, L, rad),
    given where it perceives the target, ``target`` = (x_h, y_h) (L), and its two nearest
    objects ``a`` and ``b``, each (id, kind k', x, y, distance): ids -1 for none (the ids only
    break the tie of coincident objects), positions and distances in L. n_c: the period
    counter of eq (2) (≥ 0); P: the parameter row (Table 1). Faults (sensor noise) pass
    perceived positions here; :func:`svf_terms` passes the true ones.

    Returns (ŷ'x, ŷ'y, ‖p_j1‖, f_t, f_ab, σ_a, σ_b, unit(p_aj)x, unit(p_aj)y, ‖p_ab‖) with
    σ = cos(γ_{f x'}) = unit(p_·j)·x̂' (eq 9's deflection cosine). A robot on the target takes
    its own heading as ŷ'; missing neighbours contribute nothing (σ = 0, ‖p_ab‖ = inf).
    """
    xj, yj, thj = robot
    ia, ka, ax, ay, da = a
    ib, kb, bx, by, db = b
    tx, ty = target
    zmin = P[P_DISTANCE_CLAMP]
    ztol = P[P_PHI_ZERO_TOLERANCE]
    yx, yy, d1 = target_frame(xj, yj, thj, tx, ty, zmin)
    xx, xy = yy, -yx
    f_t = target_force(d1, n_c, P[P_ATTRACTION_GAIN], P[P_APPROACH_BOOST],
                       P[P_HUNTING_RADIUS], P[P_APPROACH_PERIODS])
    f_ab = 0.0
    sig_a = 0.0
    sig_b = 0.0
    nax, nay = 0.0, 0.0
    dab = math.inf
    if ia >= 0:
        nax, nay = _away(j, ia, da, (xj, yj), (ax, ay), zmin, (xx, xy))
        sig_a = nax * xx + nay * xy
        f_ab += neighbour_force(ka, da, P) * phi(sig_a, ztol)
    if ib >= 0:
        nbx, nby = _away(j, ib, db, (xj, yj), (bx, by), zmin, (xx, xy))
        sig_b = nbx * xx + nby * xy
        f_ab += neighbour_force(kb, db, P) * phi(sig_b, ztol)
        dab = math.sqrt((bx - ax) ** 2 + (by - ay) ** 2)
    return yx, yy, d1, f_t, f_ab, sig_a, sig_b, nax, nay, dab


# Columns of the per-robot terms row that :func:`svf_terms` fills once per period.
T_YX, T_YY, T_DIST, T_FT, T_FAB, T_SIGA, T_SIGB, T_NAX, T_NAY, T_DAB = range(10)
N_TERMS = 10   # (terms_row and robot_decide spell out the 10 columns)


@njit(cache=True)
def robot_decide(j, fb, terms, near, pts_obs, vh, P):
    """Fig 3 and eq (14): robot j's desired velocity (v_je x, v_je y) for this period.

    ``terms`` is robot j's row of :func:`svf_terms` results; ``near`` = (nbr, nbr_dist) the
    sensed two nearest objects; ``pts_obs`` maps boundary points to their obstacle. Updates
    robot j's row of ``fb`` (mode, side, counter, latch, barrier; the side is chosen anew per
    episode, per barrier or per entry as ``following_side_memory`` says) and returns (vx, vy,
    entered), ``entered`` = 1 when following starts this period. ``vh`` = (vhx, vhy) is the
    perceived prey velocity v_h of eq (14). The arithmetic is :func:`robot_decide_at`'s.
    """
    nbr, nbr_dist = near
    m = nbr.shape[0]
    ia = nbr[j, 0]
    barrier = BARRIER_ROBOT if ia < m else pts_obs[ia - m]
    t = (terms[0], terms[1], terms[2], terms[3], terms[4], terms[5], terms[6], terms[7],
         terms[8], terms[9])               # a tuple, as the engine passes: one compilation
    return robot_decide_at(j, fb, t, (ia, nbr_dist[j, 0], nbr_dist[j, 1], barrier), vh, P)


@njit(cache=True)
def terms_row(terms, j):
    """Row j of an (m, N_TERMS) terms array as a tuple: no array view, so no reference-count
    updates when it is passed on (docs/performance.md)."""
    return (terms[j, 0], terms[j, 1], terms[j, 2], terms[j, 3], terms[j, 4], terms[j, 5],
            terms[j, 6], terms[j, 7], terms[j, 8], terms[j, 9])


@njit(cache=True)
def robot_decide_at(j, fb, terms, nearest, vh, P):
    """:func:`robot_decide` (Fig 3, eq 14) given robot j's terms row (a tuple or array) and
    ``nearest`` = (ia, da, db, barrier): its nearest object's id ia (-1 none), the distances
    da, db (L) to its two nearest objects, and the barrier id of the nearest (BARRIER_ROBOT
    for a robot, else its obstacle's index); ``vh`` = (vhx, vhy) the perceived prey velocity.
    Scalars rather than the sensing arrays: an array argument costs two atomic
    reference-count updates per call, and this runs once per robot and period."""
    ia, da, db, barrier = nearest
    vhx, vhy = vh
    yx, yy, f_t, f_ab = terms[T_YX], terms[T_YY], terms[T_FT], terms[T_FAB]
    nax, nay, dab = terms[T_NAX], terms[T_NAY], terms[T_DAB]
    f_dis = P[P_FOLLOWING_DISTANCE]
    radial = terms[T_DIST] - P[P_HUNTING_RADIUS]
    depth = P[P_FOLLOWING_EXIT_DEPTH]    # the paper's -1 L of Fig 3's exit test
    geom = entry_geometry(da, db, dab, f_dis)
    cos_a = nax * yx + nay * yy          # cos(dagl(angle(p_aj) - γ_y'))
    behind = ia >= 0 and cos_a > P[P_FOLLOWING_BEHIND_COSINE]
    in_front = ia >= 0 and cos_a <= 0.0
    if fb[j, FB_LATCH] == 1 and (not geom or in_front):
        fb[j, FB_LATCH] = 0
    entered = 0
    if fb[j, FB_MODE] == MODE_FOLLOW:
        if following_step(fb, j, behind, da, dab, radial, f_dis, depth) != STAY:
            fb[j, FB_MODE] = MODE_SVF
    elif fb[j, FB_LATCH] == 0 and geom and radial >= -depth:
        fb[j, FB_MODE] = MODE_FOLLOW
        fb[j, FB_COUNT] = 0
        memory = P[P_FOLLOWING_SIDE_MEMORY]   # 0 per episode, 1 per barrier, 2 per entry
        if (fb[j, FB_DIR] == 0 or memory == 2.0
                or (memory == 1.0 and fb[j, FB_BARRIER] != barrier)):
            fb[j, FB_DIR] = choose_side(nax, nay, yx, yy, yy, -yx, f_ab,
                                        P[P_SIDE_TIE_TOLERANCE])
            fb[j, FB_BARRIER] = barrier
        entered = 1
    if fb[j, FB_MODE] == MODE_FOLLOW:
        vx, vy = following_velocity(nax, nay, fb[j, FB_DIR], da, f_dis, P[P_ROBOT_MAX_SPEED],
                                    P[P_FOLLOWING_TILT_GAIN], P[P_FOLLOWING_MAX_TILT])
        return vx, vy, entered
    xx, xy = yy, -yx
    return vhx + f_t * yx + f_ab * xx, vhy + f_t * yy + f_ab * xy, entered
