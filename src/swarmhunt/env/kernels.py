"""The environment's compiled parts: observations, actions, rewards and the step of many worlds.

A step of world w reads top to bottom: write the agents' actions into ``WorldState.act``
(robot frame (x', y') → world frame, × v_m^H) → run the engine's own period
(``engine.loop.run_world_held``, the same compiled period loop as ``simulate``: decide, eqs
12-16 motion, contacts, prey, then the new state's obstacle points, sensing (Sec 3.1), SVF
terms and termination test, which the world keeps in :data:`EnvBuffers` for its next step)
→ observations (from that sensing) and rewards. One call steps every world (a loop over
worlds, or ``prange`` over them), so N worlds cost one Python round trip.

Robot frame (READING-NOTES, model.svf): ŷ' points from robot j to the target (p_j1 = t_1 - h_j),
x̂' is ŷ' rotated by -π/2; a robot on the target takes its heading as ŷ' (``svf_terms``). A
vector v of the world frame has robot-frame components (v·x̂', v·ŷ').
"""

from __future__ import annotations

import math
from collections import namedtuple

import numpy as np
from numba import njit, prange

from ..engine.loop import borrow_all, new_scratch, run_world_held, scratch_with
from ..engine.state import (
    C_OTHER, C_OTHER_KIND, C_ROBOT, CLK_CAPTURE, CLK_CONTACTS, CLK_PERIOD, CONTACT_OBSTACLE,
    CONTACT_ROBOT, Control,
)
from ..model.barriers import FB_MODE
from ..safety import NONE as SAFETY_NONE, Q_KIND
from ..model.status import ACTIVE, control_mode
from ..model.params import (
    P_GAMMA, P_HUNTING_RADIUS, P_PERCEIVE_PREY_VELOCITY, P_ROBOT_MAX_SPEED,
    P_ROBOT_SENSING_RADIUS,
)
from ..model.prey import PREY_PREV_X, PREY_PREV_Y, PREY_X, PREY_Y
from ..model.sensing import object_kind, object_position, uses_grid
from ..model.svf import N_TERMS, T_DIST, T_YX, T_YY

# --- observation layout (per agent, float32), generated from this table --------------------
# (name, size, meaning). ``last_action`` is present only with ``last_action=True``.
OBS_FIELDS = (
    ("target_position", 2, "p_j1 = t_1 - h_j in (x', y') / c_r: (0, ‖p_j1‖/c_r) unless the "
                           "robot is on the target"),
    ("target_velocity", 2, "perceived target velocity v_h of eq (14) in (x', y') / v_m^H; "
                           "zeros unless perceive_prey_velocity"),
    ("target_velocity_known", 1, "1 when v_h is perceived (perceive_prey_velocity), else 0"),
    ("a_position", 2, "nearest object a_j minus h_j in (x', y') / s_r^H (zeros if absent)"),
    ("a_kind", 3, "a_j's kind k' one-hot: robot, static, dynamic obstacle point"),
    ("a_absent", 1, "1 when nothing is sensed within s_r^H, else 0"),
    ("b_position", 2, "second nearest object b_j minus h_j in (x', y') / s_r^H"),
    ("b_kind", 3, "b_j's kind k' one-hot"),
    ("b_absent", 1, "1 when no second object is sensed"),
    ("heading", 2, "own heading θ_j as a unit vector in (x', y')"),
    ("control_mode", 4, "one-hot: SVF, following barriers (Fig 3), disabled (a contact or a "
                        "stop fault), vanished (a vanish fault)"),
    ("last_action", 2, "the previous step's (clipped) action; zeros after reset"),
)


def _offsets():
    out, o = {}, 0
    for name, size, _ in OBS_FIELDS:
        out[name] = o
        o += size
    return out


OBS_OFFSET = _offsets()
OBS_SIZE_BASE = OBS_OFFSET["last_action"]          # without the last action
OBS_SIZE_FULL = OBS_SIZE_BASE + 2
O_TPOS, O_TVEL, O_TVK = (OBS_OFFSET[n] for n in
                         ("target_position", "target_velocity", "target_velocity_known"))
O_A, O_B = OBS_OFFSET["a_position"], OBS_OFFSET["b_position"]   # position, kind (+2), absent (+5)
O_HEAD, O_MODE, O_LAST = OBS_OFFSET["heading"], OBS_OFFSET["control_mode"], OBS_OFFSET["last_action"]

# --- reward terms, in the order of the weight vector ----------------------------------------
REWARD_TERMS = ("radial", "spacing", "collision", "obstacle", "capture", "time")
R_RADIAL, R_SPACING, R_COLLISION, R_OBSTACLE, R_CAPTURE, R_TIME = range(6)

# --- the env's own arrays, one bundle (as the engine's, engine.state) -----------------------
# Every array has a leading world axis and is allocated once (worlds.HuntWorlds), so that a
# step allocates nothing of its own: actions (W, m, 2) the agents' actions as given (robot
# frame) · frame (W, m, 2) each robot's ŷ' · last_act (W, m, 2) the clipped actions ·
# weights (6,) the reward weights (REWARD_TERMS) · obs (W, m, D) float32 · rew (W, m) ·
# radial (W, m) ‖p_j1‖ - c_r · spacing (W, m) |‖p_aj‖ - ‖p_bj‖| · n_robot, n_obstacle (W, m)
# int64 the period's contacts per robot · contacts (W, 2) int64 the period's robot-robot and
# robot-obstacle contacts of the world (each pair once) · term, trunc (W,) bool the episode's end (capture;
# the period limit without capture) · limit (1,) int64 the period limit · then each world's
# sensing of its current state as the engine left it (the engine's scratch rows of
# ``engine.loop.scratch_with``, kept from one step to the next so that a step does not sense
# the state again, and read by the observation): nbr, nbr_dist (W, m, 2) the two nearest
# objects (Sec 3.1; robots lost by a vanish fault not sensed) · terms (W, m, N_TERMS) the SVF
# terms. The observation's width D tells whether it ends with the last action
# (OBS_SIZE_FULL). Editing the worlds' state between steps is not supported (reset instead):
# the kept sensing would no longer be the state's.
EnvBuffers = namedtuple("EnvBuffers", "actions frame last_act weights obs rew radial spacing "
                                      "n_robot n_obstacle contacts term trunc limit nbr nbr_dist "
                                      "terms")


def new_buffers(W: int, m: int, n_all: int, obs_size: int, weights, limit: int) -> EnvBuffers:
    """The :data:`EnvBuffers` of W worlds of m robots and n_all objects (robots + boundary
    points), zeroed."""
    return EnvBuffers(
        actions=np.zeros((W, m, 2)), frame=np.zeros((W, m, 2)), last_act=np.zeros((W, m, 2)),
        weights=np.asarray(weights, dtype=np.float64),
        obs=np.zeros((W, m, obs_size), dtype=np.float32), rew=np.zeros((W, m)),
        radial=np.zeros((W, m)), spacing=np.zeros((W, m)),
        n_robot=np.zeros((W, m), dtype=np.int64), n_obstacle=np.zeros((W, m), dtype=np.int64),
        contacts=np.zeros((W, 2), dtype=np.int64),
        term=np.zeros(W, dtype=np.bool_), trunc=np.zeros(W, dtype=np.bool_),
        limit=np.array([limit], dtype=np.int64),
        nbr=np.zeros((W, m, 2), dtype=np.int64), nbr_dist=np.zeros((W, m, 2)),
        terms=np.zeros((W, m, N_TERMS)))


@njit(cache=True, inline="always")
def _clip1(x):
    return min(max(x, -1.0), 1.0)


@njit(cache=True, inline="always")
def observe_world(w, st, g, cfg, b):
    """Every agent's observation (``OBS_FIELDS``) of world w's current state, its robot frame
    ŷ' (b.frame[w, j]) and the reward's radial error ‖p_j1‖ - c_r and spacing
    |‖p_aj‖ - ‖p_bj‖| (0 when fewer than two objects are sensed, as in Fig 4's test), from
    the state's sensing as the engine left it in b.nbr / b.nbr_dist (Sec 3.1: each robot's
    two nearest objects within s_r^H, robots lost by a vanish fault not sensed)."""
    pose, pts, prey, fb, P = st.pose[w], st.pts[w], st.prey[w], st.fb[w], cfg.P[w]
    m = pose.shape[0]
    nbr, nbr_dist, terms = b.nbr[w], b.nbr_dist[w], b.terms[w]
    s_r = P[P_ROBOT_SENSING_RADIUS]
    tx, ty = prey[PREY_X], prey[PREY_Y]
    c_r, v_m, gamma = P[P_HUNTING_RADIUS], P[P_ROBOT_MAX_SPEED], P[P_GAMMA]
    known = P[P_PERCEIVE_PREY_VELOCITY] != 0.0
    vhx, vhy = 0.0, 0.0
    if known:        # as the engine perceives it (loop.run_world, eq 14)
        vhx = (tx - prey[PREY_PREV_X]) / gamma
        vhy = (ty - prey[PREY_PREV_Y]) / gamma
    with_last = b.obs.shape[2] == OBS_SIZE_FULL
    for j in range(m):
        # ŷ' and ‖p_j1‖ (eq 2): the engine's terms of this state (model.svf.svf_terms_at)
        yx, yy, d1 = terms[j, T_YX], terms[j, T_YY], terms[j, T_DIST]
        px, py = tx - pose[j, 0], ty - pose[j, 1]
        xx, xy = yy, -yx
        b.frame[w, j, 0], b.frame[w, j, 1] = yx, yy
        b.radial[w, j] = d1 - c_r
        b.spacing[w, j] = abs(nbr_dist[j, 0] - nbr_dist[j, 1]) if nbr[j, 1] >= 0 else 0.0
        o = b.obs[w, j]
        o[O_TPOS] = (px * xx + py * xy) / c_r
        o[O_TPOS + 1] = (px * yx + py * yy) / c_r
        o[O_TVEL] = (vhx * xx + vhy * xy) / v_m
        o[O_TVEL + 1] = (vhx * yx + vhy * yy) / v_m
        o[O_TVK] = 1.0 if known else 0.0
        for c in range(2):
            base = O_A if c == 0 else O_B
            for q in range(6):
                o[base + q] = 0.0
            i = nbr[j, c]
            if i < 0:
                o[base + 5] = 1.0
                continue
            ox, oy = object_position(i, pose, pts)
            dx, dy = ox - pose[j, 0], oy - pose[j, 1]
            o[base] = _clip1((dx * xx + dy * xy) / s_r)
            o[base + 1] = _clip1((dx * yx + dy * yy) / s_r)
            o[base + 1 + object_kind(i, m, g.pts_kind)] = 1.0   # kinds 1..3 → +2..+4
        hx, hy = math.cos(pose[j, 2]), math.sin(pose[j, 2])
        o[O_HEAD] = _clip1(hx * xx + hy * xy)
        o[O_HEAD + 1] = _clip1(hx * yx + hy * yy)
        for q in range(4):
            o[O_MODE + q] = 0.0
        o[O_MODE + control_mode(fb[j, FB_MODE], st.status[w, j])] = 1.0
        if with_last:
            o[O_LAST], o[O_LAST + 1] = b.last_act[w, j, 0], b.last_act[w, j, 1]


@njit(cache=True, inline="always")
def write_actions(w, st, cfg, b):
    """Agents' actions (m, 2) in [-1, 1]² (clipped), robot frame (x', y'), into world w's
    ``act`` (world frame, L/T): v = v_m^H (a_x' x̂' + a_y' ŷ'). A zero component is written as
    -0.0, for which x + (-0.0) == x holds bit for bit: a zero residual leaves SVF's decision
    (dispatch.RESIDUAL) exactly as ``simulate`` computes it."""
    v_m = cfg.P[w, P_ROBOT_MAX_SPEED]
    for j in range(b.actions.shape[1]):
        ax, ay = _clip1(b.actions[w, j, 0]), _clip1(b.actions[w, j, 1])
        b.last_act[w, j, 0], b.last_act[w, j, 1] = ax, ay
        yx, yy = b.frame[w, j, 0], b.frame[w, j, 1]
        vx = v_m * (ax * yy + ay * yx)           # x̂' = (yy, -yx)
        vy = v_m * (-ax * yx + ay * yy)
        st.act[w, j, 0] = -0.0 if vx == 0.0 else vx
        st.act[w, j, 1] = -0.0 if vy == 0.0 else vy


@njit(cache=True, inline="always")
def _contacts(w, st, b):
    """Robot-robot and robot-obstacle contact records of world w's last period, per robot and
    in all (the env empties the buffer before each period; it holds a period's worth)."""
    n = min(st.clock[w, CLK_CONTACTS], st.contacts.shape[1])
    n_robot, n_obstacle = b.n_robot, b.n_obstacle
    for j in range(n_robot.shape[1]):
        n_robot[w, j] = 0
        n_obstacle[w, j] = 0
    b.contacts[w, 0], b.contacts[w, 1] = 0, 0
    for q in range(n):
        r = int(st.contacts[w, q, C_ROBOT])
        if r < 0:
            continue                                  # the prey's own contacts
        if st.contacts[w, q, C_OTHER_KIND] == CONTACT_ROBOT:
            n_robot[w, r] += 1
            n_robot[w, int(st.contacts[w, q, C_OTHER])] += 1
            b.contacts[w, 0] += 1
        elif st.contacts[w, q, C_OTHER_KIND] == CONTACT_OBSTACLE:
            n_obstacle[w, r] += 1
            b.contacts[w, 1] += 1


@njit(cache=True, inline="always")
def _episode_end(w, st, b):
    """World w's terminated (capture, Fig 4's test) and truncated (the period limit reached
    without capture) flags."""
    cap = st.clock[w, CLK_CAPTURE] >= 0
    b.term[w] = cap
    b.trunc[w] = not cap and st.clock[w, CLK_PERIOD] >= b.limit[0]


@njit(cache=True, inline="always")
def _control(ctl0, k_stop, held):
    return Control(k_stop, ctl0.stop_on_capture, ctl0.disable_on_contact, ctl0.record,
                   ctl0.rec_every, ctl0.faults, held)


@njit(cache=True)
def scratch_shape(st, cfg, ctl0):
    """What ``engine.loop.new_scratch`` needs for these worlds (one scenario: the same robots
    and points): (m, n_all, use_grid, faulted, guarded), the safety stage's arrays when any
    world uses the stage."""
    m, n_all = st.pose.shape[1], st.pose.shape[1] + st.pts.shape[1]
    guarded = False
    for w in range(cfg.Q.shape[0]):
        guarded = guarded or cfg.Q[w, Q_KIND] != SAFETY_NONE
    return m, n_all, uses_grid(m, n_all), ctl0.faults, guarded


@njit(cache=True)
def shared_scratch(st, cfg, ctl0):
    """The engine's period scratch for these worlds, shared by every world a call steps one
    after the other: what a world keeps from one step to the next lives in
    :data:`EnvBuffers`."""
    return new_scratch(*scratch_shape(st, cfg, ctl0))


@njit(cache=True, inline="always")
def _held(w, b, work):
    """``work`` with world w's kept sensing arrays (``engine.loop.scratch_with``)."""
    return scratch_with(work, (b.nbr[w], b.nbr_dist[w], b.terms[w]))


@njit(cache=True, inline="always")
def step_world(w, st, g, cfg, rec, ctl0, b, work):
    """One period of world w: actions → the engine's own period (``run_world_held``, k → k + 1,
    from the sensing of state k it left in ``b`` at the step before) → observations, rewards.
    ``work``: :func:`shared_scratch`."""
    write_actions(w, st, cfg, b)
    st.clock[w, CLK_CONTACTS] = 0
    k = st.clock[w, CLK_PERIOD]
    before = st.clock[w, CLK_CAPTURE] >= 0
    run_world_held(w, st, g, cfg, rec, _control(ctl0, k + 1, True), _held(w, b, work))
    _contacts(w, st, b)
    observe_world(w, st, g, cfg, b)
    _episode_end(w, st, b)
    c_r = cfg.P[w, P_HUNTING_RADIUS]
    weights, rew = b.weights, b.rew
    # Fig 4's test ignores disabled robots, so it passes once every robot is disabled: that
    # ends the episode (as in simulate) but earns no capture bonus
    active = False
    for j in range(rew.shape[1]):
        active = active or st.status[w, j] == ACTIVE
    bonus = weights[R_CAPTURE] if b.term[w] and not before and active else 0.0
    for j in range(rew.shape[1]):
        rew[w, j] = (-weights[R_RADIAL] * abs(b.radial[w, j]) / c_r
                     - weights[R_SPACING] * b.spacing[w, j] / c_r
                     - weights[R_COLLISION] * b.n_robot[w, j]
                     - weights[R_OBSTACLE] * b.n_obstacle[w, j]
                     + bonus - weights[R_TIME])


@njit(cache=True)
def sense_world(w, st, g, cfg, rec, ctl0, b, work):
    """World w's state as it is (after a reset): the engine senses it (obstacle points at
    t = kΓ, Fig 4's termination test; ``run_world_held`` at k_stop = k moves nothing) into
    ``b``'s kept sensing, then the observations."""
    run_world_held(w, st, g, cfg, rec, _control(ctl0, st.clock[w, CLK_PERIOD], False),
                   _held(w, b, work))
    observe_world(w, st, g, cfg, b)
    _episode_end(w, st, b)


@njit(cache=True)
def finite_actions(b):
    """Whether every action component is finite (checked before any world moves)."""
    a = b.actions
    for w in range(a.shape[0]):
        for j in range(a.shape[1]):
            if not (math.isfinite(a[w, j, 0]) and math.isfinite(a[w, j, 1])):
                return False
    return True


@njit(cache=True)
def _step_all(st, g, cfg, rec, ctl0, b, work):
    """:func:`step_world` for every world, the bundles borrowed once (``borrow_all``: the
    caller holds them), so that the calls of each world's step update no reference count."""
    st, g, cfg, rec = borrow_all(st), borrow_all(g), borrow_all(cfg), borrow_all(rec)
    b, work = borrow_all(b), borrow_all(work)
    for w in range(st.pose.shape[0]):
        step_world(w, st, g, cfg, rec, ctl0, b, work)


@njit(cache=True)
def _step_own(w, st, g, cfg, rec, ctl0, b, shape):
    """:func:`step_world` of world w with a scratch of its own (``shape``:
    :func:`scratch_shape`), for the parallel step: a plain call, so that the prange loop's
    body holds no inlined code for Numba's parfor passes to move or share between threads."""
    step_world(w, st, g, cfg, rec, ctl0, b, new_scratch(*shape))


@njit(cache=True)
def step_serial(st, g, cfg, rec, ctl0, b):
    """:func:`step_world` for every world, on one core; False (nothing stepped) when an
    action is not finite."""
    if not finite_actions(b):
        return False
    _step_all(st, g, cfg, rec, ctl0, b, shared_scratch(st, cfg, ctl0))
    return True


@njit(cache=True, parallel=True)
def step_parallel(st, g, cfg, rec, ctl0, b):
    """:func:`step_world` for every world, spread over all cores (``numba.prange``); False
    (nothing stepped) when an action is not finite."""
    if not finite_actions(b):
        return False
    shape = scratch_shape(st, cfg, ctl0)
    for w in prange(st.pose.shape[0]):
        _step_own(w, st, g, cfg, rec, ctl0, b, shape)
    return True


@njit(cache=True)
def sense_some(idx, st, g, cfg, rec, ctl0, b):
    """:func:`sense_world` for the worlds listed in ``idx``, their last actions zeroed."""
    work = shared_scratch(st, cfg, ctl0)
    for q in range(idx.shape[0]):
        w = idx[q]
        for j in range(b.last_act.shape[1]):
            b.last_act[w, j, 0], b.last_act[w, j, 1] = 0.0, 0.0
        sense_world(w, st, g, cfg, rec, ctl0, b, work)
