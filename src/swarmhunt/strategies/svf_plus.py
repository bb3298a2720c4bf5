"""``svf-plus``: SVF (the paper's eqs 2-4, 9, 14) with four named mechanisms beyond the paper,
each with an on/off switch (docs/svf-plus.md: the law equation by equation, the sources, the
ablation). SVF itself (strategies/svf.py, model/svf.py) is unchanged.

Robot frame as SVF's: ŷ' = unit(p_j1) (robot to target), x̂' = ŷ' rotated by -π/2, which is
the counter-clockwise tangent of the circle about the target through h_j. The law is

    v_je = v_h + f_t ŷ' + f_x x̂'                                        (SVF's eq 14 form)
    f_t  = c_1 (‖p_j1‖ - R_j) + c_2 [n_c < l]                           (eq 2, radius R_j)
    f_x  = clip(f_gap, ±v_m^H) + Σ_{objects o of the two nearest} f_o(‖p_oj‖) φ(σ_o)  (eq 9)

and the four mechanisms change it so:

1. ``bearing_spacing`` (B): f_gap = k_b R_j (g⁺ - g⁻) / 2, the gaps (rad) to the angular
   neighbours ahead (counter-clockwise) and behind about the target among the sensed robots
   of the same ring (encirclement's rule, Hafez et al.; the bearing form of cyclic pursuit);
   eq 9 then counts a robot neighbour only closer than the guard distance a_dis^1 (Table 2),
   so the ring's spacing is set by bearings, not by the distance balance of eq 9 (which is
   what leaves m = 3 uneven). Off: f_gap = 0 and eq 9 as printed.
2. ``outer_ring`` (Q): the ring holds N_cap = floor(2π c_r / d_ring) robots; a robot with
   N_cap or more sensed active robots nearer the target (ties to the lower id) takes the
   outer ring R_j = c_r + Δ_out, else R_j = c_r. Off: R_j = c_r for all (the paper's Sec 4.7
   limit then comes from spacing alone).
3. ``tangent_follow`` (T): obstacles only (robots are never barriers): when the nearest
   obstacle boundary point lies within d_f and the free velocity points into it
   (cos > 1/2), the robot follows that boundary at d_f with SVF's following velocity
   (model.barriers.following_velocity, Sec 4.6's 45° tilt) on a side chosen once per
   obstacle (the side the free velocity leans to) and kept; it leaves when the free
   velocity points away from the boundary and the segment to the target passes no point of
   the followed obstacle closer than d_f / 2 (tangent-bug's "goal visible" leave rule). Within
   d_f / 2 of a boundary the inward component of the free velocity is removed. Off: no
   following at all (eq 9's obstacle repulsion only).
   Robots are never barriers here (SVF's Fig 3 treats a close pair of robots as one, which
   is what caps SVF's ring at ~19 robots).
4. ``guard`` (G): for every robot still there and every boundary point within d_g, the
   component of the velocity toward it is removed and a push away, growing to v_m^H at
   contact, is added. Off: nothing keeps robots apart but eq 9 (sideways only).

The total is saturated at v_m^H. Memory columns: follow flag, side, obstacle id + 1.
"""

import math

from numba import njit

from ..model.barriers import following_velocity
from ..model.forces import phi
from ..model.params import (
    P_APPROACH_BOOST, P_APPROACH_PERIODS, P_ATTRACTION_GAIN, P_AVOID_DISTANCE_ROBOT,
    P_DISTANCE_CLAMP, P_FOLLOWING_MAX_TILT, P_FOLLOWING_TILT_GAIN,
    P_HUNTING_RADIUS, P_PHI_ZERO_TOLERANCE, P_ROBOT_MAX_SPEED, P_ROBOT_SENSING_RADIUS,
)
from ..model.sensing import KIND_ROBOT, object_kind
from ..model.svf import T_SIGA, T_SIGB, neighbour_force, target_frame
from .base import BIG, SMALL, StrategyInfo, StrategyParam
from .common import active, nearest_point, present, saturate

TWO_PI = 2.0 * math.pi
_SWITCH = "a switch: 0 off, 1 on"

INFO = StrategyInfo(
    name="svf-plus", title="SVF with bearing spacing, an outer ring and tangent following",
    source="the paper's SVF (eqs 2-4, 9, 14) + bearing spacing (Hafez et al. encirclement; "
           "Kim & Sugie cyclic pursuit) + tangent-bug following (Kamon, Rivlin & Rimon 1998); "
           "docs/svf-plus.md",
    senses="as SVF (target position, perceived v_h, its two nearest objects within s_r^H "
           "and their kinds) plus: the bearings about the target and distances to the target "
           "of the robots within s_r^H (encirclement's class: angular neighbours and the "
           "ring rank), and its nearest obstacle boundary point within 1.5 d_f",
    params=(
        StrategyParam("bearing_spacing", "B", "-", 1, 0, 1,
                      "mechanism 1: tangential spacing by bearing gaps", kind=int,
                      why=_SWITCH),
        StrategyParam("outer_ring", "Q", "-", 1, 0, 1,
                      "mechanism 2: robots beyond the ring's capacity wait on an outer ring",
                      kind=int, why=_SWITCH),
        StrategyParam("tangent_follow", "T", "-", 1, 0, 1,
                      "mechanism 3: tangent-bug following of obstacles (robots never barriers)",
                      kind=int, why=_SWITCH),
        StrategyParam("gap_gain", "k_b", "1/T", 1.0, 0.0, BIG,
                      "f_gap = k_b R_j (g⁺ - g⁻) / 2 (L/T), clipped to ±v_m^H"),
        StrategyParam("ring_spacing", "d_ring", "L", 1.8, SMALL, BIG,
                      "smallest spacing on the ring: N_cap = floor(2π c_r / d_ring)"),
        StrategyParam("outer_gap", "Δ_out", "L", 2.5, SMALL, BIG,
                      "outer ring radius c_r + Δ_out (default f_dis of Table 2)"),
        StrategyParam("follow_distance", "d_f", "L", 1.5, SMALL, BIG,
                      "mechanism 3: distance kept from a followed boundary (SVF keeps f_dis "
                      "= 2.5 L, which closes gaps below 2 f_dis)"),
        StrategyParam("guard", "G", "-", 1, 0, 1,
                      "mechanism 4: never close in on a robot or boundary point within d_g",
                      kind=int, why=_SWITCH),
        StrategyParam("guard_distance", "d_g", "L", 1.5, SMALL, BIG,
                      "guard range; contact-free needs d_g > 2 r + 2 v_m^H Γ (1.31 L at "
                      "Table 1, Γ = 0.45 T): two robots closing for one period"),
    ))
S_B, S_Q, S_T, S_GAIN, S_SPACING, S_OUTER, S_DF, S_G, S_DG = range(9)
M_FOLLOW, M_SIDE, M_OBS = 0, 1, 2       # memory columns


@njit(cache=True)
def _bearing(i, pose, tx, ty):
    return math.atan2(pose[i, 1] - ty, pose[i, 0] - tx)


@njit(cache=True)
def _dist_t(i, pose, tx, ty):
    return math.sqrt((pose[i, 0] - tx) ** 2 + (pose[i, 1] - ty) ** 2)


@njit(cache=True)
def ring_rank(j, pose, status, tx, ty, s_r, from_i):
    """How many active robots sensed by robot ``from_i`` (within s_r of it) are nearer the
    target (tx, ty) than robot j (ties: the lower id counts as nearer)."""
    dj = _dist_t(j, pose, tx, ty)
    r = 0
    for i in range(pose.shape[0]):
        if i == j or not active(status, i):
            continue
        if math.sqrt((pose[i, 0] - pose[from_i, 0]) ** 2
                     + (pose[i, 1] - pose[from_i, 1]) ** 2) > s_r and i != from_i:
            continue
        di = _dist_t(i, pose, tx, ty)
        if di < dj or (di == dj and i < j):
            r += 1
    return r


@njit(cache=True)
def bearing_gaps(j, pose, status, tx, ty, s_r, n_cap, tiered):
    """(g⁺, g⁻, count): the gaps (rad) to the angular neighbours ahead (counter-clockwise)
    and behind about (tx, ty) among the robots still there (a stopped robot holds its slot)
    within s_r of robot j on j's ring (when
    ``tiered``, a robot is on the inner ring when its rank is below n_cap); (0, 0, 0) if
    none. Equal bearings: the lower id counts as behind, so twins separate."""
    phi_j = _bearing(j, pose, tx, ty)
    inner_j = (not tiered) or ring_rank(j, pose, status, tx, ty, s_r, j) < n_cap
    g_ahead, g_behind, n = TWO_PI, TWO_PI, 0
    for i in range(pose.shape[0]):
        if i == j or not present(status, i):
            continue
        if math.sqrt((pose[i, 0] - pose[j, 0]) ** 2 + (pose[i, 1] - pose[j, 1]) ** 2) > s_r:
            continue
        if tiered and (ring_rank(i, pose, status, tx, ty, s_r, j) < n_cap) != inner_j:
            continue
        g = (_bearing(i, pose, tx, ty) - phi_j) % TWO_PI
        if g == 0.0:
            ahead, behind = (0.0, TWO_PI) if i > j else (TWO_PI, 0.0)
        else:
            ahead, behind = g, TWO_PI - g
        g_ahead, g_behind = min(g_ahead, ahead), min(g_behind, behind)
        n += 1
    if n == 0:
        return 0.0, 0.0, 0
    return g_ahead, g_behind, n


@njit(cache=True)
def blocked(xj, yj, tx, ty, pts, pts_obs, obs, clear):
    """True when a boundary point of obstacle ``obs`` lies within ``clear`` (L) of the
    segment from the robot (xj, yj) to the target (tx, ty): tangent-bug's "goal not visible"
    over the followed obstacle."""
    dx, dy = tx - xj, ty - yj
    ll = dx * dx + dy * dy
    for q in range(pts.shape[0]):
        if pts_obs[q] != obs:
            continue
        wx, wy = pts[q, 0] - xj, pts[q, 1] - yj
        u = 0.0 if ll == 0.0 else min(max((wx * dx + wy * dy) / ll, 0.0), 1.0)
        ex, ey = wx - u * dx, wy - u * dy
        if ex * ex + ey * ey < clear * clear:
            return True
    return False


@njit(cache=True)
def _keep_off(v, hj, obj, d_g, zmin, v_m):
    """``v`` = (vx, vy) less its component toward the object at ``obj`` = (ox, oy) when that
    is within d_g of robot j at ``hj`` = (xj, yj), plus a push away growing linearly to v_m^H
    at contact: v ← v - min(0, v·n̂) n̂ + ..."""
    vx, vy = v
    xj, yj = hj
    ox, oy = obj
    dx, dy = xj - ox, yj - oy
    d = math.sqrt(dx * dx + dy * dy)
    if d >= d_g or d < zmin:
        return vx, vy
    nx, ny = dx / d, dy / d
    c = vx * nx + vy * ny
    if c < 0.0:
        vx, vy = vx - c * nx, vy - c * ny
    push = v_m * (d_g - d) / d_g
    return vx + push * nx, vy + push * ny


@njit(cache=True)
def keep_clear(j, vx, vy, s, d_g, zmin, v_m):
    """Mechanism 4: :func:`_keep_off` every robot still there (stopped and disabled ones
    too: they are obstacles now) and every boundary point within d_g of robot j, then
    saturate at v_m^H."""
    pose = s.pose
    xj, yj = pose[j, 0], pose[j, 1]
    for i in range(pose.shape[0]):
        if i != j and present(s.status, i):
            vx, vy = _keep_off((vx, vy), (xj, yj), (pose[i, 0], pose[i, 1]), d_g, zmin, v_m)
    for q in range(s.pts.shape[0]):
        vx, vy = _keep_off((vx, vy), (xj, yj), (s.pts[q, 0], s.pts[q, 1]), d_g, zmin, v_m)
    return saturate(vx, vy, v_m)


@njit(cache=True)
def decide(j, s, S, mem):
    """svf-plus (module docstring) for robot j: (vx, vy, entered)."""
    P, pose = s.P, s.pose
    m = pose.shape[0]
    zmin, c_r, v_m = P[P_DISTANCE_CLAMP], P[P_HUNTING_RADIUS], P[P_ROBOT_MAX_SPEED]
    s_r = P[P_ROBOT_SENSING_RADIUS]
    tx, ty = s.tgt[j, 0], s.tgt[j, 1]
    xj, yj = pose[j, 0], pose[j, 1]
    yx, yy, d1 = target_frame(xj, yj, pose[j, 2], tx, ty, zmin)
    xx, xy = yy, -yx
    # mechanism 2: which ring
    n_cap = max(int(TWO_PI * c_r / S[S_SPACING]), 1)
    tiered = S[S_Q] != 0.0 and m > n_cap
    radius = c_r
    if tiered and ring_rank(j, pose, s.status, tx, ty, s_r, j) >= n_cap:
        radius = c_r + S[S_OUTER]
    f_t = P[P_ATTRACTION_GAIN] * (d1 - radius)                       # eq (2)
    if s.k < P[P_APPROACH_PERIODS]:
        f_t += P[P_APPROACH_BOOST]
    # eq (9), robots beyond the guard distance left out under mechanism 1
    f_x = 0.0
    spacing = S[S_B] != 0.0
    guard = P[P_AVOID_DISTANCE_ROBOT]
    ztol = P[P_PHI_ZERO_TOLERANCE]
    for c in range(2):
        i = s.nbr[j, c]
        if i < 0:
            continue
        kind = object_kind(i, m, s.pts_kind)
        d = s.nbr_dist[j, c]
        if spacing and kind == KIND_ROBOT and d >= guard:
            continue
        sig = s.terms[j, T_SIGA] if c == 0 else s.terms[j, T_SIGB]
        f_x += neighbour_force(kind, d, P) * phi(sig, ztol)
    # mechanism 1: bearing spacing
    if spacing:
        ga, gb, n = bearing_gaps(j, pose, s.status, tx, ty, s_r, n_cap, tiered)
        if n > 0:
            g = S[S_GAIN] * radius * (ga - gb) / 2.0
            f_x += min(max(g, -v_m), v_m)
    vx = s.vh[j, 0] + f_t * yx + f_x * xx
    vy = s.vh[j, 1] + f_t * yy + f_x * xy
    vx, vy = saturate(vx, vy, v_m)
    entered = 0
    # mechanism 3: tangent following of obstacles
    if S[S_T] != 0.0 and s.pts.shape[0] > 0:
        d_f = S[S_DF]
        q, d_o = nearest_point(j, pose, s.pts, 1.5 * d_f)
        if q < 0:
            mem[j, M_FOLLOW] = 0.0
        else:
            d_c = max(d_o, zmin)
            nx, ny = (xj - s.pts[q, 0]) / d_c, (yj - s.pts[q, 1]) / d_c
            sp = math.sqrt(vx * vx + vy * vy)
            inward = -(vx * nx + vy * ny)          # > 0: the free velocity heads into it
            obs = s.pts_obs[q] + 1.0
            if mem[j, M_FOLLOW] != 0.0 and inward <= 0.0 and not blocked(
                    xj, yj, tx, ty, s.pts, s.pts_obs, mem[j, M_OBS] - 1.0, 0.5 * d_f):
                mem[j, M_FOLLOW] = 0.0                         # leave: the way is open
            elif mem[j, M_FOLLOW] == 0.0 and d_o < d_f and inward > 0.5 * sp and sp > 0.0:
                mem[j, M_FOLLOW] = 1.0
                entered = 1
                if mem[j, M_OBS] != obs or mem[j, M_SIDE] == 0.0:
                    # the side the free velocity leans to: t₊ = n̂ rotated +90°
                    mem[j, M_SIDE] = -1.0 if (-ny * vx + nx * vy) < 0.0 else 1.0
                    mem[j, M_OBS] = obs
            if mem[j, M_FOLLOW] != 0.0:
                vx, vy = following_velocity(nx, ny, mem[j, M_SIDE], d_o, d_f, v_m,
                                            P[P_FOLLOWING_TILT_GAIN],
                                            P[P_FOLLOWING_MAX_TILT])
            elif d_o < 0.5 * d_f and inward > 0.0:
                vx, vy = vx + inward * nx, vy + inward * ny    # slide, never push in
    if S[S_G] != 0.0:
        vx, vy = keep_clear(j, vx, vy, s, S[S_DG], zmin, v_m)
    if not (math.isfinite(vx) and math.isfinite(vy)):      # a backstop: never in range
        return 0.0, 0.0, 0
    return vx, vy, entered
