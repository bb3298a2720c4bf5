"""``svf-plus``: SVF (the paper's eqs 2-4, 9, 14) with five named mechanisms beyond the paper,
each with an on/off switch (docs/svf-plus.md: the law equation by equation, the sources, the
ablation). SVF itself (strategies/svf.py, model/svf.py) is unchanged.

Robot frame as SVF's: ŷ' = unit(p_j1) (robot to target), x̂' = ŷ' rotated by -π/2, which is
the counter-clockwise tangent of the circle about the target through h_j. The law is

    v_je = v_h + f_t ŷ' + f_x x̂'                                        (SVF's eq 14 form)
    f_t  = c_1 (‖p_j1‖ - R_j) + c_2 [n_c < l]                           (eq 2, radius R_j)
    f_x  = clip(f_gap, ±v_m^H) + Σ_{objects o of the two nearest} f_o(‖p_oj‖) φ(σ_o)  (eq 9)

and the five mechanisms change it so:

1. ``bearing_spacing`` (B): f_gap = (κ_b / Γ) R_j (g⁺ - g⁻) / 2, the gaps (rad) to the angular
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
   the followed obstacle closer than d_f / 2 (tangent-bug's "goal visible" leave rule). In a
   gap between two obstacles narrower than 2 d_f it keeps to the gap's middle
   (:func:`across`) instead of d_f from the followed wall. Within
   d_f / 2 of a boundary the inward component of the free velocity is removed. Off: no
   following at all (eq 9's obstacle repulsion only).
   Robots are never barriers here (SVF's Fig 3 treats a close pair of robots as one, which
   is what caps SVF's ring at ~19 robots).
4. ``guard`` (G): for every robot still there within 2r + 2 v_m^H Γ + Δ_g, every static
   boundary point within r + v_m^H Γ + Δ_g and every moving one within r + 2 v_m^H Γ + Δ_g
   (what each can close in one period, :func:`guard_ranges`), the component of the velocity
   toward it is removed and a push away, growing to v_m^H at contact, is added. Off: nothing
   keeps robots apart but eq 9 (sideways only).
5. ``dead_reckoning`` (D): a period with no new target reading (the engine hands the held
   estimate and no v_h: a sensing dropout, or the target out of range) moves the estimate on
   by the last perceived v_h Γ per such period and keeps that v_h (:func:`dead_reckon`).
   Off: the held estimate as it is and v_h = 0, as for every strategy.

The total is saturated at v_m^H. Memory columns (``M_*``): follow flag, side, obstacle id + 1,
the last target reading and v_h, and the periods since it.
"""

import math

from numba import njit

from ..model.barriers import following_velocity
from ..model.forces import phi
from ..model.params import (
    P_APPROACH_BOOST, P_APPROACH_PERIODS, P_ATTRACTION_GAIN, P_AVOID_DISTANCE_ROBOT,
    P_DISTANCE_CLAMP, P_FOLLOWING_MAX_TILT, P_FOLLOWING_TILT_GAIN,
    P_GAMMA, P_HUNTING_RADIUS, P_PHI_ZERO_TOLERANCE, P_ROBOT_MAX_SPEED, P_ROBOT_RADIUS,
    P_ROBOT_SENSING_RADIUS,
)
from ..model.sensing import KIND_DYNAMIC, KIND_ROBOT, object_kind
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
           "ring rank), its nearest obstacle boundary point within 1.5 d_f, and every "
           "robot and boundary point within the guard's ranges (at most 2r + 2 v_m^H Γ + Δ_g)",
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
        StrategyParam("gap_rate", "κ_b", "-", 0.9, 0.0, BIG,
                      "bearing correction per period: f_gap = (κ_b / Γ) R_j (g⁺ - g⁻) / 2 "
                      "(L/T), clipped to ±v_m^H; the gaps settle for κ_b < 1 with any m"),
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
        StrategyParam("dead_reckoning", "D", "-", 1, 0, 1,
                      "mechanism 5: a period with no new target reading (the same estimate, "
                      "no v_h) moves the estimate by the last perceived v_h Γ", kind=int,
                      why=_SWITCH),
        StrategyParam("guard_margin", "Δ_g", "L", 0.19, SMALL, BIG,
                      "guard range d_g = 2 r + 2 v_m^H Γ + Δ_g: beyond two robots closing "
                      "head-on for one period (d_g = 1.5 L at Table 1, Γ = 0.45 T)"),
    ))
S_B, S_Q, S_T, S_GAIN, S_SPACING, S_OUTER, S_DF, S_G, S_D, S_DG = range(10)
# memory columns: following, side, followed obstacle + 1; mechanism 5: the last target
# reading, the last v_h and the periods since that reading
M_FOLLOW, M_SIDE, M_OBS, M_TX, M_TY, M_VX, M_VY, M_STALE = range(8)
GUARD_SWEEPS = 3     # mechanism 4's projection sweeps (keep_clear)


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
def across(xj, yj, nx, ny, pts, other, reach):
    """Mechanism 3: the distance from the robot at (xj, yj) to the nearest boundary point of
    another obstacle than ``other = (pts_obs, the followed one)`` on the far side of it from
    the followed wall (n̂ = (nx, ny) points away from the wall: the points with
    (p - h_j)·n̂ > 0), capped at ``reach``: the other side of a gap between two obstacles."""
    pts_obs, own = other
    best = reach
    for q in range(pts.shape[0]):
        if pts_obs[q] == own:
            continue
        dx, dy = pts[q, 0] - xj, pts[q, 1] - yj
        if dx * nx + dy * ny > 0.0:
            best = min(best, math.sqrt(dx * dx + dy * dy))
    return best


@njit(cache=True)
def dead_reckon(j, tx, ty, vhx, vhy, k, gamma, mem):
    """Mechanism 5: (t_1 estimate, v_h) for robot j. A period whose reading equals the last one
    exactly, with no v_h (a sensing dropout or the target out of range: the engine then
    hands the held estimate), after a reading that had a velocity, is a period with no new
    reading: the estimate moves on by the last v_h Γ per such period and v_h is kept. Any new
    reading is stored in ``mem`` and used as it is."""
    stale = (k > 0 and tx == mem[j, M_TX] and ty == mem[j, M_TY] and vhx == 0.0
             and vhy == 0.0 and (mem[j, M_VX] != 0.0 or mem[j, M_VY] != 0.0))
    if not stale:
        mem[j, M_TX], mem[j, M_TY], mem[j, M_VX], mem[j, M_VY] = tx, ty, vhx, vhy
        mem[j, M_STALE] = 0.0
        return tx, ty, vhx, vhy
    mem[j, M_STALE] += 1.0
    n = mem[j, M_STALE] * gamma
    return tx + n * mem[j, M_VX], ty + n * mem[j, M_VY], mem[j, M_VX], mem[j, M_VY]


@njit(cache=True)
def guard_ranges(r, v_m, gamma, margin):
    """Mechanism 4's ranges (L), each the distance the two bodies can close in one period Γ
    plus their radii plus Δ_g: a robot 2r + 2 v_m^H Γ + Δ_g (both move at up to v_m^H), a
    static boundary point r + v_m^H Γ + Δ_g (only the robot moves), a dynamic one
    r + 2 v_m^H Γ + Δ_g (its boundary taken no faster than v_m^H: Sec 4.6 asks less)."""
    return (2.0 * r + 2.0 * v_m * gamma + margin, r + v_m * gamma + margin,
            r + 2.0 * v_m * gamma + margin)


@njit(cache=True)
def _guard_one(v, hj, obj, d_g, zmin, push):
    """One object at ``obj`` = (ox, oy) within d_g of robot j at ``hj`` (else ``v`` as it is):
    with ``push`` > 0, v + push (d_g - d)/d_g n̂ (a push away, ``push`` at contact); with
    ``push`` = 0, v less its component toward it, v - min(0, v·n̂) n̂. n̂ = unit(h_j - o)."""
    vx, vy = v
    dx, dy = hj[0] - obj[0], hj[1] - obj[1]
    d = math.sqrt(dx * dx + dy * dy)
    if d >= d_g or d < zmin:
        return vx, vy
    nx, ny = dx / d, dy / d
    if push > 0.0:
        a = push * (d_g - d) / d_g
        return vx + a * nx, vy + a * ny
    c = vx * nx + vy * ny
    if c < 0.0:
        return vx - c * nx, vy - c * ny
    return vx, vy


@njit(cache=True)
def keep_clear(j, vx, vy, s, ranges, zmin, v_m):
    """Mechanism 4 for robot j, with the ranges of :func:`guard_ranges`. Sweep 0, over every
    robot still there (stopped and disabled ones too: they are obstacles now) and every
    static boundary point in range, one after another: the closing component toward it
    removed and a push away added (:func:`_guard_one`). In a crowd a later push can close on
    an earlier object, so up to ``GUARD_SWEEPS`` more sweeps only remove closing components
    (cyclic projections onto the half-planes v·n̂_o ≥ 0) until none is left. Moving boundary
    points come last, each with its push: a robot must back away from a boundary that moves
    in on it, even if that closes on something else. Then saturated at v_m^H."""
    pose = s.pose
    hj = (pose[j, 0], pose[j, 1])
    d_robot, d_static, d_dynamic = ranges
    for sweep in range(GUARD_SWEEPS + 1):
        push = v_m if sweep == 0 else 0.0
        bx, by = vx, vy
        for i in range(pose.shape[0]):
            if i != j and present(s.status, i):
                o = (pose[i, 0], pose[i, 1])
                vx, vy = _guard_one((vx, vy), hj, o, d_robot, zmin, 0.0)
                vx, vy = _guard_one((vx, vy), hj, o, d_robot, zmin, push)
        for q in range(s.pts.shape[0]):
            if s.pts_kind[q] != KIND_DYNAMIC:
                o = (s.pts[q, 0], s.pts[q, 1])
                vx, vy = _guard_one((vx, vy), hj, o, d_static, zmin, 0.0)
                vx, vy = _guard_one((vx, vy), hj, o, d_static, zmin, push)
        if sweep > 0 and vx == bx and vy == by:
            break
    for q in range(s.pts.shape[0]):
        if s.pts_kind[q] == KIND_DYNAMIC:
            o = (s.pts[q, 0], s.pts[q, 1])
            vx, vy = _guard_one((vx, vy), hj, o, d_dynamic, zmin, 0.0)
            vx, vy = _guard_one((vx, vy), hj, o, d_dynamic, zmin, v_m)
    return saturate(vx, vy, v_m)


@njit(cache=True)
def decide(j, s, S, mem):
    """svf-plus (module docstring) for robot j: (vx, vy, entered)."""
    P, pose = s.P, s.pose
    m = pose.shape[0]
    zmin, c_r, v_m = P[P_DISTANCE_CLAMP], P[P_HUNTING_RADIUS], P[P_ROBOT_MAX_SPEED]
    s_r = P[P_ROBOT_SENSING_RADIUS]
    tx, ty = s.tgt[j, 0], s.tgt[j, 1]
    vhx, vhy = s.vh[j, 0], s.vh[j, 1]
    if S[S_D] != 0.0:
        tx, ty, vhx, vhy = dead_reckon(j, tx, ty, vhx, vhy, s.k, P[P_GAMMA], mem)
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
            g = S[S_GAIN] / P[P_GAMMA] * radius * (ga - gb) / 2.0
            f_x += min(max(g, -v_m), v_m)
    vx = vhx + f_t * yx + f_x * xx
    vy = vhy + f_t * yy + f_x * xy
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
                # in a gap between two obstacles narrower than 2 d_f, keep to its middle
                # (else the tilt toward d_f pushes from wall to wall: the robot stalls)
                d_keep = min(d_f, 0.5 * (d_o + across(xj, yj, nx, ny, s.pts,
                                                      (s.pts_obs, s.pts_obs[q]), 2.0 * d_f)))
                vx, vy = following_velocity(nx, ny, mem[j, M_SIDE], d_o, d_keep, v_m,
                                            P[P_FOLLOWING_TILT_GAIN],
                                            P[P_FOLLOWING_MAX_TILT])
            elif d_o < 0.5 * d_f and inward > 0.0:
                vx, vy = vx + inward * nx, vy + inward * ny    # slide, never push in
    if S[S_G] != 0.0:
        vx, vy = keep_clear(j, vx, vy, s, guard_ranges(P[P_ROBOT_RADIUS], v_m, P[P_GAMMA],
                                                       S[S_DG]), zmin, v_m)
    if not (math.isfinite(vx) and math.isfinite(vy)):      # a backstop: never in range
        return 0.0, 0.0, 0
    return vx, vy, entered


def conditions(params, control_period, n_robots, values, obstacle_speeds=(), obstacle_names=()):
    """svf-plus's stability conditions (docs/svf-plus.md, "Stability conditions"), one
    :class:`~swarmhunt.model.stability.Condition` each: which of the paper's Sec 4 conditions
    still hold for it and the ones that replace them. What `swarmhunt check --strategy
    svf-plus` prints.

    params: a ``swarmhunt.params.Params`` (Tables 1-2). control_period: Γ, T, > 0.
    n_robots: m, >= 1. values: the strategy's resolved parameters (``strategies.resolve``).
    obstacle_speeds / obstacle_names: the moving obstacles' top boundary speeds (L/T) and names.
    """
    from ..model import stability as st

    p, g, m = params, float(control_period), int(n_robots)
    if not (math.isfinite(g) and g > 0.0):
        raise ValueError(f"control_period (Γ) = {control_period!r}: must be a finite number > 0")

    def f(x):
        return f"{x:.4g}"

    rows = []
    ub = st.theorem1_upper_bound(p.attraction_gain)
    ok = st.theorem1_holds(g, p.attraction_gain)
    rows.append(st.Condition(
        "Theorem 1 (unchanged)", f"0 < c_1 Γ < 2 (Γ < {ub:.3f})",
        f"c_1 Γ = {f(p.attraction_gain * g)}", ok,
        "the radial channel is eq (2) about R_j (f_gap and eq 9 act sideways only): the "
        "distance to the ring settles" if ok else
        "the distance to the ring overshoots and does not settle"))
    n_cap = max(int(TWO_PI * p.hunting_radius / values["ring_spacing"]), 1)
    n = min(m, n_cap) if values["outer_ring"] else m
    if not values["bearing_spacing"]:
        rows.append(st.Condition(
            "Theorems 2-3 (as SVF's)", "0 < Γ d_1 μ < 2", "bearing_spacing = 0", None,
            "with B off, eq 9 spaces the ring as in SVF; μ is SVF's, not checked here"))
    else:
        lam = max(2.0 - 2.0 * math.cos(TWO_PI * k / n) for k in range(n)) if n > 1 else 0.0
        x = values["gap_rate"] * lam
        ok = 0.0 < x < 4.0 or n == 1
        rows.append(st.Condition(
            "Theorems 2-3 replaced (bearing spacing)",
            f"0 < κ_b λ_max < 4 (λ_max = {f(lam)} for the {n} robots on the inner ring; "
            "κ_b < 1 is enough for every n)",
            f"κ_b = {f(values['gap_rate'])}", ok,
            "the bearing gaps on the ring settle evenly" if ok else
            "the bearing gaps may oscillate: lower κ_b"))
    if not p.robot_max_speed > p.prey_walk_speed:
        rows.append(st.Condition(
            "Theorem 4 (unchanged)", "needs v_m^H > v_o^T",
            f"v_m^H = {f(p.robot_max_speed)}, v_o^T = {f(p.prey_walk_speed)}", False,
            "the robots are no faster than the walking prey"))
    else:
        tt = st.theorem4(p.robot_max_turn_rate, p.robot_max_turn_accel, p.robot_max_speed,
                         p.robot_max_accel, p.prey_walk_speed)
        rows.append(st.Condition(
            "Theorem 4 (unchanged)", f"Γ > max(t_mit, t_mahv) = {tt.lower_limit:.3f}",
            f"Γ = {f(g)}", g > tt.lower_limit,
            "a property of the period motion and the prey, not of the law"))
    d_f = values["follow_distance"]
    sl = st.obstacle_speed_limit(g, p.robot_max_turn_rate, p.robot_max_turn_accel,
                                 p.robot_max_speed, p.robot_max_accel, d_f)
    if not values["tangent_follow"]:
        rows.append(st.Condition(
            "Section 4.6", "tangent_follow = 0", "-", None,
            "no barrier following: nothing bounds a moving obstacle's speed"))
    elif not obstacle_speeds:
        rows.append(st.Condition(
            "Section 4.6 (d_f for f_dis)", f"v_m^U = {f(sl.v_max)} with d_f = {f(d_f)}", "-",
            None, f"a robot following a moving boundary is safe if it moves no faster than "
                  f"{f(sl.v_max)}"))
    names = list(obstacle_names) or [str(i) for i in range(1, len(obstacle_speeds) + 1)]
    for name, s in zip(names, obstacle_speeds):
        ok = s <= sl.v_max
        rows.append(st.Condition(
            f"Section 4.6 obstacle {name} (d_f for f_dis)", f"speed ≤ v_m^U = {f(sl.v_max)}",
            f"speed = {f(s)}", ok, "slow enough to follow safely" if ok else
            "faster than v_m^U: a robot following it may be caught"))
    if m <= n_cap:
        ok, how = True, f"all {m} fit the inner ring: the paper's capture test"
    elif values["outer_ring"]:
        ok, how = True, (f"{m - n_cap} wait on c_r + Δ_out: capture is judged by enclosure "
                         "(docs/svf-plus.md)")
    else:
        ok, how = False, "more robots than the ring holds and outer_ring = 0: they crowd it"
    rows.append(st.Condition(
        "Section 4.7 replaced (ring capacity)",
        f"N_cap = ⌊2π c_r / d_ring⌋ = {n_cap} ≥ 3 for an enclosure", f"m = {m}",
        ok and n_cap >= 3, how if n_cap >= 3 else "d_ring > 2π c_r / 3: fewer than 3 fit"))
    d_g = guard_ranges(p.robot_radius, p.robot_max_speed, g, values["guard_margin"])[0]
    if not values["guard"]:
        rows.append(st.Condition(
            "guard (new)", "guard = 1", "guard = 0", False,
            "no guard: nothing in the law keeps robots from contact"))
    else:
        rows.append(st.Condition(
            "guard (new)", "d_g = 2r + 2 v_m^H Γ + Δ_g, Δ_g > 0",
            f"d_g = {f(d_g)} (Δ_g = {f(values['guard_margin'])})", True,
            "two robots closing head-on for one period are seen before they touch (one "
            "neighbour at a time: see docs/svf-plus.md for what this does not cover)"))
        ok = values["ring_spacing"] >= d_g
        rows.append(st.Condition(
            "guard silent on the ring (new)", "d_ring ≥ d_g",
            f"d_ring = {f(values['ring_spacing'])}", ok,
            "ring neighbours stay outside the guard" if ok else
            "the guard pushes settled ring neighbours apart: the ring may not settle"))
    return rows
