"""Exact planar geometry for obstacles: distances, inside tests, rigid motion (Numba).

Obstacles are stored flat (see ``obstacles.ObstacleSet``): each obstacle has a rigid motion
row (pivot x, y, velocity x, y, angular velocity ω) and one or more *parts*, each a chain of
vertices in body coordinates (relative to the pivot), closed (polygon) or open (polyline; a
point obstacle is a one-vertex part). At time t a body point b is at
pivot + v·t + R(ω·t)·b: positions always come from the exact motion, never from increments.
The kernels take the obstacles as one tuple ``geo`` = (verts, part_start, part_closed,
obs_part_start, motion), the first five fields of the engine's Geometry bundle.
"""

from __future__ import annotations

import math

from .. import _cache  # noqa: F401  (clears stale kernels first)
from numba import njit

# Columns of an obstacle's motion row.
M_PX, M_PY, M_VX, M_VY, M_OMEGA = range(5)


@njit(cache=True)
def body_to_world(bx, by, motion, o, t):
    """World position at time t (T) of body point (bx, by) of obstacle o."""
    a = motion[o, M_OMEGA] * t
    c, s = math.cos(a), math.sin(a)
    return (motion[o, M_PX] + motion[o, M_VX] * t + c * bx - s * by,
            motion[o, M_PY] + motion[o, M_VY] * t + s * bx + c * by)


@njit(cache=True)
def body_frame(motion, o, t):
    """Obstacle o's frame at time t: pivot (x, y) and cos, sin of its angle. A body point b is
    then at (x + c·bx - s·by, y + s·bx + c·by), the same numbers as ``body_to_world`` (one
    cos/sin for all of an obstacle's vertices; none for a static one)."""
    a = motion[o, M_OMEGA] * t
    c, s = 1.0, a                          # cos(±0) = 1, sin(±0) = ±0
    if a != 0.0:
        c, s = math.cos(a), math.sin(a)
    return motion[o, M_PX] + motion[o, M_VX] * t, motion[o, M_PY] + motion[o, M_VY] * t, c, s


@njit(cache=True)
def point_segment_distance(px, py, ax, ay, bx, by):
    """Distance (L) from point p to segment ab, and the nearest point (x, y) on ab."""
    dx, dy = bx - ax, by - ay
    den = dx * dx + dy * dy
    u = 0.0
    if den > 0.0:
        u = ((px - ax) * dx + (py - ay) * dy) / den
        u = min(1.0, max(0.0, u))
    qx, qy = ax + u * dx, ay + u * dy
    return math.sqrt((px - qx) ** 2 + (py - qy) ** 2), qx, qy


@njit(cache=True)
def _orient(ax, ay, bx, by, cx, cy):
    return (bx - ax) * (cy - ay) - (by - ay) * (cx - ax)


@njit(cache=True)
def segments_intersect(ax, ay, bx, by, cx, cy, dx, dy):
    """True when closed segments ab and cd share a point."""
    d1 = _orient(cx, cy, dx, dy, ax, ay)
    d2 = _orient(cx, cy, dx, dy, bx, by)
    d3 = _orient(ax, ay, bx, by, cx, cy)
    d4 = _orient(ax, ay, bx, by, dx, dy)
    if ((d1 > 0 and d2 < 0) or (d1 < 0 and d2 > 0)) and ((d3 > 0 and d4 < 0) or
                                                         (d3 < 0 and d4 > 0)):
        return True
    eps = 0.0
    if abs(d1) <= eps and point_segment_distance(ax, ay, cx, cy, dx, dy)[0] == 0.0:
        return True
    if abs(d2) <= eps and point_segment_distance(bx, by, cx, cy, dx, dy)[0] == 0.0:
        return True
    if abs(d3) <= eps and point_segment_distance(cx, cy, ax, ay, bx, by)[0] == 0.0:
        return True
    if abs(d4) <= eps and point_segment_distance(dx, dy, ax, ay, bx, by)[0] == 0.0:
        return True
    return False


@njit(cache=True)
def segment_segment_distance(ax, ay, bx, by, cx, cy, dx, dy):
    """Exact distance (L) between closed segments ab and cd (0 when they cross)."""
    if segments_intersect(ax, ay, bx, by, cx, cy, dx, dy):
        return 0.0
    d = point_segment_distance(ax, ay, cx, cy, dx, dy)[0]
    d = min(d, point_segment_distance(bx, by, cx, cy, dx, dy)[0])
    d = min(d, point_segment_distance(cx, cy, ax, ay, bx, by)[0])
    return min(d, point_segment_distance(dx, dy, ax, ay, bx, by)[0])


@njit(cache=True)
def part_distance(px, py, verts, part, motion, o, t):
    """Distance (L) from p to one part of obstacle o at time t, and the nearest point;
    negative distance (minus the distance to the boundary) when p is inside a closed part
    (polygon). ``part`` = (start, stop, closed): its vertex rows and whether it is closed."""
    start, stop, closed = part
    ox, oy, c, s = body_frame(motion, o, t)
    ax, ay = ox + c * verts[start, 0] - s * verts[start, 1], \
        oy + s * verts[start, 0] + c * verts[start, 1]
    best, qx, qy = math.sqrt((px - ax) ** 2 + (py - ay) ** 2), ax, ay
    inside = False
    n = stop - start
    last = stop if closed and n >= 3 else stop - 1
    for i in range(start, last):
        j = i + 1 if i + 1 < stop else start
        ax, ay = ox + c * verts[i, 0] - s * verts[i, 1], oy + s * verts[i, 0] + c * verts[i, 1]
        bx, by = ox + c * verts[j, 0] - s * verts[j, 1], oy + s * verts[j, 0] + c * verts[j, 1]
        d, x, y = point_segment_distance(px, py, ax, ay, bx, by)
        if d < best:
            best, qx, qy = d, x, y
        if closed and ((ay > py) != (by > py)):  # even-odd crossing test
            xc = ax + (py - ay) * (bx - ax) / (by - ay)
            if px < xc:
                inside = not inside
    if inside:
        best = -best
    return best, qx, qy


@njit(cache=True)
def obstacle_distance(px, py, o, geo, t):
    """Signed distance (L) from p to obstacle o of ``geo`` at time t (negative inside),
    nearest point."""
    verts, part_start, part_closed, obs_part_start, motion = geo
    best, bx, by = math.inf, px, py
    for q in range(obs_part_start[o], obs_part_start[o + 1]):
        d, x, y = part_distance(px, py, verts, (part_start[q], part_start[q + 1],
                                                part_closed[q] != 0), motion, o, t)
        if d < best:
            best, bx, by = d, x, y
    return best, bx, by


@njit(cache=True)
def path_obstacle_clearance_static(x0, y0, x1, y1, o, geo):
    """Exact minimum signed clearance (L) between the straight path x0y0→x1y1 and static
    obstacle o of ``geo``: segment-to-edge distances, negative if an end point lies inside a
    polygon.

    Bit for bit the minimum of every segment-to-edge distance and of ``part_distance`` at both
    ends, computed with less: an edge whose bounding box is farther from the path's box than
    the best so far (with a 1e-12 relative margin) cannot lower the minimum and is skipped;
    an end point outside a polygon is no closer to it than the path is (its distances to the
    edges are among the segment-to-edge terms), so ``part_distance`` is called only for an
    end point inside (one even-odd pass over the edges for both ends), and otherwise only its
    first term, the distance to the first vertex, is kept.
    """
    verts, part_start, part_closed, obs_part_start, motion = geo
    best = math.inf
    ox, oy, c, s = body_frame(motion, o, 0.0)
    lox, hix, loy, hiy = min(x0, x1), max(x0, x1), min(y0, y1), max(y0, y1)
    for q in range(obs_part_start[o], obs_part_start[o + 1]):
        start, stop = part_start[q], part_start[q + 1]
        closed = part_closed[q] != 0
        n = stop - start
        ax = ox + c * verts[start, 0] - s * verts[start, 1]
        ay = oy + s * verts[start, 0] + c * verts[start, 1]
        if n == 1:
            d = point_segment_distance(ax, ay, x0, y0, x1, y1)[0]
            best = min(best, d)
            continue
        v0x, v0y = ax, ay
        in0, in1 = False, False
        last = stop if closed and n >= 3 else stop - 1
        for i in range(start, last):
            j = i + 1 if i + 1 < stop else start
            ax = ox + c * verts[i, 0] - s * verts[i, 1]
            ay = oy + s * verts[i, 0] + c * verts[i, 1]
            bx = ox + c * verts[j, 0] - s * verts[j, 1]
            by = oy + s * verts[j, 0] + c * verts[j, 1]
            if closed:                     # even-odd crossing tests, as in part_distance
                if (ay > y0) != (by > y0) and x0 < ax + (y0 - ay) * (bx - ax) / (by - ay):
                    in0 = not in0
                if (ay > y1) != (by > y1) and x1 < ax + (y1 - ay) * (bx - ax) / (by - ay):
                    in1 = not in1
            gap = max(max(min(ax, bx) - hix, lox - max(ax, bx)),
                      max(min(ay, by) - hiy, loy - max(ay, by)))
            if gap > best + 1e-12 * best:
                continue
            best = min(best, segment_segment_distance(x0, y0, x1, y1, ax, ay, bx, by))
        if closed:
            for px, py, inside in ((x0, y0, in0), (x1, y1, in1)):
                if inside:
                    d = part_distance(px, py, verts, (start, stop, closed), motion, o,
                                      0.0)[0]
                else:
                    d = math.sqrt((px - v0x) ** 2 + (py - v0y) ** 2)
                best = min(best, d)
    return best
