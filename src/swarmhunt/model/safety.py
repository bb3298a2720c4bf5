"""The safety stage's geometry (issue 21): buffered Voronoi cells for the period's segment.

In a period a robot turns on the spot, then translates along ONE straight segment of length
travel(Γ - t_nj, v_jf, a_m^H) (eqs 12-13, 15-16; :mod:`.motion`). The stage keeps that segment
inside robot j's *buffered Voronoi cell* (Zhou et al., RA-L 2017) and outside a disc about
every sensed obstacle boundary point, by lowering v_jf only (docs/safety.md has the
guarantee, its assumptions and the proof):

- :func:`segment_limit`: the longest admissible translation D along the heading;
- :func:`cap_cruise_speed`: the largest v ≤ v_jf whose eq (13) travel stays within D;
- :func:`cell_polygon`: the buffered cell's vertices, for figures and tests;
- :func:`sampling_pad` and :func:`noise_margin`: the sampling bound h/2 and the margin that
  covers a bounded sensing error, for the caller's pad and checks.

Buffers. Robot i sensed by j (present, |p_i - p_j| ≤ s_r^H) at distance d gives the
half-plane (x - (p_i + p_j)/2)·n_ij ≤ -b_ij, n_ij = (p_i - p_j)/d, with b_ij = min(β, d/2)
and β = radius + margin/2. Robot i, running the same stage, keeps to
(x - (p_i + p_j)/2)·n_ij ≥ b_ij, so the two are ≥ 2 b_ij = min(2 radius + margin, d) apart at
every instant. b_ij = d/2 < β (a robot already inside the buffer) lets only moves that do not
go deeper: u·n_ij ≤ 0. Coincident robots (d ≤ COINCIDENT) have no n_ij: the robot stops.
An obstacle boundary point q sensed by j gives the disc |x - q| ≥ radius + margin + pad[q]
(pad: the caller's growth for the point's travel in the period plus the sampling bound,
:func:`sampling_pad`); a robot already inside a disc may only move away (u·(q - p_j) ≤ 0).
"""

from __future__ import annotations

import math

import numpy as np
from .. import _cache  # noqa: F401  (clears stale kernels first)
from numba import njit

from .motion import travel

# Two robots nearer than this (L) are coincident: no direction separates them, both stop.
COINCIDENT = 1e-12
# sample_chain spaces points at most h·(1 + SAMPLING_SLACK) apart (its ceil(ℓ/h - 1e-9)).
SAMPLING_SLACK = 1e-9


def sampling_pad(resolution: float) -> float:
    """The sampling bound (L): every point of an obstacle's boundary lies within this distance
    of one of its samples taken every ``resolution`` = h L by ``world.obstacles.sample_chain``,
    corners included: h/2·(1 + 1e-9) (docs/safety.md, "The sampling bound")."""
    return 0.5 * resolution * (1.0 + SAMPLING_SLACK)


def noise_margin(eps: float, reach: float, radius: float) -> float:
    """The margin (L) that keeps two robots ≥ 2·radius apart when each senses the other's
    position with an error of at most ``eps`` (L; its own position exact) and each moves at
    most ``reach`` (L, v_m^H·Γ) in a period: 3ε + (2·reach + ε)·ε/(2·radius), for pairs that
    start ≥ 2·radius + margin apart (docs/safety.md, "Bounded sensing noise")."""
    return 3.0 * eps + (2.0 * reach + eps) * eps / (2.0 * radius)


@njit(cache=True)
def segment_limit(j, robots, heading, points, sizes, reach=math.inf):
    """The longest translation D (L, ≥ 0; inf when nothing constrains) of robot j from
    (pose[j, 0], pose[j, 1]) along the unit heading ``heading`` = (hx, hy) that keeps the
    whole segment in

    (a) j's buffered Voronoi cell: (x - (p_i + p_j)/2)·n_ij ≤ -min(radius + margin/2, d/2)
        for every other robot i with present[i] != 0 and d = |p_i - p_j| ≤ s_r (L);
    (b) outside the disc of radius radius + margin + pad[q] (L) about every obstacle boundary
        point q of pts (n, 2) with |q - p_j| ≤ s_r (pad (n,) ≥ 0: the point's travel in the
        period plus the sampling bound).

    ``robots`` = (pose, present): pose (m, 3) the robot poses, present (m,) nonzero for
    robots that are there (stopped or disabled robots included, vanished ones not);
    ``points`` = (pts, pad); ``sizes`` = (s_r, radius, margin) (L). ``reach`` (L): the
    result is exact whenever it is below reach, and otherwise some value ≥ reach (pass the
    travel the plan wants: the robots and points that cannot bind within it are skipped on
    one comparison, which is most of them; the speed cap's result is the same either way).
    A robot coincident with another (d ≤ COINCIDENT) gets 0; one already inside a
    half-plane's buffer gets 0 for a heading into it (u·n_ij > 0) and no limit from it
    otherwise; inside a disc, 0 for a heading toward its centre (u·(q - p_j) > 0), no limit
    from it otherwise. Every division has a positive denominator; the result is never NaN.
    """
    pose, present = robots
    hx, hy = heading
    pts, pad = points
    s_r, radius, margin = sizes
    m = pose.shape[0]
    xj, yj = pose[j, 0], pose[j, 1]
    beta = radius + 0.5 * margin
    far = s_r * s_r * (1.0 + 1e-10)          # skip the square root of what is surely out
    # beyond reach: robots whose plane, points whose disc is surely (1e-9) farther than reach
    rob_reach = 4.0 * (reach + beta) * (reach + beta) * (1.0 + 1e-9)
    best = math.inf
    for i in range(m):
        if i == j or present[i] == 0:
            continue
        dx, dy = pose[i, 0] - xj, pose[i, 1] - yj
        dsq = dx * dx + dy * dy
        if dsq > far or dsq > rob_reach:
            continue                          # not sensed, or its plane is beyond reach
        d = math.sqrt(dsq)
        if d > s_r:
            continue
        if d <= COINCIDENT:
            return 0.0
        un = (hx * dx + hy * dy) / d          # u·n_ij
        if un <= 0.0:
            continue                          # moving along or away from the plane
        slack = 0.5 * d - beta                # distance from p_j to the buffered plane
        if slack <= 0.0:
            return 0.0                        # inside the buffer and heading deeper
        best = min(best, slack / un)
    near = s_r * s_r * (1.0 - 1e-10)         # ... and of what is surely in
    for q in range(pts.shape[0]):             # cheapest rejections first: no square root
        wx, wy = xj - pts[q, 0], yj - pts[q, 1]
        c = wx * wx + wy * wy
        big_r = radius + margin + pad[q]
        if c > far or c > (reach + big_r) * (reach + big_r) * (1.0 + 1e-9):
            continue                          # not sensed, or its disc is beyond reach
        b = hx * wx + hy * wy                 # u·(p_j - q): ≥ 0 moves away
        if b >= 0.0:
            continue
        gap = c - big_r * big_r               # > 0 outside the disc
        disc = b * b - gap
        if gap > 0.0 and disc < 0.0:
            continue                          # outside, and the line misses the disc
        if c > near and math.sqrt(c) > s_r:
            continue                          # not sensed
        if gap <= 0.0:
            return 0.0                        # inside the disc and heading toward q
        # the first root, -b - sqrt(disc), written without cancelling
        best = min(best, gap / (math.sqrt(disc) - b))
    return best


@njit(cache=True)
def cap_cruise_speed(v_f, tau, a_m, d_max):
    """The largest v in [0, v_f] (L/T) with travel(tau, v, a_m) ≤ d_max (L), eq (13).

    tau = Γ - t_nj (T) is the time left to translate, a_m = a_m^H (L/T², > 0). v_f itself,
    unchanged bit for bit, when its travel already fits. Otherwise the inverse of eq (13) on
    its cruising branch, v τ - v²/(2 a_m) = d_max, v = 2 a_m d / (a_m τ + sqrt(a_m² τ² -
    2 a_m d)) (the smaller root, without cancellation), then lowered ulp by ulp while rounding
    leaves the travel above d_max (at most 8 ulps; where that is not enough, near the flat top
    of the travel, by bisection to adjacent floats). The travel is increasing in v up to
    v = a_m τ, where it reaches its largest a_m τ²/2; a v_f whose travel exceeds d_max makes
    d_max < a_m τ²/2.
    """
    if not travel(tau, v_f, a_m) > d_max:
        return v_f
    if not d_max > 0.0:
        return 0.0
    at = a_m * tau
    disc = at * at - 2.0 * a_m * d_max
    v = min(2.0 * a_m * d_max / (at + math.sqrt(max(disc, 0.0))), v_f)
    for _ in range(8):
        if not travel(tau, v, a_m) > d_max:
            return v
        v = np.nextafter(v, 0.0)
    # near the top, v ≈ a_m τ, the travel is flat in v (it falls by (a_m τ - v)²/(2 a_m)) and
    # ulps do not get there: bisect [0, v] (travel(τ, 0) = 0 fits) down to adjacent floats
    lo, hi = 0.0, v
    for _ in range(2200):
        mid = 0.5 * (lo + hi)
        if mid <= lo or mid >= hi:
            break
        if travel(tau, mid, a_m) > d_max:
            hi = mid
        else:
            lo = mid
    return lo


def cell_polygon(j, pose, present, s_r, radius, margin, box):
    """Vertices (k, 2), counter-clockwise, of robot j's buffered Voronoi cell clipped to
    ``box`` = (xmin, ymin, xmax, ymax) (L): the intersection of the half-planes
    :func:`segment_limit` keeps to, (a) only (pure NumPy, for figures and tests).

    A robot coincident with another has the one-point cell [p_j]; an empty clip (p_j outside
    ``box``) gives shape (0, 2).
    """
    pose = np.asarray(pose, dtype=float)
    x0, y0, x1, y1 = (float(v) for v in box)
    poly = np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1]], dtype=float)
    pj = pose[j, :2]
    beta = radius + 0.5 * margin
    for i in range(len(pose)):
        if i == j or present[i] == 0:
            continue
        delta = pose[i, :2] - pj
        d = math.sqrt(float(delta @ delta))
        if d > s_r:
            continue
        if d <= COINCIDENT:
            return pj[None, :].copy()
        n = delta / d
        # keep (x - p_j)·n ≤ d/2 - min(β, d/2)
        poly = _clip(poly, n, 0.5 * d - min(beta, 0.5 * d) + float(pj @ n))
        if len(poly) == 0:
            break
    return poly


def _clip(poly, n, c):
    """Sutherland-Hodgman: the part of convex polygon ``poly`` with x·n ≤ c."""
    out = []
    k = len(poly)
    for a in range(k):
        p, q = poly[a], poly[(a + 1) % k]
        fp, fq = float(p @ n) - c, float(q @ n) - c
        if fp <= 0.0:
            out.append(p)
        if (fp < 0.0 < fq) or (fq < 0.0 < fp):
            out.append(p + (fp / (fp - fq)) * (q - p))
    return np.array(out, dtype=float).reshape(-1, 2)
