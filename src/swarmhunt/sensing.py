"""Sensing, Sec 3.1: each robot's two nearest objects within s_r^H; the prey's threats.

Objects are the other robots and the sensed obstacle boundary points (sampled at a fixed
resolution, READING-NOTES; the obstacles issue fills the point arrays, which may be empty).
A neighbour id is the robot index ``i < m`` or ``m + p`` for boundary point ``p``; -1 means
nothing sensed. Ties in distance go to the lower id, so sensing is deterministic.
"""

from __future__ import annotations

import math

from numba import njit

# Kinds of objects, k' of Table 2 (0 = nothing sensed).
KIND_NONE = 0
KIND_ROBOT = 1
KIND_STATIC = 2
KIND_DYNAMIC = 3


@njit(cache=True)
def nearest_two(j, pose, pts, pts_kind, s_r, nbr, nbr_dist):
    """Sec 3.1: ids and distances of robot j's two nearest objects within s_r (L, > 0).

    pose: (m, 3) robot poses; pts: (n, 2) obstacle boundary points; pts_kind: (n,) k'.
    Writes nbr[j, 0:2] (ids, -1 if none) and nbr_dist[j, 0:2] (inf if none), nearest first.
    Brute force over all objects: O(m + n) per robot.
    """
    m = pose.shape[0]
    xj, yj = pose[j, 0], pose[j, 1]
    i0, i1 = -1, -1
    d0, d1 = math.inf, math.inf
    for i in range(m + pts.shape[0]):
        if i == j:
            continue
        if i < m:
            dx, dy = pose[i, 0] - xj, pose[i, 1] - yj
        else:
            dx, dy = pts[i - m, 0] - xj, pts[i - m, 1] - yj
        d = math.sqrt(dx * dx + dy * dy)
        if d > s_r:
            continue
        if d < d0:
            i1, d1 = i0, d0
            i0, d0 = i, d
        elif d < d1:
            i1, d1 = i, d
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
