"""Fuzzer: seeded random valid scenarios across every documented range (issue 16).

Each case draws 1-40 robots (some coincident), a prey, obstacles of every kind (some moving),
Γ and every model parameter across its whole documented range (log-uniform for ranges that
span decades, the end points themselves now and then), sometimes another strategy (each
parameter up to its bounds; now and then one set to inf, NaN, 1e309 or beyond a bound, which
must be refused naming it) and faults (each value across its range), then asserts: no
exception, no NaN and no -inf in any record or metric (+inf only where documented: "no
neighbour", "no obstacle"), the stability conditions the CLI prints compute, and a batch of
the case's seeds equals lone runs (every metric, contacts, records). A second stream gives
every case a strategy (``SWARMHUNT_STRATEGY_FUZZ_CASES``, issue 23).

Quick profile: ``FUZZ_CASES`` cases (a few hundred) in the normal run. Long profile:
``SWARMHUNT_FUZZ_CASES=10000 python -m pytest -q tests/test_fuzz.py`` (``SWARMHUNT_FUZZ_SEED``
picks another stream). A failure names the case; ``fuzz_case(seed, i)`` rebuilds it.
"""

from __future__ import annotations

import math
import os
import warnings

import numpy as np
import pytest

from swarmhunt.engine.batch import simulate_batch
from swarmhunt.engine.metrics import RECORDED_METRICS
from swarmhunt.engine.run import simulate
from swarmhunt.model.status import MODE_INERT
from swarmhunt.model.params import CONTROL_PERIOD_MAX, CONTROL_PERIOD_MIN, FIELD_NAMES, PARAM_META
from swarmhunt.model.stability import conditions, mu_from_run
from swarmhunt.world.scenario import (
    ScenarioError, ScenarioWarning, start_warnings, validate_scenario,
)

FUZZ_CASES = int(os.environ.get("SWARMHUNT_FUZZ_CASES", "200"))
FUZZ_SEED = int(os.environ.get("SWARMHUNT_FUZZ_SEED", "16"))
# Arrays where +inf is documented ("no neighbour", "no obstacle", one robot).
INF_OK = {"neighbour_dist", "min_robot_distance", "obstacle_clearance", "prey_clearance"}


def _log_uniform(rng, lo, hi):
    return float(math.exp(rng.uniform(math.log(lo), math.log(hi))))


def draw_param(rng, name):
    """A value of parameter ``name`` anywhere in its documented range: an end point with
    probability 0.15, else log-uniform over ranges spanning decades, uniform otherwise."""
    m = PARAM_META[name]
    if m["kind"] is bool:
        return bool(rng.integers(2))
    lo, hi = m["lo"], m["hi"]
    u = rng.random()
    if u < 0.075 and not m["lo_open"]:
        v = lo
    elif u < 0.15 and not m["hi_open"]:
        v = hi
    elif hi / max(lo, 1e-6) > 100:
        v = _log_uniform(rng, max(lo, 1e-6), hi)
        if lo == 0 and rng.random() < 0.1:
            v = 0.0
    else:
        v = float(rng.uniform(lo, hi))
    if m["kind"] is int:
        v = int(min(round(v), hi))
    if (m["lo_open"] and v <= lo) or (m["hi_open"] and v >= hi):
        v = (lo + hi) / 2
    return v


def _polygon(rng, c, r):
    """A simple polygon: star-shaped about c (increasing angles, gaps below π), radii
    jittered (convex or not)."""
    n = int(rng.integers(3, 9))
    ang = (np.arange(n) + rng.uniform(0, 0.8, n)) * 2 * np.pi / n    # gaps below π
    rad = r * rng.uniform(0.3, 1.0, n)
    return [[float(c[0] + a * math.cos(t)), float(c[1] + a * math.sin(t))]
            for a, t in zip(rad, ang)]


def _obstacle(rng, k, scale):
    c = rng.uniform(-scale, scale, 2)
    size = _log_uniform(rng, 0.05, max(0.1, scale / 2))
    kind = ("point", "polygon", "polyline", "cross")[k % 4]
    if kind == "point":
        o = dict(kind="point", x=float(c[0]), y=float(c[1]))
    elif kind == "polygon":
        o = dict(kind="polygon", vertices=_polygon(rng, c, size))
    elif kind == "polyline":
        n = int(rng.integers(2, 6))
        pts = c + np.cumsum(rng.normal(0, size, (n, 2)), axis=0)
        o = dict(kind="polyline", vertices=[[float(x), float(y)] for x, y in pts])
    else:
        o = dict(kind="cross", center=[float(c[0]), float(c[1])], arm_length=size,
                 angle=float(rng.uniform(-4, 4)))
    r = rng.random()
    if r < 0.3:
        mv = dict(velocity=[float(v) for v in rng.normal(0, 0.3, 2)],
                  angular_velocity=float(rng.normal(0, 0.2)))
        if rng.random() < 0.3:
            mv["pivot"] = [float(v) for v in c + rng.normal(0, 1, 2)]
        if rng.random() < 0.1:                      # the extremes of the documented range
            mv["velocity"] = [float(rng.choice([-1e6, 1e6])), 0.0]
            mv["angular_velocity"] = float(rng.choice([-1e6, 1e6]))
        o["motion"] = mv
    elif r < 0.4:
        o["dynamic"] = True
    o["name"] = f"o{k}"
    return o


def _strategy(rng):
    """A strategy (``swarmhunt strategies``) with each parameter anywhere in its (finite)
    range: a bound with probability 0.2, else log-uniform over ranges spanning decades,
    uniform otherwise."""
    from swarmhunt.strategies import get, names

    info = get(str(rng.choice(names())))
    out = {"name": info.name}
    for p in info.params:
        if rng.random() < 0.5:
            u = rng.random()
            if u < 0.2:
                v = p.lo if u < 0.1 else p.hi
            elif p.lo >= 0 and p.hi / max(p.lo, 1e-6) > 100:
                v = _log_uniform(rng, max(p.lo, 1e-6), p.hi)
            else:
                v = float(rng.uniform(p.lo, p.hi))
            out[p.name] = int(round(v)) if p.kind is int else v
    return out


# Values a strategy parameter must refuse (1e309 is what TOML and the CLI read as inf).
NOT_ALLOWED = (math.inf, -math.inf, math.nan, float("1e309"))


def _spoil_strategy(rng, spec: dict) -> None:
    """Set one parameter of ``spec`` to a non-finite or out-of-range value."""
    from swarmhunt.strategies import get

    params = get(spec["name"]).params
    if not params:
        return
    p = params[int(rng.integers(len(params)))]
    bad = NOT_ALLOWED + (p.hi * 10 + 1, p.lo - abs(p.lo) - 1)
    spec[p.name] = bad[int(rng.integers(len(bad)))]


def refused_parameter(spec) -> str | None:
    """The first parameter of a strategy table outside its range (what resolve names)."""
    from swarmhunt.strategies import get

    if not isinstance(spec, dict):
        return None
    for p in get(spec["name"]).params:
        v = spec.get(p.name, p.default)
        if not (p.lo <= v <= p.hi):                 # NaN too
            return p.name
    return None


def _faults(rng, m, factor_range=(1e-3, 100.0)):
    """Some faults (world.faults), each value anywhere in its documented range
    (``factor_range``: the prey speed factors that keep the scaled speeds in theirs)."""
    out = []
    for kind in rng.permutation(["robot_loss", "sensor_noise", "sensing_dropout",
                                 "actuation_noise", "target_range", "prey_speed_factor"]):
        if rng.random() > 0.35:
            continue
        if kind == "robot_loss":
            f = dict(kind=kind, period=int(rng.integers(0, 40)),
                     mode=str(rng.choice(["stop", "vanish"])))
            if rng.random() < 0.5:
                f["fraction"] = float(rng.uniform(0.01, 1.0)) if rng.random() < 0.9 else 1.0
            else:
                f["robots"] = [int(j) for j in rng.integers(0, m, int(rng.integers(1, 4)))]
        elif kind == "sensor_noise":
            f = dict(kind=kind, sigma_target=_log_uniform(rng, 1e-6, 1e6),
                     sigma_neighbour=_log_uniform(rng, 1e-6, 1e6))
        elif kind == "sensing_dropout":
            f = dict(kind=kind, p=float(rng.choice([0.0, 1.0, rng.random()])))
        elif kind == "actuation_noise":
            f = dict(kind=kind, sigma_turn=float(rng.uniform(0, 10)),
                     sigma_travel=float(rng.uniform(0, 10)))
        elif kind == "target_range":
            f = dict(kind=kind, range=_log_uniform(rng, 1e-6, 1e12))
        else:
            f = dict(kind=kind, factor=_log_uniform(rng, *factor_range))
        out.append(f)
    return out


def fuzz_case(seed: int, i: int, strategy_p: float = 0.3) -> dict:
    """Case i of stream ``seed``: a scenario mapping (validated by the caller), with another
    strategy than SVF with probability ``strategy_p``. Valid but for one spoiled strategy
    parameter in 15% of the cases with a strategy (:func:`refused_parameter` names it)."""
    rng = np.random.default_rng([seed, i])
    scale = _log_uniform(rng, 1.0, 200.0)
    n = int(rng.integers(1, 41))
    robots = []
    for j in range(n):
        if j and rng.random() < 0.15:               # coincident with an earlier robot
            robots.append(dict(robots[int(rng.integers(j))]))
            continue
        r = dict(x=float(rng.uniform(-scale, scale)), y=float(rng.uniform(-scale, scale)))
        if rng.random() < 0.5:
            r["heading"] = float(rng.uniform(-10, 10))
        robots.append(r)
    if rng.random() < 0.05:                         # far out, within the coordinate limit
        robots[0] = dict(x=float(rng.choice([-1e9, 1e9])), y=0.0)
    prey = dict(x=float(rng.uniform(-scale, scale) / 4), y=float(rng.uniform(-scale, scale) / 4))
    if rng.random() < 0.5:
        prey["heading"] = float(rng.uniform(-4, 4))
    n_obs = int(rng.integers(0, 6))
    obstacles = [_obstacle(rng, int(rng.integers(4)) if rng.random() < 0.5 else k, scale)
                 for k in range(n_obs)]
    params = {name: draw_param(rng, name) for name in FIELD_NAMES if rng.random() < 0.4}
    gamma = (_log_uniform(rng, CONTROL_PERIOD_MIN, CONTROL_PERIOD_MAX) if rng.random() < 0.5
             else float(rng.uniform(0.2, 2.6)))
    if rng.random() < 0.05:
        gamma = float(rng.choice([CONTROL_PERIOD_MIN, CONTROL_PERIOD_MAX]))
    data = dict(name=f"fuzz-{seed}-{i}", seed=int(rng.integers(0, 2**63)),
                control_period=gamma, max_periods=int(rng.integers(1, 40)),
                robots=robots, prey=prey, obstacles=obstacles, params=params,
                on_collision=str(rng.choice(["record", "disable"])))
    if rng.random() < strategy_p:
        data["strategy"] = _strategy(rng)
    if rng.random() < 0.3:
        walk, top = params.get("prey_walk_speed", 0.25), params.get("prey_max_speed", 0.9)
        hi = min(100.0, 1e6 / top, 1e6 / walk if walk > 0 else 100.0)
        data["faults"] = _faults(rng, n, (min(max(1e-3, 1e-6 / top), hi), hi))
    # A valid scenario: a resolution too fine for the boundary-point limits is drawn again
    # from the resolutions the limits allow.
    from swarmhunt.world.obstacles import check_boundary_points

    sc = validate_scenario({**data, "params": {k: v for k, v in params.items()
                                               if k != "boundary_resolution"}})
    res = params.get("boundary_resolution", 0.25)
    while check_boundary_points(sc.obstacles, res):
        res = _log_uniform(rng, res, max(res * 1e3, 1.0))
    if "boundary_resolution" in params or res != 0.25:
        params["boundary_resolution"] = res
    if "strategy" in data and rng.random() < 0.15:
        _spoil_strategy(rng, data["strategy"])
    return data


def _check_finite(where, arrays, metrics):
    for name, a in arrays.items():
        a = np.asarray(a)
        if a.dtype.kind != "f":
            continue
        if name == "fault_applied":         # NaN marks "not applied": robots lost or disabled
            gone = arrays["control_mode"] >= MODE_INERT
            assert not np.isnan(a[~gone]).any(), f"{where}: NaN in fault_applied"
            continue
        assert not np.isnan(a).any(), f"{where}: NaN in {name}"
        assert not np.isneginf(a).any(), f"{where}: -inf in {name}"
        if name not in INF_OK:
            assert np.isfinite(a).all(), f"{where}: inf in {name}"

    def walk(key, v):
        if isinstance(v, dict):
            for k, x in v.items():
                walk(f"{key}.{k}", x)
        elif isinstance(v, list):
            for x in v:
                walk(key, x)
        elif isinstance(v, float):
            assert math.isfinite(v), f"{where}: metric {key} = {v}"

    walk("metrics", metrics)


def check_case(seed: int, i: int, strategy_p: float = 0.3) -> None:
    """Run case i: no exception, everything finite, batch == single, CLI-side checks; a
    spoiled strategy parameter is refused, naming it."""
    data = fuzz_case(seed, i, strategy_p)
    where = f"fuzz case {seed}/{i}"
    bad = refused_parameter(data.get("strategy"))
    if bad is not None:
        with pytest.raises(ScenarioError, match=rf"strategy\.{bad} = .*: allowed \["):
            validate_scenario(data, where)
        return
    sc = validate_scenario(data, where)
    start_warnings(sc)
    rows = conditions(sc.model_params, sc.control_period, len(sc.robots))   # what `run` prints
    assert rows
    stop = bool(i % 2)
    lone = [simulate(sc, seed=s, stop_on_capture=stop) for s in (sc.seed, sc.seed + 1)]
    for run in lone:
        _check_finite(where, run.arrays, run.metrics)
        mu = mu_from_run(run)                                             # what `check` does
        assert mu.mu is None or math.isfinite(mu.mu), f"{where}: mu = {mu.mu}"
    every = 1 + i % 3
    batch = simulate_batch(sc, [sc.seed, sc.seed + 1], stop_on_capture=stop, record=True,
                           record_every=every, parallel=False, max_contacts=1 + i % 5)
    for run, m, a in zip(lone, batch.metrics, batch.arrays):
        for key, v in m.items():
            if every > 1 and key in RECORDED_METRICS:     # need every period: None when thin
                assert v is None, f"{where}: {key} = {v} with record_every {every}"
                continue
            assert run.metrics[key] == v or (v != v and run.metrics[key] != run.metrics[key]), \
                f"{where}: batch {key} = {v}, lone {run.metrics[key]}"
        assert np.array_equal(a["contacts"], run.contacts), f"{where}: contacts"
        for name, rec in a.items():
            if name == "contacts":
                continue
            mine = run.arrays[name][::every]
            assert np.array_equal(rec, mine[: len(rec)], equal_nan=True), f"{where}: {name}"


@pytest.mark.parametrize("chunk", range(4))
def test_fuzz_valid_scenarios_run_finite_and_batches_equal_lone_runs(chunk):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ScenarioWarning)
        for i in range(chunk, FUZZ_CASES, 4):
            check_case(FUZZ_SEED, i)


# The strategy fuzz (issue 23: inf parameters segfaulted, hung or gave NaN): every case runs
# another strategy than SVF, its parameters up to their bounds, some spoiled (refused).
STRATEGY_FUZZ_CASES = int(os.environ.get("SWARMHUNT_STRATEGY_FUZZ_CASES", "60"))


@pytest.mark.parametrize("chunk", range(2))
def test_fuzz_strategy_parameters_up_to_their_bounds_run_finite_or_are_refused(chunk):
    refused = 0
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ScenarioWarning)
        for i in range(chunk, STRATEGY_FUZZ_CASES, 2):
            check_case(FUZZ_SEED + 1, i, strategy_p=1.0)
            refused += refused_parameter(fuzz_case(FUZZ_SEED + 1, i, 1.0)["strategy"]) is not None
    assert 0 < refused < STRATEGY_FUZZ_CASES // 2, refused    # both outcomes are exercised


if __name__ == "__main__":      # the long profile outside pytest, with a failure list
    import sys
    import time
    import traceback

    n = int(sys.argv[1]) if len(sys.argv) > 1 else FUZZ_CASES
    t0, failures = time.time(), []
    for i in range(n):
        try:
            check_case(FUZZ_SEED, i)
        except Exception:
            failures.append(i)
            print(f"case {i}:", traceback.format_exc().strip().splitlines()[-1], flush=True)
        if i % 500 == 0:
            print(f"{i} cases, {len(failures)} failures, {time.time() - t0:.0f} s", flush=True)
    print(f"done: {n} cases, {len(failures)} failures {failures[:50]}, {time.time() - t0:.0f} s")
