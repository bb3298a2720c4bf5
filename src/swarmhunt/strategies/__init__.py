"""Hunting strategies on one engine: each is a compiled per-robot decision (v_je of a period)
with typed parameters; sensing, the period motion (12)-(16), the prey, obstacles, collisions,
records, termination and metrics are shared (see docs/architecture.md and docs/strategies.md).

The registry: the built-in strategies of :data:`BUILTIN` (modules of this package with ``INFO``,
a :class:`~.base.StrategyInfo`, and a compiled ``decide(j, s, S, mem)``; id = position), then
the plug-ins: strategies in the user's own files or packages (:mod:`.plugins`,
docs/tutorial-strategy.md), added by :func:`register`, by a ``FILE.py:NAME`` /
``package.module:NAME`` reference wherever a strategy is named, or by the
``swarmhunt.strategies`` entry-point group (id = a hash of the plug-in's source). The run-time
dispatch chain (:mod:`.dispatch`) is generated from the same entries.

``names()`` lists them, ``get(name)`` gives a :class:`~.base.StrategyInfo` (with its ``sid``),
``resolve(spec)`` validates a name or ``{"name": ..., **params}`` into a full dict with every
parameter, and ``param_row(spec)`` gives the kernel's (sid, parameter row).
"""

from __future__ import annotations

import dataclasses
from functools import lru_cache
from importlib import import_module

import numpy as np

from . import plugins
from .base import (  # noqa: F401
    N_STRATEGY_PARAMS, Sensed, StrategyInfo, StrategyParam, check_params,
)

# The registry: every built-in strategy module, in the order `swarmhunt strategies` lists them.
# A strategy's id (StrategyInfo.sid, what the compiled loop dispatches on) is its position here.
BUILTIN = ("svf", "pursuit", "lp_rule", "encirclement", "cyclic_pursuit", "apf", "group_chase",
           "svf_plus")
DEFAULT = "svf"


@dataclasses.dataclass(frozen=True)
class Entry:
    """One registered strategy: its info (with its id), its compiled decision, where it is
    defined (a file, for messages) and, for a plug-in, ``module``: how another process loads
    it (an absolute file path or a module name; None for built-ins and for strategies
    registered by a direct :func:`register` call only)."""
    info: StrategyInfo
    decide: object
    where: str = "swarmhunt (built-in)"
    module: object = None
    # optional: the same decision from robot j's own terms row and its nearest objects as
    # scalars, decide_scalar(j, fb, terms, nearest, vh, P) -> (vx, vy, entered) with
    # nearest = (ia, da, db, barrier) and vh = (vhx, vhy); the loop then passes no bundle per
    # robot (svf: measured ~25% of a paper-sim1 period, docs/performance.md)
    digest: str = ""
    scalar: object = None
    # optional: the strategy's own stability conditions (what `swarmhunt check` prints),
    # conditions(params, control_period, n_robots, values, obstacle_speeds, obstacle_names)
    # -> list of model.stability.Condition; None: it states none (svf's are the paper's)
    conditions: object = None


@lru_cache(maxsize=None)
def _builtin() -> tuple[Entry, ...]:
    out = []
    for sid, mod_name in enumerate(BUILTIN):
        mod = import_module(f".{mod_name}", __name__)
        out.append(Entry(dataclasses.replace(mod.INFO, sid=sid), mod.decide,
                         where=f"swarmhunt.strategies.{mod_name} (built-in)",
                         scalar=getattr(mod, "decide_scalar", None),
                         conditions=getattr(mod, "conditions", None)))
    return tuple(out)


_PLUGINS: dict = {}          # name -> Entry, in registration order (after the built-ins)
_VERSIONS: dict = {}         # sid -> Entry: every plug-in version registered in this process
_ENTRY_POINTS_LOADED = []    # [True] once the swarmhunt.strategies entry points are loaded
_LOADING: list = []          # the module a plug-in is being loaded from (register's default)


def entries() -> tuple[Entry, ...]:
    """The registry's entries: the built-ins (id = position), then the plug-ins (entry points
    of the ``swarmhunt.strategies`` group, loaded on first call, and registered ones)."""
    _load_entry_points()
    return _builtin() + tuple(_PLUGINS.values())


def register(info, decide=None, *, module=None, conditions=None):
    """Add a plug-in strategy to the registry, after the built-ins: ``info`` a
    :class:`~.base.StrategyInfo`, ``decide`` its compiled ``decide(j, s, S, mem)``. As a
    decorator: ``@register(INFO)`` above ``@njit def decide(...)``. Returns the decide.

    Its id is a hash of its name and source (:mod:`.plugins`), so an edited file is a new
    kernel. A name already taken by a strategy defined elsewhere is an error naming both
    places; the same name from the same place replaces the entry (the file was edited).
    ``module``: how worker processes load it again (a file path or a module name); default
    the module being loaded by a ``FILE:NAME`` / ``module:NAME`` reference, else none (the
    strategy then exists in this process only)."""
    if decide is None:
        return lambda fn: register(info, fn, module=module, conditions=conditions)
    _add(info, decide, module, conditions)
    return decide


def _add(info, decide, module=None, conditions=None) -> Entry:
    if module is None and _LOADING:
        module = _LOADING[-1]
    where = plugins.where_defined(decide, module)
    plugins.check(info, decide, where)
    dig = plugins.digest(info.name, decide)
    entry = Entry(dataclasses.replace(info, sid=plugins.sid_of(dig)), decide, where,
                  str(module) if module is not None else None, dig, conditions=conditions)
    for e in _builtin():
        if e.info.name == info.name:
            raise plugins.PluginError(f"strategy name {info.name!r} is defined twice: in "
                                      f"{where} and in {e.where}: rename the plug-in")
    old = _PLUGINS.get(info.name)
    if old is not None and old.where != where:
        raise plugins.PluginError(f"strategy name {info.name!r} is defined twice: in {where} "
                                  f"and in {old.where}: rename one of them")
    _PLUGINS[info.name] = entry
    _VERSIONS[entry.info.sid] = entry
    return entry


def versions() -> dict:
    """Every plug-in version registered in this process by id (an edited file replaces its
    entry in :func:`entries` but a world made before still runs its own version)."""
    return dict(_VERSIONS)


def unregister(name: str) -> None:
    """Remove a plug-in from the registry (built-ins stay)."""
    _PLUGINS.pop(name, None)


def _register_module(mod, location, name: str, where: str) -> Entry:
    """The entry ``name`` of a loaded plug-in module: the strategies it registered while
    loading, else its module-level ``INFO`` and ``decide``."""
    found = {e.info.name: e for e in _PLUGINS.values()
             if getattr(e.decide, "py_func", e.decide).__module__ == mod.__name__}
    if name not in found:
        info = getattr(mod, "INFO", None)
        if info is None and not found:
            raise plugins.PluginError(
                f"{where}: no INFO here: define INFO = StrategyInfo(name={name!r}, ...) and a "
                "compiled decide(j, s, S, mem), or call swarmhunt.strategies.register(INFO, "
                "decide)")
        if info is not None and getattr(info, "name", None) == name:
            return _add(info, getattr(mod, "decide", None), location,
                        getattr(mod, "conditions", None))
        have = sorted(found) or [getattr(info, "name", repr(info))]
        raise plugins.PluginError(f"{where}: defines strategy {', '.join(map(repr, have))}, "
                                  f"not {name!r}")
    return found[name]


def load(ref: str, module=None) -> Entry:
    """The entry of a plug-in named ``FILE.py:NAME`` or ``package.module:NAME`` (or NAME with
    ``module`` given), loading and registering it (again when its file changed)."""
    where, name = (module, ref) if module is not None else plugins.split_ref(ref)
    if not where or not name:
        raise plugins.PluginError(f"strategy {ref!r}: write FILE.py:NAME or "
                                  "package.module:NAME")
    location = plugins.location(str(where))
    _LOADING.append(location)
    try:
        mod = plugins.load_module(location)
        return _register_module(mod, location, name, plugins.module_file(mod))
    finally:
        _LOADING.pop()


def _load_entry_points() -> None:
    if _ENTRY_POINTS_LOADED:
        return
    _ENTRY_POINTS_LOADED.append(True)
    for ep in plugins.entry_points():
        try:
            load(ep.name, module=ep.module)
        except plugins.PluginError as e:
            dist = getattr(getattr(ep, "dist", None), "name", "?")
            raise plugins.PluginError(f"entry point {ep.name} = {ep.value!r} "
                                      f"({plugins.ENTRY_POINT_GROUP}, distribution {dist}): "
                                      f"{e}") from None


def names() -> list[str]:
    return [e.info.name for e in entries()]


def entry(name: str) -> Entry:
    """The registry entry of ``name`` (a plug-in reference ``FILE.py:NAME`` or
    ``module:NAME`` is loaded)."""
    if ":" in name:
        where, _, rest = name.rpartition(":")
        if "=" in rest or where.strip() in names():       # NAME:param=value is not a name
            raise ValueError(f"strategy.name = {name!r}: unknown strategy (a name here takes "
                             "no parameters: give them as a table, or as NAME:param=value "
                             "to run --strategy); allowed: " + ", ".join(names()) +
                             ", or a plug-in as FILE.py:NAME or package.module:NAME")
        return load(name)
    for e in entries():
        if e.info.name == name:
            return e
    raise ValueError(f"strategy.name = {name!r}: unknown strategy; allowed: "
                     f"{', '.join(names())}, or a plug-in as FILE.py:NAME or "
                     "package.module:NAME")


def get(name: str) -> StrategyInfo:
    return entry(name).info


def resolve(spec) -> dict:
    """A strategy given as a name, a dict ``{"name": ..., **params}`` or None (the default,
    svf) as a full dict: the name and every parameter (defaults filled in, each checked against
    its range). A plug-in is named ``FILE.py:NAME``, ``package.module:NAME`` or ``{"name":
    NAME, "module": FILE or module}``; its full dict keeps ``module`` (an absolute path or
    the module name) so that other processes load it. Errors are ValueError naming the field
    (``strategy.<param>``)."""
    if spec is None:
        spec = DEFAULT
    if isinstance(spec, str):
        spec = {"name": spec}
    if not isinstance(spec, dict):
        raise ValueError(f"strategy = {spec!r}: give a name or a table with 'name'")
    spec = dict(spec)
    name = spec.pop("name", DEFAULT)
    module = spec.pop("module", None)
    if not isinstance(name, str):
        raise ValueError(f"strategy.name = {name!r}: must be a strategy name ({', '.join(names())})")
    if module is not None and not isinstance(module, str):
        raise ValueError(f"strategy.module = {module!r}: must be a file path or a module name")
    e = load(name, module) if module is not None else entry(name)
    info, name = e.info, e.info.name
    values = check_params(info.params, spec, "strategy", f"strategy {name!r}",
                          "none (its parameters are Tables 1-3: [params])")
    out = {"name": name}
    if e.module is not None:
        out["module"] = e.module
    out.update(values)
    return out


def param_row(spec) -> tuple[int, np.ndarray]:
    """The kernel's strategy id and parameter row (float64, N_STRATEGY_PARAMS) of ``spec``."""
    full = resolve(spec)
    info = get(full["name"])
    row = np.zeros(N_STRATEGY_PARAMS)
    for i, p in enumerate(info.params):
        row[i] = full[p.name]
    return info.sid, row
