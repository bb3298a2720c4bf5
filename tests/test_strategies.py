"""The strategy interface: registry, validation, the CLI, each decision on hand-built
geometry, batches mixing strategies, and edge cases under every strategy."""

import math

import numpy as np
import pytest
from typer.testing import CliRunner

from swarmhunt import load_scenario, simulate, simulate_batch, strategies
from swarmhunt.cli import app
from swarmhunt.model.barriers import BARRIER_NONE, FB_BARRIER, N_FB
from swarmhunt.model.params import Params
from swarmhunt.model.svf import N_TERMS, robot_decide, svf_terms
from swarmhunt.strategies.base import N_MEMORY, Sensed
from swarmhunt.strategies.dispatch import EXTERNAL, RESIDUAL, decide
from swarmhunt.world.scenario import ScenarioError

SVF, PURSUIT = strategies.get("svf").sid, strategies.get("pursuit").sid   # ids by registry

SIM1 = load_scenario("paper-sim1")


def _sensed(robots, target, gamma=0.45, act=None):
    """What each robot senses (nearest two robots, no obstacles) at a hand-built state."""
    from swarmhunt.model.sensing import nearest_two

    pose = np.array([[x, y, th] for x, y, th in robots], dtype=float)
    m = len(pose)
    P = Params().to_array(gamma)
    pts, pts_kind = np.zeros((0, 2)), np.zeros(0, np.int64)
    nbr, nbr_dist = np.empty((m, 2), np.int64), np.empty((m, 2))
    terms = np.empty((m, N_TERMS))
    for j in range(m):
        nearest_two(j, pose, pts, pts_kind, 50.0, nbr, nbr_dist)
    for j in range(m):
        terms[j] = svf_terms(j, pose, (nbr, nbr_dist), (pts, pts_kind), (target[0], target[1]),
                             100, P)
    fb = np.zeros((m, N_FB), np.int64)
    fb[:, FB_BARRIER] = BARRIER_NONE
    act = np.zeros((m, 2)) if act is None else np.asarray(act, float)
    return Sensed(100, float(target[0]), float(target[1]), 0.0, 0.0, pose, fb,
                  np.zeros(m, np.int64), nbr, nbr_dist,
                  terms, pts, np.zeros(0, np.int64), pts_kind, P, act,
                  np.tile(np.asarray(target, float), (m, 1)), np.zeros((m, 2)))


def _row(spec):
    return strategies.param_row(spec)[1]


def test_registry_lists_svf_and_pursuit_with_unique_ids():
    names = strategies.names()
    assert names[:2] == ["svf", "pursuit"]
    sids = [strategies.get(n).sid for n in names]
    assert len(set(sids)) == len(sids)
    assert strategies.get("svf").sid == SVF and strategies.get("pursuit").sid == PURSUIT


def test_pursuit_far_robot_closes_in_at_full_speed():
    # robot at (-20, 0) facing +x, target at the origin: gap 20 - 9 = 11 L, 11 / 0.45 > v_m
    s = _sensed([(-20.0, 0.0, 0.0), (30.0, 30.0, 0.0)], (0.0, 0.0))
    vx, vy, entered = decide(PURSUIT, 0, s, _row("pursuit"), np.zeros((2, N_MEMORY)))
    assert (vx, vy, entered) == pytest.approx((0.9, 0.0, 0)), "v_m^H = 0.9 towards +x"
    half = _row({"name": "pursuit", "speed_fraction": 0.5})
    assert decide(PURSUIT, 0, s, half, np.zeros((2, N_MEMORY)))[0] == pytest.approx(0.45)


def test_pursuit_lands_on_the_circle_and_backs_out_from_inside():
    # at (0, -9.1): gap 0.1 L → speed 0.1 / 0.45 along +y (towards the target)
    s = _sensed([(0.0, -9.1, 0.0), (0.0, 5.0, 0.0)], (0.0, 0.0))
    mem = np.zeros((2, N_MEMORY))
    vx, vy, _ = decide(PURSUIT, 0, s, _row("pursuit"), mem)
    assert vx == pytest.approx(0.0, abs=1e-15) and vy == pytest.approx(0.1 / 0.45)
    # robot 1 at (0, 5), inside: gap -4 → full speed away from the target (+y)
    vx, vy, _ = decide(PURSUIT, 1, s, _row("pursuit"), mem)
    assert vx == pytest.approx(0.0, abs=1e-15) and vy == pytest.approx(0.9)


def test_pursuit_robot_on_the_target_backs_out_along_its_heading():
    s = _sensed([(0.0, 0.0, math.pi / 2), (20.0, 0.0, 0.0)], (0.0, 0.0))
    vx, vy, _ = decide(PURSUIT, 0, s, _row("pursuit"), np.zeros((2, N_MEMORY)))
    assert np.isfinite([vx, vy]).all()
    assert vx == pytest.approx(0.0, abs=1e-12) and vy == pytest.approx(-0.9)


def test_svf_through_the_dispatch_equals_the_law_itself():
    s = _sensed([(-12.0, 1.0, 0.3), (-11.0, 2.5, 0.0), (5.0, -9.0, 1.0)], (0.0, 0.0))
    for j in range(3):
        fb1, fb2 = s.fb.copy(), s.fb.copy()
        got = decide(SVF, j, s._replace(fb=fb1), _row("svf"), np.zeros((3, N_MEMORY)))
        want = robot_decide(j, fb2, s.terms[j], (s.nbr, s.nbr_dist), s.pts_obs, (0.0, 0.0), s.P)
        assert got == want and np.array_equal(fb1, fb2)


def test_external_and_residual_actions():
    act = [[0.3, -0.2], [0.0, 0.1]]
    s = _sensed([(-12.0, 1.0, 0.3), (-11.0, 2.5, 0.0)], (0.0, 0.0), act=act)
    mem = np.zeros((2, N_MEMORY))
    assert decide(EXTERNAL, 0, s, _row("svf"), mem) == (0.3, -0.2, 0)
    base = decide(SVF, 1, s._replace(fb=s.fb.copy()), _row("svf"), mem)
    res = decide(RESIDUAL, 1, s._replace(fb=s.fb.copy()), _row("svf"), mem)
    assert res == (base[0] + 0.0, base[1] + 0.1, base[2])


@pytest.mark.parametrize("spec,field", [
    ("nope", "strategy.name"),
    ({"name": "pursuit", "speed": 1.0}, "strategy.speed"),
    ({"name": "pursuit", "speed_fraction": 0.0}, "strategy.speed_fraction"),
    ({"name": "pursuit", "speed_fraction": "fast"}, "strategy.speed_fraction"),
    ({"name": "svf", "attraction_gain": 1.0}, "strategy.attraction_gain"),
])
def test_bad_strategies_are_errors_naming_the_field(spec, field):
    with pytest.raises(ValueError, match=field.replace(".", r"\.")):
        strategies.resolve(spec)
    with pytest.raises(ScenarioError, match=field.replace(".", r"\.")):
        SIM1.with_changes(strategy=spec)


def test_scenario_file_strategy_table_and_resolved_toml(tmp_path):
    text = (load_scenario("paper-sim1").to_toml()
            + '\n[strategy]\nname = "pursuit"\nspeed_fraction = 0.5\n')
    text = text.replace('[strategy]\nname = "svf"\n', "", 1)
    f = tmp_path / "s.toml"
    f.write_text(text)
    sc = load_scenario(f)
    assert sc.strategy == {"name": "pursuit", "speed_fraction": 0.5}
    assert 'name = "pursuit"' in sc.resolved().to_toml()
    assert "speed_fraction = 0.5" in sc.resolved().to_toml()
    default = SIM1.resolved().to_toml()
    assert '[strategy]\nname = "svf"' in default


def test_cli_runs_with_strategy_and_rejects_bad_ones(tmp_path):
    r = CliRunner().invoke(app, ["run", "paper-sim1", "--strategy", "pursuit", "--periods",
                                 "40", "--no-plots", "--out", str(tmp_path / "a")])
    assert r.exit_code == 0, r.output
    assert '"strategy": "pursuit"' in (tmp_path / "a" / "metrics.json").read_text()
    r = CliRunner().invoke(app, ["run", "paper-sim1", "--strategy", "pursuit:speed_fraction=3",
                                 "--no-plots", "--out", str(tmp_path / "b")])
    assert r.exit_code == 2 and "strategy.speed_fraction" in r.output
    assert not (tmp_path / "b").exists()
    r = CliRunner().invoke(app, ["strategies"])
    assert r.exit_code == 0 and "pursuit" in r.output and "svf" in r.output


def test_batch_mixing_strategies_equals_single_runs():
    specs = ["svf", "pursuit", {"name": "pursuit", "speed_fraction": 0.4}, "svf"]
    seeds = [0, 1, 2, 3]
    for parallel in (True, False):
        b = simulate_batch("paper-sim1", seeds=seeds, periods=120, stop_on_capture=False,
                           record=True, strategies=specs, parallel=parallel, max_contacts=4096)
        for i, (seed, spec) in enumerate(zip(seeds, specs)):
            one = simulate("paper-sim1", seed=seed, periods=120, stop_on_capture=False,
                           strategy=spec)
            assert b.metrics[i] == one.metrics
            for name, a in b.arrays[i].items():
                assert np.array_equal(a, one.arrays[name]), (spec, name)


def _finite(run):
    for name in ("robot_pose", "plan", "final_pose", "prey_pose", "radial_error"):
        assert np.isfinite(run.arrays[name]).all(), name


@pytest.mark.parametrize("strategy", ["svf", "pursuit"])
@pytest.mark.parametrize("robots", [
    [(-12.0, 3.0)],                                   # one robot
    [(-12.0, 3.0), (-12.0, 3.0), (-12.0, 3.0)],       # coincident robots
    [(-3.1, 2.1), (5.0, 5.0)],                        # a robot on the target
])
def test_edge_cases_stay_finite_under_every_strategy(strategy, robots):
    sc = SIM1.with_changes(robots=[dict(x=x, y=y) for x, y in robots], max_periods=150)
    run = simulate(sc, strategy=strategy, stop_on_capture=False)
    _finite(run)
    assert run.metrics["strategy"] == strategy
