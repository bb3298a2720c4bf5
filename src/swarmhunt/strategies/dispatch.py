"""The compiled dispatch from a world's strategy id to its decision.

Adding a strategy: write ``strategies/<name>.py`` with ``INFO`` (a unique ``sid``) and a
compiled ``decide(j, s, S, mem) -> (vx, vy, entered)``, add it to ``DECIDE`` and one branch to
:func:`decide` here, and its module name to ``MODULES`` in ``strategies/__init__.py``.

Two ways in: :func:`decide` branches on the id at run time (every strategy is compiled into
the caller); :func:`decide_as` picks at compile time from a literal ``kind`` (the engine
passes the one strategy id all worlds of a run share), so a run compiles only its own
strategy. ``kind = MIXED`` falls back to :func:`decide` (a batch mixing strategies).
"""

from numba import njit, types
from numba.extending import overload

from . import apf, cyclic_pursuit, encirclement, group_chase, lp_rule, pursuit, svf

SVF, PURSUIT = 0, 1
LP_RULE, ENCIRCLEMENT, CYCLIC_PURSUIT, APF, GROUP_CHASE = 2, 3, 4, 5, 6
EXTERNAL, RESIDUAL = 100, 101   # the RL environment's actions (act), raw or added to SVF's
MIXED = -1                      # decide_as: the worlds mix strategies, decide per world


@njit(cache=True)
def external(j, s, S, mem):
    """The RL environment's action for robot j, as given (L/T, world frame)."""
    return s.act[j, 0], s.act[j, 1], 0


@njit(cache=True)
def residual(j, s, S, mem):
    """SVF's decision (Fig 3, eq 14) plus the RL environment's action for robot j."""
    vx, vy, entered = svf.decide(j, s, S, mem)
    return vx + s.act[j, 0], vy + s.act[j, 1], entered


DECIDE = {SVF: svf.decide, PURSUIT: pursuit.decide, LP_RULE: lp_rule.decide,
          ENCIRCLEMENT: encirclement.decide, CYCLIC_PURSUIT: cyclic_pursuit.decide,
          APF: apf.decide, GROUP_CHASE: group_chase.decide, EXTERNAL: external,
          RESIDUAL: residual}


@njit(cache=True)
def decide(sid, j, s, S, mem):
    """Robot j's desired velocity v_je (L/T, world frame) of this period under strategy sid,
    and 1 when it entered following barriers (SVF only)."""
    if sid == PURSUIT:
        return pursuit.decide(j, s, S, mem)
    if sid == LP_RULE:
        return lp_rule.decide(j, s, S, mem)
    if sid == ENCIRCLEMENT:
        return encirclement.decide(j, s, S, mem)
    if sid == CYCLIC_PURSUIT:
        return cyclic_pursuit.decide(j, s, S, mem)
    if sid == APF:
        return apf.decide(j, s, S, mem)
    if sid == GROUP_CHASE:
        return group_chase.decide(j, s, S, mem)
    if sid == EXTERNAL:
        return external(j, s, S, mem)
    if sid == RESIDUAL:
        return residual(j, s, S, mem)
    return svf.decide(j, s, S, mem)


def decide_as(kind, sid, j, s, S, mem):
    """:func:`decide` for compiled code, with the strategy chosen at compile time from the
    literal ``kind`` (a strategy id, or MIXED: ``sid`` chooses at run time)."""
    raise NotImplementedError("decide_as is called from compiled code only")


@overload(decide_as, prefer_literal=True)
def _decide_as(kind, sid, j, s, S, mem):
    k = kind.literal_value if isinstance(kind, types.IntegerLiteral) else MIXED
    if k == MIXED or k not in DECIDE:
        return lambda kind, sid, j, s, S, mem: decide(sid, j, s, S, mem)
    one = DECIDE[k]
    return lambda kind, sid, j, s, S, mem: one(j, s, S, mem)
