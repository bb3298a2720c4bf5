"""Model parameters: Tables 1-3 of the paper plus the reading knobs of READING-NOTES.

Every field carries its paper symbol, table, unit, default and valid range in its metadata
(``Params.describe()`` lists them; ``swarmhunt params`` prints them). Units: lengths in the
paper's length unit (L), times in its time unit (T), angles in radians.

The stepping kernels take the parameters as one float64 vector (:meth:`Params.to_array`),
indexed by the ``P_*`` constants below, so that a batch of worlds can carry one row each.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field

import numpy as np

INF = math.inf


# Every range is finite (issue 16): the paper's quantities live within a few decades of 1 in
# its units (lengths 0.02-50 L, speeds 0.25-0.9 L/T, gains 0.8-5.1, potentials 3.5-8.5).
# A bound written as 0 (open) or inf becomes SMALL or BIG: outside [1e-6, 1e6] a value has no
# meaning at the model's scale, and inside it eqs (2)-(16) stay finite (with distance_clamp
# ≥ 1e-6 and exponents ≤ EXPONENT_MAX, (z/a)^d ≥ 1e-120 and every force ≤ 1e126).
SMALL, BIG = 1e-6, 1e6
EXPONENT_MAX = 10.0
_EXPONENT_WHY = (f"; at most {EXPONENT_MAX:g}: beyond that the weight is already a step in "
                 "distance and larger exponents only under- or overflow (z/a)^d")
RANGE_NOTE = (f"positive quantities lie in [{SMALL:g}, {BIG:g}] and non-negative ones in "
              f"[0, {BIG:g}]: beyond these the value has no meaning at the paper's scale, and "
              "within them the engine's arithmetic stays finite")


def _p(default, symbol, table, unit, lo, hi, doc, *, lo_open=False, hi_open=True, kind=float):
    """A parameter field with its paper metadata; ``lo``/``hi`` bound the valid range.

    An open lower bound of 0 becomes ``SMALL`` (closed) and an upper bound of inf becomes
    ``BIG`` (``approach_periods``: the largest max_periods), see ``RANGE_NOTE``."""
    why = ""
    if lo == 0 and lo_open:
        lo, lo_open, why = SMALL, False, RANGE_NOTE
    if hi == INF:
        hi, hi_open, why = (10_000_000 if kind is int else BIG), False, RANGE_NOTE
    return field(
        default=default,
        metadata=dict(
            symbol=symbol, table=table, unit=unit, lo=lo, hi=hi,
            lo_open=lo_open, hi_open=hi_open, kind=kind, doc=doc, why=why,
        ),
    )


@dataclass(frozen=True)
class Params:
    """Parameters of the SVF hunting system (Tables 1-3) and the documented reading knobs."""

    # --- Table 1: the hunting system -------------------------------------------------------
    attraction_gain: float = _p(0.8, "c_1", "Table 1", "1/T", 0.0, INF,
                                "slope of the target force f_t, eq (2)", lo_open=True)
    approach_boost: float = _p(3.2, "c_2", "Table 1", "L/T", 0.0, INF,
                               "extra approach pull during the first l periods, eq (2)")
    repulsion_gain: float = _p(5.1, "d_1", "Table 1", "L/T", 0.0, INF,
                               "scale of the neighbour repulsion f_o, eq (3)", lo_open=True)
    approach_periods: int = _p(12, "l", "Table 1", "periods", 0, INF,
                               "periods during which c_2 acts, eq (2)", kind=int)
    hunting_radius: float = _p(9.0, "c_r", "Table 1", "L", 0.0, INF,
                               "effective hunting radius, eq (2)", lo_open=True)
    prey_domain_radius: float = _p(6.4, "p_r^T", "Table 1", "L", 0.0, INF,
                                   "radius of the prey's potential domain G_t1, Sec 2.2",
                                   lo_open=True)
    robot_sensing_radius: float = _p(50.0, "s_r^H", "Table 1", "L", 0.0, INF,
                                     "robots sense neighbours within this radius, Sec 3.1",
                                     lo_open=True)
    prey_sensing_radius: float = _p(10.5, "s_r^T", "Table 1", "L", 0.0, INF,
                                    "the prey senses nothing beyond this radius, Sec 2.2",
                                    lo_open=True)
    robot_potential: float = _p(3.5, "rho_h", "Table 1", "-", 0.0, INF,
                                "potential of one robot, eq (6)", lo_open=True)
    prey_potential: float = _p(8.0, "rho_t (printed rho_l)", "Table 1", "-", 0.0, INF,
                               "potential of the prey; escape when rho* > rho_t, eq (7)",
                               lo_open=True)
    radius_tolerance: float = _p(0.02, "epsilon_1", "Table 1", "L", 0.0, INF,
                                 "termination: |‖p_j1‖ - c_r| < epsilon_1, Fig 4",
                                 lo_open=True)
    neighbour_tolerance: float = _p(0.6, "epsilon_2", "Table 1", "L", 0.0, INF,
                                    "termination: |‖p_aj‖ - ‖p_bj‖| < epsilon_2, Fig 4",
                                    lo_open=True)
    prey_walk_speed: float = _p(0.25, "v_o^T", "Table 1", "L/T", 0.0, INF,
                                "prey walking speed (and escape acceleration), eq (7)")
    prey_max_speed: float = _p(0.9, "v_m^T", "Table 1", "L/T", 0.0, INF,
                               "prey top speed while escaping, eq (7)", lo_open=True)
    robot_max_speed: float = _p(0.9, "v_m^H", "Table 1", "L/T", 0.0, INF,
                                "robot top linear speed, eq (1), (16)", lo_open=True)
    robot_max_accel: float = _p(40.0, "a_m^H", "Table 1", "L/T^2", 0.0, INF,
                                "robot top linear acceleration, eq (13), (16)", lo_open=True)
    robot_max_turn_rate: float = _p(8.0, "omega_m^H", "Table 1", "rad/T", 0.0, INF,
                                    "robot top angular speed, eq (12), (15)", lo_open=True)
    robot_max_turn_accel: float = _p(180.0, "omega_am^H", "Table 1", "rad/T^2", 0.0, INF,
                                     "robot top angular acceleration, eq (12), (15)",
                                     lo_open=True)
    # --- Table 2: robots' collision avoidance ----------------------------------------------
    avoid_distance_robot: float = _p(1.1, "a_dis^1", "Table 2", "L", 0.0, INF,
                                     "f_o scale distance for robot neighbours, eq (3)",
                                     lo_open=True)
    avoid_distance_static: float = _p(1.8, "a_dis^2", "Table 2", "L", 0.0, INF,
                                      "f_o scale distance for static obstacles, eq (3)",
                                      lo_open=True)
    avoid_distance_dynamic: float = _p(3.5, "a_dis^3", "Table 2", "L", 0.0, INF,
                                       "f_o scale distance for dynamic obstacles, eq (3)",
                                       lo_open=True)
    repulsion_exponent_robot: float = _p(1.2, "d_2^1", "Table 2", "-", 0.0, EXPONENT_MAX,
                                         "f_o exponent for robot neighbours, eq (3)"
                                         + _EXPONENT_WHY, hi_open=False)
    repulsion_exponent_static: float = _p(2.2, "d_2^2", "Table 2", "-", 0.0, EXPONENT_MAX,
                                          "f_o exponent for static obstacles, eq (3)"
                                          + _EXPONENT_WHY, hi_open=False)
    repulsion_exponent_dynamic: float = _p(2.2, "d_2^3", "Table 2", "-", 0.0, EXPONENT_MAX,
                                           "f_o exponent for dynamic obstacles, eq (3)"
                                           + _EXPONENT_WHY, hi_open=False)
    following_distance: float = _p(2.5, "f_dis", "Table 2", "L", 0.0, INF,
                                   "following-barriers distance, Sec 3.2 / Fig 3",
                                   lo_open=True)
    # --- Table 3: the prey's obstacle avoidance --------------------------------------------
    prey_avoid_static: float = _p(1.8, "a_t^s (printed a_r^s)", "Table 3", "L", 0.0, INF,
                                  "the prey flees static obstacles within this, eq (6)",
                                  lo_open=True)
    prey_avoid_dynamic: float = _p(3.5, "a_t^u (printed a_r^U)", "Table 3", "L", 0.0, INF,
                                   "the prey flees dynamic obstacles within this, eq (6)",
                                   lo_open=True)
    prey_static_exponent: float = _p(2.3, "d_3", "Table 3", "-", 0.0, EXPONENT_MAX,
                                     "weight exponent of static obstacles in eq (6)"
                                     + _EXPONENT_WHY, hi_open=False)
    prey_dynamic_exponent: float = _p(3.2, "d_4", "Table 3", "-", 0.0, EXPONENT_MAX,
                                      "weight exponent of dynamic obstacles in eq (6)"
                                      + _EXPONENT_WHY, hi_open=False)
    static_potential: float = _p(8.5, "rho_s", "Table 3", "-", 0.0, INF,
                                 "potential of a static obstacle, eq (6)", lo_open=True)
    dynamic_potential: float = _p(8.5, "rho_u", "Table 3", "-", 0.0, INF,
                                  "potential of a dynamic obstacle, eq (6)", lo_open=True)
    # --- Reading knobs (READING-NOTES; not in the paper) -----------------------------------
    wander_turn_probability: float = _p(0.02, "-", "reading", "1/period", 0.0, 1.0,
                                        "chance per period that the prey redraws its "
                                        "wandering heading theta_o uniformly, eq (7)",
                                        hi_open=False)
    distance_clamp: float = _p(1e-3, "-", "reading", "L", SMALL, 1.0,
                               "distances are clamped below at this before any division, "
                               "eq (3) and unit vectors", lo_open=True, hi_open=False)
    perceive_prey_velocity: bool = _p(True, "v_h", "reading", "-", False, True,
                                      "add the perceived prey velocity (finite difference "
                                      "of its position over the last period) in eq (14)",
                                      kind=bool)
    following_tilt_gain: float = _p(math.pi / 4, "-", "reading", "rad/L", 0.0, INF,
                                    "following barriers: tilt alpha = gain*(f_dis-‖p_aj‖), "
                                    "clipped to +-following_max_tilt")
    following_max_tilt: float = _p(math.pi / 4, "-", "reading (Sec 4.6: 45 deg)", "rad",
                                   0.0, math.pi / 2, "largest tilt toward/away from the "
                                   "barrier while following", hi_open=False)
    following_behind_cosine: float = _p(0.5, "-", "reading", "-", 0.0, 1.0,
                                        "following barriers: a period counts toward the "
                                        "exit counter when cos(dagl(angle(p_aj) - γ_y')) "
                                        "exceeds this (the paper prints 0)", hi_open=True)
    robot_radius: float = _p(0.25, "-", "reading", "L", 0.0, INF,
                             "robot body radius for contacts: a robot touches an obstacle "
                             "closer than this, another robot closer than twice this")
    prey_radius: float = _p(0.25, "-", "reading", "L", 0.0, INF,
                            "prey body radius for its obstacle contacts")
    boundary_resolution: float = _p(0.25, "-", "reading", "L", 0.0, INF,
                                    "spacing of the sensed obstacle boundary points",
                                    lo_open=True)
    # --- Reading knobs that were hidden constants in the code (issue 9) -------------------
    # Not in the paper's tables: tolerances and the printed -1 L, named so that a reader can
    # see and change every number the model uses.
    side_tie_tolerance: float = _p(1e-9, "-", "reading", "-", 0.0, 1.0,
                                   "following barriers entry: when |t₊·ŷ'| is below this "
                                   "the side is chosen from sign((t₊·x̂')·f_ab) instead "
                                   "(READING-NOTES)", hi_open=False)
    following_exit_depth: float = _p(1.0, "-", "reading (Sec 3.2: -1)", "L", 0.0, INF,
                                     "following barriers ends when ‖p_j1‖ - c_r < -this "
                                     "(the paper's -1), and does not start while that "
                                     "holds")
    zero_speed: float = _p(1e-12, "-", "reading", "L/T", 0.0, INF,
                           "a desired speed |v_je| at or below this is zero desired "
                           "velocity: no turn and no move in that period, eqs (15)-(16)")
    phi_zero_tolerance: float = _p(1e-9, "-", "reading", "-", 0.0, 0.5,
                                   "eq (4): a deflection cosine |σ| below this counts as "
                                   "σ = 0, so φ = +1 (a neighbour exactly ahead or behind "
                                   "along y', Sec 6.2's collinear h1, h4, h5; without it "
                                   "rounding to ±1e-16 picks φ's branch)", hi_open=False)
    following_side_memory: int = _p(1, "-", "reading", "-", 0, 2,
                                    "following barriers: when the side is chosen anew. "
                                    "0: once per episode (READING-NOTES), 1: at an entry "
                                    "whose barrier (an obstacle, or robots as one) differs "
                                    "from the one the side was chosen for, 2: at every "
                                    "entry",
                                    kind=int, hi_open=False)

    def __post_init__(self):
        for f in dataclasses.fields(self):
            check_value(f.name, getattr(self, f.name))

    def replace(self, **changes) -> "Params":
        """A copy with some fields changed (validated)."""
        return dataclasses.replace(self, **changes)

    def to_array(self, control_period: float) -> np.ndarray:
        """The float64 vector the kernels read, indexed by the ``P_*`` constants."""
        out = np.empty(N_PARAMS, dtype=np.float64)
        for i, name in enumerate(FIELD_NAMES):
            out[i] = float(getattr(self, name))
        out[P_GAMMA] = control_period
        return out

    def as_dict(self) -> dict:
        return {name: getattr(self, name) for name in FIELD_NAMES}

    @staticmethod
    def describe() -> list[dict]:
        """One row per field: name, symbol, table, unit, default, range text, description."""
        rows = []
        for f in dataclasses.fields(Params):
            m = f.metadata
            rows.append(dict(name=f.name, symbol=m["symbol"], table=m["table"],
                             unit=m["unit"], default=f.default, range=range_text(f.name),
                             doc=m["doc"]))
        return rows


FIELD_NAMES = tuple(f.name for f in dataclasses.fields(Params))
#: Each parameter's metadata (symbol, table, unit, range, meaning), by field name.
PARAM_META = {f.name: f.metadata for f in dataclasses.fields(Params)}

# Kernel indices: one per field, in declaration order, then the control period Γ.
# Written out so that readers and numba's globals see them; :func:`check_indices` (run at
# import, and by tests/test_reading_knobs.py) keeps them in step with the field order.
P_ATTRACTION_GAIN = 0
P_APPROACH_BOOST = 1
P_REPULSION_GAIN = 2
P_APPROACH_PERIODS = 3
P_HUNTING_RADIUS = 4
P_PREY_DOMAIN_RADIUS = 5
P_ROBOT_SENSING_RADIUS = 6
P_PREY_SENSING_RADIUS = 7
P_ROBOT_POTENTIAL = 8
P_PREY_POTENTIAL = 9
P_RADIUS_TOLERANCE = 10
P_NEIGHBOUR_TOLERANCE = 11
P_PREY_WALK_SPEED = 12
P_PREY_MAX_SPEED = 13
P_ROBOT_MAX_SPEED = 14
P_ROBOT_MAX_ACCEL = 15
P_ROBOT_MAX_TURN_RATE = 16
P_ROBOT_MAX_TURN_ACCEL = 17
P_AVOID_DISTANCE_ROBOT = 18
P_AVOID_DISTANCE_STATIC = 19
P_AVOID_DISTANCE_DYNAMIC = 20
P_REPULSION_EXPONENT_ROBOT = 21
P_REPULSION_EXPONENT_STATIC = 22
P_REPULSION_EXPONENT_DYNAMIC = 23
P_FOLLOWING_DISTANCE = 24
P_PREY_AVOID_STATIC = 25
P_PREY_AVOID_DYNAMIC = 26
P_PREY_STATIC_EXPONENT = 27
P_PREY_DYNAMIC_EXPONENT = 28
P_STATIC_POTENTIAL = 29
P_DYNAMIC_POTENTIAL = 30
P_WANDER_TURN_PROBABILITY = 31
P_DISTANCE_CLAMP = 32
P_PERCEIVE_PREY_VELOCITY = 33
P_FOLLOWING_TILT_GAIN = 34
P_FOLLOWING_MAX_TILT = 35
P_FOLLOWING_BEHIND_COSINE = 36
P_ROBOT_RADIUS = 37
P_PREY_RADIUS = 38
P_BOUNDARY_RESOLUTION = 39
P_SIDE_TIE_TOLERANCE = 40
P_FOLLOWING_EXIT_DEPTH = 41
P_ZERO_SPEED = 42
P_PHI_ZERO_TOLERANCE = 43
P_FOLLOWING_SIDE_MEMORY = 44
P_GAMMA = 45
N_PARAMS = P_GAMMA + 1


def check_indices() -> None:
    """Raise ImportError unless every ``P_<FIELD>`` equals its field's position and P_GAMMA
    follows the last field (a plain check, not an ``assert``: ``python -O`` keeps it)."""
    g = globals()
    wrong = [n for i, n in enumerate(FIELD_NAMES) if g.get("P_" + n.upper()) != i]
    if wrong or P_GAMMA != len(FIELD_NAMES):
        raise ImportError(f"params.py: kernel indices out of step with the fields: {wrong}, "
                          f"P_GAMMA = {P_GAMMA} for {len(FIELD_NAMES)} fields")


check_indices()


def range_text(name: str) -> str:
    """The valid range of a field, e.g. ``(0, inf)`` or ``[0, 1]``."""
    m = PARAM_META[name]
    if m["kind"] is bool:
        return "true or false"
    lo = "(" if m["lo_open"] else "["
    hi = ")" if m["hi_open"] else "]"
    return f"{lo}{m['lo']:g}, {m['hi']:g}{hi}"


def check_value(name: str, value) -> None:
    """Raise ValueError naming the field, the value and the allowed range if out of range."""
    if name not in PARAM_META:
        raise ValueError(f"unknown parameter {name!r}; allowed: {', '.join(FIELD_NAMES)}")
    m = PARAM_META[name]
    kind = m["kind"]
    if kind is bool:
        if not isinstance(value, (bool, np.bool_)):
            raise ValueError(f"{name} = {value!r}: must be true or false")
        return
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise ValueError(f"{name} = {value!r}: must be a number in {range_text(name)}")
    if kind is int and float(value) != int(value):
        raise ValueError(f"{name} = {value!r}: must be a whole number in {range_text(name)}")
    v = float(value)
    lo, hi = m["lo"], m["hi"]
    bad = (not math.isfinite(v) or v < lo or v > hi
           or (m["lo_open"] and v == lo) or (m["hi_open"] and v == hi))
    if bad:
        raise ValueError(f"{name} = {value!r}: out of range, allowed {range_text(name)} "
                         f"({m['symbol']}, {m['table']}, unit {m['unit']})")


# Γ (Sec 3.2; Simulations use 0.45 and 0.6). Below 1e-3 T a run needs 10^3 periods per unit
# time; above 1e3 T one period outlasts any motion the model describes (Theorem 1 already asks
# Γ < 2/c_1), and Γ = 1e300 overflowed the time stamps k·Γ into NaN.
CONTROL_PERIOD_MIN, CONTROL_PERIOD_MAX = 1e-3, 1e3


def check_control_period(gamma) -> float:
    """Validate Γ, the control period (Sec 3.2; Simulations use 0.45 and 0.6), T, in
    [CONTROL_PERIOD_MIN, CONTROL_PERIOD_MAX]."""
    allowed = f"[{CONTROL_PERIOD_MIN:g}, {CONTROL_PERIOD_MAX:g}]"
    if isinstance(gamma, bool) or not isinstance(gamma, (int, float, np.integer, np.floating)):
        raise ValueError(f"control_period = {gamma!r}: must be a number in {allowed}")
    g = float(gamma)
    if not (math.isfinite(g) and CONTROL_PERIOD_MIN <= g <= CONTROL_PERIOD_MAX):
        raise ValueError(f"control_period = {gamma!r}: out of range, allowed {allowed} "
                         "(Gamma, Sec 3.2, unit T)")
    return g
