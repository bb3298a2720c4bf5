"""Closed-form stop-rotate-translate period motion, eqs (12)-(13) and (15)-(16).

Each control period Γ starts from rest. The robot first turns toward θ_je (ω accelerates at
ω_am^H up to ω_m^H, then coasts; it stops turning the instant it reaches θ_je), then
translates (v accelerates at a_m^H up to v_jf, then holds). A period is summarised by a
*plan* of three numbers: the signed angle turned, the time spent turning and the cruise speed
v_jf (0 when the robot only turns). :func:`pose_at` gives the exact pose at any instant of the
period from the start pose and the plan: no numerical integration anywhere.
"""

from __future__ import annotations

import math

import numpy as np
from .. import _cache  # noqa: F401  (clears stale kernels first)
from numba import njit

from .forces import dagl


@njit(cache=True)
def turn_time(dtheta, w_m, w_am):
    """Eq (15): time t_nj to turn by |dtheta| (rad) from rest.

    w_m = ω_m^H (rad/T, > 0), w_am = ω_am^H (rad/T², > 0). t_nj1 = ω_m/ω_am is the time to
    reach ω_m; the angle covered meanwhile is ω_am t_nj1²/2. Longer turns coast at ω_m for
    t_nj2 = (|Δθ| - ω_am t_nj1²/2)/ω_m; shorter ones take sqrt(2|Δθ|/ω_am).
    """
    a = abs(dtheta)
    t1 = w_m / w_am
    a1 = 0.5 * w_am * t1 * t1
    if a >= a1:
        return t1 + (a - a1) / w_m
    return math.sqrt(2.0 * a / w_am)


@njit(cache=True)
def turned_angle(t, w_m, w_am):
    """Eq (12): unsigned angle (rad) turned after time t (T, ≥ 0) from rest at full effort."""
    t1 = w_m / w_am
    if t <= t1:
        return 0.5 * w_am * t * t
    return 0.5 * w_am * t1 * t1 + w_m * (t - t1)


@njit(cache=True)
def cruise_speed(speed, gamma, t_n, v_m, a_m):
    """Eq (16): the cruise speed v_jf for a desired speed |v_je| (L/T, ≥ 0).

    Γ_mj = Γ - t_nj is the time left to translate. v_jc is the speed that, accelerating from
    rest at a_m = a_m^H (L/T², > 0) and then holding, covers |v_je|·Γ within Γ_mj:
    v_jc = (Γ_mj - sqrt(Γ_mj² - 2|v_je|Γ/a_m))·a_m; when the square root is of a negative
    number v_jc = v_m^H; v_jf = min(v_jc, v_m^H). Caller guarantees Γ > t_nj.
    """
    gm = gamma - t_n
    disc = gm * gm - 2.0 * speed * gamma / a_m
    if disc >= 0.0:
        vc = (gm - math.sqrt(disc)) * a_m
    else:
        vc = v_m
    if vc > v_m:
        vc = v_m
    return vc


@njit(cache=True)
def travel(tau, v_f, a_m):
    """Distance (L) covered tau (T, ≥ 0) after the translation starts, eq (13)."""
    if v_f <= 0.0 or tau <= 0.0:
        return 0.0
    ta = v_f / a_m
    if tau <= ta:
        return 0.5 * a_m * tau * tau
    return 0.5 * v_f * ta + v_f * (tau - ta)


@njit(cache=True)
def plan_period(theta_bef, theta_e, speed, gamma, kin, v_m, zero_speed):
    """Eqs (12)/(13), (15), (16): plan one period toward heading theta_e at speed |v_je|.

    ``kin`` = (a_m^H, ω_m^H, ω_am^H), the kinematic limits (L/T², rad/T, rad/T²); v_m = v_m^H
    (L/T). Returns (turn, t_turn, v_f): the signed angle turned (rad), the turning time (T)
    and the cruise speed (L/T). When Γ ≤ t_nj the robot only turns, by as much as Γ allows
    (12), and v_f = 0. A zero desired speed (|v_je| ≤ zero_speed, the ``zero_speed`` reading
    knob, L/T) means no turn and no move.
    """
    a_m, w_m, w_am = kin
    if speed <= zero_speed:
        return 0.0, 0.0, 0.0
    d = dagl(theta_e - theta_bef)
    t_n = turn_time(d, w_m, w_am)
    if gamma <= t_n:
        a = turned_angle(gamma, w_m, w_am)
        if a > abs(d):
            a = abs(d)
        return math.copysign(a, d), gamma, 0.0
    return d, t_n, cruise_speed(speed, gamma, t_n, v_m, a_m)


@njit(cache=True)
def pose_at(start, plan, kin, t):
    """Exact pose (x, y, θ) at time t ∈ [0, Γ] into a period: ``start`` = (x0, y0, θ0) the
    pose at its start (L, L, rad), ``plan`` = (turn, t_turn, v_f) (a tuple, or a plan row:
    its first three entries), ``kin`` = (a_m^H, ω_m^H, ω_am^H)."""
    x0, y0, th0 = start[0], start[1], start[2]
    turn, t_turn, v_f = plan[0], plan[1], plan[2]
    a_m, w_m, w_am = kin
    if t <= t_turn:
        a = turned_angle(t, w_m, w_am)
        if a > abs(turn):
            a = abs(turn)
        return x0, y0, th0 + math.copysign(a, turn)
    th = th0 + turn
    s = travel(t - t_turn, v_f, a_m)
    return x0 + s * math.cos(th), y0 + s * math.sin(th), th


def poses_at(start, plan, t, params):
    """Vectorised :func:`pose_at` for drawing: start (..., 3), plan (..., 3), t (T) a scalar
    or an array broadcastable to start's leading shape. ``params`` is a
    :class:`~swarmhunt.params.Params`. Returns an array shaped like ``start``.
    """
    start = np.asarray(start, dtype=float)
    shape = np.broadcast_shapes(start.shape, np.shape(plan))
    s = np.broadcast_to(start, shape).reshape(-1, 3)
    p = np.broadcast_to(np.asarray(plan, dtype=float), shape).reshape(-1, 3)
    ts = np.broadcast_to(np.asarray(t, dtype=float), shape[:-1]).reshape(-1)
    out = np.empty((s.shape[0], 3))
    kin = (float(params.robot_max_accel), float(params.robot_max_turn_rate),
           float(params.robot_max_turn_accel))
    for i in range(s.shape[0]):
        out[i] = pose_at((s[i, 0], s[i, 1], s[i, 2]), (p[i, 0], p[i, 1], p[i, 2]), kin,
                         float(ts[i]))
    return out.reshape(shape)


@njit(cache=True)
def _quartic_min_on(c0, c1, c2, c3, c4, L):
    """Minimum of f(τ) = c0 + c1 τ + ... + c4 τ⁴ over τ ∈ [0, L] (exact: roots of f')."""
    best = min(c0, c0 + L * (c1 + L * (c2 + L * (c3 + L * c4))))
    # f'(τ) = c1 + 2 c2 τ + 3 c3 τ² + 4 c4 τ³; solve in s = τ/L ∈ [0, 1]
    n, r0, r1, r2 = _cubic_roots(4.0 * c4 * L ** 3, 3.0 * c3 * L ** 2, 2.0 * c2 * L, c1)
    for i in range(n):
        s = r0 if i == 0 else (r1 if i == 1 else r2)
        if 0.0 < s < 1.0:
            tau = s * L
            f = c0 + tau * (c1 + tau * (c2 + tau * (c3 + tau * c4)))
            if f < best:
                best = f
    return best


@njit(cache=True)
def _polish(a, b, c, d, s):
    for _ in range(2):  # two Newton steps on the original polynomial
        f = ((a * s + b) * s + c) * s + d
        g = (3.0 * a * s + 2.0 * b) * s + c
        if g != 0.0:
            s -= f / g
    return s


@njit(cache=True)
def _cubic_roots(a, b, c, d):
    """Real roots of a s³ + b s² + c s + d = 0: (count ≤ 3, r0, r1, r2)."""
    scale = max(max(abs(a), abs(b)), max(abs(c), abs(d)))
    if scale == 0.0:
        return 0, 0.0, 0.0, 0.0
    a, b, c, d = a / scale, b / scale, c / scale, d / scale
    if abs(a) < 1e-12:
        if abs(b) < 1e-12:
            if abs(c) < 1e-15:
                return 0, 0.0, 0.0, 0.0
            return 1, -d / c, 0.0, 0.0
        disc = c * c - 4.0 * b * d
        if disc < 0.0:
            return 0, 0.0, 0.0, 0.0
        sq = math.sqrt(disc)
        return 2, (-c + sq) / (2.0 * b), (-c - sq) / (2.0 * b), 0.0
    p, q, r = b / a, c / a, d / a
    pp = q - p * p / 3.0
    qq = 2.0 * p ** 3 / 27.0 - p * q / 3.0 + r
    disc = (qq / 2.0) ** 2 + (pp / 3.0) ** 3
    if disc > 0.0:
        sq = math.sqrt(disc)
        u = -qq / 2.0 + sq
        v = -qq / 2.0 - sq
        r0 = math.copysign(abs(u) ** (1.0 / 3.0), u) + \
            math.copysign(abs(v) ** (1.0 / 3.0), v) - p / 3.0
        return 1, _polish(a, b, c, d, r0), 0.0, 0.0
    if pp == 0.0:
        return 1, _polish(a, b, c, d, -p / 3.0), 0.0, 0.0
    m = 2.0 * math.sqrt(-pp / 3.0)
    arg = min(1.0, max(-1.0, 3.0 * qq / (pp * m)))
    th = math.acos(arg) / 3.0
    r0 = m * math.cos(th) - p / 3.0
    r1 = m * math.cos(th - 2.0 * math.pi / 3.0) - p / 3.0
    r2 = m * math.cos(th - 4.0 * math.pi / 3.0) - p / 3.0
    return 3, _polish(a, b, c, d, r0), _polish(a, b, c, d, r1), _polish(a, b, c, d, r2)


@njit(cache=True)
def _phase_poly(r, a_m, t, t_mid):
    """Position as p0 + p1 τ + p2 τ² (τ = time after t) in the motion phase holding at t_mid
    of a robot ``r`` = (x0, y0, c, s, t_turn, v_f) (:func:`min_distance_cs`'s tuple; (c, s)
    the cosine and sine of the heading after the turn).

    The phase (rest, accelerating, cruising) is read at the interval's midpoint t_mid, so a
    breakpoint rounded a hair off never extrapolates the wrong phase over the interval.
    """
    x0, y0, c, s, t_turn, v_f = r
    if t_mid < t_turn or v_f <= 0.0:
        return x0, y0, 0.0, 0.0, 0.0, 0.0
    tau0 = max(t - t_turn, 0.0)
    d0 = travel(tau0, v_f, a_m)
    if t_mid - t_turn < v_f / a_m:  # accelerating: d = a/2 (tau0 + τ)²
        d0 = 0.5 * a_m * tau0 * tau0
        d1 = a_m * tau0
        d2 = 0.5 * a_m
    else:
        d1 = v_f
        d2 = 0.0
    return x0 + d0 * c, y0 + d0 * s, d1 * c, d1 * s, d2 * c, d2 * s


@njit(cache=True)
def _piece_min(ri, rj, a_m, t0, t1, cutoff):
    """Minimum squared distance of two robots over [t0, t1] (one motion phase each): exact
    whenever it can be below ``cutoff`` (L); otherwise the smaller end value, itself ≥ cutoff.
    ri, rj: each robot as (x, y, cos, sin, t, v) (:func:`min_distance_cs`).

    The relative position is A + Bτ + Cτ². A piece whose ends and largest relative speed
    (|B| + 2|C|L) keep it above the cutoff is not solved; with C = 0 the minimum of the
    quadratic is closed form; otherwise the quartic's derivative is solved (cubic).
    """
    tm = 0.5 * (t0 + t1)
    L = t1 - t0
    ax, ay, bx, by, cx, cy = _phase_poly(ri, a_m, t0, tm)
    ex, ey, fx, fy, gx, gy = _phase_poly(rj, a_m, t0, tm)
    A0, A1 = ax - ex, ay - ey
    B0, B1 = bx - fx, by - fy
    C0, C1 = cx - gx, cy - gy
    f0 = A0 * A0 + A1 * A1
    e0, e1 = A0 + L * (B0 + L * C0), A1 + L * (B1 + L * C1)
    fL = e0 * e0 + e1 * e1
    ends = min(f0, fL)
    if L <= 0.0:
        return f0
    speed = math.sqrt(B0 * B0 + B1 * B1) + 2.0 * L * math.sqrt(C0 * C0 + C1 * C1)
    if 0.5 * (math.sqrt(f0) + math.sqrt(fL)) - 0.5 * speed * L >= cutoff:
        return ends
    c1 = 2.0 * (A0 * B0 + A1 * B1)
    c2 = B0 * B0 + B1 * B1 + 2.0 * (A0 * C0 + A1 * C1)
    if C0 == 0.0 and C1 == 0.0:          # both robots still or cruising: a quadratic
        if c2 > 0.0:
            tau = -c1 / (2.0 * c2)
            if 0.0 < tau < L:
                return min(ends, f0 + tau * (c1 + tau * c2))
        return ends
    return _quartic_min_on(f0, c1, c2, 2.0 * (B0 * C0 + B1 * C1), C0 * C0 + C1 * C1, L)


@njit(cache=True)
def min_distance_in_period(ri, rj, gamma, a_m, cutoff=math.inf):
    """Exact minimum distance (L) between two robots over one period, eqs (12)-(13).

    Each robot is (x, y, θ, plan): its start pose and its plan (turn, t_turn, v_f), a tuple
    or a plan row. Each robot's
    position is piecewise polynomial of degree ≤ 2 in time (rest, acceleration, cruise); on
    each common piece the squared distance is a quartic minimised exactly through the real
    roots of its derivative. With a ``cutoff`` the result is exact whenever it is below the
    cutoff, and otherwise some distance the pair really has in the period (≥ cutoff).
    """
    xi, yi, thi, pi = ri
    xj, yj, thj, pj = rj
    return min_distance_cs((xi, yi, math.cos(thi + pi[0]), math.sin(thi + pi[0]), pi[1], pi[2]),
                           (xj, yj, math.cos(thj + pj[0]), math.sin(thj + pj[0]), pj[1], pj[2]),
                           gamma, a_m, cutoff)


@njit(cache=True)
def min_distance_cs(ri, rj, gamma, a_m, cutoff):
    """:func:`min_distance_in_period` with each robot given as a tuple (x, y, cos, sin, t, v):
    its start position (L), the cosine and sine of its heading after its turn (computed once
    per robot and period by the engine), its turning time t (T) and cruise speed v (L/T):
    scalars, not a plan row, because an array argument costs two atomic reference-count
    updates per call (docs/performance.md). gamma: Γ (T); a_m: a_m^H (L/T²); cutoff (L)."""
    ti, vi, tj, vj = ri[4], ri[5], rj[4], rj[5]
    a0 = min(max(ti, 0.0), gamma)
    a1 = min(ti + (vi / a_m if vi > 0 else 0.0), gamma)
    b0 = min(max(tj, 0.0), gamma)
    b1 = min(tj + (vj / a_m if vj > 0 else 0.0), gamma)
    # merge the two sorted pairs of breakpoints: s0 ≤ s1 ≤ s2 ≤ s3
    s0, s3 = min(a0, b0), max(a1, b1)
    u, v = max(a0, b0), min(a1, b1)
    s1, s2 = min(u, v), max(u, v)
    best = _piece_min(ri, rj, a_m, 0.0, s0, cutoff)
    lo = s0
    for hi in (s1, s2, s3, gamma):
        if hi > lo:
            best = min(best, _piece_min(ri, rj, a_m, lo, hi, cutoff))
            lo = hi
    return math.sqrt(max(best, 0.0))
