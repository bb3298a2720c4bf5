"""Sensing, Sec 3.1: each robot's two nearest objects within s_r^H; the prey's threats.

Objects are the other robots and the sensed obstacle boundary points (sampled at a fixed
resolution, READING-NOTES; the obstacles issue fills the point arrays, which may be empty).
A neighbour id is the robot index ``i < m`` or ``m + p`` for boundary point ``p``; -1 means
nothing sensed. Ties in distance go to the lower id, so sensing is deterministic.
"""

from __future__ import annotations

import math

from .. import _cache  # noqa: F401  (clears stale kernels first)
from numba import njit

# Kinds of objects, k' of Table 2 (0 = nothing sensed).
KIND_NONE = 0
KIND_ROBOT = 1
KIND_STATIC = 2
KIND_DYNAMIC = 3


@njit(cache=True)
def _far_sq(d1, s_r):
    """A bound on squared distances: an object with dx² + dy² above it is, after the square
    root, certainly farther than min(d1, s_r) (L), strictly, so the searches skip its square
    root and comparisons and still pick exactly what they would with them (the margin 1e-10
    covers the roundings of the square, the bound and the root; below 1e-150 L, where squares
    lose precision, nothing is skipped)."""
    b = min(d1, s_r)
    return b * b * (1.0 + 1e-10) if b > 1e-150 else math.inf


@njit(cache=True)
def nearest_two(j, pose, pts, pts_kind, s_r, nbr, nbr_dist, gone=None):
    """Sec 3.1: ids and distances of robot j's two nearest objects within s_r (L, > 0).

    pose: (m, 3) robot poses; pts: (n, 2) obstacle boundary points; pts_kind: (n,) k'.
    Writes nbr[j, 0:2] (ids, -1 if none) and nbr_dist[j, 0:2] (inf if none), nearest first.
    Brute force over all objects: O(m + n) per robot. gone: optional (m,) flags of robots that
    are not there to sense (lost by a ``vanish`` fault; None: every robot is there).
    """
    m = pose.shape[0]
    xj, yj = pose[j, 0], pose[j, 1]
    i0, i1 = -1, -1
    d0, d1 = math.inf, math.inf
    far = _far_sq(d1, s_r)
    for i in range(m + pts.shape[0]):
        if i == j or (gone is not None and i < m and gone[i] != 0):
            continue
        if i < m:
            dx, dy = pose[i, 0] - xj, pose[i, 1] - yj
        else:
            dx, dy = pts[i - m, 0] - xj, pts[i - m, 1] - yj
        dsq = dx * dx + dy * dy
        if dsq > far:
            continue
        d = math.sqrt(dsq)
        if d > s_r:
            continue
        if d < d0:
            i1, d1 = i0, d0
            i0, d0 = i, d
            far = _far_sq(d1, s_r)
        elif d < d1:
            i1, d1 = i, d
            far = _far_sq(d1, s_r)
    nbr[j, 0], nbr[j, 1] = i0, i1
    nbr_dist[j, 0], nbr_dist[j, 1] = d0, d1


@njit(cache=True)
def object_position(i, pose, pts):
    """Position (x, y) of the object with id i (robot or boundary point)."""
    m = pose.shape[0]
    if i < m:
        return pose[i, 0], pose[i, 1]
    return pts[i - m, 0], pts[i - m, 1]


@njit(cache=True)
def object_kind(i, m, pts_kind):
    """k' of the object with id i: 1 robot, 2 static, 3 dynamic obstacle, 0 none."""
    if i < 0:
        return KIND_NONE
    if i < m:
        return KIND_ROBOT
    return pts_kind[i - m]


# --- uniform grid (counting sort) for large worlds ----------------------------------------
# Worlds with at least this many objects (robots + boundary points) and this many robots use
# the grid; it returns exactly what the brute-force search returns (same distances, ties to
# the lower id). Building it costs ~7.5 ns an object and a brute-force pair ~1 ns, so a few
# robots among many boundary points sense faster without it: with robots spread at random
# the two cost the same at about 8 robots, from 250 to 5,000 points; paper-sim2's 8 robots,
# gathered near the prey among 524 points, sense 1.7x faster without (docs/performance.md).
GRID_MIN_OBJECTS = 256
GRID_MIN_ROBOTS = 10


@njit(cache=True)
def uses_grid(m, n_all):
    """Whether a world of ``m`` robots and ``n_all`` objects (robots + boundary points)
    senses and searches robot pairs through the grid."""
    return n_all >= GRID_MIN_OBJECTS and m >= GRID_MIN_ROBOTS


@njit(cache=True)
def build_grid(pose, pts, cell_start, items, cell_of, cell_xy):
    """Bucket every object (robots, then boundary points) into a uniform grid by counting
    sort. ``cell_start`` must hold at least 4·n + 17 entries, ``items``/``cell_of`` n and
    ``cell_xy`` (n, 2): the objects' positions in cell order, so searches read memory in
    sequence.

    Returns (x0, y0, h, nx, ny): grid origin, cell size (L) and shape. The cell size is about
    the mean spacing of the objects (so a cell holds one or two of them), enlarged if needed
    so that nx·ny ≤ 4·n + 16. O(n).
    """
    m = pose.shape[0]
    n = m + pts.shape[0]
    x0, y0, x1, y1 = math.inf, math.inf, -math.inf, -math.inf
    for i in range(n):
        x, y = (pose[i, 0], pose[i, 1]) if i < m else (pts[i - m, 0], pts[i - m, 1])
        x0, y0, x1, y1 = min(x0, x), min(y0, y), max(x1, x), max(y1, y)
    w, hgt = max(x1 - x0, 1e-9), max(y1 - y0, 1e-9)
    h = max(math.sqrt(w * hgt / n), 1e-6)
    while True:
        nx = int(w / h) + 1
        ny = int(hgt / h) + 1
        if nx * ny <= 4 * n + 16:
            break
        h *= 1.5
    nc = nx * ny
    for c in range(nc + 1):
        cell_start[c] = 0
    for i in range(n):
        x, y = (pose[i, 0], pose[i, 1]) if i < m else (pts[i - m, 0], pts[i - m, 1])
        c = min(int((x - x0) / h), nx - 1) + nx * min(int((y - y0) / h), ny - 1)
        cell_of[i] = c
        cell_start[c + 1] += 1
    for c in range(nc):
        cell_start[c + 1] += cell_start[c]
    fill = cell_start[:nc].copy()
    for i in range(n):          # ascending ids within each cell
        c = cell_of[i]
        q = fill[c]
        items[q] = i
        if i < m:
            cell_xy[q, 0], cell_xy[q, 1] = pose[i, 0], pose[i, 1]
        else:
            cell_xy[q, 0], cell_xy[q, 1] = pts[i - m, 0], pts[i - m, 1]
        fill[c] = q + 1
    return x0, y0, h, nx, ny


@njit(cache=True)
def nearest_two_grid(j, pose, s_r, grid, cells, out, gone=None):
    """:func:`nearest_two` through the grid: rings of cells around robot j are searched
    outward until no unsearched cell can hold an object nearer than the second found.
    ``grid`` = (x0, y0, h, nx, ny) and ``cells`` = (cell_start, items, cell_xy) as
    :func:`build_grid` gives and fills them; ``out`` = (nbr, nbr_dist), robot j's rows
    written."""
    x0, y0, h, nx, ny = grid
    cell_start, items, cell_xy = cells
    nbr, nbr_dist = out
    m = pose.shape[0]
    xj, yj = pose[j, 0], pose[j, 1]
    cx = min(int((xj - x0) / h), nx - 1)
    cy = min(int((yj - y0) / h), ny - 1)
    i0, i1 = -1, -1
    d0, d1 = math.inf, math.inf
    far = _far_sq(d1, s_r)
    r = 0
    rmax = max(max(cx, nx - 1 - cx), max(cy, ny - 1 - cy))
    while r <= rmax:
        for gy in range(cy - r, cy + r + 1):
            if gy < 0 or gy >= ny:
                continue
            edge = gy == cy - r or gy == cy + r
            step = 1 if edge else 2 * r
            gx = cx - r
            while gx <= cx + r:
                if 0 <= gx < nx:
                    c = gx + nx * gy
                    for q in range(cell_start[c], cell_start[c + 1]):
                        i = items[q]
                        if i == j or (gone is not None and i < m and gone[i] != 0):
                            continue
                        dx, dy = cell_xy[q, 0] - xj, cell_xy[q, 1] - yj
                        dsq = dx * dx + dy * dy
                        if dsq > far:
                            continue
                        d = math.sqrt(dsq)
                        if d > s_r:
                            continue
                        if d < d0 or (d == d0 and i < i0):
                            i1, d1 = i0, d0
                            i0, d0 = i, d
                            far = _far_sq(d1, s_r)
                        elif d < d1 or (d == d1 and i < i1):
                            i1, d1 = i, d
                            far = _far_sq(d1, s_r)
                gx += step
        # every unsearched object lies outside the searched block of cells, at least this far
        # from robot j (strict test: ties must go to the lower id, as in the brute force)
        gap = min(min(xj - (x0 + (cx - r) * h), x0 + (cx + r + 1) * h - xj),
                  min(yj - (y0 + (cy - r) * h), y0 + (cy + r + 1) * h - yj))
        if d1 < gap or gap > s_r:
            break
        r += 1
    nbr[j, 0], nbr[j, 1] = i0, i1
    nbr_dist[j, 0], nbr_dist[j, 1] = d0, d1


@njit(cache=True)
def robots_near(i, radius, pose, grid, cell_start, items, out):
    """Robot ids j > i within ``radius`` (L) of robot i's cell neighbourhood, into ``out``;
    returns their count (a superset: callers measure the distances)."""
    x0, y0, h, nx, ny = grid
    m = pose.shape[0]
    cx = min(int((pose[i, 0] - x0) / h), nx - 1)
    cy = min(int((pose[i, 1] - y0) / h), ny - 1)
    # cells to search on each side, clamped to the grid: an infinite or huge radius (a lone
    # robot has no finite upper bound on the pair distance) must not overflow int()
    span = max(nx, ny)
    r = span if not radius < span * h else int(radius / h) + 1
    n = 0
    for gy in range(max(cy - r, 0), min(cy + r, ny - 1) + 1):
        for gx in range(max(cx - r, 0), min(cx + r, nx - 1) + 1):
            c = gx + nx * gy
            for q in range(cell_start[c], cell_start[c + 1]):
                j = items[q]
                if i < j < m:
                    if n < out.shape[0]:
                        out[n] = j
                    n += 1
    return n


@njit(cache=True)
def sense_all(pose, objects, s_r, grid_arrays, out, gone, grid_code=True):
    """Sec 3.1 for every robot: the two nearest objects within s_r (L, > 0) into
    ``out`` = (nbr, nbr_dist), through the grid when ``grid_arrays`` = (use_grid, cell_start,
    items, cell_of, cell_xy) says so (its arrays as :func:`build_grid` needs them) or by brute
    force. objects: (pts, pts_kind), the obstacle boundary points and their kinds k'. gone:
    (gone, any_gone): robots flagged in ``gone`` are not sensed when ``any_gone`` (``gone``
    may be None: no robot is gone; the searches without it are passed an explicit None, so
    that they compile once). Returns the grid (x0, y0, h, nx, ny), a dummy without it. The
    engine and the RL environment's observations both sense through here. ``grid_code`` None
    leaves the grid code out of the compiled function (the engine's compile-time switch for
    worlds too small for the grid); then ``use_grid`` must be False."""
    pts, pts_kind = objects
    use_grid, cell_start, items, cell_of, cell_xy = grid_arrays
    nbr, nbr_dist = out
    gone, any_gone = gone
    m = pose.shape[0]
    grid = (0.0, 0.0, 1.0, 1, 1)
    if grid_code is not None and use_grid:
        grid = build_grid(pose, pts, cell_start, items, cell_of, cell_xy)
        cells = (cell_start, items, cell_xy)
        for j in range(m):
            if any_gone:
                nearest_two_grid(j, pose, s_r, grid, cells, out, gone)
            else:
                nearest_two_grid(j, pose, s_r, grid, cells, out, None)
    else:
        for j in range(m):
            if any_gone:
                nearest_two(j, pose, pts, pts_kind, s_r, nbr, nbr_dist, gone)
            else:
                nearest_two(j, pose, pts, pts_kind, s_r, nbr, nbr_dist, None)
    return grid
