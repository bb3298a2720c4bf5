"""Hunting metrics that need every period (issue 11; definitions in docs/comparison.md).

:func:`hunting_metrics` reads the per-period arrays of a run recorded at every period
(``record_every = 1``): robot_pose, prey_pose, radial_error, plan and control_mode. Without
such records (``simulate(record=False)``, ``simulate_batch(record=False)``, a study without
``record = true``) these metrics are ``None`` (see :data:`RECORDED_METRICS`).
"""

from __future__ import annotations

import numpy as np
from numba import njit

#: Metrics filled only from records of every period; ``None`` otherwise.
RECORDED_METRICS = (
    "enclosed", "enclosure_period", "on_ring_max", "path_length", "path_length_mean",
    "path_length_max", "rotation_total", "oscillation_radial", "oscillation_bearing_deg",
    "leader_changes", "following_barriers_periods")

#: Default of ``enclosure_hold``: periods the prey must stay enclosed (issue 11).
ENCLOSURE_HOLD = 10


def empty_hunting_metrics() -> dict:
    """The recorded metrics, all ``None`` (a run without records of every period)."""
    return {k: None for k in RECORDED_METRICS}


def max_gap_rad(angles: np.ndarray) -> float:
    """Largest angular gap (rad) between the given bearings around a full turn (2π for 0 or
    1 bearing)."""
    if len(angles) < 2:
        return 2.0 * np.pi
    a = np.sort(np.asarray(angles) % (2.0 * np.pi))
    return float(np.max(np.diff(np.concatenate([a, a[:1] + 2.0 * np.pi]))))


@njit(cache=True)
def _state_pass(pose, prey, radial, tol):
    """One pass over the recorded states (issue 25: a Python loop per state before):
    per state, whether the robots within ε_1 of c_r enclose the prey (:func:`enclosed_states`),
    how many are within it, the leader (the robot furthest ahead along the prey's heading;
    the first NaN when a robot has vanished, as NumPy's argmax gives), and every robot's
    bearing about the prey, arctan2(y_j - y_h, x_j - x_h) (rad, (T, m))."""
    T, m = radial.shape
    enc = np.zeros(T, dtype=np.bool_)
    ring = np.zeros(T, dtype=np.int64)
    lead = np.zeros(T, dtype=np.int64)
    bearing = np.empty((T, m))
    ang = np.empty(m)
    two_pi = 2.0 * np.pi
    for k in range(T):
        n = 0
        for j in range(m):
            bearing[k, j] = np.arctan2(pose[k, j, 1] - prey[k, 1], pose[k, j, 0] - prey[k, 0])
            if abs(radial[k, j]) < tol:               # insertion sort: m is small
                b = np.mod(bearing[k, j], two_pi)
                i = n
                while i > 0 and ang[i - 1] > b:
                    ang[i] = ang[i - 1]
                    i -= 1
                ang[i] = b
                n += 1
        ring[k] = n
        if n >= 3:
            widest = (ang[0] + two_pi) - ang[n - 1]
            for i in range(n - 1):
                widest = max(widest, ang[i + 1] - ang[i])
            enc[k] = widest < np.pi
        ux, uy = np.cos(prey[k, 2]), np.sin(prey[k, 2])
        best, arg = -np.inf, 0
        for j in range(m):
            ahead = (pose[k, j, 0] - prey[k, 0]) * ux + (pose[k, j, 1] - prey[k, 1]) * uy
            if np.isnan(ahead):
                arg = j
                break
            if ahead > best:
                best, arg = ahead, j
        lead[k] = arg
    return enc, ring, lead, bearing


def bearing_steps(pose, prey):
    """Each robot's change of bearing about the prey from state to state (rad, (T-1, m)):
    ``np.diff(np.unwrap(bearing, axis=0), axis=0)`` of the bearings arctan2(y_j - y_h,
    x_j - x_h), compiled with NumPy's unwrap arithmetic step by step (the same floats)."""
    pose, prey, radial, _ = _state_args(pose, prey, np.zeros(pose.shape[:2]), 0.0)
    return _unwrapped_steps(_state_pass(pose, prey, radial, 0.0)[3])


@njit(cache=True)
def _unwrapped_steps(bearing):
    """``np.diff(np.unwrap(bearing, axis=0), axis=0)`` of bearings (T, m), compiled."""
    T, m = bearing.shape
    out = np.empty((max(T - 1, 0), m))
    two_pi = 2.0 * np.pi
    for j in range(m):
        prev = bearing[0, j]
        up_prev, corr = prev, 0.0
        for k in range(1, T):
            p = bearing[k, j]
            dd = p - prev
            ddmod = np.mod(dd + np.pi, two_pi) - np.pi
            if ddmod == -np.pi and dd > 0:
                ddmod = np.pi
            if not abs(dd) < np.pi:
                corr += ddmod - dd
            up = p + corr
            out[k - 1, j] = up - up_prev
            prev, up_prev = p, up
    return out


def enclosed_states(robot_pose, prey_pose, radial_error, radius_tolerance) -> np.ndarray:
    """Per state: is the prey strictly inside the convex hull of the robots within
    c_r ± ε_1 of it (Table 1 ε_1 = ``radius_tolerance``, L)? A point lies strictly inside the
    hull of points around it exactly when their bearings about it leave no gap of π or more
    (:func:`max_gap_rad`, compiled over all states at once)."""
    return _state_pass(*_state_args(robot_pose, prey_pose, radial_error, radius_tolerance))[0]


def _state_args(pose, prey, radial, tol):
    return (np.ascontiguousarray(pose, dtype=np.float64),
            np.ascontiguousarray(prey, dtype=np.float64),
            np.ascontiguousarray(radial, dtype=np.float64), float(tol))


def first_held(flags: np.ndarray, hold: int):
    """First index from which ``flags`` stays true for ``hold`` consecutive entries (None)."""
    run = 0
    for k, f in enumerate(flags):
        run = run + 1 if f else 0
        if run >= hold:
            return k - hold + 1
    return None


@njit(cache=True)
def _plan_pass(plan, gamma, a_m, w_m, w_am):
    """:func:`period_travel` and :func:`period_rotation` in one compiled pass over the plans
    (issue 25), element by element with the arithmetic of their NumPy forms (a NaN plan, a
    removed robot's, travels 0 and turns NaN, as there)."""
    T, m = plan.shape[0], plan.shape[1]
    dist, rot = np.zeros((T, m)), np.empty((T, m))
    t1 = w_m / w_am
    for k in range(T):
        for j in range(m):
            turn, t_turn, v_f, t_stop = plan[k, j, 0], plan[k, j, 1], plan[k, j, 2], plan[k, j, 3]
            t_end = np.minimum(gamma, t_stop)
            tau = np.maximum(t_end - t_turn, 0.0)
            if v_f > 0 and tau > 0:
                ta = v_f / a_m
                dist[k, j] = (0.5 * a_m * tau * tau if tau <= ta
                              else 0.5 * v_f * ta + v_f * (tau - ta))
            rot[k, j] = abs(turn)
            if t_end < t_turn:                    # stopped before the turn ended
                t = np.maximum(t_end, 0.0)
                turned = 0.5 * w_am * t * t if t <= t1 else 0.5 * w_am * t1 * t1 + w_m * (t - t1)
                rot[k, j] = np.minimum(rot[k, j], turned)
    return dist, rot


def _plans(plan):
    return np.ascontiguousarray(plan, dtype=np.float64)


def period_travel(plan: np.ndarray, gamma: float, a_m: float) -> np.ndarray:
    """Distance (L) each robot covers in each period, exact from its closed-form plan:
    eq (13)'s travel(min(Γ, t_stop) - t_turn, v_f, a_m^H) (model.motion.travel, over the
    records). plan (T, m, 4): turn, t_turn, v_f, t_stop."""
    return _plan_pass(_plans(plan), float(gamma), float(a_m), 1.0, 1.0)[0]


def period_rotation(plan: np.ndarray, gamma: float, w_m: float, w_am: float) -> np.ndarray:
    """|angle| (rad) each robot turns in each period: |turn| of eq (12), cut by a stop before
    the turn ends (t_stop < t_turn: eq (12)'s angle after t_stop, model.motion.turned_angle)."""
    return _plan_pass(_plans(plan), float(gamma), 1.0, float(w_m), float(w_am))[1]


def hunting_metrics(arrays: dict, params, gamma: float, capture_period=None,
                    enclosure_hold: int = ENCLOSURE_HOLD) -> dict:
    """The metrics of :data:`RECORDED_METRICS` from a run's arrays recorded every period.

    params: the run's :class:`~swarmhunt.params.Params` (ε_1, a_m^H, ω_m^H, ω_am^H of Table 1);
    gamma: the control period Γ (T, > 0). capture_period: the paper's termination period
    (Fig 4) or None.
    enclosure_hold: periods (≥ 1) the prey must stay enclosed (docs/comparison.md).
    """
    if int(enclosure_hold) < 1:
        raise ValueError(f"enclosure_hold = {enclosure_hold}: must be a whole number ≥ 1")
    pose, prey = arrays["robot_pose"], arrays["prey_pose"]
    radial, plan, mode = arrays["radial_error"], arrays["plan"], arrays["control_mode"]
    if len(radial) == 0:
        return empty_hunting_metrics()
    enc, ring, lead, bearing = _state_pass(*_state_args(pose, prey, radial,
                                                        params.radius_tolerance))
    enc_k = first_held(enc, int(enclosure_hold))
    dist, rot = _plan_pass(_plans(plan), float(gamma), params.robot_max_accel,
                           params.robot_max_turn_rate, params.robot_max_turn_accel)
    travel = dist.sum(axis=0)
    start = capture_period if capture_period is not None else enc_k
    osc_r = osc_b = None
    if start is not None and len(radial) - start >= 3:
        osc_r = float(np.mean(np.std(radial[start:], axis=0)))
        steps = _unwrapped_steps(bearing[start:])
        osc_b = float(np.degrees(np.mean(np.std(steps, axis=0))))
    return dict(
        enclosed=enc_k is not None,
        enclosure_period=enc_k,
        on_ring_max=int(ring.max()),
        path_length=[float(v) for v in travel],
        path_length_mean=float(travel.mean()),
        path_length_max=float(travel.max()),
        rotation_total=float(rot.sum()),
        oscillation_radial=osc_r,
        oscillation_bearing_deg=osc_b,
        leader_changes=int(np.sum(lead[1:] != lead[:-1])),
        following_barriers_periods=int(np.sum(mode == 1)),
    )


#: The state and decision records that must be finite in every run (the others may hold the
#: documented +inf of "no neighbour" / "no obstacle", or NaN for robots a fault removed).
FINITE_RECORDS = ("robot_pose", "prey_pose", "plan", "radial_error")


def assert_finite(arrays: dict, where: str, every: int = 1) -> None:
    """Raise FloatingPointError when a state or decision of a run is NaN or inf: naming the
    array, the world ``where`` and the first period with a non-finite value. ``arrays``: the
    records (one row per ``every`` periods, :data:`FINITE_RECORDS`; those absent are skipped)
    and ``final_pose`` / ``final_prey`` (the state at the end, no period axis). A non-finite
    state is a bug, never a capture (issue 23)."""
    for name in FINITE_RECORDS + ("final_pose", "final_prey"):
        a = arrays.get(name)
        if a is None or np.isfinite(a).all():
            continue
        if name.startswith("final_"):
            at = "at the end of the run"
        else:
            row = int(np.flatnonzero(~np.isfinite(a).reshape(len(a), -1).all(axis=1))[0])
            at = f"first at period {row * every}"
        raise FloatingPointError(f"{where}: the run's {name} holds NaN or inf, {at}; the "
                                 "state left the finite range (please report this with the "
                                 "scenario)")
