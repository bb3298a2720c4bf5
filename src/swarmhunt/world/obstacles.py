"""Obstacles: scenario schema, validation, flat arrays for the kernels, boundary sampling.

Kinds (the scenario's ``[[obstacles]]`` tables, ``kind = ...``):

- ``point``: one point (x, y);
- ``polygon``: a simple polygon of ≥ 3 vertices in either winding (convex or not);
  self-intersecting or degenerate ones are errors;
- ``polyline``: an open chain of ≥ 2 vertices (a wall);
- ``cross``: the paper's cross, two segments of length 2·``arm_length`` crossing at ``center``
  at ``angle`` (rad) and ``angle + π/2``.

Any of them may carry a ``motion`` (rigid: ``velocity`` of the pivot, ``angular_velocity``
about the pivot, ``pivot`` defaulting to the vertices' centroid or the cross's centre). A moving
obstacle is dynamic (k' = 3 of Tables 2-3); a still one is static (k' = 2) unless
``dynamic = true``. Robots sense obstacles as boundary points sampled every
``boundary_resolution`` L along the edges (vertices included), as a range sensor returns them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Annotated, Literal, Optional, Union

import numpy as np
from pydantic import Field, model_validator

from .schema import Strict
from ..model.sensing import KIND_DYNAMIC, KIND_STATIC

# Coordinates (L) and obstacle speeds: finite bounds keep positions, time stamps k·Γ and the
# motion's angles ω·t finite for any run of up to 10^7 periods of at most 1e3 T.
COORD_MAX = 1e9
SPEED_MAX = 1e6
Coord = Annotated[float, Field(ge=-COORD_MAX, le=COORD_MAX)]
Vec = Annotated[list[Coord], Field(min_length=2, max_length=2)]  # [x, y]
Velocity = Annotated[list[Annotated[float, Field(ge=-SPEED_MAX, le=SPEED_MAX)]],
                     Field(min_length=2, max_length=2)]
# Sampled boundary points (``boundary_resolution``): at most this many per obstacle and in all
# (about 100 bytes of kernel arrays each); a scenario over either is rejected before sampling.
MAX_POINTS_PER_OBSTACLE = 200_000
MAX_POINTS_TOTAL = 1_000_000


class Motion(Strict):
    """Rigid motion: the pivot translates at ``velocity`` (L/T) and the body turns about it at
    ``angular_velocity`` (rad/T, counter-clockwise positive)."""
    velocity: Velocity = [0.0, 0.0]
    angular_velocity: float = Field(default=0.0, ge=-SPEED_MAX, le=SPEED_MAX)
    pivot: Optional[Vec] = None


class _Obstacle(Strict):
    name: str = ""
    dynamic: Optional[bool] = None
    motion: Optional[Motion] = None

    @model_validator(mode="after")
    def _moving_is_dynamic(self):
        if self.motion is not None and self.dynamic is False:
            raise ValueError("a moving obstacle is dynamic (k' = 3): drop `dynamic = false`")
        return self

    @property
    def is_dynamic(self) -> bool:
        return self.motion is not None or bool(self.dynamic)

    def parts(self) -> list[tuple[np.ndarray, bool]]:
        """(vertices (n, 2), closed) of each part, in world coordinates at t = 0."""
        raise NotImplementedError

    def default_pivot(self) -> Vec:
        v = np.concatenate([p for p, _ in self.parts()])
        return float(v[:, 0].mean()), float(v[:, 1].mean())


class PointObstacle(_Obstacle):
    kind: Literal["point"]
    x: Coord
    y: Coord

    def parts(self):
        return [(np.array([[self.x, self.y]]), False)]


def _check_chain(v: list, closed: bool):
    a = np.asarray(v, dtype=float)
    need = 3 if closed else 2
    if a.ndim != 2 or a.shape[1] != 2 or len(a) < need:
        raise ValueError(f"needs at least {need} vertices [x, y], got {len(a)}")
    if np.any(np.all(a == np.roll(a, -1, axis=0), axis=1)[: None if closed else -1]):
        raise ValueError("has two equal consecutive vertices (degenerate edge)")
    if not closed:
        return
    from .geometry import segments_intersect

    n = len(a)
    for i in range(n):
        for j in range(i + 1, n):
            if j == i + 1 or (i == 0 and j == n - 1):
                continue  # neighbouring edges share a vertex
            p, q = a[i], a[(i + 1) % n]
            r, s = a[j], a[(j + 1) % n]
            if segments_intersect(p[0], p[1], q[0], q[1], r[0], r[1], s[0], s[1]):
                raise ValueError(f"is self-intersecting (edges {i} and {j} cross): a polygon "
                                 "must be simple")
    area = 0.5 * np.sum(a[:, 0] * np.roll(a[:, 1], -1) - np.roll(a[:, 0], -1) * a[:, 1])
    if abs(area) < 1e-12:
        raise ValueError("is degenerate (zero area)")


class PolygonObstacle(_Obstacle):
    kind: Literal["polygon"]
    vertices: list[Vec] = Field(min_length=3)

    @model_validator(mode="after")
    def _simple(self):
        _check_chain(self.vertices, closed=True)
        return self

    def parts(self):
        return [(np.asarray(self.vertices, dtype=float), True)]


class PolylineObstacle(_Obstacle):
    kind: Literal["polyline"]
    vertices: list[Vec] = Field(min_length=2)

    @model_validator(mode="after")
    def _chain(self):
        _check_chain(self.vertices, closed=False)
        return self

    def parts(self):
        return [(np.asarray(self.vertices, dtype=float), False)]


class CrossObstacle(_Obstacle):
    kind: Literal["cross"]
    center: Vec
    arm_length: float = Field(gt=0, le=COORD_MAX)
    angle: float = 0.0

    def parts(self):
        c = np.asarray(self.center, dtype=float)
        out = []
        for a in (self.angle, self.angle + math.pi / 2):
            d = self.arm_length * np.array([math.cos(a), math.sin(a)])
            out.append((np.array([c - d, c + d]), False))
        return out

    def default_pivot(self):
        return tuple(self.center)


ObstacleSpec = Annotated[Union[PointObstacle, PolygonObstacle, PolylineObstacle, CrossObstacle],
                         Field(discriminator="kind")]


@dataclass
class ObstacleSet:
    """All obstacles of a scenario as flat arrays (see ``geometry``).

    verts (V, 2) body coordinates; part_start (P+1,) offsets into verts; part_closed (P,);
    obs_part_start (O+1,) offsets into parts; motion (O, 5) pivot, velocity, ω; kind (O,) k';
    pts_body (N, 2) sampled boundary points in body coordinates; pts_obs (N,) their obstacle.
    """
    verts: np.ndarray
    part_start: np.ndarray
    part_closed: np.ndarray
    obs_part_start: np.ndarray
    motion: np.ndarray
    kind: np.ndarray
    pts_body: np.ndarray
    pts_obs: np.ndarray
    names: list

    @property
    def count(self) -> int:
        return len(self.kind)

    def max_boundary_speed(self) -> np.ndarray:
        """Per obstacle, the largest speed (L/T) any boundary point reaches: |v| + |ω|·R_max,
        R_max the farthest vertex from the pivot (the paper's cross: 0.0462·6 + 0.05).
        Computed once per set (a batch's worlds share one)."""
        known = self.__dict__.get("_max_boundary_speed")
        if known is not None:
            return known.copy()
        out = np.zeros(self.count)
        for o in range(self.count):
            v = self.verts[self.part_start[self.obs_part_start[o]]:
                           self.part_start[self.obs_part_start[o + 1]]]
            r = float(np.max(np.hypot(v[:, 0], v[:, 1]))) if len(v) else 0.0
            out[o] = math.hypot(*self.motion[o, 2:4]) + abs(self.motion[o, 4]) * r
        self.__dict__["_max_boundary_speed"] = out.copy()
        return out

    def bounds(self) -> np.ndarray:
        """Per obstacle a bounding circle in body coordinates: centre x, y, radius R (L), and
        the largest speed of that centre (L/T). Rigid motion keeps every point within R."""
        out = np.zeros((self.count, 4))
        for o in range(self.count):
            v = self.verts[self.part_start[self.obs_part_start[o]]:
                           self.part_start[self.obs_part_start[o + 1]]]
            c = v.mean(axis=0)
            out[o, :2] = c
            out[o, 2] = float(np.max(np.hypot(*(v - c).T))) * (1 + 1e-12) + 1e-12
            out[o, 3] = math.hypot(*self.motion[o, 2:4]) + abs(self.motion[o, 4]) * math.hypot(*c)
        return out

    def polylines_at(self, t: float) -> list[tuple[int, np.ndarray, bool]]:
        """World vertices of every part at time t: (obstacle index, (n, 2), closed)."""
        out = []
        for o in range(self.count):
            px, py, vx, vy, w = self.motion[o]
            c, s = math.cos(w * t), math.sin(w * t)
            for q in range(self.obs_part_start[o], self.obs_part_start[o + 1]):
                b = self.verts[self.part_start[q]:self.part_start[q + 1]]
                xy = np.column_stack([px + vx * t + c * b[:, 0] - s * b[:, 1],
                                      py + vy * t + s * b[:, 0] + c * b[:, 1]])
                out.append((o, xy, bool(self.part_closed[q])))
        return out

    def arrays(self) -> dict:
        return {f"obstacle_{k}": getattr(self, k) for k in
                ("verts", "part_start", "part_closed", "obs_part_start", "motion", "kind",
                 "pts_body", "pts_obs")}

    @classmethod
    def from_arrays(cls, a: dict, names=None) -> "ObstacleSet":
        kw = {k: a[f"obstacle_{k}"] for k in ("verts", "part_start", "part_closed",
                                             "obs_part_start", "motion", "kind", "pts_body",
                                             "pts_obs")}
        return cls(names=names or [""] * len(kw["kind"]), **kw)


def sample_chain(v: np.ndarray, closed: bool, resolution: float) -> np.ndarray:
    """Boundary points every ≤ ``resolution`` L along a chain, vertices included."""
    if len(v) == 1:
        return v.copy()
    ends = np.vstack([v, v[:1]]) if closed else v
    pts = []
    for a, b in zip(ends[:-1], ends[1:]):
        n = max(1, int(math.ceil(math.hypot(*(b - a)) / resolution - 1e-9)))
        u = np.arange(n) / n
        pts.append(a + u[:, None] * (b - a))
    if not closed:
        pts.append(v[-1:])
    return np.vstack(pts)


def chain_point_count(v: np.ndarray, closed: bool, resolution: float) -> int:
    """How many points :func:`sample_chain` returns, computed without sampling."""
    if len(v) == 1:
        return 1
    ends = np.vstack([v, v[:1]]) if closed else v
    lengths = np.hypot(*(ends[1:] - ends[:-1]).T)
    n = np.maximum(1.0, np.ceil(lengths / resolution - 1e-9))
    return int(min(n.sum(), 1e18)) + (0 if closed else 1)


def check_boundary_points(specs, resolution: float) -> list[str]:
    """Problems with the sampled boundary's size, one line per obstacle over
    ``MAX_POINTS_PER_OBSTACLE`` and one if the total exceeds ``MAX_POINTS_TOTAL``."""
    problems, total = [], 0
    for o, spec in enumerate(specs):
        n = sum(chain_point_count(v, closed, resolution) for v, closed in spec.parts())
        total += n
        if n > MAX_POINTS_PER_OBSTACLE:
            problems.append(
                f"obstacles[{o}] ({spec.name or spec.kind + str(o + 1)}): its boundary sampled "
                f"every boundary_resolution = {resolution:g} L needs {n:,} points, more than "
                f"the limit of {MAX_POINTS_PER_OBSTACLE:,} per obstacle (make it smaller or "
                "raise boundary_resolution)")
    if total > MAX_POINTS_TOTAL:
        problems.append(f"obstacles: {total:,} boundary points in all at boundary_resolution = "
                        f"{resolution:g} L, more than the limit of {MAX_POINTS_TOTAL:,}")
    return problems


def build_obstacles(specs, resolution: float) -> ObstacleSet:
    """Flatten validated obstacle specs into an :class:`ObstacleSet` (body coordinates)."""
    verts, part_start, part_closed, obs_part_start = [], [0], [], [0]
    motion, kind, pts, pts_obs, names = [], [], [], [], []
    for o, spec in enumerate(specs):
        mv = spec.motion
        if mv is not None:
            pivot = mv.pivot if mv.pivot is not None else spec.default_pivot()
            row = [pivot[0], pivot[1], mv.velocity[0], mv.velocity[1], mv.angular_velocity]
        else:
            row = [0.0, 0.0, 0.0, 0.0, 0.0]  # static: body = world coordinates, exactly
        motion.append(row)
        kind.append(KIND_DYNAMIC if spec.is_dynamic else KIND_STATIC)
        names.append(spec.name or f"{spec.kind}{o + 1}")
        for v, closed in spec.parts():
            b = v - np.array(row[:2])
            verts.append(b)
            part_start.append(part_start[-1] + len(b))
            part_closed.append(1 if closed else 0)
            s = sample_chain(b, closed, resolution)
            pts.append(s)
            pts_obs.append(np.full(len(s), o))
        obs_part_start.append(len(part_closed))
    cat = (lambda xs, shape: np.vstack(xs) if xs else np.zeros(shape))
    return ObstacleSet(
        verts=cat(verts, (0, 2)).astype(np.float64),
        part_start=np.array(part_start, dtype=np.int64),
        part_closed=np.array(part_closed, dtype=np.int64),
        obs_part_start=np.array(obs_part_start, dtype=np.int64),
        motion=np.array(motion, dtype=np.float64).reshape(-1, 5),
        kind=np.array(kind, dtype=np.int64),
        pts_body=cat(pts, (0, 2)).astype(np.float64),
        pts_obs=np.concatenate(pts_obs).astype(np.int64) if pts_obs else np.zeros(0, np.int64),
        names=names)
