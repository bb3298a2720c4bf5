"""The stepping engine: one world's state as arrays and the compiled period loop (Fig 4).

A period k reads top to bottom: sense (two nearest objects, Sec 3.1) → record and test
termination (Fig 4, absolute values) → decide (prey: eqs 6-7; robots: Fig 3 or eq 14) →
plan and move (eqs 12-16, closed form) → measure the period's exact minimum robot distance.
See ``docs/architecture.md`` for the state layout and how batches of worlds reuse it.
"""

from __future__ import annotations

import math
import os

import numpy as np
from numba import literally, njit, prange, typeof, types
from numba.extending import intrinsic
from numba.np.arrayobj import make_array, populate_array

from ..model.barriers import BARRIER_NONE, BARRIER_ROBOT, FB_BARRIER, FB_MODE, N_FB
from ..model.forces import dagl
from ..model.motion import min_distance_cs, plan_period, pose_at, travel, turn_time, turned_angle
from ..model.params import (
    P_GAMMA, P_HUNTING_RADIUS, P_NEIGHBOUR_TOLERANCE, P_PERCEIVE_PREY_VELOCITY, P_PREY_RADIUS,
    P_RADIUS_TOLERANCE, P_ROBOT_MAX_ACCEL, P_ROBOT_MAX_SPEED, P_ROBOT_MAX_TURN_ACCEL,
    P_ROBOT_MAX_TURN_RATE, P_ROBOT_RADIUS, P_ROBOT_SENSING_RADIUS, P_ZERO_SPEED,
)
from ..model.prey import (
    N_PREY, PREY_HEADING, PREY_PREV_X, PREY_PREV_Y, PREY_SPEED, PREY_WANDER, PREY_X,
    PREY_Y, next_uniform, prey_advance, prey_decide, prey_move,
)
from ..model.sensing import (
    build_grid, object_kind, object_position, robots_near, sense_all, uses_grid,
)
from ..model.status import ACTIVE, DISABLED, STOPPED, VANISHED, control_mode
from ..model.svf import (
    N_TERMS, T_DIST, T_FAB, T_SIGA, T_SIGB, svf_terms, svf_terms_at, terms_row,
)
from ..model.safety import cap_cruise_speed, segment_limit
from ..safety import NONE as SAFETY_NONE, Q_GAP, Q_GROWTH, Q_KIND, Q_MARGIN, safety_row
from ..strategies import param_row
from ..strategies.base import N_MEMORY, Sensed
from ..strategies.dispatch import MIXED, decide_as, has_scalar, mixed_kind, scalar_as
from ..world.collisions import (
    N_SAMPLES, is_moving, pair_contact_time, prey_obstacle_clearance, robot_obstacle_clearance,
)
from ..world.faults import (
    F_DROPOUT, F_SIGMA_NEIGHBOUR, F_SIGMA_TARGET, F_SIGMA_TRAVEL, F_SIGMA_TURN,
    F_TARGET_RANGE, N_FAULT, N_FAULT_STREAMS, R_ACTUATION, R_DROPOUT, R_SAFETY, R_SENSING,
)
from ..world.geometry import body_frame, obstacle_distance
from ..world.obstacles import build_obstacles
from .state import (  # noqa: F401  (the layout constants are imported from here by run.py)
    C_CLEARANCE, C_OTHER, C_OTHER_KIND, C_PERIOD, C_ROBOT, C_TIME, CLK_CAPTURE,
    CLK_CONTACTS, CLK_FB_ENTRIES, CLK_PERIOD, CLK_SAFETY_CUTS, CLK_WANDER, CONTACT_OBSTACLE,
    CONTACT_ROBOT,
    MIN_PREY_OBSTACLE, MIN_ROBOT_OBSTACLE, MIN_ROBOT_ROBOT, N_CLOCK, H_DIST, H_NBR,
    H_TARGET, H_TERMS, N_HELD, Config, Control, Geometry, Limits, Records, Scratch, WorldState,
    new_records,
)


class World:
    """One world: its :data:`~.state.WorldState` (leading world axis of length 1),
    :data:`~.state.Geometry` and :data:`~.state.Config`, with each state array also
    reachable as an attribute (``world.pose`` is ``world.state.pose[0]``, and so on).
    ``strategy``: a name or ``{"name": ..., **params}`` (default svf). ``safety``: the safety
    stage, a kind or ``{"kind": ..., **params}`` (default none). ``faults``: the fault
    arrays (F, loss_at, loss_mode, fault stream states) of :mod:`swarmhunt.world.faults`, or
    None.
    """

    def __init__(self, pose, prey_xy, prey_heading, params, control_period, seed_state,
                 obstacles=None, max_contacts=4096, strategy=None, faults=None, safety=None):
        m = pose.shape[0]
        fb = np.zeros((m, N_FB), dtype=np.int64)
        fb[:, FB_BARRIER] = BARRIER_NONE
        rng, prey_heading = _start_rng(seed_state, prey_heading)
        prey = np.zeros(N_PREY)
        prey[[PREY_X, PREY_PREV_X]] = prey_xy[0]
        prey[[PREY_Y, PREY_PREV_Y]] = prey_xy[1]
        prey[[PREY_HEADING, PREY_WANDER]] = prey_heading
        prey[PREY_SPEED] = params.prey_walk_speed
        clock = np.zeros(N_CLOCK, dtype=np.int64)
        clock[CLK_CAPTURE] = -1
        if obstacles is None:
            obstacles = build_obstacles([], params.boundary_resolution)
        self.obstacles = obstacles

        def one(a):                         # a world axis of length 1
            return np.ascontiguousarray(a)[None]

        self.state = WorldState(
            pose=one(np.asarray(pose, dtype=np.float64)), fb=one(fb),
            status=one(np.zeros(m, dtype=np.int64)), prey=one(prey),
            rng=one(rng), clock=one(clock), minima=one(np.full(3, math.inf)),
            contacts=one(np.zeros((max_contacts, 6))),
            pts=one(obstacles.pts_body.copy()),   # static obstacles: body = world coordinates
            obs_near=one(np.zeros((obstacles.count, 2))), mem=one(np.zeros((m, N_MEMORY))),
            act=one(np.zeros((m, 2))), frng=one(np.zeros(N_FAULT_STREAMS, dtype=np.uint64)),
            held=one(np.zeros((m, N_HELD))), blocked=one(np.zeros((m, 2), dtype=np.int64)))
        self.state.held[0, :, H_TARGET] = prey_xy[0]   # the target's start is known
        self.state.held[0, :, H_TARGET + 1] = prey_xy[1]
        F, loss_at = np.zeros(N_FAULT), np.full(m, -1, dtype=np.int64)
        F[F_TARGET_RANGE] = np.inf
        loss_mode = np.zeros(m, dtype=np.int64)
        self.has_faults = faults is not None
        if faults is not None:
            F, loss_at, loss_mode, streams = faults
            self.state.frng[0] = streams
        self.geometry = Geometry(
            verts=obstacles.verts, part_start=obstacles.part_start,
            part_closed=obstacles.part_closed, obs_part_start=obstacles.obs_part_start,
            motion=obstacles.motion, obs_bound=obstacles.bounds(), pts_body=obstacles.pts_body,
            pts_obs=obstacles.pts_obs, pts_kind=obstacles.kind[obstacles.pts_obs],
            obs_kind=obstacles.kind)
        sid, row = param_row(strategy)
        self.config = Config(P=one(params.to_array(control_period)), S=one(row),
                             sid=np.array([sid], dtype=np.int64), F=one(F),
                             loss_at=one(loss_at), loss_mode=one(loss_mode),
                             Q=one(safety_row(safety, params.boundary_resolution)))

    @classmethod
    def reseeded(cls, world: "World", seed_states, prey_heading=None):
        """Copies of ``world`` (one without faults) that differ only by their generator's
        start state, one per entry of ``seed_states``: the stacked WorldState and Config
        bundles and the worlds, views into them (see :meth:`use`); what ``World(...)`` gives
        for each seed state, without building each world. prey_heading: the scenario's (None:
        each world draws its own from its generator, as ``World`` does)."""
        if world.has_faults:
            raise ValueError("World.reseeded: worlds with faults draw their faults from the "
                             "seed; build each with World(...)")
        W = len(seed_states)
        st = WorldState(*[np.repeat(a, W, axis=0) for a in world.state])
        cfg = Config(*[np.repeat(a, W, axis=0) for a in world.config])
        out = []
        for i, seed in enumerate(seed_states):
            rng, heading = _start_rng(seed, prey_heading)
            st.rng[i] = rng
            st.prey[i, PREY_HEADING] = st.prey[i, PREY_WANDER] = heading
            w = cls.__new__(cls)
            w.obstacles, w.geometry, w.has_faults = world.obstacles, world.geometry, False
            w.use(st, cfg, i)
            out.append(w)
        return st, cfg, out

    def use(self, state: WorldState, config: Config, w: int):
        """Make this world world ``w`` of a batch's stacked bundles (views, no copies)."""
        self.state = WorldState(*[a[w:w + 1] for a in state])
        self.config = Config(*[a[w:w + 1] for a in config])

    def __getattr__(self, name):
        for bundle in ("state", "config"):
            b = self.__dict__.get(bundle)
            if b is not None and name in b._fields:
                return getattr(b, name)[0]
        g = self.__dict__.get("geometry")
        if g is not None and name == "geo":
            return tuple(g)[:5]
        if g is not None and name in g._fields:
            return getattr(g, name)
        raise AttributeError(name)


def _start_rng(seed_state, prey_heading):
    """A world's generator state (a 1-array of its 64-bit start state) and the prey's start
    heading: as given, else the generator's first draw, uniform in [-π, π) (Table 1)."""
    rng = np.array([seed_state], dtype=np.uint64)
    if prey_heading is None:
        prey_heading = -math.pi + 2.0 * math.pi * next_uniform(rng)
    return rng, prey_heading


def new_record(m, periods, faults=False):
    """Records of one world (a batch of one): see :func:`~.state.new_records`."""
    return new_records(m, periods, 1, faults)


@intrinsic
def _borrow(typingctx, a):
    """A view of array ``a`` that carries no reference count (a NULL meminfo), as the arrays
    a parallel loop's worker receives: passing it to a compiled function, slicing it or
    dropping it updates no count. Each array argument otherwise costs two atomic count
    updates per call, which made the serial path ~1.3× slower than the prange one
    (docs/performance.md). Only for arrays that outlive every use of the view: the bundles'
    arrays, which the caller holds for the whole call."""
    if not isinstance(a, types.Array):
        return None

    def codegen(context, builder, sig, args):
        return _borrowed_array(context, builder, sig.args[0], args[0])

    return a(a), codegen


def _borrowed_array(context, builder, t, value):
    src = make_array(t)(context, builder, value=value)
    out = make_array(t)(context, builder)
    populate_array(out, data=src.data, shape=src.shape, strides=src.strides,
                   itemsize=src.itemsize, meminfo=None)
    return out._getvalue()


@intrinsic
def borrow_all(typingctx, bundle):
    """``bundle`` (a tuple or namedtuple: the state, geometry, config, records or scratch
    bundles, the RL environment's buffers) with every array in it a borrowed view, as
    :func:`_borrow` makes one: a compiled function that passes its bundles on to many calls
    per world (the environment's step) borrows them once, so that no call updates ~50
    reference counts. Only for bundles the caller holds for the whole call (its arguments),
    and only for bundles of arrays alone (anything else is a typing error: a member passed
    through without its reference would be released once too often)."""
    if not isinstance(bundle, types.BaseTuple) or \
            not all(isinstance(t, types.Array) for t in bundle.types):
        return None

    def codegen(context, builder, sig, args):
        out = args[0]
        for i, t in enumerate(sig.args[0].types):
            view = _borrowed_array(context, builder, t, builder.extract_value(out, i))
            out = builder.insert_value(out, view, i)
        return out

    return bundle(bundle), codegen


@njit(cache=True)
def _add_contact(contacts, clock, k, t, robot, other_kind, other, clearance):
    n = clock[CLK_CONTACTS]
    if n < contacts.shape[0]:
        contacts[n, C_PERIOD] = k
        contacts[n, C_TIME] = t
        contacts[n, C_ROBOT] = robot
        contacts[n, C_OTHER_KIND] = other_kind
        contacts[n, C_OTHER] = other
        contacts[n, C_CLEARANCE] = clearance
    clock[CLK_CONTACTS] = n + 1


@njit(cache=True)
def _obstacles_at(t, pts, pts_body, pts_obs, geo, prey, obs_near):
    """Moving obstacles' boundary points at time t (exact motion), and each obstacle's point
    nearest the prey (eq 6's obstacle terms). One frame (cos, sin) per run of an obstacle's
    points: the same numbers as ``body_to_world`` point by point."""
    motion = geo[4]
    last, fx, fy, c, s = -1, 0.0, 0.0, 1.0, 0.0
    for i in range(pts.shape[0]):
        o = pts_obs[i]
        if is_moving(motion, o):
            if o != last:
                fx, fy, c, s = body_frame(motion, o, t)
                last = o
            bx, by = pts_body[i, 0], pts_body[i, 1]
            pts[i, 0], pts[i, 1] = fx + c * bx - s * by, fy + s * bx + c * by
    for o in range(obs_near.shape[0]):
        d, qx, qy = obstacle_distance(prey[PREY_X], prey[PREY_Y], o, geo, t)
        obs_near[o, 0], obs_near[o, 1] = qx, qy


@njit(cache=True, error_model="numpy", inline="always")
def _views(st, cfg, w):
    """World ``w``'s rows of the state and config bundles as borrowed views (:func:`_borrow`:
    the caller holds the bundles), so that passing them to the phases updates no count."""
    s = WorldState(_borrow(st.pose[w]), _borrow(st.fb[w]), _borrow(st.status[w]),
                   _borrow(st.prey[w]), _borrow(st.rng[w]), _borrow(st.clock[w]),
                   _borrow(st.minima[w]), _borrow(st.contacts[w]), _borrow(st.pts[w]),
                   _borrow(st.obs_near[w]), _borrow(st.mem[w]), _borrow(st.act[w]),
                   _borrow(st.frng[w]), _borrow(st.held[w]), _borrow(st.blocked[w]))
    c = Config(_borrow(cfg.P[w]), _borrow(cfg.S[w]), cfg.sid[w], _borrow(cfg.F[w]),
               _borrow(cfg.loss_at[w]), _borrow(cfg.loss_mode[w]), _borrow(cfg.Q[w]))
    return s, c


@njit(cache=True, error_model="numpy", inline="always")
def _geometry(g):
    """The shared geometry bundle as borrowed views."""
    return Geometry(_borrow(g.verts), _borrow(g.part_start), _borrow(g.part_closed),
                    _borrow(g.obs_part_start), _borrow(g.motion), _borrow(g.obs_bound),
                    _borrow(g.pts_body), _borrow(g.pts_obs), _borrow(g.pts_kind),
                    _borrow(g.obs_kind))


@njit(cache=True, error_model="numpy")
def new_scratch(m, n_all, use_grid, faulted, guarded):
    """A world's per-period work arrays (:data:`~.state.Scratch`), allocated once per call:
    the grid's only when ``use_grid``, the perceived copies only when ``faulted``, the
    safety stage's only when ``guarded``."""
    g_n = n_all if use_grid else 0
    nf = m if faulted else 0
    n_cand = 4096 if use_grid else 0
    return Scratch(
        np.empty((m, 2), dtype=np.int64), np.empty((m, 2)), np.empty((m, N_TERMS)),
        np.empty((m, 4)), np.empty(m), np.empty(m), np.empty((m, 2)), np.empty(N_SAMPLES + 1),
        np.empty(m), np.empty(1), np.empty((m, 2)), np.empty((m, 2)),
        np.zeros(m, dtype=np.int64), np.empty((nf, N_TERMS)), np.empty((nf, 2)),
        np.empty((nf, 2), dtype=np.int64), np.zeros((nf, 7)),
        np.empty(4 * g_n + 17, dtype=np.int64), np.empty(g_n, dtype=np.int64),
        np.empty(g_n, dtype=np.int64), np.empty((g_n, 2)), np.empty(n_cand, dtype=np.int64),
        np.ones(m if guarded else 0, dtype=np.int64), np.empty(n_all - m if guarded else 0),
        np.empty((m if guarded else 0, 3)))


@njit(cache=True, error_model="numpy", inline="always")
def _borrow_scratch(x):
    """:func:`new_scratch`'s arrays as borrowed views (the caller holds ``x``)."""
    return Scratch(
        _borrow(x.nbr), _borrow(x.nbr_dist), _borrow(x.terms), _borrow(x.plan),
        _borrow(x.t_contact), _borrow(x.trav), _borrow(x.hcs), _borrow(x.prey_dist),
        _borrow(x.clear), _borrow(x.prey_clear), _borrow(x.tgt), _borrow(x.vh),
        _borrow(x.gone), _borrow(x.pterms), _borrow(x.pnd), _borrow(x.pnbr), _borrow(x.frows),
        _borrow(x.cell_start), _borrow(x.items), _borrow(x.cell_of), _borrow(x.cell_xy),
        _borrow(x.cand), _borrow(x.present), _borrow(x.pad), _borrow(x.seen))


@njit(cache=True, inline="always")
def limits(P):
    """The kinematic and sensing limits a period uses, from the parameter vector (Table 1):
    Γ, a_m^H, w_m^H, w_am^H, v_m^H, the zero-speed threshold, r, c_r, s_r^H."""
    return Limits(P[P_GAMMA], P[P_ROBOT_MAX_ACCEL], P[P_ROBOT_MAX_TURN_RATE],
                  P[P_ROBOT_MAX_TURN_ACCEL], P[P_ROBOT_MAX_SPEED], P[P_ZERO_SPEED],
                  P[P_ROBOT_RADIUS], P[P_HUNTING_RADIUS], P[P_ROBOT_SENSING_RADIUS])


@njit(cache=True, error_model="numpy")
def _period_min_distance(s, x, lim, k, use_grid, grid_on, grid, any_gone):
    """Exact minimum robot-robot distance over the period from the plans (eqs 12-16), and
    every robot-robot contact (centres closer than 2·radius). Pairs that cannot come closer
    than the best so far are skipped; with the grid only nearby pairs are visited. Robots
    that are gone (``x.gone``, a vanish fault) take no part. ``grid_on`` None: the grid
    code is not compiled in (``use_grid`` is then False)."""
    pose, plan, status, nbr, nbr_dist = s.pose, x.plan, s.status, x.nbr, x.nbr_dist
    trav, hcs, gone, cand = x.trav, x.hcs, x.gone, x.cand
    gamma, a_m, radius = lim.gamma, lim.a_m, lim.radius
    kin = (lim.a_m, lim.w_m, lim.w_am)
    m = pose.shape[0]
    best = math.inf
    s_max = 0.0
    for i in range(m):          # distance each robot covers, and its heading after the turn
        trav[i] = travel(gamma - plan[i, 1], plan[i, 2], a_m)
        s_max = max(s_max, trav[i])
        hcs[i, 0] = math.cos(pose[i, 2] + plan[i, 0])
        hcs[i, 1] = math.sin(pose[i, 2] + plan[i, 0])
    # an upper bound on the minimum: any start distance (robots 0 and 1's, the sensed
    # nearest robots')
    ub = math.inf
    if m >= 2 and not any_gone:
        ub = math.sqrt((pose[0, 0] - pose[1, 0]) ** 2 + (pose[0, 1] - pose[1, 1]) ** 2)
    for j in range(m):
        for c in range(2):
            if 0 <= nbr[j, c] < m and not (any_gone and gone[j] != 0):
                ub = min(ub, nbr_dist[j, c])
    reach = math.inf
    if grid_on is not None and use_grid:
        reach = max(ub, 2.0 * radius) + 2.0 * s_max
    # pairs that cannot come closer than it are not searched. (Sensing's distance of the pair
    # may differ from this loop's by an ulp, hence the margin: a skipped pair could never
    # have lowered ``best`` or made a contact, so results are the same as searching all.)
    skip = ub * (1.0 + 1e-12)
    for i in range(m):
        si = trav[i]
        n = m - i - 1
        use_i_grid = False
        if grid_on is not None and use_grid:
            n = robots_near(i, reach, pose, grid, x.cell_start, x.items, cand)
            if n > cand.shape[0]:
                n = m - i - 1
            else:
                use_i_grid = True
        for q in range(n):
            j = cand[q] if use_i_grid else i + 1 + q
            if any_gone and (gone[i] != 0 or gone[j] != 0):
                continue
            dx, dy = pose[i, 0] - pose[j, 0], pose[i, 1] - pose[j, 1]
            d0 = math.sqrt(dx ** 2 + dy ** 2)
            if d0 < best:
                best = d0
            # a lower bound on the pair's distance over the period: its separation along the
            # start direction n (|r(t)| ≥ r(t)·n; each robot moves straight along its heading
            # after the turn, up to its travel), less a margin for the roundings
            if d0 > 1e-150:
                ui = (hcs[i, 0] * dx + hcs[i, 1] * dy) / d0
                uj = (hcs[j, 0] * dx + hcs[j, 1] * dy) / d0
                low = d0 + min(0.0, si * ui) - max(0.0, trav[j] * uj) \
                    - 1e-12 * (d0 + si + trav[j])
            else:                            # (no start direction: both travels)
                low = d0 - si - trav[j]
            if low < max(min(best, skip), 2.0 * radius):
                d = min_distance_cs((pose[i, 0], pose[i, 1], hcs[i, 0], hcs[i, 1], plan[i, 1],
                                     plan[i, 2]), (pose[j, 0], pose[j, 1], hcs[j, 0], hcs[j, 1],
                                                   plan[j, 1], plan[j, 2]),
                                    gamma, a_m, max(best, 2.0 * radius))
                if d < best:
                    best = d
                if d < 2.0 * radius and not (status[i] != ACTIVE and status[j] != ACTIVE):
                    tc = pair_contact_time(pose[i], pose[j], plan[i], plan[j], 2.0 * radius,
                                           gamma, kin)
                    _add_contact(s.contacts, s.clock, k, tc, i, np.int64(CONTACT_ROBOT), j,
                                 d - 2.0 * radius)
                    for r in (i, j):
                        if x.t_contact[r] < 0.0 or tc < x.t_contact[r]:
                            x.t_contact[r] = tc
    return best


@njit(cache=True)
def _gauss(rng):
    """One standard normal draw (Box-Muller) from a SplitMix64 stream ``rng`` (1,)."""
    u1 = 1.0 - next_uniform(rng)               # (0, 1]
    u2 = next_uniform(rng)
    return math.sqrt(-2.0 * math.log(u1)) * math.cos(2.0 * math.pi * u2)


@njit(cache=True)
def _lose_robots(k, status, loss_at, loss_mode, gone):
    """Robot loss faults due at period k (world.faults): mode stop leaves an inert robot (as a
    disabling contact does), vanish removes it from sensing, pairs and the ring. Returns
    whether any robot is gone."""
    any_gone = False
    for j in range(status.shape[0]):
        if loss_at[j] == k:
            if loss_mode[j] == VANISHED and status[j] != VANISHED:
                status[j] = VANISHED
            elif loss_mode[j] == STOPPED and status[j] == ACTIVE:
                status[j] = STOPPED
        gone[j] = 1 if status[j] == VANISHED else 0
        any_gone = any_gone or gone[j] != 0
    return any_gone


@njit(cache=True, error_model="numpy")
def _perceive(j, k, s, g, x, c, target):
    """What robot j perceives this period under the sensing faults (world.faults, the fault
    row ``c.F``; ``target`` = (tx, ty) the target's true position): a dropped
    period repeats what it sensed last; otherwise the target (within ``target_range``, else
    the held estimate) and its two nearest objects, each with Gaussian position noise, give
    its decision terms (:func:`model.svf.svf_terms_at`). Fills robot j's rows of the perceived
    arrays (``x.pterms``, ``x.pnd``, ``x.pnbr``, ``x.tgt``) and of ``s.held``, and
    ``x.frows[j]`` (the fault record: target noise, neighbour shifts, dropped). With zero
    noise, p = 0 and an infinite range nothing is drawn and every value equals the true one
    bit for bit. Returns whether robot j sensed the target this period (if not, it perceives
    no target velocity v_h)."""
    P, F = c.P, c.F
    tx, ty = target
    pose, pts, pts_kind, frng, held = s.pose, s.pts, g.pts_kind, s.frng, s.held
    nbr, nbr_dist, pterms, pnd, pnbr, frow = x.nbr, x.nbr_dist, x.pterms, x.pnd, x.pnbr, \
        x.frows[j]
    m = pose.shape[0]
    if F[F_DROPOUT] > 0.0 and k > 0 and next_uniform(frng[R_DROPOUT:R_DROPOUT + 1]) < F[F_DROPOUT]:
        x.tgt[j, 0], x.tgt[j, 1] = held[j, H_TARGET], held[j, H_TARGET + 1]
        for c in range(N_TERMS):
            pterms[j, c] = held[j, H_TERMS + c]
        for c in range(2):
            pnd[j, c] = held[j, H_DIST + c]
            pnbr[j, c] = np.int64(held[j, H_NBR + c])
        frow[0], frow[1], frow[2], frow[3], frow[4] = 0.0, 0.0, 0.0, 0.0, 1.0
        return False
    rng = frng[R_SENSING:R_SENSING + 1]
    xj, yj = pose[j, 0], pose[j, 1]
    dtx, dty = 0.0, 0.0
    sees = math.sqrt((tx - xj) ** 2 + (ty - yj) ** 2) <= F[F_TARGET_RANGE]
    if sees:
        if F[F_SIGMA_TARGET] > 0.0:
            dtx = F[F_SIGMA_TARGET] * _gauss(rng)
            dty = F[F_SIGMA_TARGET] * _gauss(rng)
        ex, ey = tx + dtx, ty + dty
    else:
        ex, ey = held[j, H_TARGET], held[j, H_TARGET + 1]
    shift = np.zeros(2)
    xy = np.zeros(4)
    d = np.empty(2)
    for c in range(2):
        i = nbr[j, c]
        d[c] = nbr_dist[j, c]
        if i >= 0:
            ox, oy = object_position(i, pose, pts)
            if F[F_SIGMA_NEIGHBOUR] > 0.0:
                nx = F[F_SIGMA_NEIGHBOUR] * _gauss(rng)
                ny = F[F_SIGMA_NEIGHBOUR] * _gauss(rng)
                ox, oy = ox + nx, oy + ny
                shift[c] = math.sqrt(nx * nx + ny * ny)
                d[c] = math.sqrt((ox - xj) ** 2 + (oy - yj) ** 2)
            xy[2 * c], xy[2 * c + 1] = ox, oy
    ia, ib = nbr[j, 0], nbr[j, 1]
    t = svf_terms_at(j, (xj, yj, pose[j, 2]), (ia, object_kind(ia, m, pts_kind), xy[0], xy[1],
                     d[0]), (ib, object_kind(ib, m, pts_kind), xy[2], xy[3], d[1]), (ex, ey), k, P)
    for c in range(N_TERMS):
        pterms[j, c] = t[c]
        held[j, H_TERMS + c] = t[c]
    x.tgt[j, 0], x.tgt[j, 1] = ex, ey
    held[j, H_TARGET], held[j, H_TARGET + 1] = ex, ey
    for c in range(2):
        pnd[j, c] = d[c]
        pnbr[j, c] = nbr[j, c]
        held[j, H_DIST + c] = d[c]
        held[j, H_NBR + c] = float(nbr[j, c])
    frow[0], frow[1], frow[2], frow[3], frow[4] = dtx, dty, shift[0], shift[1], 0.0
    return sees


@njit(cache=True)
def _actuate(plan_j, F, frng, gamma, w_m, w_am, frow):
    """Actuation noise: the executed turn and cruise speed are the plan's times (1 + σ ε),
    ε standard normal; the turning time follows the executed turn (eq 15), a turn that no
    longer fits in Γ is cut to what Γ allows and the robot does not translate (eq 12)."""
    ft, fd = 1.0, 1.0
    rng = frng[R_ACTUATION:R_ACTUATION + 1]
    if F[F_SIGMA_TURN] > 0.0:
        ft = 1.0 + F[F_SIGMA_TURN] * _gauss(rng)
    if F[F_SIGMA_TRAVEL] > 0.0:
        fd = max(0.0, 1.0 + F[F_SIGMA_TRAVEL] * _gauss(rng))
    frow[5], frow[6] = ft, fd
    if ft == 1.0 and fd == 1.0:
        return
    turn = plan_j[0] * ft
    t_n = turn_time(turn, w_m, w_am)
    if t_n >= gamma:
        a = min(turned_angle(gamma, w_m, w_am), abs(turn))
        plan_j[0], plan_j[1], plan_j[2] = math.copysign(a, turn), gamma, 0.0
    else:
        plan_j[0], plan_j[1], plan_j[2] = turn, t_n, plan_j[2] * fd


# --- the phases of a period (run_world calls them in order) --------------------------------

@njit(cache=True, error_model="numpy", inline="always")
def _sense(s, g, x, s_r, use_grid, grid_on, faults, any_gone):
    """Sense (Sec 3.1): every robot's two nearest objects within s_r^H into ``x.nbr`` /
    ``x.nbr_dist``; returns the neighbour grid (a dummy without it). Without faults no robot
    can be gone, and the sensing without the ``gone`` test is compiled."""
    grid = (use_grid, x.cell_start, x.items, x.cell_of, x.cell_xy)
    if faults is not None:
        return sense_all(s.pose, (s.pts, g.pts_kind), s_r, grid, (x.nbr, x.nbr_dist),
                         (x.gone, any_gone), grid_on)
    return sense_all(s.pose, (s.pts, g.pts_kind), s_r, grid, (x.nbr, x.nbr_dist),
                     (None, False), grid_on)


@njit(cache=True, error_model="numpy", inline="always")
def _held_grid(s, x, use_grid, grid_on):
    """The neighbour grid of a held state (``Control.held``): its cells are built again from
    the poses and points (O(n), the same cells as the sensing that filled the held scratch);
    a dummy without the grid."""
    if grid_on is not None and use_grid:
        return build_grid(s.pose, s.pts, x.cell_start, x.items, x.cell_of, x.cell_xy)
    return (0.0, 0.0, 1.0, 1, 1)


@njit(cache=True, error_model="numpy", inline="always")
def _terms_and_test(k, s, g, x, P, tx, ty):
    """Eqs (2)-(4), (9) for every robot into ``x.terms``, and Fig 4's termination test with
    absolute values over the active robots: (passed, number of active robots)."""
    pose, nbr, nbr_dist, terms = s.pose, x.nbr, x.nbr_dist, x.terms
    c_r = P[P_HUNTING_RADIUS]
    done = True
    n_active = 0                             # robots taking part in the termination test
    for j in range(pose.shape[0]):
        t = svf_terms(j, pose, (nbr, nbr_dist), (s.pts, g.pts_kind), (tx, ty), k, P)
        for c in range(N_TERMS):
            terms[j, c] = t[c]
        if s.status[j] == ACTIVE:            # inert robots take no part in the test
            n_active += 1
            if abs(terms[j, T_DIST] - c_r) >= P[P_RADIUS_TOLERANCE]:
                done = False
            if nbr[j, 1] >= 0 and \
                    abs(nbr_dist[j, 0] - nbr_dist[j, 1]) >= P[P_NEIGHBOUR_TOLERANCE]:
                done = False
    return done, n_active


@njit(cache=True, error_model="numpy", inline="always")
def _record_state(rec, at, s, x, c_r):
    """State k into records row ``row`` of world ``ri``'s records, ``at`` = (ri, row): poses,
    the prey, radial errors, f_ab, σ, the two nearest objects and their distances."""
    ri, row = at
    pose, terms = s.pose, x.terms
    for j in range(pose.shape[0]):
        rec.radial_error[ri, row, j] = terms[j, T_DIST] - c_r
        rec.f_ab[ri, row, j] = terms[j, T_FAB]
        rec.sigma[ri, row, j, 0] = terms[j, T_SIGA]
        rec.sigma[ri, row, j, 1] = terms[j, T_SIGB]
        for c in range(2):
            rec.neighbours[ri, row, j, c] = x.nbr[j, c]
            rec.neighbour_dist[ri, row, j, c] = x.nbr_dist[j, c]
            rec.robot_pose[ri, row, j, c] = pose[j, c]
        rec.robot_pose[ri, row, j, 2] = pose[j, 2]
    rec.prey_pose[ri, row, 0] = s.prey[PREY_X]
    rec.prey_pose[ri, row, 1] = s.prey[PREY_Y]
    rec.prey_pose[ri, row, 2] = s.prey[PREY_HEADING]
    rec.prey_pose[ri, row, 3] = s.prey[PREY_SPEED]


@njit(cache=True, error_model="numpy", inline="always")
def _perceive_all(k, s, g, c, x, tx, ty, faults):
    """What the robots decide on (a :data:`~swarmhunt.strategies.base.Sensed` bundle): the
    true target and sensing, or with faults each active robot's perception
    (:func:`_perceive`; inert robots keep the true rows)."""
    P = c.P
    gamma = P[P_GAMMA]
    vhx, vhy = 0.0, 0.0
    if P[P_PERCEIVE_PREY_VELOCITY] != 0.0:
        vhx = (tx - s.prey[PREY_PREV_X]) / gamma
        vhy = (ty - s.prey[PREY_PREV_Y]) / gamma
    m = s.pose.shape[0]
    for j in range(m):
        x.tgt[j, 0], x.tgt[j, 1] = tx, ty
        x.vh[j, 0], x.vh[j, 1] = vhx, vhy
    s_nbr, s_nd, s_terms = x.nbr, x.nbr_dist, x.terms
    if faults is not None:
        for j in range(m):
            for q in range(N_TERMS):
                x.pterms[j, q] = x.terms[j, q]
            for q in range(2):
                x.pnd[j, q], x.pnbr[j, q] = x.nbr_dist[j, q], x.nbr[j, q]
        for j in range(m):
            if s.status[j] == ACTIVE:
                if not _perceive(j, k, s, g, x, c, (tx, ty)):
                    x.vh[j, 0], x.vh[j, 1] = 0.0, 0.0
        s_nbr, s_nd, s_terms = x.pnbr, x.pnd, x.pterms
    return Sensed(k, tx, ty, vhx, vhy, s.pose, s.fb, s.status, s_nbr, s_nd, s_terms, s.pts,
                  g.pts_obs, g.pts_kind, P, s.act, x.tgt, x.vh)


@njit(cache=True, error_model="numpy", inline="always")
def _decide_and_plan(kind, sensed, s, c, x, lim, faults):
    """Decide (the strategy's v_je, eq 14 for SVF; never NaN or inf: a non-finite decision
    is taken as standing still) and plan the period (eqs 12/13, 15, 16) for every active
    robot into ``x.plan``; inert robots plan nothing. With faults, the actuation noise.
    Returns the number of robots that entered following barriers."""
    entries = 0
    pose, plan = s.pose, x.plan
    m = pose.shape[0]
    for j in range(m):
        x.t_contact[j] = -1.0
        plan[j, 3] = lim.gamma
        if s.status[j] != ACTIVE:
            plan[j, 0], plan[j, 1], plan[j, 2] = 0.0, 0.0, 0.0
            continue
        if has_scalar(kind, c.sid):       # the registry's scalar path: no bundle per robot
            ia = sensed.nbr[j, 0]
            vx, vy, entered = scalar_as(
                kind, c.sid, j, s.fb, terms_row(sensed.terms, j),
                (ia, sensed.nbr_dist[j, 0], sensed.nbr_dist[j, 1],
                 BARRIER_ROBOT if ia < m else sensed.pts_obs[ia - m]),
                (sensed.vh[j, 0], sensed.vh[j, 1]), c.P)
        else:
            vx, vy, entered = decide_as(kind, c.sid, j, sensed, c.S, s.mem)
        if not (math.isfinite(vx) and math.isfinite(vy)):
            vx, vy = 0.0, 0.0
        entries += entered
        p = plan_period(pose[j, 2], math.atan2(vy, vx), math.sqrt(vx * vx + vy * vy),
                        lim.gamma, (lim.a_m, lim.w_m, lim.w_am), lim.v_m, lim.zero_speed)
        plan[j, 0], plan[j, 1], plan[j, 2] = p
    return entries


@njit(cache=True, error_model="numpy", inline="always")
def _actuation_faults(s, c, x, lim):
    """Actuation noise (world.faults) on every active robot's plan, in robot order (the
    stream's draws are those of a robot-by-robot decide, plan and actuate)."""
    for j in range(s.pose.shape[0]):
        if s.status[j] == ACTIVE:
            _actuate(x.plan[j], c.F, s.frng, lim.gamma, lim.w_m, lim.w_am, x.frows[j])


@njit(cache=True, error_model="numpy", inline="always")
def _safety(s, g, c, x, lim, t0):
    """The safety stage (swarmhunt.safety, docs/safety.md) between the decision and the
    motion: each active robot's translation of the period is shortened, by lowering its
    cruise speed v_jf only, so that its straight segment stays in its buffered Voronoi cell
    of the robots it senses and clear of every sensed boundary point by r + δ + that point's
    pad (κ × its perceived travel over the last period + the sampling bound). The turn is
    untouched. Counts each robot's run of blocked periods (the stage cut more than half the
    travel it wanted) in ``s.blocked``; returns the number of robots whose travel it cut.
    Under a sensor_noise fault (σ_n > 0) each robot sees every other robot's position with
    that noise (its own stream, R_SAFETY), as its strategy sees its neighbours."""
    Q, pose, plan = c.Q, s.pose, x.plan
    margin, growth, sampled = Q[Q_MARGIN], Q[Q_GROWTH], 0.5 * Q[Q_GAP] * (1.0 + 1e-9)
    for i in range(pose.shape[0]):
        x.present[i] = 0 if s.status[i] == VANISHED else 1
    last, fx, fy, cs, sn = -1, 0.0, 0.0, 1.0, 0.0
    for q in range(x.pad.shape[0]):           # each point's travel as the robots saw it
        o = g.pts_obs[q]
        pad = sampled
        if is_moving(g.motion, o):
            if o != last:
                fx, fy, cs, sn = body_frame(g.motion, o, t0 - lim.gamma)
                last = o
            bx, by = g.pts_body[q, 0], g.pts_body[q, 1]
            dx = s.pts[q, 0] - (fx + cs * bx - sn * by)
            dy = s.pts[q, 1] - (fy + sn * bx + cs * by)
            pad += growth * math.sqrt(dx * dx + dy * dy)
        x.pad[q] = pad
    cuts = 0
    sigma, rng = c.F[F_SIGMA_NEIGHBOUR], s.frng[R_SAFETY:R_SAFETY + 1]
    for j in range(pose.shape[0]):
        if s.status[j] != ACTIVE:
            continue
        tau = lim.gamma - plan[j, 1]
        want = travel(tau, plan[j, 2], lim.a_m)
        v = plan[j, 2]
        if want > 0.0:
            th = pose[j, 2] + plan[j, 0]
            seen = pose
            if sigma > 0.0:
                seen = x.seen
                for i in range(pose.shape[0]):
                    seen[i, 0], seen[i, 1], seen[i, 2] = pose[i, 0], pose[i, 1], pose[i, 2]
                    if i != j:
                        seen[i, 0] += sigma * _gauss(rng)
                        seen[i, 1] += sigma * _gauss(rng)
            d = segment_limit(j, (seen, x.present), (math.cos(th), math.sin(th)),
                              (s.pts, x.pad), (lim.s_r, lim.radius, margin), want)
            v = cap_cruise_speed(plan[j, 2], tau, lim.a_m, d)
        if v < plan[j, 2]:
            cuts += 1
        if want > 0.0 and travel(tau, v, lim.a_m) < 0.5 * want:
            s.blocked[j, 0] += 1
            s.blocked[j, 1] = max(s.blocked[j, 1], s.blocked[j, 0])
        else:
            s.blocked[j, 0] = 0
        plan[j, 2] = v
    return cuts


@njit(cache=True, error_model="numpy")
def _clearances(s, g, x, lim, t0, mode, P):
    """Each robot's exact clearance to the obstacles over the period into ``x.clear`` (and
    the running minimum), its obstacle contacts, and the prey's clearance."""
    geo = (g.verts, g.part_start, g.part_closed, g.obs_part_start, g.motion)
    kin = (lim.a_m, lim.w_m, lim.w_am)
    pose, plan, minima = s.pose, x.plan, s.minima
    for j in range(pose.shape[0]):
        if s.status[j] == VANISHED:
            continue
        cl, o_min, tc, o_hit = robot_obstacle_clearance(
            (pose[j, 0], pose[j, 1], pose[j, 2], plan[j]), t0, lim.gamma, lim.radius, geo,
            g.obs_bound, kin)
        x.clear[j] = cl
        if cl < minima[MIN_ROBOT_OBSTACLE]:
            minima[MIN_ROBOT_OBSTACLE] = cl
        if tc >= 0.0 and s.status[j] == ACTIVE:
            _add_contact(s.contacts, s.clock, s.clock[CLK_PERIOD], tc, j,
                         np.int64(CONTACT_OBSTACLE), o_hit, cl)
            if x.t_contact[j] < 0.0 or tc < x.t_contact[j]:
                x.t_contact[j] = tc
    prey = s.prey
    for i in range(N_SAMPLES + 1):
        x.prey_dist[i] = prey_advance(prey[PREY_SPEED], mode, lim.gamma * i / N_SAMPLES, P)[0]
    pc = prey_obstacle_clearance(prey[PREY_X], prey[PREY_Y], prey[PREY_HEADING], x.prey_dist,
                                 t0, lim.gamma, P[P_PREY_RADIUS], geo)
    x.prey_clear[0] = pc
    if pc < minima[MIN_PREY_OBSTACLE]:
        minima[MIN_PREY_OBSTACLE] = pc
    if pc < 0.0:
        _add_contact(s.contacts, s.clock, s.clock[CLK_PERIOD], -1.0, np.int64(-1),
                     np.int64(CONTACT_OBSTACLE), np.int64(-1), pc)


@njit(cache=True, inline="always")
def _disable_on_contact(s, x):
    """``on_collision = "disable"``: a robot that touched anything this period stops at the
    contact's time and is inert from now on (Sec 4.6)."""
    for j in range(s.pose.shape[0]):
        if x.t_contact[j] >= 0.0 and s.status[j] == ACTIVE:
            s.status[j] = DISABLED
            x.plan[j, 3] = x.t_contact[j]


@njit(cache=True, error_model="numpy", inline="always")
def _record_period(rec, at, s, x, mode, best, with_obs, faults):
    """Period k into records row ``row`` of world ``ri``'s records, ``at`` = (ri, row): the
    prey's mode, the exact minimum robot distance, each robot's control mode and plan,
    clearances (with obstacles), the faults applied."""
    ri, row = at
    rec.prey_mode[ri, row] = mode
    rec.min_robot_distance[ri, row] = best
    if with_obs:
        rec.prey_clearance[ri, row] = x.prey_clear[0]
    for j in range(s.pose.shape[0]):
        if with_obs and s.status[j] != VANISHED:
            rec.obstacle_clearance[ri, row, j] = x.clear[j]
        rec.control_mode[ri, row, j] = control_mode(s.fb[j, FB_MODE], s.status[j])
        for c in range(4):
            rec.plan[ri, row, j, c] = x.plan[j, c]
        if faults is not None:
            for c in range(7):
                rec.fault_applied[ri, row, j, c] = x.frows[j, c] if s.status[j] == ACTIVE \
                    else math.nan


@njit(cache=True, error_model="numpy", inline="always")
def _move(s, x, lim, mode, P):
    """Move every robot along its plan to the period's end (or its stop time), closed form
    (eqs 12-13), and the prey (eq 7)."""
    pose, plan, kin = s.pose, x.plan, (lim.a_m, lim.w_m, lim.w_am)
    for j in range(pose.shape[0]):
        px, py, th = pose_at((pose[j, 0], pose[j, 1], pose[j, 2]),
                             (plan[j, 0], plan[j, 1], plan[j, 2]), kin,
                             min(lim.gamma, plan[j, 3]))
        pose[j, 0], pose[j, 1], pose[j, 2] = px, py, dagl(th)
    prey_move(s.prey, mode, lim.gamma, P)


@njit(cache=True, error_model="numpy")
def run_world(w, st, g, cfg, rec, ctl, kind, obstacles, faults, grid_on):
    """Step world ``w`` of the bundles from its current period until ``ctl.k_stop`` or
    capture (Fig 4); every strategy takes the same path and differs in ``decide`` only.

    Four compile-time switches (see :func:`switches`) let Numba compile only what a run
    needs: ``kind``, a literal int, the strategy id of every world (its ``decide`` alone is
    compiled) or ``MIXED`` (each world's ``cfg.sid`` picks, every strategy compiled);
    ``obstacles`` and ``faults``, None when no world has any (their code is pruned) or True
    (the code then runs as the run-time data say: obstacles present, ``ctl.faults``);
    ``grid_on``, None when the worlds are too small for the neighbour grid (its code is pruned)
    or True (the grid is then used where :func:`~swarmhunt.model.sensing.uses_grid` says).
    The results do not depend on the switches, only the compiled code does.

    Records state k and period k in row k // rec_every of the world's records when
    ``ctl.record`` and k is a multiple of ``rec_every``, and applies the termination test
    before deciding, so calling again from the returned period repeats nothing but that
    state's (pure) sensing. Returns the period counter reached.
    """
    m, n_all = st.pose.shape[1], st.pose.shape[1] + st.pts.shape[1]
    use_grid = grid_on is not None and uses_grid(m, n_all)
    faulted = faults is not None and ctl.faults
    if ctl.held:
        raise ValueError("run_world allocates its scratch: Control.held needs run_world_held")
    work = new_scratch(m, n_all, use_grid, faulted, cfg.Q[w, Q_KIND] != SAFETY_NONE)
    if faulted:
        return _periods(w, st, g, cfg, rec, ctl, kind, obstacles, True, grid_on, work)
    return _periods(w, st, g, cfg, rec, ctl, kind, obstacles, None, grid_on, work)


@njit(cache=True, error_model="numpy", inline="always")
def scratch_with(x, sensing):
    """Scratch ``x`` (:func:`new_scratch`) with its sensing arrays replaced by ``sensing`` =
    (nbr, nbr_dist, terms), one world's rows of a caller's arrays (shaped as ``x``'s), as
    borrowed views: what a caller that steps many worlds one period at a time keeps per world
    for :func:`run_world_held`, while the rest of the scratch, rewritten every period (the
    vanished robots at each pass's start, the grid's cells by :func:`_held_grid`), is shared
    by all of them."""
    nbr, nbr_dist, terms = sensing
    return Scratch(
        _borrow(nbr), _borrow(nbr_dist), _borrow(terms), x.plan, x.t_contact, x.trav, x.hcs,
        x.prey_dist, x.clear, x.prey_clear, x.tgt, x.vh, x.gone, x.pterms, x.pnd, x.pnbr,
        x.frows, x.cell_start, x.items, x.cell_of, x.cell_xy, x.cand, x.present, x.pad, x.seen)


@njit(cache=True, error_model="numpy", inline="always")
def run_world_held(w, st, g, cfg, rec, ctl, work):
    """:func:`run_world` of the general kernel (:data:`GENERAL`) with the caller's scratch
    ``work`` (:func:`new_scratch`, :func:`scratch_with`), which the caller keeps for world
    ``w`` from one call to the next: with ``ctl.held`` the call's first pass takes state k's
    obstacle points, sensing, terms and termination test as the call before left them in
    ``work`` (a pure function of the state, which nothing but the caller's actions changed
    in between) and starts at the prey's decision (state k's record row, when recording,
    is the one the call before wrote: pass the same records); without it the call computes
    them, as :func:`run_world` does. Either way ``work`` ends holding the returned period's
    sensing. Outcomes equal :func:`run_world`'s bit for bit (tests/test_env.py's digests)."""
    if ctl.faults:
        return _periods(w, st, g, cfg, rec, ctl, MIXED, True, True, True, work)
    return _periods(w, st, g, cfg, rec, ctl, MIXED, True, None, True, work)


@njit(cache=True, error_model="numpy")
def _periods(w, st, g, cfg, rec, ctl, kind, obstacles, faults, grid_on, work):
    """:func:`run_world`'s loop, one period a pass, as its phases: (faults) → obstacles now →
    sense → terms and termination test → record state → prey decides → perceive → decide and
    plan → (safety stage) → (actuation faults) → measure (robot pairs, obstacles) → (disable
    on contact) → record period → move.
    ``work`` is the scratch bundle the caller holds; ``faults`` is None unless this world
    runs the fault path."""
    s, c = _views(st, cfg, w)
    gg, x = _geometry(g), _borrow_scratch(work)
    lim = limits(c.P)
    with_obs = obstacles is not None and gg.obs_kind.shape[0] > 0
    use_grid = grid_on is not None and x.items.shape[0] > 0
    ri = np.int64(w) * np.int64(ctl.record)   # this world's records (a dummy row when off)
    clock, any_gone, held = s.clock, False, ctl.held
    while True:
        k = clock[CLK_PERIOD]
        row = k // ctl.rec_every if ctl.record and k % ctl.rec_every == 0 else -1
        t0 = k * lim.gamma                    # exact time of this period's start
        if faults is not None:
            any_gone = _lose_robots(k, s.status, c.loss_at, c.loss_mode, x.gone)
        tx, ty = s.prey[PREY_X], s.prey[PREY_Y]
        if held:        # state k as the call before left it: points, sensing, terms, test
            held = False
            grid = _held_grid(s, x, use_grid, grid_on)
        else:
            if with_obs:
                _obstacles_at(t0, s.pts, gg.pts_body, gg.pts_obs,
                              (gg.verts, gg.part_start, gg.part_closed, gg.obs_part_start,
                               gg.motion), s.prey, s.obs_near)
            grid = _sense(s, gg, x, lim.s_r, use_grid, grid_on, faults, any_gone)
            done, n_active = _terms_and_test(k, s, gg, x, c.P, tx, ty)
            if row >= 0:
                _record_state(rec, (ri, row), s, x, lim.c_r)
            if done and n_active > 0 and clock[CLK_CAPTURE] < 0:  # (no robot left: no capture)
                clock[CLK_CAPTURE] = k
        if k >= ctl.k_stop or (ctl.stop_on_capture and clock[CLK_CAPTURE] >= 0):
            return k
        mode = _prey_decide(s, gg, c.P, x.gone, any_gone)
        clock[CLK_WANDER + mode] += 1
        sensed = _perceive_all(k, s, gg, c, x, tx, ty, faults)
        clock[CLK_FB_ENTRIES] += _decide_and_plan(kind, sensed, s, c, x, lim, faults)
        if c.Q[Q_KIND] != SAFETY_NONE:
            clock[CLK_SAFETY_CUTS] += _safety(s, gg, c, x, lim, t0)
        if faults is not None:
            _actuation_faults(s, c, x, lim)
        best = _period_min_distance(s, x, lim, k, use_grid, grid_on, grid, any_gone)
        if best < s.minima[MIN_ROBOT_ROBOT]:
            s.minima[MIN_ROBOT_ROBOT] = best
        if with_obs:
            _clearances(s, gg, x, lim, t0, mode, c.P)
        if ctl.disable_on_contact:
            _disable_on_contact(s, x)
        if row >= 0:
            _record_period(rec, (ri, row), s, x, mode, best, with_obs, faults)
        _move(s, x, lim, mode, c.P)
        clock[CLK_PERIOD] = k + 1


@njit(cache=True, error_model="numpy", inline="always")
def _prey_decide(s, g, P, gone, any_gone):
    """The prey's decision (eqs 6-7) from the robots it senses (those still there) and each
    obstacle's point nearest it; returns its mode."""
    seen = s.pose[gone == 0] if any_gone else s.pose
    return prey_decide(s.prey, seen, s.obs_near, g.obs_kind, P, s.rng)


@njit(cache=True, parallel=True)
def run_batch_parallel(st, g, cfg, rec, ctl, kind, obstacles, faults, grid_on):
    """Step every world of the bundles, worlds spread over all cores (``numba.prange``);
    ``kind``, ``obstacles``, ``faults``, ``grid_on``: see :func:`run_world`, :func:`switches`."""
    for w in prange(st.pose.shape[0]):
        run_world(w, st, g, cfg, rec, ctl, literally(kind), obstacles, faults, grid_on)


@njit(cache=True, error_model="numpy")
def run_batch_serial(st, g, cfg, rec, ctl, kind, obstacles, faults, grid_on):
    """Step every world of the bundles on one core (a single run is a batch of one). (Two
    functions, not one body compiled twice: Numba's cache keys its entries by function.)"""
    for w in range(st.pose.shape[0]):
        run_world(w, st, g, cfg, rec, ctl, literally(kind), obstacles, faults, grid_on)


def control(k_stop, stop_on_capture, disable_on_contact=False, record=False, rec_every=1,
            faults=False, held=False):
    """The :data:`~.state.Control` scalars, typed as the kernels expect them."""
    return Control(int(k_stop), bool(stop_on_capture), bool(disable_on_contact), bool(record),
                   int(rec_every), bool(faults), bool(held))


def switches(sid, n_obstacles, faults, n_robots, n_objects):
    """The compile-time switches of :func:`run_world` for worlds whose strategy ids are
    ``sid`` (an int array), with ``n_obstacles`` obstacles, ``faults`` whether any world has
    faults, ``n_robots`` robots and ``n_objects`` robots + obstacle boundary points per
    world: (the common strategy
    id or MIXED, then True or None for obstacles, faults and the neighbour grid). Each
    distinct combination is its own compiled kernel (cached on disk like the others), so a
    first run compiles only its strategy and only the obstacle, fault and grid code it
    uses. With the environment variable ``SWARMHUNT_KERNELS=general`` every call uses the
    one general kernel instead (compiled once, about twice as long; for sessions that run
    many kinds of worlds, such as the test suite); results are the same bit for bit."""
    ids = np.unique(np.asarray(sid))
    if os.environ.get("SWARMHUNT_KERNELS", "") == "general":
        return (mixed_kind(ids),) + GENERAL[1:]
    kind = int(ids[0]) if len(ids) == 1 else mixed_kind(ids)
    return (kind, (True if n_obstacles > 0 else None), (True if faults else None),
            (True if uses_grid(n_robots, n_objects) else None))


# The one kernel that runs anything (every strategy, obstacle, fault and grid code compiled
# in): what switches() returns when SWARMHUNT_KERNELS=general, and what the RL environment uses.
GENERAL = (MIXED, True, True, True)


def world_switches(world, faults, sid=None):
    """:func:`switches` of ``world`` or of a batch of worlds that share its geometry and robot
    count: ``sid``, their strategy ids (default the world's own)."""
    m = world.state.pose.shape[1]
    return switches(world.config.sid if sid is None else sid, world.obstacles.count, faults,
                    m, m + world.geometry.pts_body.shape[0])


def call_kernel(kernel, st, g, cfg, rec, ctl, kind, obstacles, faults, grid_on):
    """``kernel(st, g, cfg, rec, ctl, kind, obstacles, faults, grid_on)`` (run_batch_serial or
    run_batch_parallel), straight to its compiled entry point once it exists: calling the
    dispatcher with a plain int for the literal ``kind`` makes Numba retype the call every time
    (``literally``'s retry, about 10 ms a call), and typing the bundles in Python costs about
    0.3 ms, so the entry point is looked up by the arrays' dtypes, dimensions and layout."""
    args = (st, g, cfg, rec, ctl, kind, obstacles, faults, grid_on)
    key = (kernel, kind, obstacles, faults, grid_on, tuple(type(x) for x in ctl),
           tuple((a.dtype.char, a.ndim, a.flags.c_contiguous, a.flags.writeable)
                 for bundle in (st, g, cfg, rec) for a in bundle))
    entry = _ENTRY.get(key)
    if entry is not None:
        return entry(*args)
    out = kernel(*args)              # compile or load from the cache (the retry happens once)
    sig = tuple(typeof(a) for a in args[:5]) + (types.literal(kind),) + tuple(
        typeof(a) for a in args[6:])
    compiled = kernel.overloads.get(sig)
    if compiled is not None:
        _ENTRY[key] = compiled.entry_point
    return out


_ENTRY = {}   # call_kernel's compiled entry points


def step(world: World, k_stop: int, stop_on_capture: bool, rec: Records | None,
         disable_on_contact: bool = False, rec_every: int = 1) -> int:
    """Run ``world`` up to period ``k_stop`` (or capture); fill ``rec`` (one world's
    :data:`~.state.Records`, see :func:`new_record`) if given, one row every ``rec_every``
    periods. Returns the period counter reached."""
    call_kernel(run_batch_serial, world.state, world.geometry, world.config,
                EMPTY_RECORD if rec is None else rec,
                control(k_stop, stop_on_capture, disable_on_contact, rec is not None,
                        rec_every, world.has_faults),
                *world_switches(world, world.has_faults))
    return int(world.clock[CLK_PERIOD])


#: The records passed when a call records nothing (one dummy row of 0 robots; never written).
EMPTY_RECORD = new_records(0, 0)
