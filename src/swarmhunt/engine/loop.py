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

from ..model.barriers import (
    BARRIER_NONE, BARRIER_ROBOT, FB_BARRIER, FB_DISABLED, FB_MODE, MODE_DISABLED, MODE_VANISHED,
    N_FB,
)
from ..world.collisions import (
    N_SAMPLES, is_moving, pair_contact_time, prey_obstacle_clearance, robot_obstacle_clearance,
)
from ..model.forces import dagl
from ..world.geometry import body_frame, obstacle_distance
from ..world.obstacles import build_obstacles
from ..model.motion import (
    min_distance_cs, plan_period, pose_at, travel, turn_time, turned_angle,
)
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
    object_kind, object_position, robots_near, sense_all, uses_grid,
)
from ..model.svf import (
    N_TERMS, T_DIST, T_FAB, T_SIGA, T_SIGB, robot_decide_at, svf_terms, svf_terms_at,
    terms_row,
)
from ..world.faults import (
    F_DROPOUT, F_SIGMA_NEIGHBOUR, F_SIGMA_TARGET, F_SIGMA_TRAVEL, F_SIGMA_TURN,
    F_TARGET_RANGE, LOSS_STOP, LOSS_VANISH, N_FAULT, R_ACTUATION, R_DROPOUT, R_SENSING,
)

from ..strategies import param_row
from ..strategies.base import N_MEMORY, Sensed
from ..strategies.dispatch import MIXED, SVF, decide_as
from .state import (  # noqa: F401  (the layout constants are imported from here by run.py)
    C_CLEARANCE, C_OTHER, C_OTHER_KIND, C_PERIOD, C_ROBOT, C_TIME, CLK_CAPTURE,
    CLK_CONTACTS, CLK_FB_ENTRIES, CLK_PERIOD, CLK_WANDER, CONTACT_OBSTACLE, CONTACT_ROBOT,
    MIN_PREY_OBSTACLE, MIN_ROBOT_OBSTACLE, MIN_ROBOT_ROBOT, N_CLOCK, H_DIST, H_NBR,
    H_TARGET, H_TERMS, N_HELD, Config, Control, Geometry, Records, WorldState, new_records,
)


class World:
    """One world: its :data:`~.state.WorldState` (leading world axis of length 1),
    :data:`~.state.Geometry` and :data:`~.state.Config`, with each state array also
    reachable as an attribute (``world.pose`` is ``world.state.pose[0]``, and so on).
    ``strategy``: a name or ``{"name": ..., **params}`` (default svf). ``faults``: the fault
    arrays (F, loss_at, loss_mode, fault stream states) of :mod:`swarmhunt.world.faults`, or
    None.
    """

    def __init__(self, pose, prey_xy, prey_heading, params, control_period, seed_state,
                 obstacles=None, max_contacts=4096, strategy=None, faults=None):
        m = pose.shape[0]
        fb = np.zeros((m, N_FB), dtype=np.int64)
        fb[:, FB_BARRIER] = BARRIER_NONE
        rng = np.array([seed_state], dtype=np.uint64)
        if prey_heading is None:
            prey_heading = -math.pi + 2.0 * math.pi * next_uniform(rng)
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
            pose=one(np.asarray(pose, dtype=np.float64)), fb=one(fb), prey=one(prey),
            rng=one(rng), clock=one(clock), minima=one(np.full(3, math.inf)),
            contacts=one(np.zeros((max_contacts, 6))),
            pts=one(obstacles.pts_body.copy()),   # static obstacles: body = world coordinates
            obs_near=one(np.zeros((obstacles.count, 2))), mem=one(np.zeros((m, N_MEMORY))),
            act=one(np.zeros((m, 2))), frng=one(np.zeros(3, dtype=np.uint64)),
            held=one(np.zeros((m, N_HELD))))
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
                             loss_at=one(loss_at), loss_mode=one(loss_mode))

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
        src = make_array(sig.args[0])(context, builder, value=args[0])
        out = make_array(sig.return_type)(context, builder)
        populate_array(out, data=src.data, shape=src.shape, strides=src.strides,
                       itemsize=src.itemsize, meminfo=None)
        return out._getvalue()

    return a(a), codegen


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
    verts, part_start, part_closed, obs_part_start, motion = geo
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
        d, qx, qy = obstacle_distance(prey[PREY_X], prey[PREY_Y], o, verts, part_start,
                                      part_closed, obs_part_start, motion, t)
        obs_near[o, 0], obs_near[o, 1] = qx, qy


@njit(cache=True)
def _period_min_distance(pose, plan, fb, nbr, nbr_dist, gamma, a_m, radius, kin, use_grid,
                         grid_code, grid, cell_start, items, cand, contacts, clock, k,
                         t_contact, trav, hcs, gone, any_gone):
    """Exact minimum robot-robot distance over the period from the plans (eqs 12-16), and
    every robot-robot contact (centres closer than 2·radius). Pairs that cannot come closer
    than the best so far are skipped; with the grid only nearby pairs are visited. Robots
    that are gone (``gone``, a vanish fault) take no part. ``grid_code`` None: the grid
    code is not compiled in (``use_grid`` is then False)."""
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
    if grid_code is not None and use_grid:
        reach = max(ub, 2.0 * radius) + 2.0 * s_max
    # pairs that cannot come closer than it are not searched. (Sensing's distance of the pair
    # may differ from this loop's by an ulp, hence the margin: a skipped pair could never
    # have lowered ``best`` or made a contact, so results are the same as searching all.)
    skip = ub * (1.0 + 1e-12)
    for i in range(m):
        si = trav[i]
        n = m - i - 1
        use_i_grid = False
        if grid_code is not None and use_grid:
            n = robots_near(i, reach, pose, grid, cell_start, items, cand)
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
                d = min_distance_cs(pose[i, 0], pose[i, 1], hcs[i, 0], hcs[i, 1], plan[i, 1],
                                    plan[i, 2], pose[j, 0], pose[j, 1], hcs[j, 0], hcs[j, 1],
                                    plan[j, 1], plan[j, 2], gamma, a_m, max(best, 2.0 * radius))
                if d < best:
                    best = d
                if d < 2.0 * radius and not (fb[i, FB_DISABLED] and fb[j, FB_DISABLED]):
                    tc = pair_contact_time(pose[i], pose[j], plan[i], plan[j], 2.0 * radius,
                                           gamma, kin)
                    _add_contact(contacts, clock, k, tc, i, np.int64(CONTACT_ROBOT), j,
                                 d - 2.0 * radius)
                    for r in (i, j):
                        if t_contact[r] < 0.0 or tc < t_contact[r]:
                            t_contact[r] = tc
    return best


@njit(cache=True)
def _gauss(rng):
    """One standard normal draw (Box-Muller) from a SplitMix64 stream ``rng`` (1,)."""
    u1 = 1.0 - next_uniform(rng)               # (0, 1]
    u2 = next_uniform(rng)
    return math.sqrt(-2.0 * math.log(u1)) * math.cos(2.0 * math.pi * u2)


@njit(cache=True)
def _lose_robots(k, fb, loss_at, loss_mode, gone):
    """Robot loss faults due at period k: mode stop leaves an inert robot (as a disabling
    contact does), vanish removes it from sensing, pairs and the ring. Returns whether any
    robot is gone."""
    any_gone = False
    for j in range(fb.shape[0]):
        if loss_at[j] == k and fb[j, FB_DISABLED] < loss_mode[j]:
            fb[j, FB_DISABLED] = loss_mode[j]
            fb[j, FB_MODE] = MODE_DISABLED if loss_mode[j] == LOSS_STOP else MODE_VANISHED
        gone[j] = 1 if fb[j, FB_DISABLED] == LOSS_VANISH else 0
        any_gone = any_gone or gone[j] != 0
    return any_gone


@njit(cache=True)
def _perceive(j, k, pose, nbr, nbr_dist, pts, pts_kind, tx, ty, P, F, frng, held, pterms,
              pnd, pnbr, ptgt, frow):
    """What robot j perceives this period under the sensing faults (world.faults): a dropped
    period repeats what it sensed last; otherwise the target (within ``target_range``, else
    the held estimate) and its two nearest objects, each with Gaussian position noise, give
    its decision terms (:func:`model.svf.svf_terms_at`). Fills robot j's rows of the perceived
    arrays and of ``held``, and ``frow`` (the fault record: target noise, neighbour shifts,
    dropped). With zero noise, p = 0 and an infinite range nothing is drawn and every value
    equals the true one bit for bit. Returns whether robot j sensed the target this period
    (if not, it perceives no target velocity v_h)."""
    m = pose.shape[0]
    if F[F_DROPOUT] > 0.0 and k > 0 and next_uniform(frng[R_DROPOUT:R_DROPOUT + 1]) < F[F_DROPOUT]:
        ptgt[j, 0], ptgt[j, 1] = held[j, H_TARGET], held[j, H_TARGET + 1]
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
    t = svf_terms_at(j, xj, yj, pose[j, 2], ia, object_kind(ia, m, pts_kind), xy[0], xy[1],
                     d[0], ib, object_kind(ib, m, pts_kind), xy[2], xy[3], d[1], ex, ey, k, P)
    for c in range(N_TERMS):
        pterms[j, c] = t[c]
        held[j, H_TERMS + c] = t[c]
    ptgt[j, 0], ptgt[j, 1] = ex, ey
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
    # the world's arrays as borrowed views (_borrow): the caller holds the bundles
    pose, fb, prey = _borrow(st.pose[w]), _borrow(st.fb[w]), _borrow(st.prey[w])
    rng, clock, minima = _borrow(st.rng[w]), _borrow(st.clock[w]), _borrow(st.minima[w])
    contacts, pts = _borrow(st.contacts[w]), _borrow(st.pts[w])
    obs_near = _borrow(st.obs_near[w])
    mem, act, frng, held = _borrow(st.mem[w]), _borrow(st.act[w]), _borrow(st.frng[w]), \
        _borrow(st.held[w])
    P, S, F, sid = _borrow(cfg.P[w]), _borrow(cfg.S[w]), _borrow(cfg.F[w]), cfg.sid[w]
    loss_at, loss_mode = _borrow(cfg.loss_at[w]), _borrow(cfg.loss_mode[w])
    geo = (_borrow(g.verts), _borrow(g.part_start), _borrow(g.part_closed),
           _borrow(g.obs_part_start), _borrow(g.motion))
    obs_bound, pts_kind, obs_kind = _borrow(g.obs_bound), _borrow(g.pts_kind), _borrow(g.obs_kind)
    pts_obs, pts_body = _borrow(g.pts_obs), _borrow(g.pts_body)
    ri = np.int64(w) * np.int64(ctl.record)   # this world's records (a dummy row when off)
    k_stop, rec_every = ctl.k_stop, ctl.rec_every
    m = pose.shape[0]
    n_obs = obs_kind.shape[0]
    n_all = m + pts.shape[0]
    nbr = np.empty((m, 2), dtype=np.int64)
    nbr_dist = np.empty((m, 2))
    terms = np.empty((m, N_TERMS))
    plan = np.empty((m, 4))
    t_contact = np.empty(m)
    trav = np.empty(m)
    hcs = np.empty((m, 2))
    prey_dist = np.empty(N_SAMPLES + 1)
    use_grid = uses_grid(m, n_all)
    if grid_on is None:                  # (the caller says no world here reaches it)
        use_grid = False
    g_n = n_all if use_grid else 0
    cell_start = np.empty(4 * g_n + 17, dtype=np.int64)
    items = np.empty(g_n, dtype=np.int64)
    cell_of = np.empty(g_n, dtype=np.int64)
    cell_xy = np.empty((g_n, 2))
    cand = np.empty(4096 if use_grid else 0, dtype=np.int64)
    tgt = np.empty((m, 2))               # each robot's target position as it perceives it
    vh = np.empty((m, 2))                # and its velocity v_h (eq 14)
    nf = 0                               # perceived copies, used only with faults
    if faults is not None and ctl.faults:
        nf = m
    pterms, pnd = np.empty((nf, N_TERMS)), np.empty((nf, 2))
    pnbr, frows = np.empty((nf, 2), dtype=np.int64), np.zeros((nf, 7))
    gone = np.zeros(m, dtype=np.int64)   # robots lost by a vanish fault
    any_gone = False
    gamma = P[P_GAMMA]
    c_r = P[P_HUNTING_RADIUS]
    s_r = P[P_ROBOT_SENSING_RADIUS]
    a_m, w_m, w_am = P[P_ROBOT_MAX_ACCEL], P[P_ROBOT_MAX_TURN_RATE], P[P_ROBOT_MAX_TURN_ACCEL]
    kin = (a_m, w_m, w_am)
    radius = P[P_ROBOT_RADIUS]
    while True:
        k = clock[CLK_PERIOD]
        row = k // rec_every if ctl.record and k % rec_every == 0 else -1
        t0 = k * gamma                       # exact time of this period's start
        if faults is not None and ctl.faults:
            any_gone = _lose_robots(k, fb, loss_at, loss_mode, gone)
        if obstacles is not None and n_obs > 0:
            _obstacles_at(t0, pts, pts_body, pts_obs, geo, prey, obs_near)
        tx, ty = prey[PREY_X], prey[PREY_Y]
        done = True
        n_active = 0                         # robots taking part in the termination test
        if faults is not None and ctl.faults:
            grid = sense_all(pose, pts, pts_kind, s_r, use_grid, cell_start, items, cell_of,
                             cell_xy, nbr, nbr_dist, gone, any_gone, grid_on)
        else:                                # (no robot can be gone: the sensing without)
            grid = sense_all(pose, pts, pts_kind, s_r, use_grid, cell_start, items, cell_of,
                             cell_xy, nbr, nbr_dist, None, False, grid_on)
        for j in range(m):
            t = svf_terms(j, pose, nbr, nbr_dist, pts, pts_kind, tx, ty, k, P)
            for c in range(N_TERMS):
                terms[j, c] = t[c]
            radial = terms[j, T_DIST] - c_r
            if fb[j, FB_DISABLED] == 0:      # inert robots take no part in the test
                n_active += 1
                if abs(radial) >= P[P_RADIUS_TOLERANCE]:
                    done = False
                if nbr[j, 1] >= 0 and \
                        abs(nbr_dist[j, 0] - nbr_dist[j, 1]) >= P[P_NEIGHBOUR_TOLERANCE]:
                    done = False
            if row >= 0:
                rec.radial_error[ri, row, j] = radial
                rec.f_ab[ri, row, j] = terms[j, T_FAB]
                rec.sigma[ri, row, j, 0] = terms[j, T_SIGA]
                rec.sigma[ri, row, j, 1] = terms[j, T_SIGB]
                for c in range(2):
                    rec.neighbours[ri, row, j, c] = nbr[j, c]
                    rec.neighbour_dist[ri, row, j, c] = nbr_dist[j, c]
                    rec.robot_pose[ri, row, j, c] = pose[j, c]
                rec.robot_pose[ri, row, j, 2] = pose[j, 2]
        if row >= 0:
            rec.prey_pose[ri, row, 0] = tx
            rec.prey_pose[ri, row, 1] = ty
            rec.prey_pose[ri, row, 2] = prey[PREY_HEADING]
            rec.prey_pose[ri, row, 3] = prey[PREY_SPEED]
        if done and n_active > 0 and clock[CLK_CAPTURE] < 0:   # (no robot left: no capture)
            clock[CLK_CAPTURE] = k
        if k >= k_stop or (ctl.stop_on_capture and clock[CLK_CAPTURE] >= 0):
            return k
        # --- decide ---------------------------------------------------------------------
        seen = pose                          # the robots the prey senses: those still there
        if faults is not None and ctl.faults:
            if any_gone:
                seen = pose[gone == 0]
        mode = prey_decide(prey, seen, obs_near, obs_kind, P, rng)
        clock[CLK_WANDER + mode] += 1
        vhx, vhy = 0.0, 0.0
        if P[P_PERCEIVE_PREY_VELOCITY] != 0.0:
            vhx = (tx - prey[PREY_PREV_X]) / gamma
            vhy = (ty - prey[PREY_PREV_Y]) / gamma
        for j in range(m):
            tgt[j, 0], tgt[j, 1] = tx, ty
            vh[j, 0], vh[j, 1] = vhx, vhy
        s_nbr, s_nd, s_terms = nbr, nbr_dist, terms   # what the robots decide on
        if faults is not None and ctl.faults:   # what each robot perceives (world.faults)
            for j in range(m):               # (inert robots keep the true rows)
                for c in range(N_TERMS):
                    pterms[j, c] = terms[j, c]
                for c in range(2):
                    pnd[j, c], pnbr[j, c] = nbr_dist[j, c], nbr[j, c]
            for j in range(m):
                if fb[j, FB_DISABLED] == 0:
                    if not _perceive(j, k, pose, nbr, nbr_dist, pts, pts_kind, tx, ty, P, F,
                                     frng, held, pterms, pnd, pnbr, tgt, frows[j]):
                        vh[j, 0], vh[j, 1] = 0.0, 0.0
            s_nbr, s_nd, s_terms = pnbr, pnd, pterms
        sensed = Sensed(k, tx, ty, vhx, vhy, pose, fb, s_nbr, s_nd, s_terms, pts, pts_obs,
                        pts_kind, P, act, tgt, vh)
        for j in range(m):
            t_contact[j] = -1.0
            plan[j, 3] = gamma
            if fb[j, FB_DISABLED] != 0:
                plan[j, 0], plan[j, 1], plan[j, 2] = 0.0, 0.0, 0.0
                continue
            if sid == SVF:     # the paper's law called directly: the dispatch's bundle costs
                ia = s_nbr[j, 0]
                vx, vy, entered = robot_decide_at(
                    j, fb, terms_row(s_terms, j), ia, s_nd[j, 0], s_nd[j, 1],
                    BARRIER_ROBOT if ia < m else pts_obs[ia - m], vh[j, 0], vh[j, 1], P)
            else:              # SVF ~30% (measured, docs/architecture.md)
                vx, vy, entered = decide_as(kind, sid, j, sensed, S, mem)
            clock[CLK_FB_ENTRIES] += entered
            p = plan_period(pose[j, 2], math.atan2(vy, vx), math.sqrt(vx * vx + vy * vy),
                            gamma, w_m, w_am, P[P_ROBOT_MAX_SPEED], a_m, P[P_ZERO_SPEED])
            plan[j, 0], plan[j, 1], plan[j, 2] = p
            if faults is not None and ctl.faults:
                _actuate(plan[j], F, frng, gamma, w_m, w_am, frows[j])
        # --- exact minimum robot-robot distance over the period, robot contacts ------------
        best = _period_min_distance(pose, plan, fb, nbr, nbr_dist, gamma, a_m, radius, kin,
                                    use_grid, grid_on, grid, cell_start, items, cand, contacts,
                                    clock, k, t_contact, trav, hcs, gone, any_gone)
        if best < minima[MIN_ROBOT_ROBOT]:
            minima[MIN_ROBOT_ROBOT] = best
        # --- clearances to the exact obstacle geometry, obstacle contacts ----------------
        if obstacles is not None and n_obs > 0:
            for j in range(m):
                if any_gone and gone[j] != 0:
                    continue
                cl, o_min, tc, o_hit = robot_obstacle_clearance(
                    pose[j, 0], pose[j, 1], pose[j, 2], plan[j], t0, gamma, radius, geo,
                    obs_bound, kin)
                if row >= 0:
                    rec.obstacle_clearance[ri, row, j] = cl
                if cl < minima[MIN_ROBOT_OBSTACLE]:
                    minima[MIN_ROBOT_OBSTACLE] = cl
                if tc >= 0.0 and fb[j, FB_DISABLED] == 0:
                    _add_contact(contacts, clock, k, tc, j, np.int64(CONTACT_OBSTACLE), o_hit, cl)
                    if t_contact[j] < 0.0 or tc < t_contact[j]:
                        t_contact[j] = tc
            for i in range(N_SAMPLES + 1):
                prey_dist[i] = prey_advance(prey[PREY_SPEED], mode, gamma * i / N_SAMPLES, P)[0]
            pc = prey_obstacle_clearance(tx, ty, prey[PREY_HEADING], prey_dist, t0, gamma,
                                         P[P_PREY_RADIUS], geo)
            if row >= 0:
                rec.prey_clearance[ri, row] = pc
            if pc < minima[MIN_PREY_OBSTACLE]:
                minima[MIN_PREY_OBSTACLE] = pc
            if pc < 0.0:
                _add_contact(contacts, clock, k, -1.0, np.int64(-1), np.int64(CONTACT_OBSTACLE),
                             np.int64(-1), pc)
        if ctl.disable_on_contact:
            for j in range(m):
                if t_contact[j] >= 0.0 and fb[j, FB_DISABLED] == 0:
                    fb[j, FB_DISABLED] = 1           # stops where it is, from now on inert
                    fb[j, FB_MODE] = MODE_DISABLED
                    plan[j, 3] = t_contact[j]
        if row >= 0:
            rec.prey_mode[ri, row] = mode
            rec.min_robot_distance[ri, row] = best
            for j in range(m):
                rec.control_mode[ri, row, j] = fb[j, FB_MODE]
                for c in range(4):
                    rec.plan[ri, row, j, c] = plan[j, c]
                if faults is not None and ctl.faults:
                    for c in range(7):
                        rec.fault_applied[ri, row, j, c] = frows[j, c] if fb[j, FB_DISABLED] \
                            == 0 else math.nan
        # --- move -----------------------------------------------------------------------
        for j in range(m):
            x, y, th = pose_at(pose[j, 0], pose[j, 1], pose[j, 2], plan[j, 0], plan[j, 1],
                               plan[j, 2], a_m, w_m, w_am, min(gamma, plan[j, 3]))
            pose[j, 0], pose[j, 1], pose[j, 2] = x, y, dagl(th)
        prey_move(prey, mode, gamma, P)
        clock[CLK_PERIOD] = k + 1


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
            faults=False):
    """The :data:`~.state.Control` scalars, typed as the kernels expect them."""
    return Control(int(k_stop), bool(stop_on_capture), bool(disable_on_contact), bool(record),
                   int(rec_every), bool(faults))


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
    if os.environ.get("SWARMHUNT_KERNELS", "") == "general":
        return GENERAL
    ids = np.unique(np.asarray(sid))
    kind = int(ids[0]) if len(ids) == 1 else MIXED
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
                _EMPTY_RECORD if rec is None else rec,
                control(k_stop, stop_on_capture, disable_on_contact, rec is not None,
                        rec_every, world.has_faults),
                *world_switches(world, world.has_faults))
    return int(world.clock[CLK_PERIOD])


_EMPTY_RECORD = new_records(0, 0)
