"""The engine's bundles: every array the compiled loop reads or writes travels in one of five
named tuples, so adding a field changes one definition here (and nothing is passed by
position).

Every per-world array has a leading world axis (a single run is a batch of one):

- :data:`WorldState` (mutable, per world): pose (W, m, 3) x, y, θ · fb (W, m, N_FB) int64
  SVF's following-barriers rows (mode, side, counter, latch, barrier; model.barriers) ·
  status (W, m) int64 each robot's status (model.status: active, disabled, vanished,
  stopped) ·
  prey (W, N_PREY) x, y, heading, speed, wandering heading θ_o, position at the previous
  period start, mode · rng (W, 1) uint64 SplitMix64 state · clock (W, N_CLOCK) int64 ·
  minima (W, 3) running minima · contacts (W, C, 6) contact records · pts (W, n, 2) obstacle
  boundary points now · obs_near (W, n_obs, 2) each obstacle's point nearest the prey ·
  mem (W, m, N_MEMORY) the strategy's per-robot memory · act (W, m, 2) external actions
  (the RL environment's v_je, world frame) · frng (W, 4) uint64 the fault streams (sensing
  noise, dropout, actuation, the safety stage's sensing; world.faults) · held (W, m, N_HELD) what each robot sensed last
  (its target estimate, decision terms, neighbours), for dropout and the target range ·
  blocked (W, m, 2) int64 each robot's current and longest run of periods the safety stage
  blocked (docs/safety.md, liveness).
- :data:`Geometry` (shared by the worlds of a batch): verts, part_start, part_closed,
  obs_part_start, motion (the obstacles' parts; the kernels' ``geo`` tuple is the first
  five), obs_bound, pts_body, pts_obs, pts_kind, obs_kind. (Flat: a parallel loop cannot
  take a tuple nested in a tuple.)
- :data:`Config` (per world): P (W, N_PARAMS) the model parameter vector, S (W,
  N_STRATEGY_PARAMS) the strategy's parameter row, sid (W,) the strategy id, F (W, N_FAULT)
  the fault row, loss_at (W, m) the period each robot is lost (-1 never), loss_mode (W, m),
  Q (W, N_SAFETY) the safety stage's row (swarmhunt.safety: kind, margin, growth, gap).
- :data:`Control` (scalars): k_stop, stop_on_capture, disable_on_contact, record, rec_every,
  faults (any world has faults: the kernel takes the fault path).
- :data:`Records` (per world, or one dummy row when not recording): see :func:`new_records`.
"""

from __future__ import annotations

from collections import namedtuple

import numpy as np

from ..model.svf import N_TERMS

# Columns of WorldState.held: what a robot sensed last (for dropout and the target range).
H_TARGET = 0                       # its target estimate x, y
H_TERMS = 2                        # its decision terms (model.svf.svf_terms_at), N_TERMS
H_DIST = H_TERMS + N_TERMS         # perceived distances to its two nearest objects
H_NBR = H_DIST + 2                 # their ids (as floats)
N_HELD = H_NBR + 2

WorldState = namedtuple("WorldState", "pose fb status prey rng clock minima contacts pts obs_near "
                                      "mem act frng held blocked")
Geometry = namedtuple("Geometry", "verts part_start part_closed obs_part_start motion obs_bound "
                                  "pts_body pts_obs pts_kind obs_kind")
Config = namedtuple("Config", "P S sid F loss_at loss_mode Q")
# held: the scratch the caller passes holds state k's obstacle points, sensing, terms and grid
# from the call before (the RL environment keeps them per world), so the call's first pass
# starts at the prey's decision instead of computing them again (engine.loop.run_world_held).
Control = namedtuple("Control", "k_stop stop_on_capture disable_on_contact record rec_every "
                                "faults held")
# A world's per-period work arrays (engine.loop.new_scratch): the two nearest objects and their
# distances, the SVF terms, the plans (turn, t_turn, v_f, t_stop), contact times, travels and
# headings after the turn, the prey's sampled advance, clearances, each robot's perceived
# target and its velocity, the vanished robots, the perceived copies under faults and the
# fault record, the neighbour grid's arrays, and the safety stage's robots present,
# boundary-point pads and robot positions as seen under noise (swarmhunt.safety; empty when
# the world uses no stage).
Scratch = namedtuple("Scratch", "nbr nbr_dist terms plan t_contact trav hcs prey_dist clear "
                                "prey_clear tgt vh gone pterms pnd pnbr frows cell_start items "
                                "cell_of cell_xy cand present pad seen")
# The limits of a period (Table 1, from the parameter vector): Γ, a_m^H, w_m^H, w_am^H,
# v_m^H, the zero-speed threshold, r, c_r, s_r^H.
Limits = namedtuple("Limits", "gamma a_m w_m w_am v_m zero_speed radius c_r s_r")
Records = namedtuple("Records", "robot_pose prey_pose radial_error f_ab sigma neighbours "
                                "neighbour_dist control_mode plan prey_mode min_robot_distance "
                                "obstacle_clearance prey_clearance fault_applied")

# Layout of the int64 clock vector of a world.
CLK_PERIOD, CLK_CAPTURE, CLK_FB_ENTRIES, CLK_CONTACTS = 0, 1, 2, 3
CLK_WANDER, CLK_CONFRONT, CLK_ESCAPE = 4, 5, 6   # periods the prey spent in each mode
CLK_SAFETY_CUTS = 7          # robot-periods whose translation the safety stage shortened
N_CLOCK = 8
# Layout of the float64 running minima of a world.
MIN_ROBOT_ROBOT, MIN_ROBOT_OBSTACLE, MIN_PREY_OBSTACLE = 0, 1, 2
# Columns of a contact record: period, time into the period (T), robot (-1: the prey),
# other's kind (1 robot, 2 obstacle), other's index, clearance at the period's minimum (L).
C_PERIOD, C_TIME, C_ROBOT, C_OTHER_KIND, C_OTHER, C_CLEARANCE = range(6)
CONTACT_ROBOT, CONTACT_OBSTACLE = 1, 2


def _unfilled(shape, fill, dtype=np.float64):
    """A records array the kernel writes in full for every row it keeps (see
    :data:`WRITTEN_RECORDS`): left unfilled (``fill`` is what an unwritten entry would have
    held; tests/test_hardening.py fills it with a poison value to check the claim)."""
    return np.empty(shape, dtype=dtype)


def new_records(m: int, periods: int, worlds: int = 1, faults: bool = False) -> Records:
    """Per-period recording arrays of ``worlds`` worlds of m robots for ``periods`` periods.

    State quantities have periods + 1 rows (states 0..T); per-period decisions have T rows.
    ``fault_applied`` (T, m, 7) is the noise actually applied (world.faults.FAULT_RECORD), of
    width 0 without faults. The arrays of :data:`WRITTEN_RECORDS` are not filled (every row
    the run keeps is written whole); the others start at their "nothing" value (inf: no
    obstacle, NaN: no fault applied).
    """
    s, t, w = periods + 1, periods, worlds
    return Records(
        robot_pose=_unfilled((w, s, m, 3), np.nan),
        prey_pose=_unfilled((w, s, 4), np.nan),         # x, y, heading, speed
        radial_error=_unfilled((w, s, m), np.nan),      # ‖p_j1‖ - c_r (Figure 6)
        f_ab=_unfilled((w, s, m), np.nan),              # eq (9) (Figure 7)
        sigma=_unfilled((w, s, m, 2), np.nan),          # cos of the deflection angles, eq (9)
        neighbours=_unfilled((w, s, m, 2), -1, np.int64),
        neighbour_dist=_unfilled((w, s, m, 2), np.inf),
        control_mode=_unfilled((w, t, m), -1, np.int8),
        plan=_unfilled((w, t, m, 4), np.nan),           # turn, t_turn, v_f, t_stop (12-16)
        prey_mode=_unfilled((w, t), -1, np.int8),
        min_robot_distance=_unfilled((w, t), np.inf),   # exact, over each period
        obstacle_clearance=np.full((w, t, m), np.inf),  # each robot's minimum over the period
        prey_clearance=np.full((w, t), np.inf),
        fault_applied=np.full((w, t, m if faults else 0, 7), np.nan),
    )


#: Records that engine.loop's _record_state / _record_period write whole for every row.
WRITTEN_RECORDS = ("robot_pose", "prey_pose", "radial_error", "f_ab", "sigma", "neighbours",
                   "neighbour_dist", "control_mode", "plan", "prey_mode", "min_robot_distance")


# Which record arrays hold states (periods + 1 rows) rather than periods.
STATE_RECORDS = ("robot_pose", "prey_pose", "radial_error", "f_ab", "sigma", "neighbours",
                 "neighbour_dist")


def stack(bundles: list, cls):
    """One bundle of ``cls`` whose arrays stack the per-world arrays (leading axis 1) of
    ``bundles`` along the world axis."""
    return cls(*[np.concatenate([getattr(b, f) for b in bundles]) for f in cls._fields])
