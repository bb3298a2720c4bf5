"""Stability results of the paper, Section 4 (Theorems 1-4, eqs (25)-(27), Sections 4.6-4.7).

Plain functions of numbers, one per result; :func:`conditions` gathers them into rows for a
scenario (what ``swarmhunt check`` prints). Units: lengths L, times T, angles rad, as in
``swarmhunt.params``. Invalid inputs raise ``ValueError`` naming the argument, its value and what
is allowed. The only NaN results are the documented "not valid here" markers of :func:`mu_j`.
See ``docs/stability.md`` for the formulas, the paper's figures checked and the readings.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

# ---------------------------------------------------------------------------------------------
# argument checks


def _real(name: str, value, *, positive: bool = False, nonneg: bool = False) -> float:
    """``value`` as a finite float, else ValueError naming ``name``."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(
            value, (int, float, np.integer, np.floating)):
        raise ValueError(f"{name} = {value!r}: must be a real number")
    v = float(value)
    if not math.isfinite(v):
        raise ValueError(f"{name} = {value!r}: must be finite")
    if positive and not v > 0:
        raise ValueError(f"{name} = {value!r}: must be > 0")
    if nonneg and not v >= 0:
        raise ValueError(f"{name} = {value!r}: must be >= 0")
    return v


def _count(name: str, value) -> int:
    """``value`` as a whole number >= 1, else ValueError naming ``name``."""
    ok = not isinstance(value, (bool, np.bool_)) and isinstance(
        value, (int, float, np.integer, np.floating))
    if not ok or not math.isfinite(float(value)) or float(value) != int(value) or value < 1:
        raise ValueError(f"{name} = {value!r}: must be a whole number >= 1")
    return int(value)


def _array(name: str, value, *, positive: bool = False, nonneg: bool = False) -> np.ndarray:
    """``value`` as a finite float array, else ValueError naming ``name``."""
    try:
        a = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise ValueError(f"{name} = {value!r}: must be real numbers") from None
    if not np.all(np.isfinite(a)):
        raise ValueError(f"{name} = {value!r}: must be finite")
    if positive and not np.all(a > 0):
        raise ValueError(f"{name} = {value!r}: must be > 0")
    if nonneg and not np.all(a >= 0):
        raise ValueError(f"{name} = {value!r}: must be >= 0")
    return a


def _gamma(value) -> float:
    return _real("control_period (Gamma)", value, positive=True)


# ---------------------------------------------------------------------------------------------
# Theorem 1 (Section 4.1)


def theorem1_upper_bound(attraction_gain: float) -> float:
    """Largest control period allowed by Theorem 1 (Sec 4.1): Γ < 2/c_1.

    attraction_gain: c_1, 1/T, > 0 (Table 1: 0.8, giving 2.5).
    """
    return 2.0 / _real("attraction_gain (c_1)", attraction_gain, positive=True)


def theorem1_holds(control_period: float, attraction_gain: float) -> bool:
    """Theorem 1 (Sec 4.1, eq (23)): the target-distance deviation converges if 0 < c_1 Γ < 2.

    control_period: Γ, T, > 0. attraction_gain: c_1, 1/T, > 0.
    """
    x = _real("attraction_gain (c_1)", attraction_gain, positive=True) * _gamma(control_period)
    return 0.0 < x < 2.0


# ---------------------------------------------------------------------------------------------
# Theorems 2 and 3 (Sections 4.2, 4.3)


def phi(sigma, zero_tolerance=None):
    """Mapping function φ(σ) of eq (4), σ clipped into [-1, 1] first (READING-NOTES).

    φ = 0.75 + (σ - 0.5)² for 0 ≤ σ ≤ 1 and -0.75 - (σ + 0.5)² for σ < 0.
    sigma: σ = cos(γ), dimensionless, any finite number (array or scalar). zero_tolerance:
    |σ| below it counts as 0 (``Params.phi_zero_tolerance``, its default when None).
    """
    from .forces import phi as phi_scalar   # the engine's own eq (4), one definition
    from .params import Params

    if zero_tolerance is None:
        zero_tolerance = Params().phi_zero_tolerance
    out = np.vectorize(phi_scalar, otypes=[float])(_array("sigma", sigma),
                                                   float(zero_tolerance))
    return float(out) if out.ndim == 0 else out


def delta_abx(dist_a, dist_b, f_ab):
    """Neighbour deviation δ_jabx'(k) in this project's reading (docs/stability.md).

    δ = |‖p_bj‖ - ‖p_aj‖| / 2 with the sign of f_ab (eq (9)): the robot's offset from the
    midpoint of its two nearest neighbours, signed as Theorem 2's proof requires. It is 0 where
    f_ab = 0. Vectorised.
    dist_a, dist_b: ‖p_aj‖, ‖p_bj‖, L, > 0. f_ab: f_ab_j, L/T, finite.
    """
    da = _array("dist_a (||p_aj||)", dist_a, positive=True)
    db = _array("dist_b (||p_bj||)", dist_b, positive=True)
    out = 0.5 * np.abs(db - da) * np.sign(_array("f_ab", f_ab))
    return float(out) if out.ndim == 0 else out


def mu_j(sigma_a, dist_a, a_dis_a, d2_a, sigma_b, dist_b, a_dis_b, d2_b, delta_abx):
    """μ_j(k) of Theorem 2 (Sec 4.2, eq (24)), vectorised over NumPy arrays (broadcast).

    μ_j = [φ(σ_a)/(‖p_aj‖/a_dis^{k'})^{d_2^{k'}} + φ(σ_b)/(‖p_bj‖/a_dis^{k''})^{d_2^{k''}}] / δ_jabx'
    with φ of eq (4) (the exponent printed d_1^{k'} read as d_2^{k'}, READING-NOTES).
    Entries where the definition is not valid (δ = 0, or μ_j ≤ 0) are NaN.

    sigma_a, sigma_b: σ = cos(γ_{f_aj x'}), cos(γ_{f_bj x'}), dimensionless, finite (clipped).
    dist_a, dist_b: ‖p_aj‖, ‖p_bj‖, L, > 0.
    a_dis_a, a_dis_b: a_dis^{k'}, a_dis^{k''} of the neighbour's kind (Table 2), L, > 0.
    d2_a, d2_b: d_2^{k'}, d_2^{k''} (Table 2), dimensionless, >= 0.
    delta_abx: δ_jabx'(k), L, finite (see :func:`delta_abx` for the reading used here).
    Returns a float for scalar inputs, else an array.
    """
    term_a = phi(sigma_a) / (_array("dist_a (||p_aj||)", dist_a, positive=True)
                             / _array("a_dis_a (a_dis^k')", a_dis_a, positive=True)) \
        ** _array("d2_a (d_2^k')", d2_a, nonneg=True)
    term_b = phi(sigma_b) / (_array("dist_b (||p_bj||)", dist_b, positive=True)
                             / _array("a_dis_b (a_dis^k'')", a_dis_b, positive=True)) \
        ** _array("d2_b (d_2^k'')", d2_b, nonneg=True)
    delta = _array("delta_abx (delta_jabx')", delta_abx)
    num, delta = np.broadcast_arrays(term_a + term_b, delta)
    out = np.full(num.shape, np.nan)
    ok = delta != 0.0
    out[ok] = num[ok] / delta[ok]
    out[~(out > 0.0)] = np.nan
    return float(out) if out.ndim == 0 else out


def mu_max(sigma_a, dist_a, a_dis_a, d2_a, sigma_b, dist_b, a_dis_b, d2_b, delta_abx):
    """μ = max μ_j(k) of Theorem 2 (Sec 4.2) over the valid entries of :func:`mu_j`.

    Same arguments as :func:`mu_j` (all robots j and steps k flattened together).
    Returns None if no entry is valid.
    """
    v = np.ravel(mu_j(sigma_a, dist_a, a_dis_a, d2_a, sigma_b, dist_b, a_dis_b, d2_b,
                      delta_abx))
    v = v[~np.isnan(v)]
    return float(v.max()) if v.size else None


def theorem2_holds(control_period: float, repulsion_gain: float, mu: float) -> bool:
    """Theorem 2 (Sec 4.2): the neighbour deviation converges if 0 < Γ d_1 μ < 2.

    control_period: Γ, T, > 0. repulsion_gain: d_1, L/T, > 0.
    mu: μ = max μ_j(k) (:func:`mu_max`), 1/L, > 0.
    """
    x = (_gamma(control_period) * _real("repulsion_gain (d_1)", repulsion_gain, positive=True)
         * _real("mu", mu, positive=True))
    return 0.0 < x < 2.0


def theorem3_holds(control_period: float, repulsion_gain: float, avoid_distance: float,
                   repulsion_exponent: float, mu_prime: float) -> bool:
    """Theorem 3 (Sec 4.3), all a_dis and d_2 equal: 0 < Γ d_1 (a_dis^1)^{d_2} μ' < 2.

    (The exponent printed d_1^{k'} is read as d_2^{k'}, READING-NOTES.)
    control_period: Γ, T, > 0. repulsion_gain: d_1, L/T, > 0.
    avoid_distance: a_dis^1, L, > 0. repulsion_exponent: d_2^1, dimensionless, >= 0.
    mu_prime: μ' = max μ_j(k) with ‖p‖^{d_2} in the denominators (:func:`mu_max` with
    a_dis = 1), L^{d_2 - 1}, > 0.
    """
    x = (_gamma(control_period) * _real("repulsion_gain (d_1)", repulsion_gain, positive=True)
         * _real("avoid_distance (a_dis^1)", avoid_distance, positive=True)
         ** _real("repulsion_exponent (d_2^1)", repulsion_exponent, nonneg=True)
         * _real("mu_prime (mu')", mu_prime, positive=True))
    return 0.0 < x < 2.0


# ---------------------------------------------------------------------------------------------
# μ and μ' measured over a recorded run (Theorems 2, 3)

# Neighbour kinds k' (Table 2), as in ``swarmhunt.sensing``: 1 robot, 2 static, 3 dynamic.
_KIND_FIELDS = {1: ("avoid_distance_robot", "repulsion_exponent_robot"),
                2: ("avoid_distance_static", "repulsion_exponent_static"),
                3: ("avoid_distance_dynamic", "repulsion_exponent_dynamic")}


@dataclass(frozen=True, eq=False)
class RunMu:
    """μ of Theorem 2 and μ' of Theorem 3 measured over a recorded run (:func:`mu_from_run`).

    Robot-periods (k, j) are the states k = 0..T-1 (each with the period it starts) and robots j.
    """

    mu: float | None          # Theorem 2: μ = max μ_j(k) over the valid robot-periods, 1/L
    mu_prime: float | None    # Theorem 3: μ' (‖p‖^{d_2} denominators); None if no valid entry
    #                           or Theorem 3 does not apply (see theorem3_applies)
    theorem3_applies: bool    # every neighbour used has a_dis^{k'} = a_dis^1 and d_2^{k'} = d_2^1
    mu_median: float | None   # median μ_j(k) over the valid robot-periods (for scale), 1/L
    argmax: tuple[int, int] | None   # (period k, robot j) where μ is reached
    delta_at_max: float | None       # δ_jabx' at that robot-period, L
    periods: int              # T: periods looked at (states 0..T-1)
    valid: int                # robot-periods where μ_j(k) is defined and > 0
    considered: int           # robot-periods in SVF mode with two neighbours of known kind
    following: int            # robot-periods left out: the robot was following barriers (mode 1)
    unusable: int             # other robot-periods left out: fewer than two neighbours, a
    #                           neighbour of unknown kind, mode not recorded, or off the circle
    mu_j: np.ndarray          # (T, m) μ_j(k), NaN where left out or not valid


def _kind_params(kind: np.ndarray, p) -> tuple[np.ndarray, np.ndarray]:
    """a_dis^{k'} and d_2^{k'} arrays for an array of kinds (NaN where the kind is unknown)."""
    a = np.full(kind.shape, np.nan)
    e = np.full(kind.shape, np.nan)
    for k, (fa, fe) in _KIND_FIELDS.items():
        a[kind == k] = _real(f"{fa} (a_dis^{k})", getattr(p, fa), positive=True)
        e[kind == k] = _real(f"{fe} (d_2^{k})", getattr(p, fe), nonneg=True)
    return a, e


def mu_from_arrays(arrays: dict, params, *, on_circle: bool = False) -> RunMu:
    """μ (Theorem 2, Sec 4.2) and μ' (Theorem 3, Sec 4.3) from a run's recorded arrays.

    For each robot j and state k = 0..T-1 (the states that start a recorded period) whose
    period is run in SVF mode (``control_mode`` 0: the theorems assume the following-barriers
    conditions are not met) and which has two sensed neighbours of known kind:
    μ_j(k) = :func:`mu_j` with σ_a, σ_b = ``sigma``, ‖p_aj‖, ‖p_bj‖ = ``neighbour_dist``
    (clamped below at ``distance_clamp`` as eq (3) is), a_dis^{k'}, d_2^{k'} of each
    neighbour's kind and δ_jabx' = :func:`delta_abx` of the distances and ``f_ab``.
    μ = max μ_j(k) over the valid entries; μ' uses ‖p‖^{d_2^1} denominators (a_dis = 1), so
    μ = (a_dis^1)^{d_2^1} μ' where Theorem 3 applies.

    Neighbour kinds: ``arrays['neighbour_kind']`` (T+1, m, 2; 1 robot, 2 static, 3 dynamic) when
    recorded; otherwise ids 0 <= id < m are robots (k' = 1) and any other id is of unknown kind
    and its robot-period is left out.
    arrays: ``Run.arrays`` (``sigma``, ``neighbour_dist``, ``neighbours``, ``f_ab``,
    ``control_mode``, and ``radial_error`` when on_circle). params: a ``Params``.
    on_circle: keep only robot-periods with |‖p_j1‖ - c_r| < ε_1 (``radius_tolerance``), the
    setting in which the paper studies δ_jabx' (Sec 4.1, before Theorem 2).
    """
    try:
        mode = np.asarray(arrays["control_mode"])
        sigma = np.asarray(arrays["sigma"], dtype=np.float64)
        dist = np.asarray(arrays["neighbour_dist"], dtype=np.float64)
        nbr = np.asarray(arrays["neighbours"])
        f_ab = np.asarray(arrays["f_ab"], dtype=np.float64)
    except KeyError as e:
        raise ValueError(f"arrays: missing recorded array {e.args[0]!r}") from None
    if mode.ndim != 2:
        raise ValueError(f"arrays['control_mode']: shape {mode.shape}, expected (T, m)")
    T, m = mode.shape
    for name, a, shape in (("sigma", sigma, (T + 1, m, 2)), ("neighbour_dist", dist, (T + 1, m, 2)),
                           ("neighbours", nbr, (T + 1, m, 2)), ("f_ab", f_ab, (T + 1, m))):
        if a.shape[0] < T or a.shape[1:] != shape[1:]:
            raise ValueError(f"arrays[{name!r}]: shape {a.shape}, expected {shape} "
                             f"(control_mode is {mode.shape})")
    sigma, dist, nbr, f_ab = sigma[:T], dist[:T], nbr[:T], f_ab[:T]
    if "neighbour_kind" in arrays:
        kind = np.asarray(arrays["neighbour_kind"])[:T]
        kind = np.where(nbr >= 0, kind, 0)
    else:
        kind = np.where((nbr >= 0) & (nbr < m), 1, 0)
    a_dis, d2 = _kind_params(kind, params)
    svf = mode == 0
    following = mode == 1
    ok = svf & np.all(np.isfinite(a_dis), axis=-1) & np.all(np.isfinite(dist), axis=-1)
    ok &= np.all(np.isfinite(sigma), axis=-1) & np.isfinite(f_ab)
    if on_circle:
        radial = np.asarray(arrays["radial_error"], dtype=np.float64)[:T]
        ok &= np.abs(radial) < _real("radius_tolerance (epsilon_1)", params.radius_tolerance,
                                     positive=True)
    zmin = _real("distance_clamp", params.distance_clamp, positive=True)
    out = np.full((T, m), np.nan)
    out_p = np.full((T, m), np.nan)
    if ok.any():
        s, d, a, e = sigma[ok], np.maximum(dist[ok], zmin), a_dis[ok], d2[ok]
        delta = delta_abx(d[:, 0], d[:, 1], f_ab[ok])
        out[ok] = mu_j(s[:, 0], d[:, 0], a[:, 0], e[:, 0], s[:, 1], d[:, 1], a[:, 1], e[:, 1],
                       delta)
        a1 = _real("avoid_distance_robot (a_dis^1)", params.avoid_distance_robot, positive=True)
        e1 = _real("repulsion_exponent_robot (d_2^1)", params.repulsion_exponent_robot,
                   nonneg=True)
        out_p[ok] = mu_j(s[:, 0], d[:, 0], 1.0, e1, s[:, 1], d[:, 1], 1.0, e1, delta)
        same = bool(np.all((a == a1) & (e == e1)))
    else:
        same = True
    valid = ~np.isnan(out)
    n_valid = int(valid.sum())
    if n_valid:
        k, j = np.unravel_index(np.nanargmax(out), out.shape)
        mu = float(out[k, j])
        argmax = (int(k), int(j))
        dk = np.maximum(dist[k, j], zmin)
        delta_max = float(delta_abx(dk[0], dk[1], f_ab[k, j]))
        median = float(np.nanmedian(out))
        mu_p = float(np.nanmax(out_p)) if same else None
    else:
        mu = argmax = delta_max = median = mu_p = None
    n_follow = int(following.sum())
    return RunMu(mu=mu, mu_prime=mu_p, theorem3_applies=same, mu_median=median, argmax=argmax,
                 delta_at_max=delta_max, periods=int(T), valid=n_valid,
                 considered=int(ok.sum()), following=n_follow,
                 unusable=int(T * m - ok.sum() - n_follow), mu_j=out)


def mu_from_run(run, *, on_circle: bool = False) -> RunMu:
    """μ and μ' of Theorems 2 and 3 measured over a recorded run (a ``swarmhunt.Run``).

    See :func:`mu_from_arrays`; the parameters are the run's scenario parameters.
    """
    return mu_from_arrays(run.arrays, run.scenario.model_params, on_circle=on_circle)


# ---------------------------------------------------------------------------------------------
# Theorem 4 (Section 4.4, eq (25))


@dataclass(frozen=True)
class TurnTimes:
    """Times of Theorem 4 / eq (25), in T."""

    t_n1: float        # time to reach ω_m^H at ω_am^H
    t_n2: float        # time turning at ω_m^H for the rest of a 180° turn
    t_nt: float        # time for a 180° turn
    t_mit: float       # least Γ with Γ_nt² - 2 v_o^T Γ / a_m^H > 0
    t_mahv: float      # least Γ with the compensation speed of (16) within v_m^H
    lower_limit: float  # max(t_mit, t_mahv): Theorem 4 wants Γ above this


def theorem4(robot_max_turn_rate: float, robot_max_turn_accel: float, robot_max_speed: float,
             robot_max_accel: float, prey_walk_speed: float) -> TurnTimes:
    """Theorem 4 (Sec 4.4, eq (25)): the lower limit Γ > max(t_mit, t_mahv).

    t_n1 = ω_m/ω_am, t_n2 = [π - ω_am t_n1²/2]/ω_m, t_nt = t_n1 + t_n2,
    t_mit = (t_nt + v_o/a_m) + sqrt(2 v_o t_nt/a_m + (v_o/a_m)²),
    t_mahv = (2 t_nt v_m + v_m²/a_m) / (2 (v_m - v_o)).
    If a half turn ends before ω_m is reached (π < ω_am t_n1²/2), eq (15)'s second branch
    applies: t_nt = sqrt(2π/ω_am), reported as t_n1 = t_nt, t_n2 = 0.

    robot_max_turn_rate: ω_m^H, rad/T, > 0. robot_max_turn_accel: ω_am^H, rad/T², > 0.
    robot_max_speed: v_m^H, L/T, > prey_walk_speed. robot_max_accel: a_m^H, L/T², > 0.
    prey_walk_speed: v_o^T, L/T, >= 0.
    """
    w = _real("robot_max_turn_rate (omega_m^H)", robot_max_turn_rate, positive=True)
    wa = _real("robot_max_turn_accel (omega_am^H)", robot_max_turn_accel, positive=True)
    vm = _real("robot_max_speed (v_m^H)", robot_max_speed, positive=True)
    am = _real("robot_max_accel (a_m^H)", robot_max_accel, positive=True)
    vo = _real("prey_walk_speed (v_o^T)", prey_walk_speed, nonneg=True)
    if not vm > vo:
        raise ValueError(f"robot_max_speed (v_m^H) = {robot_max_speed!r}: must be greater than "
                         f"prey_walk_speed (v_o^T) = {prey_walk_speed!r} (t_mahv divides by "
                         "v_m^H - v_o^T)")
    t_n1 = w / wa
    if math.pi >= wa * t_n1 ** 2 / 2:
        t_n2 = (math.pi - wa * t_n1 ** 2 / 2) / w
        t_nt = t_n1 + t_n2
    else:
        t_nt = math.sqrt(2 * math.pi / wa)
        t_n1, t_n2 = t_nt, 0.0
    r = vo / am
    t_mit = (t_nt + r) + math.sqrt(2 * vo * t_nt / am + r ** 2)
    t_mahv = (2 * t_nt * vm + vm ** 2 / am) / (2 * (vm - vo))
    return TurnTimes(t_n1, t_n2, t_nt, t_mit, t_mahv, max(t_mit, t_mahv))


def _lower_limit(p) -> float:
    """Theorem 4's lower limit for Params p; inf when the robots are no faster than the
    walking prey (v_m^H ≤ v_o^T: no Γ lets them keep up, t_mahv has no finite value)."""
    if not p.robot_max_speed > p.prey_walk_speed:
        return math.inf
    return theorem4(p.robot_max_turn_rate, p.robot_max_turn_accel, p.robot_max_speed,
                    p.robot_max_accel, p.prey_walk_speed).lower_limit


# ---------------------------------------------------------------------------------------------
# Sufficient intervals (26), (27)


def interval_26(params, mu: float | None = None) -> tuple[float, float]:
    """Eq (26) (Theorems 1, 2, 4): max(t_mit, t_mahv) < Γ < min(2/c_1, 2/(d_1 μ)).

    params: a ``swarmhunt.params.Params`` (c_1, d_1 and the Theorem 4 fields are read).
    mu: μ of Theorem 2, 1/L, > 0; None if unknown, and then the upper end is 2/c_1 only
    (Theorem 2 unchecked). Returns (lower, upper); lower >= upper means the interval is empty.
    """
    upper = theorem1_upper_bound(params.attraction_gain)
    if mu is not None:
        upper = min(upper, 2.0 / (_real("repulsion_gain (d_1)", params.repulsion_gain,
                                        positive=True) * _real("mu", mu, positive=True)))
    return _lower_limit(params), upper


def interval_27(params, mu_prime: float | None = None) -> tuple[float, float]:
    """Eq (27) (Theorems 1, 3, 4): max(t_mit, t_mahv) < Γ < min(2/c_1, 2/(d_1 (a_dis^1)^{d_2} μ')).

    params: a ``Params``; a_dis^1 = ``avoid_distance_robot``, d_2 = ``repulsion_exponent_robot``.
    mu_prime: μ' of Theorem 3, L^{d_2 - 1}, > 0; None if unknown, and then the upper end is
    2/c_1 only (Theorem 3 unchecked). Returns (lower, upper).
    """
    upper = theorem1_upper_bound(params.attraction_gain)
    if mu_prime is not None:
        k = (_real("repulsion_gain (d_1)", params.repulsion_gain, positive=True)
             * _real("avoid_distance_robot (a_dis^1)", params.avoid_distance_robot,
                     positive=True)
             ** _real("repulsion_exponent_robot (d_2^1)", params.repulsion_exponent_robot,
                      nonneg=True))
        upper = min(upper, 2.0 / (k * _real("mu_prime (mu')", mu_prime, positive=True)))
    return _lower_limit(params), upper


# ---------------------------------------------------------------------------------------------
# Section 4.6: moving (deforming) obstacles


@dataclass(frozen=True)
class ObstacleSpeedLimit:
    """v_m^U of Section 4.6 and how it was obtained."""

    case: int                   # 1, 2 or 3 (the paper's ①②③ on Γ_nt)
    gamma_nt: float             # Γ_nt = Γ - t_nt, T
    v_same: float | None        # v_hot (case 2) or v_hob (case 3); None in case 1
    v_opposite: float | None    # v_opt (case 2) or v_opb (case 3); None in case 1
    v_max: float                # v_m^U, L/T


def obstacle_speed_limit(control_period: float, robot_max_turn_rate: float,
                         robot_max_turn_accel: float, robot_max_speed: float,
                         robot_max_accel: float, following_distance: float
                         ) -> ObstacleSpeedLimit:
    """Largest safe boundary speed v_m^U of a moving obstacle, Section 4.6, formulas as printed.

    Γ_nt = Γ - t_nt (t_nt of Theorem 4), T_a = v_m/a_m, D = a_m T_a²/2 + v_m (Γ - T_a):
    ① Γ_nt ≤ 0: v_m^U = 0.
    ② 0 < Γ_nt ≤ T_a: v_hot = a_m Γ_nt² cos(π/4) / (2Γ),
       v_opt = (f_dis - a_m Γ²/2)/Γ if Γ ≤ T_a else (f_dis - D)/Γ; v_m^U = min(v_hot, v_opt).
    ③ Γ_nt > T_a: v_hob = (a_m T_a²/2 + v_m (Γ_nt - T_a)) cos(π/4) / Γ,
       v_opb = (f_dis - D)/Γ; v_m^U = min(v_hob, v_opb).
    v_m^U is floored at 0 (a negative v_opb/v_opt means no speed is safe).

    control_period: Γ, T, > 0. robot_max_turn_rate: ω_m^H, rad/T, > 0.
    robot_max_turn_accel: ω_am^H, rad/T², > 0. robot_max_speed: v_m^H, L/T, > 0.
    robot_max_accel: a_m^H, L/T², > 0. following_distance: f_dis, L, > 0.
    """
    g = _gamma(control_period)
    vm = _real("robot_max_speed (v_m^H)", robot_max_speed, positive=True)
    am = _real("robot_max_accel (a_m^H)", robot_max_accel, positive=True)
    fd = _real("following_distance (f_dis)", following_distance, positive=True)
    t_nt = theorem4(robot_max_turn_rate, robot_max_turn_accel, vm, am, 0.0).t_nt
    g_nt = g - t_nt
    ta = vm / am
    travel = am * ta ** 2 / 2 + vm * (g - ta)      # distance covered in Γ from rest, if g > ta
    c45 = math.cos(math.pi / 4)
    if g_nt <= 0:
        return ObstacleSpeedLimit(1, g_nt, None, None, 0.0)
    if g_nt <= ta:
        v_same = am * g_nt ** 2 * c45 / (2 * g)
        v_opp = (fd - am * g ** 2 / 2) / g if g <= ta else (fd - travel) / g
        return ObstacleSpeedLimit(2, g_nt, v_same, v_opp, max(0.0, min(v_same, v_opp)))
    v_same = (am * ta ** 2 / 2 + vm * (g_nt - ta)) * c45 / g
    v_opp = (fd - travel) / g
    return ObstacleSpeedLimit(3, g_nt, v_same, v_opp, max(0.0, min(v_same, v_opp)))


def boundary_speed(angular_speed: float, radius: float, linear_speed: float) -> float:
    """Top speed of a point of a rotating, translating obstacle (Sec 5.2): ω R + v.

    angular_speed: ω, rad/T, >= 0. radius: R, L, >= 0. linear_speed: v, L/T, >= 0.
    The paper's cross: 0.0462 · 6 + 0.05 = 0.3272.
    """
    return (_real("angular_speed (omega)", angular_speed, nonneg=True)
            * _real("radius (R)", radius, nonneg=True)
            + _real("linear_speed (v)", linear_speed, nonneg=True))


def obstacle_speeds_allowed(v_max: float, obstacle_speeds) -> list[bool]:
    """Section 4.6 check: is each obstacle's maximum boundary speed within v_m^U?

    A speed passes if it is not greater than v_m^U (the paper's wording).
    v_max: v_m^U (:func:`obstacle_speed_limit`), L/T, >= 0.
    obstacle_speeds: maximum boundary speeds (e.g. :func:`boundary_speed`), L/T, each >= 0.
    """
    v = _real("v_max (v_m^U)", v_max, nonneg=True)
    return [_real(f"obstacle_speeds[{i}]", s, nonneg=True) <= v
            for i, s in enumerate(obstacle_speeds)]


# ---------------------------------------------------------------------------------------------
# Section 4.7: how many robots fit on the circle


@dataclass(frozen=True)
class RingCounts:
    """Robot counts of Section 4.7."""

    half_spacing_ratio: float  # 2π c_r / (2 f_dis), unrounded (Table values: 11.3097)
    easy_max: int              # ⌈2π c_r / (2 f_dis)⌉ (12): up to this, case ①
    full_max: int              # ⌊2π c_r / f_dis⌋ (22): up to this, case ②; beyond, case ③


_RING_SENTENCES = {
    1: "all robots can reach the effective hunting circle and spread evenly",
    2: "most robots reach the circle; a few may keep following other robots outside it",
    3: "more robots than fit on the circle: some robots always stay outside it following others",
}


def ring_counts(hunting_radius: float, following_distance: float) -> RingCounts:
    """Section 4.7: ⌈2π c_r/(2 f_dis)⌉ and ⌊2π c_r/f_dis⌋.

    hunting_radius: c_r, L, > 0. following_distance: f_dis, L, > 0.
    """
    x = (2 * math.pi * _real("hunting_radius (c_r)", hunting_radius, positive=True)
         / _real("following_distance (f_dis)", following_distance, positive=True))
    return RingCounts(x / 2, math.ceil(x / 2), math.floor(x))


def ring_case(n_robots: int, hunting_radius: float, following_distance: float
              ) -> tuple[int, str]:
    """Section 4.7: which case m falls in, and what the paper predicts for it.

    ① 0 < m ≤ ⌈2π c_r/(2 f_dis)⌉, ② ⌈2π c_r/(2 f_dis)⌉ < m ≤ ⌊2π c_r/f_dis⌋,
    ③ m > ⌊2π c_r/f_dis⌋. Returns (case, sentence).
    n_robots: m, robots, whole number >= 1. hunting_radius: c_r, L, > 0.
    following_distance: f_dis, L, > 0.
    """
    m = _count("n_robots (m)", n_robots)
    rc = ring_counts(hunting_radius, following_distance)
    case = 1 if m <= rc.easy_max else 2 if m <= rc.full_max else 3
    return case, _RING_SENTENCES[case]


# ---------------------------------------------------------------------------------------------
# All conditions for one scenario


@dataclass(frozen=True)
class Condition:
    """One row of a stability check."""

    name: str
    bound: str
    value: str
    holds: bool | None   # None: not applicable / not checkable with the inputs given
    meaning: str


def _f(x: float) -> str:
    return f"{x:.4g}"


def _b(x: float) -> str:
    """A bound: three decimals, or three significant digits below 0.01."""
    return f"{x:.3f}" if abs(x) >= 0.01 else f"{x:.3g}"


def conditions(params, control_period: float, n_robots: int, obstacle_speeds=(),
               mu: float | None = None, obstacle_names=None) -> list[Condition]:
    """The paper's stability conditions for one scenario, one :class:`Condition` per row.

    Rows: Theorem 1, Theorem 2, Theorem 4, eq (26), Section 4.6 (one row per obstacle speed, or
    one row giving v_m^U when there are none), Section 4.7. (Eq (27) and Theorem 3 are the
    equal-parameter form of (26) and Theorem 2 and are not repeated.)

    params: a ``swarmhunt.params.Params``. control_period: Γ, T, > 0.
    n_robots: m, whole number >= 1.
    obstacle_speeds: maximum boundary speeds of the moving obstacles, L/T, each >= 0.
    mu: μ of Theorem 2, 1/L, > 0, or None (Theorem 2 is then not checked, and (26)'s upper end
    is 2/c_1 only); :func:`mu_from_run` measures it.
    obstacle_names: one name per obstacle speed, used in the row names (default: 1, 2, ...).
    """
    p = params
    g = _gamma(control_period)
    m = _count("n_robots (m)", n_robots)
    rows = []

    ub = theorem1_upper_bound(p.attraction_gain)
    ok = theorem1_holds(g, p.attraction_gain)
    rows.append(Condition(
        "Theorem 1", f"0 < c_1 Γ < 2 (Γ < 2/c_1 = {ub:.3f})", f"c_1 Γ = {_f(p.attraction_gain * g)}",
        ok, f"Γ = {_f(g)} " + ("lets every robot settle onto the hunting circle without "
                                "oscillating away" if ok else
                                "is too long: the distance to the hunting circle overshoots "
                                "and does not settle")))

    if mu is None:
        rows.append(Condition(
            "Theorem 2", "0 < Γ d_1 μ < 2", "μ not given", None,
            "needs μ = max μ_j(k) measured over a run, so the neighbour spacing is not "
            "checked here"))
    else:
        ok = theorem2_holds(g, p.repulsion_gain, mu)
        x = g * p.repulsion_gain * mu
        rows.append(Condition(
            "Theorem 2", f"0 < Γ d_1 μ < 2 (Γ < {_b(2 / (p.repulsion_gain * mu))})",
            f"Γ d_1 μ = {_f(x)} (μ = {_f(mu)})", ok,
            "the spacing between neighbouring robots settles" if ok else
            "the spacing between neighbouring robots may oscillate instead of settling"))

    if not p.robot_max_speed > p.prey_walk_speed:
        rows.append(Condition(
            "Theorem 4", "Γ > max(t_mit, t_mahv), needs v_m^H > v_o^T",
            f"v_m^H = {_f(p.robot_max_speed)}, v_o^T = {_f(p.prey_walk_speed)}", False,
            "the robots are no faster than the walking prey, so no Γ lets them keep up"))
    else:
        tt = theorem4(p.robot_max_turn_rate, p.robot_max_turn_accel, p.robot_max_speed,
                      p.robot_max_accel, p.prey_walk_speed)
        ok = g > tt.lower_limit
        rows.append(Condition(
            "Theorem 4", f"Γ > max(t_mit, t_mahv) = {tt.lower_limit:.3f}", f"Γ = {_f(g)}", ok,
            f"Γ = {_f(g)} leaves time in each period to turn 180° and still keep up with the "
            "walking prey" if ok else
            f"Γ = {_f(g)} is below the Theorem 4 lower limit {tt.lower_limit:.3f}: robots may "
            "lag a prey that turns a lot (the paper still succeeds there, e.g. Simulation 1 at "
            "0.45)"))

    lo, hi = interval_26(p, mu)
    ok = lo < g < hi
    rows.append(Condition(
        "Eq (26)", f"{lo:.3f} < Γ < {_b(hi)}" + ("" if mu is not None else
                                                   " (upper end 2/c_1 only: μ not given)"),
        f"Γ = {_f(g)}", ok,
        "Γ lies in the paper's sufficient interval for hunting a walking prey" if ok else
        ("the interval is empty (its lower end is not below its upper end): no Γ meets the "
         "paper's sufficient condition with these parameters" if lo >= hi else
         "Γ lies outside the paper's sufficient interval, so success is not guaranteed "
         "(though often achieved)")))

    sl = obstacle_speed_limit(g, p.robot_max_turn_rate, p.robot_max_turn_accel,
                              p.robot_max_speed, p.robot_max_accel, p.following_distance)
    names = {2: ("v_hot", "v_opt"), 3: ("v_hob", "v_opb")}.get(sl.case)
    how = ("case 1: no time left to translate" if names is None else
           f"case {sl.case}: {names[0]} = {_f(sl.v_same)}, {names[1]} = {_f(sl.v_opposite)}")
    speeds = list(obstacle_speeds)
    allowed = obstacle_speeds_allowed(sl.v_max, speeds)
    if not speeds:
        rows.append(Condition(
            "Section 4.6", "v_m^U (no moving obstacles given)", f"v_m^U = {_f(sl.v_max)} ({how})",
            None, f"a robot following a moving obstacle is safe if no boundary point moves "
                  f"faster than {_f(sl.v_max)}"))
    names = list(obstacle_names) if obstacle_names is not None else []
    if len(names) not in (0, len(speeds)):
        raise ValueError(f"obstacle_names = {obstacle_names!r}: give one name per obstacle "
                         f"speed ({len(speeds)})")
    for i, (s, ok) in enumerate(zip(speeds, allowed), 1):
        rows.append(Condition(
            f"Section 4.6 obstacle {names[i - 1] if names else i}",
            f"speed ≤ v_m^U = {_f(sl.v_max)} ({how})",
            f"speed = {_f(s)}", ok,
            f"an obstacle boundary moving at {_f(s)} is slow enough for robots to follow it "
            "safely" if ok else
            f"an obstacle boundary moving at {_f(s)} is faster than v_m^U = {_f(sl.v_max)}: a "
            "robot following it may be caught"))

    rc = ring_counts(p.hunting_radius, p.following_distance)
    case, sentence = ring_case(m, p.hunting_radius, p.following_distance)
    rows.append(Condition(
        "Section 4.7", f"m ≤ ⌈2π c_r/(2 f_dis)⌉ = {rc.easy_max} (⌊2π c_r/f_dis⌋ = {rc.full_max})",
        f"m = {m} (case {case})", case == 1, f"with {m} robots {sentence}"))
    return rows


def scenario_conditions(scenario, mu: float | None = None,
                        own=None) -> list[Condition] | None:
    """:func:`conditions` for a resolved scenario (a ``swarmhunt.Scenario``): its parameters,
    Γ, robot count, and the maximum boundary speeds of its dynamic obstacles (k' = 3) by
    name. The one source of `swarmhunt check`'s table and of the line `swarmhunt run` prints
    about it. mu: Theorem 2's μ (:func:`mu_from_run` of a run of the scenario), or None.

    For a strategy other than SVF, Sections 4.1-4.7 do not apply (they analyse SVF's
    decision, eqs (2)-(16)): ``own`` is then that strategy's own conditions function (the
    registry's ``Entry.conditions``, called with the scenario's parameters, Γ, m, the
    strategy's resolved parameters and the moving obstacles), and None is returned when it
    has none (see :func:`not_applicable`).
    """
    name = scenario.strategy.get("name", "svf")
    if name != "svf" and own is None:
        return None
    obs = scenario.obstacle_set()
    moving = [i for i, k in enumerate(obs.kind) if k == 3]       # dynamic obstacles (k' = 3)
    top = obs.max_boundary_speed() if moving else []
    speeds, names = [float(top[i]) for i in moving], [obs.names[i] for i in moving]
    if name != "svf":
        return own(scenario.model_params, scenario.control_period, len(scenario.robots),
                   scenario.strategy, speeds, names)
    return conditions(scenario.model_params, scenario.control_period, len(scenario.robots),
                      obstacle_speeds=speeds, obstacle_names=names, mu=mu)


def not_applicable(scenario) -> str:
    """The sentence shown instead of the conditions for a strategy other than SVF."""
    return (f"the paper's stability conditions (Sec 4: Theorems 1-4, eqs (26)-(27), Sections "
            f"4.6-4.7) analyse SVF; they do not apply to strategy "
            f"{scenario.strategy.get('name')!r}")
