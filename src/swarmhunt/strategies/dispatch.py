"""The compiled dispatch from a world's strategy id to its decision, generated from the
registry (:func:`swarmhunt.strategies.entries`): nothing here names a strategy but the
RL environment's two action modes.

Two ways in: :func:`decide` branches on the id at run time (every registered strategy is
compiled into the caller, a chain of ``if sid == ...`` generated from the registry);
:func:`decide_as` picks at compile time from a literal ``kind`` (the engine passes the one
strategy id all worlds of a run share), so a run compiles only its own strategy.
``kind = MIXED`` falls back to the run-time chain (a batch mixing strategies); with plug-ins
among the worlds the kind is :func:`mixed_kind`'s key of their ids instead (any kind that is
no strategy id compiles the chain).
"""

import hashlib

from numba import njit, types
from numba.extending import overload

from . import DEFAULT, entries, get, versions
from .plugins import PLUGIN_BASE
from .svf import decide as _svf_decide

EXTERNAL, RESIDUAL = 100, 101   # the RL environment's actions (act), raw or added to SVF's
MIXED = -1                      # decide_as: the worlds mix strategies, decide per world


@njit(cache=True)
def external(j, s, S, mem):
    """The RL environment's action for robot j, as given (L/T, world frame)."""
    return s.act[j, 0], s.act[j, 1], 0


@njit(cache=True)
def residual(j, s, S, mem):
    """SVF's decision (Fig 3, eq 14) plus the RL environment's action for robot j."""
    vx, vy, entered = _svf_decide(j, s, S, mem)
    return vx + s.act[j, 0], vy + s.act[j, 1], entered


def mixed_kind(ids) -> int:
    """The literal ``kind`` of worlds whose strategy ids are ``ids`` when they differ (or
    with SWARMHUNT_KERNELS=general): MIXED while every id is a built-in one, else a negative
    key of the plug-in ids among them, so that each set of plug-ins (each version of each
    plug-in file: their ids are hashes of their source) has its own compiled chain and a
    kernel compiled or cached without a plug-in never runs its worlds."""
    extra = tuple(sorted({int(i) for i in ids if int(i) >= PLUGIN_BASE}))
    if not extra:
        return MIXED
    key = hashlib.sha1(",".join(map(str, extra)).encode()).hexdigest()
    kind = MIXED - 1 - int(key[:12], 16)
    _KEYED[kind] = extra
    return kind


_KEYED = {}      # mixed_kind's keys in this process: kind -> the plug-in ids it chains


def table(plugin_ids=()) -> dict:
    """The compiled decisions by id: the built-in strategies, the env's two modes and the
    plug-ins ``plugin_ids`` (only these: a kernel's cached code refers to the module of every
    decision compiled into it, so a kernel must hold only the plug-ins its worlds load)."""
    out = {e.info.sid: e.decide for e in entries() if e.info.sid < PLUGIN_BASE}
    out[EXTERNAL], out[RESIDUAL] = external, residual
    known = versions()
    out.update({sid: known[sid].decide for sid in plugin_ids if sid in known})
    return out


def _chain(plugin_ids=()):
    """The run-time chain ``if sid == i: return decide_i(...)`` over :func:`table`, the
    default strategy last (an unknown id decides as the default, as before)."""
    tab, default = table(plugin_ids), get(DEFAULT).sid
    lines = ["def chain(kind, sid, j, s, S, mem):"]
    for sid in tab:
        if sid != default:
            lines += [f"    if sid == {sid}:", f"        return d{sid}(j, s, S, mem)"]
    lines.append(f"    return d{default}(j, s, S, mem)")
    scope = {f"d{sid}": fn for sid, fn in tab.items()}
    exec(compile("\n".join(lines), "<swarmhunt.strategies.dispatch chain>", "exec"), scope)
    return scope["chain"]


def decide_as(kind, sid, j, s, S, mem):
    """Robot j's desired velocity v_je (L/T, world frame) of this period and 1 when it entered
    following barriers (SVF only), for compiled code: the strategy is chosen at compile time
    from the literal ``kind`` (a strategy id), or at run time from ``sid`` when ``kind`` is
    MIXED."""
    raise NotImplementedError("decide_as is called from compiled code only")


@overload(decide_as, prefer_literal=True)
def _decide_as(kind, sid, j, s, S, mem):
    k = kind.literal_value if isinstance(kind, types.IntegerLiteral) else MIXED
    tab = table((k,) if k >= PLUGIN_BASE else ())
    if k not in tab:
        return _chain(_KEYED.get(k, ()))
    one = tab[k]
    return lambda kind, sid, j, s, S, mem: one(j, s, S, mem)


def _scalars() -> dict:
    """The built-in strategies with a scalar path (Entry.scalar), by id."""
    return {e.info.sid: e.scalar for e in entries()
            if e.info.sid < PLUGIN_BASE and e.scalar is not None}


def has_scalar(kind, sid):
    """For compiled code: whether the strategy (literal ``kind``, or ``sid`` when MIXED) has a
    scalar path (:func:`scalar_as`)."""
    raise NotImplementedError("has_scalar is called from compiled code only")


@overload(has_scalar, prefer_literal=True)
def _has_scalar(kind, sid):
    k = kind.literal_value if isinstance(kind, types.IntegerLiteral) else MIXED
    ids = tuple(_scalars())
    if k != MIXED:
        yes = k in ids
        return lambda kind, sid: yes
    return lambda kind, sid: sid in ids


def scalar_as(kind, sid, j, fb, terms, nearest, vh, P):
    """For compiled code: the scalar path of the strategy (literal ``kind``, or ``sid`` when
    MIXED), for robot j's terms row (a tuple), ``nearest`` = (ia, da, db, barrier): its
    nearest object ia (-1 none), the distances da, db (L), the nearest object's barrier id,
    and ``vh`` = (vhx, vhy) the perceived target velocity; only called where
    :func:`has_scalar` is true."""
    raise NotImplementedError("scalar_as is called from compiled code only")


@overload(scalar_as, prefer_literal=True)
def _scalar_as(kind, sid, j, fb, terms, nearest, vh, P):
    k = kind.literal_value if isinstance(kind, types.IntegerLiteral) else MIXED
    tab = _scalars()
    if k in tab:
        one = tab[k]
        return lambda kind, sid, j, fb, terms, nearest, vh, P: one(j, fb, terms, nearest, vh, P)
    default = tab[get(DEFAULT).sid]
    lines = ["def chain(kind, sid, j, fb, terms, nearest, vh, P):"]
    for sid_ in tab:
        lines += [f"    if sid == {sid_}:",
                  f"        return s{sid_}(j, fb, terms, nearest, vh, P)"]
    lines.append("    return s0(j, fb, terms, nearest, vh, P)")
    scope = {f"s{i}": fn for i, fn in tab.items()}
    scope["s0"] = default
    exec(compile("\n".join(lines), "<swarmhunt.strategies.dispatch scalar chain>", "exec"),
         scope)
    return scope["chain"]


@njit(cache=True)
def decide(sid, j, s, S, mem):
    """:func:`decide_as` with the strategy chosen at run time by ``sid``."""
    return decide_as(MIXED, sid, j, s, S, mem)
