"""The hard-cases study (issue 22) and its built-in scenarios: they load strictly, are listed,
match the numbers their comments design them from, and a few periods of each stay finite."""

import itertools
import math

import numpy as np
import pytest
from typer.testing import CliRunner

from swarmhunt import load_scenario, simulate_batch
from swarmhunt.cli import app
from swarmhunt.studies.runner import expand
from swarmhunt.studies.spec import builtin_study_names, load_study_spec
from swarmhunt.world.scenario import builtin_names

HARD = ["hard-narrow", "hard-rotating", "hard-m100", "hard-clutter", "hard-fast-prey",
        "hard-far"]
STRATEGIES = ["svf", "svf-plus", "lp-rule", "encirclement"]


def test_study_lists_every_hard_scenario_with_paper_sec6_settings():
    assert "hard-cases" in builtin_study_names()
    assert sorted(n for n in builtin_names() if n.startswith("hard-")) == sorted(HARD)
    spec, folder = load_study_spec("hard-cases")
    assert list(spec.scenarios) == HARD
    assert not spec.stop_on_capture and spec.record and spec.periods is None
    exp = expand(spec, folder)
    assert len(exp) == len(HARD) * len(STRATEGIES) * 100
    assert [g.label for g in exp.groups] == HARD
    assert sorted({e.seed for e in exp.episodes}) == list(range(100))
    assert list(spec.strategies) == STRATEGIES


@pytest.mark.parametrize("name", HARD)
def test_each_loads_strictly_and_is_listed(name):
    sc = load_scenario(name, strict=True)            # no robot touching an obstacle or a robot
    assert sc.name == name and sc.description.startswith("Harder case")
    res = CliRunner().invoke(app, ["scenarios"], env={"COLUMNS": "200"})
    assert res.exit_code == 0 and name in res.output


def _gaps(sc):
    """x-gaps between consecutive wall blocks of hard-narrow."""
    xs = sorted((min(v[0] for v in o.vertices), max(v[0] for v in o.vertices))
                for o in sc.obstacles)
    return [round(b[0] - a[1], 3) for a, b in itertools.pairwise(xs)]


def test_designed_numbers():
    p = load_scenario("hard-narrow").model_params
    gaps = _gaps(load_scenario("hard-narrow"))
    assert gaps == [2.0, 2.5, 3.0, 3.5] and max(gaps) < 2 * p.following_distance
    assert min(gaps) > 4 * p.robot_radius                         # passable by one robot
    rot = load_scenario("hard-rotating")
    assert sum(o.motion is not None for o in rot.obstacles) == 4
    m100 = load_scenario("hard-m100")
    assert len(m100.robots) == 100 > math.floor(2 * math.pi * p.hunting_radius
                                                 / p.following_distance)
    fast = load_scenario("hard-fast-prey").model_params
    assert p.prey_walk_speed < fast.prey_walk_speed < fast.robot_max_speed
    assert fast.prey_max_speed > fast.robot_max_speed
    far = load_scenario("hard-far")
    d = [math.hypot(r.x - far.prey.x, r.y - far.prey.y) for r in far.robots]
    assert 40 <= min(d) < p.robot_sensing_radius < max(d) <= 60
    assert len(load_scenario("hard-clutter").obstacles) == 18


@pytest.mark.parametrize("name", HARD)
def test_a_few_periods_of_each_strategy_stay_finite(name):
    b = simulate_batch(name, [0] * len(STRATEGIES), periods=4, stop_on_capture=False,
                       record=True, strategies=STRATEGIES, parallel=False)
    for m, arrays in zip(b.metrics, b.arrays):
        assert m["periods"] == 4
        for key in ("robot_pose", "prey_pose", "plan", "radial_error"):
            assert np.isfinite(arrays[key]).all(), (name, m["strategy"], key)
        assert not any(isinstance(v, float) and not math.isfinite(v)
                       for k, v in m.items() if k not in ("capture_period",)), m
    assert np.isfinite(b.final_pose).all()
