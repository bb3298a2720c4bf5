"""The paper's strategy: the simplified virtual-force model, eqs (8)-(11) and (14), with
following barriers (Sec 3.2, Fig 3). The law itself lives in :mod:`swarmhunt.model.svf`; this
module puts it on the strategy slot. Its parameters are Tables 1-3 (``swarmhunt params``)."""

from numba import njit

from ..model.barriers import BARRIER_ROBOT
from ..model.svf import robot_decide_at, terms_row
from .base import StrategyInfo

INFO = StrategyInfo(
    name="svf", title="simplified virtual force (the paper)",
    source="the paper, Sec 3, eqs (2)-(16), Fig 3",
    senses="target position; its two nearest objects within s_r^H (robots or obstacle "
           "boundary points) and their kinds k'; perceived target velocity if "
           "perceive_prey_velocity",
    params=())


@njit(cache=True)
def decide(j, s, S, mem):
    """Fig 3 and eq (14) for robot j (see :func:`swarmhunt.model.svf.robot_decide`): the
    scalar form :func:`~swarmhunt.model.svf.robot_decide_at`, which passes no array view."""
    ia = s.nbr[j, 0]
    barrier = BARRIER_ROBOT if ia < s.pose.shape[0] else s.pts_obs[ia - s.pose.shape[0]]
    return robot_decide_at(j, s.fb, terms_row(s.terms, j),
                           (ia, s.nbr_dist[j, 0], s.nbr_dist[j, 1], barrier),
                           (s.vh[j, 0], s.vh[j, 1]), s.P)


# The scalar form of the same decision (the registry's ``scalar`` path: the loop calls it with
# robot j's terms row as a tuple and its nearest objects, no bundle; same arithmetic).
decide_scalar = robot_decide_at
