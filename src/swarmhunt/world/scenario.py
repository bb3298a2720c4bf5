"""Scenario files (TOML): validated, frozen, and written back fully resolved.

A scenario names the arena and the run: ``name``, ``description``, ``seed``,
``control_period`` (Γ), ``max_periods``, a ``[params]`` table of overrides of
:class:`~swarmhunt.params.Params`, ``[[robots]]`` (x, y, optional heading), ``[prey]``
(x, y, optional heading), ``obstacles`` (a list of tables, see :mod:`swarmhunt.obstacles`)
``on_collision`` (``record`` or ``disable``) and an optional ``[strategy]`` table (``name``,
default ``svf``, plus that strategy's parameters) and an optional ``[[faults]]`` list (see
:mod:`swarmhunt.world.faults`). Unknown keys and out-of-range values are errors that
name the key, its path and what is allowed: a bad file never starts a run.

Limits checked on loading (issue 16): the ``name`` is also the run folder's name, so it is 1-64
characters from ``A-Z a-z 0-9 . _ -`` starting with a letter or digit (``NAME_RULE``);
coordinates lie within ±1e9 L; Γ in [1e-3, 1e3] T; the sampled obstacle boundary within
``obstacles.MAX_POINTS_PER_OBSTACLE`` per obstacle and ``MAX_POINTS_TOTAL`` in all. A start
that is legal but suspect (a robot or the prey inside or touching an obstacle, two robots
closer than 2·robot_radius) is a warning (:func:`start_warnings`), an error with ``strict``.
"""

from __future__ import annotations

import dataclasses
import math
import re
import warnings
from collections.abc import Sequence
from importlib import resources
from pathlib import Path
from typing import Optional

from typing import Literal

import numpy as np
from pydantic import Field, ValidationError, create_model, field_validator, model_validator

from .faults import FAULT_KINDS, FaultSpec, check_faults
from .obstacles import Coord, ObstacleSet, ObstacleSpec, build_obstacles, check_boundary_points
from ..model.params import (
    CONTROL_PERIOD_MAX, CONTROL_PERIOD_MIN, FIELD_NAMES, Params, PARAM_META, range_text,
)
from .schema import Strict as _Strict
from .tomlfile import parse_toml, read_text as _read_text

NAME_MAX = 64
NAME_RULE = (f"1-{NAME_MAX} characters from A-Z a-z 0-9 . _ - starting with a letter or digit "
             "(the name is also the run folder's name)")
_NAME_RE = re.compile(r"[A-Za-z0-9][A-Za-z0-9._-]*")


class ScenarioError(ValueError):
    """A scenario that cannot be used; the message names every bad field."""


class ScenarioWarning(UserWarning):
    """A legal scenario whose start looks wrong (see :func:`start_warnings`)."""


def _param_field(name):
    m = PARAM_META[name]
    kind = m["kind"]
    default = dataclasses.fields(Params)[FIELD_NAMES.index(name)].default
    if kind is bool:
        return (bool, Field(default=default, description=m["doc"]))
    bounds = {}
    if m["lo"] != -math.inf:
        bounds["gt" if m["lo_open"] else "ge"] = m["lo"]
    if m["hi"] != math.inf:
        bounds["lt" if m["hi_open"] else "le"] = m["hi"]
    return (int if kind is int else float, Field(default=default, description=m["doc"], **bounds))


ParamsModel = create_model(
    "ParamsModel", __base__=_Strict, **{name: _param_field(name) for name in FIELD_NAMES})


class RobotSpec(_Strict):
    """One robot h_j: initial position (L) and optional heading θ_j (rad; default: facing
    the target, the READING-NOTES reading for Simulation 1)."""
    x: Coord
    y: Coord
    heading: Optional[float] = None


class PreySpec(_Strict):
    """The prey t_1: initial position (L) and optional initial wandering heading θ_o^T (rad;
    default: drawn from the seed)."""
    x: Coord
    y: Coord
    heading: Optional[float] = None


class RobotArray(Sequence):
    """The robots of a scenario built by :meth:`Scenario.from_arrays`: one (N, 3) float array
    of x (L), y (L), heading θ_j (rad; NaN = facing the prey's start), already checked, with
    no per-robot pydantic object. It behaves as the list of :class:`RobotSpec` (``len``,
    indexing and iteration build the specs on demand)."""

    def __init__(self, xyh: np.ndarray):
        self.xyh = xyh

    def __len__(self) -> int:
        return len(self.xyh)

    def __getitem__(self, i):
        if isinstance(i, slice):
            return [self[j] for j in range(*i.indices(len(self)))]
        x, y, h = (float(v) for v in self.xyh[i])
        return RobotSpec.model_construct(x=x, y=y, heading=None if math.isnan(h) else h)

    def __eq__(self, other):
        if isinstance(other, RobotArray):
            return np.array_equal(self.xyh, other.xyh, equal_nan=True)
        return list(self) == other if isinstance(other, list) else NotImplemented

    __hash__ = None

    def dump(self) -> list[dict]:
        return [dict(x=x, y=y, heading=None if math.isnan(h) else h)
                for x, y, h in self.xyh.tolist()]


def _robot_array(robots, where: str = "robots") -> np.ndarray:
    """Check an (N, 2) or (N, 3) array of robot starts (x, y[, heading]) and return it as a
    C-contiguous (N, 3) float64 array (heading NaN where not given)."""
    from .obstacles import COORD_MAX

    try:
        a = np.asarray(robots, dtype=np.float64)
    except (TypeError, ValueError) as e:
        raise ScenarioError(f"{where}: not an array of numbers ({e})") from None
    if a.ndim != 2 or a.shape[1] not in (2, 3) or len(a) < 1:
        raise ScenarioError(f"{where}: shape {a.shape}; allowed (N, 2) for x, y or (N, 3) "
                            "for x, y, heading, with N >= 1")
    xy = a[:, :2]
    bad = ~np.isfinite(xy) | (np.abs(xy) > COORD_MAX)
    if bad.any():
        j, c = np.argwhere(bad)[0]
        raise ScenarioError(f"{where}[{j}].{'xy'[c]} = {float(a[j, c])!r}: allowed a finite "
                            f"number in [-{COORD_MAX:g}, {COORD_MAX:g}] (L)")
    out = np.full((len(a), 3), np.nan)
    out[:, :2] = xy
    if a.shape[1] == 3:
        h = a[:, 2]
        if np.isinf(h).any():
            j = int(np.flatnonzero(np.isinf(h))[0])
            raise ScenarioError(f"{where}[{j}].heading = {float(h[j])!r}: allowed a finite angle "
                                "(rad), or NaN for facing the prey")
        out[:, 2] = h
    return out


class Scenario(_Strict):
    """A validated scenario. Build with :func:`load_scenario` or directly."""
    name: str = Field(description=NAME_RULE)
    description: str = ""
    seed: int = Field(default=0, ge=0)
    control_period: float = Field(ge=CONTROL_PERIOD_MIN, le=CONTROL_PERIOD_MAX,
                                  description="Γ, the control period (T)")
    max_periods: int = Field(default=1000, ge=1, le=10_000_000)
    params: ParamsModel = Field(default_factory=ParamsModel)
    robots: list[RobotSpec] = Field(min_length=1)
    prey: PreySpec
    obstacles: list[ObstacleSpec] = Field(default_factory=list)
    on_collision: Literal["record", "disable"] = "record"
    strategy: dict = Field(default_factory=lambda: {"name": "svf"},
                           description="the hunting strategy: name and its parameters")
    faults: list[FaultSpec] = Field(default_factory=list,
                                    description="faults: robot loss, noise, dropout, ...")
    safety: Optional[dict] = Field(default=None,
                                   description="the safety stage: kind and its parameters "
                                               "(None: none, the paper as printed)")

    @model_validator(mode="after")
    def _faults(self):
        check_faults(self.faults, len(self.robots))
        return self

    @field_validator("strategy", mode="before")
    @classmethod
    def _strategy(cls, v):
        """``[strategy]``: a name or a table ``name = ...`` plus that strategy's parameters
        (``swarmhunt strategies``); resolved to every parameter, each checked."""
        from ..strategies import resolve

        return resolve(v)

    @field_validator("safety", mode="before")
    @classmethod
    def _safety(cls, v):
        """``[safety]``: a kind or a table ``kind = ...`` plus its parameters (``swarmhunt
        params --safety bvc``); resolved to every parameter, each checked. ``none`` is
        stored as None, so a scenario without a stage writes no ``[safety]`` table (and its
        study episode ids are those it always had)."""
        from ..safety import resolve

        full = resolve(v)
        return None if full["kind"] == "none" else full

    @field_validator("name")
    @classmethod
    def _folder_safe(cls, v: str) -> str:
        if len(v) > NAME_MAX or not _NAME_RE.fullmatch(v):
            shown = repr(v) if len(v) <= 40 else repr(v[:40]) + "..."
            raise ValueError(f"bad scenario name {shown} ({len(v)} characters): allowed "
                             f"{NAME_RULE}")
        return v

    @model_validator(mode="after")
    def _scaled_prey_speeds(self):
        """A prey_speed_factor fault scales v_o^T and v_m^T: the results must stay in range
        (else the run would fail when it builds its parameters)."""
        from ..model.params import check_value

        for i, f in enumerate(self.faults):
            if f.kind == "prey_speed_factor":
                for name in ("prey_walk_speed", "prey_max_speed"):
                    v = getattr(self.params, name) * f.factor
                    try:
                        check_value(name, v)
                    except ValueError:
                        raise ValueError(
                            f"faults[{i}].factor = {f.factor:g} scales {name} to {v:.4g}, "
                            f"outside its range {range_text(name)}") from None
        return self

    @model_validator(mode="after")
    def _boundary_size(self):
        problems = check_boundary_points(self.obstacles, self.params.boundary_resolution)
        if problems:
            raise ValueError("; ".join(problems))
        return self

    @classmethod
    def from_arrays(cls, robots, prey, *, name: str = "arrays", control_period: float = 0.45,
                    **fields) -> "Scenario":
        """A scenario whose robots come from one array, without a pydantic object per robot
        (a million-robot world in well under a second).

        robots: (N, 2) x, y (L), or (N, 3) with heading θ_j (rad; NaN = facing the prey); each
        coordinate finite and within ±1e9 L. prey: (x, y) or (x, y, heading). fields: any other
        scenario field (seed, max_periods, params, obstacles, strategy, faults, ...), validated
        as in a TOML file. Raises :class:`ScenarioError` naming the bad field.
        """
        xyh = _robot_array(robots)
        prey = list(np.asarray(prey, dtype=float).tolist())
        if len(prey) not in (2, 3):
            raise ScenarioError(f"prey: {len(prey)} numbers; allowed (x, y) or (x, y, heading)")
        pdict = dict(x=prey[0], y=prey[1], **({"heading": prey[2]} if len(prey) == 3 else {}))
        return cls._with_robot_array(dict(name=name, control_period=float(control_period),
                                          prey=pdict, **fields), xyh, "<Scenario.from_arrays>")

    @classmethod
    def _with_robot_array(cls, data: dict, xyh: np.ndarray, source: str) -> "Scenario":
        """Validate ``data`` (all but the robots) with one stand-in robot, then put the checked
        robot array in; the checks that count robots (faults) are run for all of them."""
        from pydantic import TypeAdapter

        data = dict(data)
        faults = data.pop("faults", [])
        first = RobotArray(xyh[:1])[0]
        sc = validate_scenario({**data, "robots": [first.model_dump()]}, source)
        try:
            faults = TypeAdapter(list[FaultSpec]).validate_python(faults, strict=True)
            check_faults(faults, len(xyh))
        except ValidationError as err:
            raise ScenarioError(f"{source}: invalid scenario: " + "; ".join(
                f"{field_path(('faults',) + tuple(e['loc']))}: {e['msg']}" for e in err.errors())
            ) from None
        except ValueError as e:
            raise ScenarioError(f"{source}: faults: {e}") from None
        sc.__dict__["robots"] = RobotArray(xyh)
        sc.__dict__["faults"] = faults
        return sc

    def model_dump(self, **kw):
        if not isinstance(self.robots, RobotArray):
            return super().model_dump(**kw)
        exclude = kw.pop("exclude", None) or set()
        data = super().model_dump(exclude=set(exclude) | {"robots"}, **kw)
        if "robots" not in exclude:
            rob = self.robots.dump()
            if kw.get("exclude_none"):
                rob = [{k: v for k, v in r.items() if v is not None} for r in rob]
            data["robots"] = rob
            data = {k: data[k] for k in type(self).model_fields if k in data}  # field order
        return data

    def robot_poses(self) -> np.ndarray:
        """(N, 3) start poses x, y, heading, headings resolved as :meth:`robot_headings`."""
        if isinstance(self.robots, RobotArray):
            pose = self.robots.xyh.copy()
            miss = np.isnan(pose[:, 2])
            px, py = self.prey.x, self.prey.y      # math.atan2, as the TOML path: same bits
            pose[miss, 2] = [math.atan2(py - y, px - x) for x, y in pose[miss, :2].tolist()]
            return pose
        return np.array([[r.x, r.y, h] for r, h in zip(self.robots, self.robot_headings())],
                        dtype=np.float64).reshape(-1, 3)

    def obstacle_set(self) -> ObstacleSet:
        """The obstacles as flat kernel arrays, boundary sampled at ``boundary_resolution``."""
        return build_obstacles(self.obstacles, self.params.boundary_resolution)

    @property
    def model_params(self) -> Params:
        """The :class:`Params` of this scenario (defaults with the overrides applied)."""
        return Params(**self.params.model_dump())

    def with_changes(self, **changes) -> "Scenario":
        """A validated copy with top-level fields changed; ``params`` may be a partial dict."""
        if isinstance(self.robots, RobotArray) and "robots" not in changes:
            data = self.model_dump(exclude={"robots"})
            if "params" in changes:
                data["params"] = {**data["params"], **changes.pop("params")}
            data.update(changes)
            return Scenario._with_robot_array(data, self.robots.xyh, f"<{self.name} changed>")
        data = self.model_dump()
        if "params" in changes:
            data["params"] = {**data["params"], **changes.pop("params")}
        data.update(changes)
        return validate_scenario(data, source=f"<{self.name} changed>")

    def robot_headings(self) -> list[float]:
        """Initial headings: as given, else facing the prey's start."""
        if isinstance(self.robots, RobotArray):
            return self.robot_poses()[:, 2].tolist()
        return [r.heading if r.heading is not None
                else math.atan2(self.prey.y - r.y, self.prey.x - r.x) for r in self.robots]

    def resolved(self) -> "Scenario":
        """Every default written out (robot headings included), so the file repeats the run."""
        if isinstance(self.robots, RobotArray):
            return Scenario._with_robot_array(self.model_dump(exclude={"robots"}),
                                              self.robot_poses(), f"<{self.name} resolved>")
        rob = [dict(x=r.x, y=r.y, heading=h) for r, h in zip(self.robots, self.robot_headings())]
        return self.with_changes(robots=rob)

    def to_toml(self) -> str:
        """TOML text of this scenario (``None`` values are left out)."""
        import tomli_w

        return tomli_w.dumps(self.model_dump(exclude_none=True))


def field_path(loc) -> str:
    out = ""
    for part in loc:
        out += f"[{part}]" if isinstance(part, int) else (f".{part}" if out else str(part))
    return out


def format_errors(err: ValidationError, source: str) -> str:
    lines = [f"{source}: invalid scenario ({err.error_count()} problem(s)):"]
    for e in err.errors():
        where = field_path(e["loc"]) or "(top level)"
        msg = e["msg"]
        if e["type"] == "extra_forbidden":
            msg = "unknown key"
            parent = e["loc"][:-1]
            if parent == ("params",):
                msg += f"; allowed parameters: {', '.join(FIELD_NAMES)}"
        elif len(e["loc"]) == 2 and e["loc"][0] == "params" and e["loc"][1] in PARAM_META:
            name = e["loc"][1]
            m = PARAM_META[name]
            msg += f" ({m['symbol']}, {m['table']}, unit {m['unit']}, allowed {range_text(name)})"
        if e["type"] == "value_error":       # our own validators name field and value
            msg = msg.removeprefix("Value error, ")
        if e["type"] == "union_tag_invalid":  # a fault kind typo: name the kinds, one line
            tag = (e.get("ctx") or {}).get("tag", e.get("input"))
            msg = (f"kind = {tag!r}: unknown fault kind; allowed: "
                   f"{', '.join(FAULT_KINDS)} (docs/robustness.md)")
            lines.append(f"  {where}: {msg}")
            continue
        got = e.get("input")
        quiet = e["type"] in ("missing", "extra_forbidden") or (
            e["type"] == "value_error" and (not e["loc"] or e["loc"][0] in ("strategy", "safety")))
        got_text = "" if quiet else f", got {got!r}"     # (those messages name the value)
        lines.append(f"  {where}: {msg}{got_text}")
    return "\n".join(lines)


def validate_scenario(data: dict, source: str = "<scenario>") -> Scenario:
    """Validate a scenario mapping; raise :class:`ScenarioError` naming every bad field."""
    try:
        return Scenario.model_validate(data)
    except ValidationError as err:
        raise ScenarioError(format_errors(err, source)) from None


def builtin_names() -> list[str]:
    """Names of the scenarios shipped inside the package."""
    root = resources.files("swarmhunt.world") / "scenarios"
    return sorted(p.name[:-5] for p in root.iterdir() if p.name.endswith(".toml"))


def start_warnings(scenario: Scenario) -> list[str]:
    """Problems of a legal start, one line each: a robot or the prey inside or touching an
    obstacle (closer to its boundary than robot_radius / prey_radius, or inside a polygon), two
    robots closer than 2·robot_radius (centres; coincident robots included)."""
    from .geometry import obstacle_distance

    p = scenario.params
    xy = np.array([[r.x, r.y] for r in scenario.robots], dtype=float)
    out = []
    order = np.argsort(xy[:, 0], kind="stable")       # pairs closer than 2 r: sweep along x
    sx, gap = xy[order], 2 * p.robot_radius
    close, count, d = [], 0, 0
    while d + 1 < len(sx):
        d += 1
        near = np.nonzero(sx[d:, 0] - sx[:-d, 0] < gap)[0]
        if len(near) == 0:
            break
        dist = np.hypot(*(sx[near + d] - sx[near]).T)
        hit = dist < gap
        count += int(hit.sum())
        close += [(order[i], order[i + d], g) for i, g in zip(near[hit][:10], dist[hit][:10])]
        if len(close) >= 10 and d >= 64:               # enough examples; stop counting
            count = -count
            break
    for a, b, g in sorted((min(a, b), max(a, b), g) for a, b, g in close)[:10]:
        out.append(f"robots[{a}] and robots[{b}] start {g:.4g} L apart, closer than "
                   f"2·robot_radius = {gap:g} L")
    if abs(count) > 10:
        out.append(f"... and {'at least ' if count < 0 else ''}{abs(count) - 10} more pairs "
                   "of robots that close")
    if scenario.obstacles:
        obs = scenario.obstacle_set()
        bounds = obs.bounds()
        who = [(f"robots[{j}]", xy[j], p.robot_radius) for j in range(len(xy))]
        who.append(("the prey", np.array([scenario.prey.x, scenario.prey.y]), p.prey_radius))
        pos = np.array([w[1] for w in who])
        for o in range(obs.count):
            centre = bounds[o, :2] + obs.motion[o, :2]          # world frame at t = 0
            reach = bounds[o, 2] + max(p.robot_radius, p.prey_radius)
            for i in np.nonzero(np.hypot(*(pos - centre).T) <= reach)[0]:
                label, (x, y), rad = who[i]
                d = obstacle_distance(x, y, o, (obs.verts, obs.part_start, obs.part_closed,
                                                obs.obs_part_start, obs.motion), 0.0)[0]
                if d < 0:
                    out.append(f"{label} starts inside obstacle {obs.names[o]!r} "
                               f"(obstacles[{o}])")
                elif d <= rad:
                    out.append(f"{label} starts touching obstacle {obs.names[o]!r} "
                               f"(obstacles[{o}]): {d:.4g} L from it, radius {rad:g} L")
    return out


def read_text(path: Path) -> str:
    """The file as UTF-8 text, or a one-line ScenarioError naming the file and the problem
    (:func:`swarmhunt.world.tomlfile.read_text`, the loader studies share)."""
    return _read_text(path, "scenario", ScenarioError)


def load_scenario(name_or_path: str | Path, strict: bool = False) -> Scenario:
    """Load a built-in scenario by name (see ``swarmhunt scenarios``) or a TOML file by path.

    The start is checked by :func:`start_warnings`: each problem is a
    :class:`ScenarioWarning` (Python's ``warnings``), or with ``strict`` a ScenarioError."""
    path = Path(name_or_path)
    if path.is_file():
        text, source = read_text(path), str(path)
    elif str(name_or_path) in builtin_names():
        res = resources.files("swarmhunt.world") / "scenarios" / f"{name_or_path}.toml"
        text, source = res.read_text(encoding="utf-8"), f"built-in {name_or_path}"
    else:
        raise ScenarioError(f"no scenario {str(name_or_path)!r}: not a file, and not a built-in "
                            f"(built-ins: {', '.join(builtin_names())})")
    scenario = validate_scenario(parse_toml(text, source, ScenarioError), source)
    problems = start_warnings(scenario)
    if strict and problems:
        raise ScenarioError(f"{source}: refused with --strict ({len(problems)} problem(s) at "
                            "the start):\n" + "\n".join(f"  {p}" for p in problems))
    for p in problems:
        warnings.warn(f"{source}: {p}", ScenarioWarning, stacklevel=2)
    return scenario
