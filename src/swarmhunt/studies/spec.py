"""Study files (TOML): a declared grid of scenarios × strategies × parameters × seeds.

A study names ``scenarios`` (built-in names or paths, relative to the study file), the
``strategies`` (names, or tables ``{name = "...", <parameter> = value}``), a ``[grid]`` of
parameter values (``mode = "product"`` or ``"zip"``), the ``seeds`` (a count N: seeds
0..N-1, or a list), the period limit ``periods``, ``stop_on_capture`` and optional
``[[fault_sets]]`` (a label and ``faults`` tables each: every scenario runs under each). Grid
keys are the model parameters of ``swarmhunt params`` and the scenario's ``control_period``
(Γ).

:func:`load_study_spec` validates a file (unknown keys and bad values are errors that name the
field: a bad study starts nothing); :func:`expand` resolves it into :class:`Episode` records,
each with a stable id (:func:`episode_id`), grouped by the scenario they run on. See
docs/studies.md.
"""

from __future__ import annotations

import difflib
import hashlib
import itertools
import json
import math
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Any, Optional, Union

from pydantic import Field, ValidationError

from ..world.schema import Strict

#: The default strategy: the paper's SVF controller.
DEFAULT_STRATEGY = "svf"
#: Grid keys that change the scenario itself rather than a model parameter.
SCENARIO_KEYS = ("control_period",)
#: Most episodes one study may expand to: the expansion holds every episode in memory (about
#: 250 bytes each, 250 MB at the cap) and is checked before anything is built (split a bigger
#: study into several, e.g. by seed ranges).
MAX_EPISODES = 1_000_000
#: Most values one grid key (or ``check --sweep`` option) may expand to (a guard against a
#: mistyped step).
MAX_VALUES = 10_000


#: Fingerprint fields whose change makes a study folder's rows another study's: a rerun into
#: the folder may change the rest as long as every stored episode stays one of the spec's.
FIXED_FIELDS = ("version", "spec.name", "spec.periods", "spec.stop_on_capture",
                "spec.measure_mu", "spec.record")


class StudyError(ValueError):
    """A study that cannot be run; the message names the field, the value and what is allowed."""


class FaultSet(Strict):
    """One fault condition of a study: a label (its column value) and the scenario's
    ``[[faults]]`` tables for it (see swarmhunt.world.faults; empty: no fault)."""
    label: str = Field(min_length=1, max_length=100)
    faults: list[dict[str, Any]] = Field(default_factory=list)


class StudySpec(Strict):
    """A validated study file (see the module docstring and docs/studies.md)."""
    name: str = Field(min_length=1, max_length=100, pattern=r"^[A-Za-z0-9][A-Za-z0-9._-]*$")
    description: str = ""
    scenarios: list[str] = Field(min_length=1)
    strategies: list[Union[str, dict[str, Any]]] = Field(
        default_factory=lambda: [DEFAULT_STRATEGY], min_length=1)
    grid: dict[str, Any] = Field(default_factory=dict)
    seeds: Union[int, list[int]]
    periods: Optional[int] = Field(default=None, ge=1, le=10_000_000)
    stop_on_capture: bool = True
    measure_mu: bool = Field(default=False, description=(
        "also measure Theorem 2's μ per episode (records every period: slower)"))
    record: bool = Field(default=False, description=(
        "record every period so that the per-period hunting metrics (enclosure, path "
        "length, oscillation, ...; engine.metrics) are filled: slower, more memory"))
    chunk_size: Optional[int] = Field(default=None, ge=1, le=100_000, description=(
        "episodes per chunk (default: the rule of chunk_size_for)"))
    fault_sets: list[FaultSet] = Field(default_factory=list, description=(
        "fault conditions, each a label and [[faults]] tables; every scenario runs under "
        "each (results get a fault_set column); default: the scenarios' own faults"))
    safety: list[Union[str, dict[str, Any]]] = Field(default_factory=list, description=(
        "safety stages (kinds or tables with kind; swarmhunt.safety): every scenario runs "
        "under each (results get a safety column); default: the scenarios' own"))


# ---------------------------------------------------------------------------------------------
# grid values: START:STOP:STEP, A,B,C or one number (also the options of ``check --sweep``)


class GridError(ValueError):
    """A bad grid specification; the message names the option."""


def _number(text: str, option: str, spec: str) -> float:
    try:
        v = float(text)
    except ValueError:
        raise GridError(f"{option} {spec!r}: {text.strip()!r} is not a number") from None
    if not math.isfinite(v):
        raise GridError(f"{option} {spec!r}: {text.strip()!r} is not finite")
    return v


def parse_values(spec: str, option: str) -> list[float]:
    """Expand a grid option: ``START:STOP:STEP`` (STOP included), ``A,B,C`` or one number.

    Every value must be > 0; at most :data:`MAX_VALUES` values. Raises :class:`GridError`
    naming ``option`` (e.g. ``--gammas``). ``0.2:1.2:0.05`` gives 0.2, 0.25, ..., 1.2 (21
    values, rounded to 12 significant digits so that they print as typed). The count is
    checked before any value is made, so ``1e-300:1e300:1e-300`` is an error, not a hang.
    """
    if not isinstance(spec, str) or not spec.strip():
        raise GridError(f"{option} {spec!r}: give START:STOP:STEP, a comma list A,B,C or a "
                        "number")
    text = spec.strip()
    if ":" in text:
        parts = text.split(":")
        if len(parts) != 3:
            raise GridError(f"{option} {spec!r}: a range is START:STOP:STEP (three numbers, "
                            "e.g. 0.2:1.2:0.05)")
        start, stop, step = (_number(p, option, spec) for p in parts)
        if not step > 0:
            raise GridError(f"{option} {spec!r}: STEP = {step:g} must be > 0")
        if stop < start:
            raise GridError(f"{option} {spec!r}: STOP = {stop:g} is below START = {start:g}")
        steps = (stop - start) / step          # inf when the quotient overflows
        if not steps < MAX_VALUES:
            size = f"about {steps + 1:.3g} values" if math.isfinite(steps) else \
                "more values than a float can count"
            raise GridError(f"{option} {spec!r}: STEP = {step:g} gives {size} from START to "
                            f"STOP, more than {MAX_VALUES} (the most a range may have)")
        n = math.floor(steps + 1e-9) + 1
        values = [float(f"{start + i * step:.12g}") for i in range(n)]
    else:
        values = [_number(p, option, spec) for p in text.split(",") if p.strip() != ""]
        if not values:
            raise GridError(f"{option} {spec!r}: no values")
        if len(values) > MAX_VALUES:
            raise GridError(f"{option} {spec!r}: {len(values)} values, more than {MAX_VALUES}")
    bad = [v for v in values if not v > 0]
    if bad:
        raise GridError(f"{option} {spec!r}: {bad[0]:g} is not allowed, every value must be > 0")
    return values


# ---------------------------------------------------------------------------------------------
# loading and validating


def _hint(key: str, allowed) -> str:
    close = difflib.get_close_matches(key, list(allowed), n=1)
    return f"; did you mean {close[0]!r}?" if close else ""


def _pydantic_problems(err: ValidationError) -> list[str]:
    from ..world.scenario import field_path        # one way to write a field's path

    lines = []
    for e in err.errors():
        where = field_path(e["loc"]) or "(top level)"
        if e["type"] == "extra_forbidden" and len(e["loc"]) == 1:
            msg = ("unknown key; allowed: " + ", ".join(StudySpec.model_fields)
                   + _hint(str(e["loc"][0]), StudySpec.model_fields))
        else:
            msg = e["msg"]
        got = "" if e["type"] in ("missing", "extra_forbidden") else f", got {e.get('input')!r}"
        lines.append(f"{where}: {msg}{got}")
    return lines


def _raise(source: str, problems: list[str]) -> None:
    """One problem: one line; several: a line each under a count (as scenario files)."""
    if len(problems) == 1:
        raise StudyError(f"{source}: {problems[0]}")
    if problems:
        raise StudyError(f"{source}: invalid study ({len(problems)} problems):\n  "
                         + "\n  ".join(problems))


def validate_study_spec(data: dict, source: str = "<study>") -> StudySpec:
    """Validate a study mapping; raise :class:`StudyError` listing every problem at once.

    Checks the types with pydantic, then the seeds, grid, strategies and fault set labels by
    hand (their rules depend on the parameter table and the strategy registry) for every
    field whose type is right, so one error lists the problems of all fields (as scenario
    files do). The scenarios are checked by :func:`expand`.
    """
    if not isinstance(data, dict):
        raise StudyError(f"{source}: a study is a table of keys, got {type(data).__name__}")
    try:
        spec, problems, bad = StudySpec.model_validate(data), [], set()
    except ValidationError as err:
        problems = _pydantic_problems(err)
        bad = {e["loc"][0] for e in err.errors() if e["loc"]}
        spec = StudySpec.model_construct(**{k: v for k, v in data.items()
                                            if k in StudySpec.model_fields and k not in bad})
    if "seeds" in data and "seeds" not in bad:
        problems += _seed_problems(spec)[1]
    if "grid" not in bad:
        problems += _grid(spec)[1]
    if "strategies" not in bad:
        problems += _strategies(spec)[1]
    if "safety" not in bad:
        problems += _safety(spec)[1]
    if "fault_sets" not in bad:
        # (model_construct leaves them tables when another field failed)
        labels = [f["label"] if isinstance(f, dict) else f.label for f in spec.fault_sets]
        problems += [f"fault_sets: label {x!r} is used twice"
                     for x in dict.fromkeys(x for x in labels if labels.count(x) > 1)]
    _raise(source, problems)
    episode_count(spec, source)
    return spec


def _safety(spec: StudySpec) -> tuple[list[tuple[str, Optional[dict]]], list[str]]:
    """The spec's safety stages as (label, resolved spec or None for none) and the problems:
    each must be a kind or a table that swarmhunt.safety.resolve accepts; labels unique."""
    from ..safety import resolve

    out, problems = [], []
    for i, entry in enumerate(spec.safety):
        try:
            full = resolve(entry)
        except ValueError as e:
            problems.append(f"safety[{i}]: {e}")
            continue
        info = [f"{k}={v:g}" for k, v in full.items() if k != "kind"
                and isinstance(entry, dict) and k in entry]
        label = full["kind"] + (":" + ",".join(info) if info else "")
        if label in [x for x, _ in out]:
            problems.append(f"safety[{i}]: {label!r} is listed twice")
        out.append((label, None if full["kind"] == "none" else full))
    return out, problems


def safety_entries(spec: StudySpec) -> list[tuple[str, Optional[dict]]]:
    """The safety axis of a validated spec: [(label, stage)]; [(\"\", keep the scenario's)]
    when it has none."""
    return _safety(spec)[0] or [("", "keep")]


def builtin_study_names() -> list[str]:
    """Names of the studies shipped inside the package (``studies/builtin/*.toml``)."""
    root = resources.files("swarmhunt.studies") / "builtin"
    return sorted(p.name[:-5] for p in root.iterdir() if p.name.endswith(".toml"))


def load_study_spec(name_or_path: str | Path) -> tuple[StudySpec, Optional[Path]]:
    """Load a built-in study by name or a study TOML file by path.

    Returns (spec, folder of the file, None for a built-in): relative scenario paths are
    looked up in that folder first.
    """
    from ..world.tomlfile import parse_toml, read_text

    path = Path(name_or_path)
    if path.is_file():     # one line naming the file for UTF-16, Latin-1 or binary files
        text, source, folder = read_text(path, "study", StudyError), str(path), path.parent
    elif str(name_or_path) in builtin_study_names():
        res = resources.files("swarmhunt.studies") / "builtin" / f"{name_or_path}.toml"
        text, source, folder = res.read_text(encoding="utf-8"), f"built-in {name_or_path}", None
    else:
        raise StudyError(f"no study {str(name_or_path)!r}: not a file, and not a built-in "
                         f"(built-ins: {', '.join(builtin_study_names())})")
    return validate_study_spec(parse_toml(text, source, StudyError), source), folder


def _seed_problems(spec: StudySpec) -> tuple[list[int], list[str]]:
    s = spec.seeds
    if isinstance(s, int):
        if s < 1:
            return [], [f"seeds = {s}: a count must be >= 1 (or give a list of seeds >= 0)"]
        return range(s), []                     # (a list only once the size is checked)
    if not s:
        return [], ["seeds = []: give a count >= 1 or a non-empty list"]
    problems = [f"seeds: {v} is negative; seeds must be >= 0" for v in s if v < 0]
    problems += [f"seeds: {v} is listed twice" for v in dict.fromkeys(v for v in s
                                                                      if s.count(v) > 1)]
    return list(s), problems


def seed_values(spec: StudySpec, source: str = "<study>") -> list[int]:
    """The seeds: ``seeds = N`` gives 0..N-1 (N ≥ 1); a list must be whole numbers ≥ 0."""
    seeds, problems = _seed_problems(spec)
    _raise(source, problems)
    episode_count(spec, source)
    return list(seeds)


def _grid_values(key: str, raw) -> tuple[list, list[str]]:
    where = f"grid.{key}"
    if isinstance(raw, str):
        try:
            return parse_values(raw, where), []
        except GridError as e:
            return [], [str(e)]
    if not isinstance(raw, list):
        return [], [f"{where} = {raw!r}: give a list of values or START:STOP:STEP"]
    if not raw:
        return [], [f"{where} = []: empty; give at least one value"]
    for v in raw:
        if isinstance(v, float) and not math.isfinite(v):
            return [], [f"{where}: {v!r} is not finite"]
        if not isinstance(v, (int, float, bool)):
            return [], [f"{where}: {v!r} is not a number or true/false"]
    return list(raw), []


def _grid(spec: StudySpec) -> tuple[dict, list[str]]:
    """({key: values}, problems) of the spec's [grid], without its mode."""
    from ..model.params import FIELD_NAMES

    grid = dict(spec.grid)
    mode = grid.pop("mode", "product")
    problems = []
    if mode not in ("product", "zip"):
        problems.append(f"grid.mode = {mode!r}: allowed 'product' or 'zip'")
    allowed = (*SCENARIO_KEYS, *FIELD_NAMES)
    for key in [k for k in grid if k not in allowed]:
        problems.append(f"grid.{key}: unknown parameter; allowed: mode, {', '.join(allowed)} "
                        f"(see `swarmhunt params`){_hint(key, allowed)}")
    if spec.grid and not grid:
        problems.append("grid: only mode is given; list at least one parameter or leave "
                        "[grid] out")
    values = {}
    for k in [k for k in grid if k in allowed]:
        values[k], bad = _grid_values(k, grid[k])
        problems += bad
    if problems:
        return values, problems
    if mode == "zip":
        lengths = {k: len(v) for k, v in values.items()}
        if len(set(lengths.values())) > 1:
            problems.append("grid: mode 'zip' needs lists of one length, got "
                            + ", ".join(f"{k} {n}" for k, n in lengths.items()))
    return values, problems


def grid_size(spec: StudySpec, source: str = "<study>") -> int:
    """The number of grid points (1 for an empty grid), without making them."""
    values, problems = _grid(spec)
    _raise(source, problems)
    if spec.grid.get("mode") == "zip":
        return len(next(iter(values.values())))
    return math.prod(len(v) for v in values.values())


def grid_points(spec: StudySpec, source: str = "<study>") -> list[dict]:
    """The grid as a list of {key: value} points, in order (the last key varies fastest).

    ``mode = "product"`` (default): every combination; ``"zip"``: the i-th value of every
    key together (all lists equally long). An empty ``[grid]`` is one point, {}. Keys: the
    parameters of :class:`~swarmhunt.Params` and ``control_period``. The only grid expansion
    of the package (``check --sweep``'s grid is a study: :func:`.sweep.sweep_study`).
    """
    n = grid_size(spec, source)
    if n > MAX_EPISODES:
        raise StudyError(f"{source}: grid: {n:,} points, more than {MAX_EPISODES:,} (the cap "
                         "on a study's episodes, MAX_EPISODES)")
    values = _grid(spec)[0]
    combos = (zip(*values.values()) if spec.grid.get("mode") == "zip"
              else itertools.product(*values.values()))
    return [dict(zip(values, c)) for c in combos]


# ---------------------------------------------------------------------------------------------
# strategies (through the registry of swarmhunt.strategies)


def check_strategy(name: str, params: dict, where: str) -> dict:
    """The strategy ``name`` with ``params`` resolved (every parameter, defaults filled in);
    raise :class:`StudyError` unless it is a known strategy taking these parameters."""
    from ..strategies import resolve

    try:
        return resolve({"name": name, **params})
    except (KeyError, ValueError, TypeError) as e:
        msg = e.args[0] if e.args else str(e)
        raise StudyError(f"{where}: {msg}") from None


def _strategies(spec: StudySpec) -> tuple[list[tuple[str, dict]], list[str]]:
    out, seen, problems = [], [], []
    for i, entry in enumerate(spec.strategies):
        where = f"strategies[{i}]"
        if isinstance(entry, str):
            name, params = entry, {}
        else:
            if "name" not in entry or not isinstance(entry["name"], str):
                problems.append(f"{where}: a table needs name = \"<strategy>\", got {entry!r}")
                continue
            params = {k: v for k, v in entry.items() if k != "name"}
            name = entry["name"]
        try:
            full = check_strategy(name, params, where)
        except StudyError as e:
            problems.append(str(e))
            continue
        if "module" in full:         # a plug-in: its name, and where workers load it from
            name, params = full["name"], {**params, "module": full["module"]}
        if full in seen:
            problems.append(f"{where}: {entry!r} is listed twice (same strategy and "
                            "parameters as an earlier entry)")
            continue
        seen.append(full)
        out.append((name, params))
    return out, problems


def strategy_entries(spec: StudySpec, source: str = "<study>") -> list[tuple[str, dict]]:
    """The strategies as (name, parameter overrides as given), validated, in the order given.
    Two entries that resolve to the same strategy and parameters are an error."""
    out, problems = _strategies(spec)
    _raise(source, problems)
    return out


# ---------------------------------------------------------------------------------------------
# expansion into episodes


@dataclass(frozen=True)
class Group:
    """Episodes that run on one scenario (one simulate_batch call per chunk of them).

    scenario: the resolved scenario with the grid's scenario-level keys applied (seed 0);
    label: its name; index: position in the study; fault_set: the label of the study's fault
    set it runs under ("" without fault sets); safety: its safety stage's label ("" when the
    study lists none).
    """
    index: int
    label: str
    scenario: Any
    toml: str
    fault_set: str = ""
    safety: str = ""


@dataclass(frozen=True)
class Point:
    """One grid point on one scenario: its parameter overrides and resolved digest."""
    group: int
    values: dict
    params: dict          # the model-parameter part of ``values``
    digest: str           # sha256 of the resolved scenario's TOML text (seed 0)
    columns: dict         # every parameter differing from the defaults, with its value


@dataclass(frozen=True, slots=True)
class Episode:
    """One episode: indexes into the expansion's points and strategies, the seed, the id."""
    id: str
    point: int
    strategy: int
    seed: int


@dataclass
class Expansion:
    """A study resolved: groups, points, strategies, episodes (see :func:`expand`)."""
    spec: StudySpec
    groups: list[Group]
    points: list[Point]
    strategies: list[tuple[str, dict]]
    episodes: list[Episode]
    param_columns: list[str]
    version: str

    def __len__(self):
        return len(self.episodes)

    def fingerprint(self) -> dict:
        """What a stored study is compared with on a rerun: the spec, the digest of every
        resolved scenario (a scenario file edited since changes it) and the version."""
        spec = self.spec.model_dump(mode="json")
        if not spec.get("record"):          # (folders made before the field existed match)
            spec.pop("record", None)
        return dict(spec=spec, version=self.version,
                    scenarios={g.label: hashlib.sha256(g.toml.encode()).hexdigest()[:16]
                               for g in self.groups})


def scenario_for(name: str, folder: Optional[Path]):
    from ..world.scenario import load_scenario

    if folder is not None and not Path(name).is_absolute() and (folder / name).is_file():
        return load_scenario(folder / name)
    return load_scenario(name)


def strategy_text(name: str, params: dict) -> str:
    """The canonical text of a strategy and its parameters, every default filled in (part of
    the episode id): ``{"name":"pursuit","speed_fraction":1.0}``."""
    from ..strategies import entry

    full = check_strategy(name, params, "strategy")
    if "module" in full:                         # a plug-in: its code's version too
        full["code"] = entry(full["name"]).digest[:16]
    return json.dumps(full, sort_keys=True, separators=(",", ":"))


def episode_id(scenario_digest: str, strategy: str, seed: int, periods: int,
               stop_on_capture: bool, version: str) -> str:
    """The stable id of an episode: sha256 over the resolved scenario's digest (its TOML text
    with seed 0), the strategy text (:func:`strategy_text`), the seed, the period limit,
    stop_on_capture and the package version; 20 hex digits (80 bits)."""
    text = json.dumps([scenario_digest, strategy, int(seed), int(periods), bool(stop_on_capture),
                       version], separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()[:20]


def episode_count(spec: StudySpec, source: str = "<study>") -> tuple[int, str]:
    """(episodes, the product that gives them as text) of a validated spec, computed from the
    counts alone (nothing is built); a count above :data:`MAX_EPISODES` is a
    :class:`StudyError` that states it."""
    s = spec.seeds
    factors = [(len(spec.scenarios), "scenario(s)")]
    if spec.fault_sets:
        factors.append((len(spec.fault_sets), "fault set(s)"))
    if spec.safety:
        factors.append((len(spec.safety), "safety stage(s)"))
    factors += [(grid_size(spec, source), "grid point(s)"),
                (len(spec.strategies), "strateg(y/ies)"),
                (s if isinstance(s, int) else len(s), "seed(s)")]
    n = math.prod(f for f, _ in factors)
    text = f"{n:,} episodes (" + " × ".join(f"{f:,} {what}" for f, what in factors) + ")"
    if n > MAX_EPISODES:
        raise StudyError(f"{source}: {text}: more than {MAX_EPISODES:,}, the most one study "
                         "may hold (its episodes are kept in memory, about 250 bytes each); "
                         "split it into several studies, e.g. by seed ranges")
    return n, text


def expand(spec: StudySpec, folder: Optional[Path] = None, source: str = "<study>",
           version: Optional[str] = None) -> Expansion:
    """Resolve ``spec`` into groups, grid points and episodes with their ids.

    Every scenario and every grid point on it is validated here (a ScenarioError or a bad
    parameter combination is a :class:`StudyError` naming the scenario and the point), so a
    bad study fails before anything runs. Episodes come scenario by scenario, grid point by
    grid point, strategy by strategy, seed by seed. Memory: about 250 bytes per episode.
    """
    from .. import __version__
    from ..model.params import Params
    from ..world.scenario import ScenarioError

    version = version or __version__
    seeds = seed_values(spec, source)             # the size is checked before anything is built
    points_spec = grid_points(spec, source)
    strategies = strategy_entries(spec, source)
    defaults = Params()
    grid_keys = [k for k in (points_spec[0] if points_spec else {}) if k not in SCENARIO_KEYS]
    groups, points, changed = [], [], set(grid_keys)
    labels = {}
    for si, name in enumerate(spec.scenarios):
        try:
            base = scenario_for(name, folder)
        except ScenarioError as e:
            raise StudyError(f"{source}: scenarios[{si}]: {e}") from None
        label = base.name if base.name not in labels else f"{base.name}#{si}"
        labels[label] = si
        by_level = {}
        for fs, (sl, sf), pv in itertools.product(spec.fault_sets or [None],
                                                  safety_entries(spec), points_spec):
            level = {k: v for k, v in pv.items() if k in SCENARIO_KEYS}
            params = {k: v for k, v in pv.items() if k not in SCENARIO_KEYS}
            key = json.dumps([level, fs.label if fs else None, sl], sort_keys=True)
            try:
                if key not in by_level:
                    # seed 0 and the default strategy: the episode's seed and the study's
                    # strategies replace the scenario's own (and its fault sets the faults)
                    strategy = ({"strategy": DEFAULT_STRATEGY}
                                if "strategy" in type(base).model_fields else {})
                    faults = {"faults": fs.faults} if fs is not None else {}
                    stage = {} if sf == "keep" else {"safety": sf or "none"}
                    sc = base.with_changes(seed=0, **level, **strategy, **faults, **stage, **(
                        {"max_periods": spec.periods} if spec.periods else {})).resolved()
                    by_level[key] = len(groups)
                    groups.append(Group(len(groups), label, sc, sc.to_toml(),
                                        fs.label if fs else "", sl))
                g = groups[by_level[key]]
                full = g.scenario.with_changes(params=params) if params else g.scenario
                mp = full.model_params               # the cross-field checks of Params
            except (ScenarioError, ValueError) as e:
                raise StudyError(f"{source}: scenarios[{si}] ({label}) at grid point "
                                 f"{pv}" + (f", fault set {fs.label!r}" if fs else "")
                                 + f": {e}") from None
            cols = {f: getattr(mp, f) for f in type(defaults).__dataclass_fields__
                    if getattr(mp, f) != getattr(defaults, f)}
            changed.update(cols)
            digest = hashlib.sha256(full.to_toml().encode()).hexdigest()
            points.append(Point(g.index, pv, params, digest, cols))
    texts = [strategy_text(n_, p) for n_, p in strategies]
    episodes = []
    for pi, p in enumerate(points):
        limit = groups[p.group].scenario.max_periods
        for ti, st in enumerate(texts):
            for seed in seeds:
                episodes.append(Episode(episode_id(p.digest, st, seed, limit,
                                                   spec.stop_on_capture, version),
                                        pi, ti, seed))
    order = [f for f in type(defaults).__dataclass_fields__ if f in changed]
    return Expansion(spec, groups, points, strategies, episodes, order, version)
