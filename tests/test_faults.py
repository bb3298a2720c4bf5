"""Faults (world.faults): each by itself with its effect worked out, determinism, no
non-finite values under any fault, and batch == single with faults."""

import math

import numpy as np
import pytest

from swarmhunt import load_scenario, simulate, simulate_batch
from swarmhunt.model.motion import pose_at
from swarmhunt.model.status import ACTIVE, STOPPED
from swarmhunt.world.scenario import ScenarioError

SIM1 = load_scenario("paper-sim1")


def _world(robots, prey=(0.0, 0.0), periods=60, **changes):
    return SIM1.with_changes(name="tiny", robots=[dict(x=x, y=y) for x, y in robots],
                             prey=dict(x=prey[0], y=prey[1], heading=0.0), max_periods=periods,
                             **changes)


def _same(a, b):
    assert a.arrays.keys() == b.arrays.keys()
    for k in a.arrays:
        assert np.array_equal(a.arrays[k], b.arrays[k], equal_nan=True), k


def test_faults_that_never_fire_leave_the_run_identical():
    base = simulate("paper-sim1", seed=2, periods=120, stop_on_capture=False)
    quiet = [{"kind": "sensor_noise", "sigma_target": 0.0, "sigma_neighbour": 0.0},
             {"kind": "sensing_dropout", "p": 0.0},
             {"kind": "actuation_noise", "sigma_turn": 0.0, "sigma_travel": 0.0},
             {"kind": "robot_loss", "fraction": 0.5, "period": 10_000},
             {"kind": "target_range", "range": 1e9},
             {"kind": "prey_speed_factor", "factor": 1.0}]
    run = simulate("paper-sim1", seed=2, periods=120, stop_on_capture=False, faults=quiet)
    fa = run.arrays.pop("fault_applied")
    _same(base, run)
    assert np.all(fa[..., :5] == 0.0) and np.all(fa[..., 5:] == 1.0)


def test_stopped_robot_stays_and_is_sensed_as_an_inert_object():
    sc = _world([(-12.0, 0.0), (12.0, 0.0), (0.0, 12.0)],
                faults=[{"kind": "robot_loss", "robots": [1], "period": 5, "mode": "stop"}])
    run = simulate(sc, stop_on_capture=False)
    pose = run.robot_pose
    assert np.array_equal(pose[5:, 1], np.repeat(pose[5:6, 1], len(pose) - 5, axis=0))
    assert not np.array_equal(pose[4, 1], pose[5, 1])          # it moved before the loss
    assert np.all(run.control_mode[5:, 1] == 2) and np.all(run.control_mode[:5, 1] != 2)
    assert np.any(run.neighbours[5:, [0, 2]] == 1)               # others still sense it
    # a loss is not a contact: disabled_robots counts robots a contact disabled
    assert run.metrics["lost_robots"] == 1 and run.metrics["disabled_robots"] == 0
    assert list(run.arrays["fb_state"][:, 4]) == [ACTIVE, STOPPED, ACTIVE]   # the status


def test_vanished_robot_is_neither_sensed_nor_in_the_ring():
    sc = _world([(-12.0, 0.0), (12.0, 0.0), (0.0, 12.0)], periods=400,
                faults=[{"kind": "robot_loss", "robots": [1], "period": 5, "mode": "vanish"}])
    run = simulate(sc, stop_on_capture=False)
    assert np.all(run.control_mode[5:, 1] == 3)
    assert not np.any(run.neighbours[6:, [0, 2]] == 1)
    assert np.any(run.neighbours[:5, [0, 2]] == 1)
    # the two left end opposite each other on the circle: one gap of about 180°
    assert run.metrics["ring_gap_deg_min"] == pytest.approx(180.0, abs=15.0)


def test_fraction_loss_is_drawn_from_the_seed():
    f = [{"kind": "robot_loss", "fraction": 0.25, "period": 0}]

    def lost(seed):
        run = simulate("paper-sim1", seed=seed, periods=2, faults=f)
        return frozenset(np.flatnonzero(run.control_mode[0] == 2).tolist())

    assert len(lost(3)) == 3 and lost(3) == lost(3)          # round(0.25 × 12), same seed
    assert len({lost(s) for s in range(3, 9)}) > 1           # other seeds, other robots


def test_sensor_noise_is_seeded_and_has_the_given_spread():
    f = [{"kind": "sensor_noise", "sigma_target": 0.3, "sigma_neighbour": 0.1}]
    a = simulate("paper-sim1", seed=1, periods=200, stop_on_capture=False, faults=f)
    b = simulate("paper-sim1", seed=1, periods=200, stop_on_capture=False, faults=f)
    _same(a, b)
    fa = a.fault_applied
    d = fa[..., :2].ravel()
    assert np.std(d) == pytest.approx(0.3, rel=0.05) and abs(np.mean(d)) < 0.02
    # neighbour shifts are |N(0, σ²I)|: Rayleigh with mean σ sqrt(π/2)
    assert np.mean(fa[..., 2]) == pytest.approx(0.1 * math.sqrt(math.pi / 2), rel=0.05)
    c = simulate("paper-sim1", seed=1, periods=200, stop_on_capture=False, faults=[
        {"kind": "sensor_noise", "sigma_target": 0.3, "sigma_neighbour": 0.1},
        {"kind": "actuation_noise", "sigma_turn": 0.0}])
    _same(a, c)      # a quiet second fault leaves the noise streams as they were


def test_dropout_one_freezes_the_decisions():
    sc = _world([(-12.0, -3.0), (14.0, 2.0)], periods=40,
                faults=[{"kind": "sensing_dropout", "p": 1.0}])
    run = simulate(sc, stop_on_capture=False)
    assert np.all(run.fault_applied[0, :, 4] == 0) and np.all(run.fault_applied[1:, :, 4] == 1)
    # the same v_je every period: after the first period's turn every robot keeps its heading
    th = run.robot_pose[2:, :, 2]
    assert np.allclose(th, th[0], atol=1e-12)
    assert np.all(np.abs(run.plan[2:, :, 0]) < 1e-12)


def test_actuation_noise_executes_the_recorded_plan_exactly():
    f = [{"kind": "actuation_noise", "sigma_turn": 0.1, "sigma_travel": 0.1}]
    run = simulate("paper-sim1", seed=0, periods=60, stop_on_capture=False, faults=f)
    p = run.params
    fa = run.fault_applied
    assert np.std(fa[..., 5]) == pytest.approx(0.1, rel=0.15)
    assert np.std(fa[..., 6]) == pytest.approx(0.1, rel=0.15)
    for k in (0, 17, 59):
        for j in range(12):
            x, y, th = pose_at(tuple(run.robot_pose[k, j]), tuple(run.plan[k, j, :3]),
                               (p.robot_max_accel, p.robot_max_turn_rate,
                                p.robot_max_turn_accel), 0.45)
            assert np.allclose([x, y], run.robot_pose[k + 1, j, :2], atol=1e-12)
    base = simulate("paper-sim1", seed=0, periods=60, stop_on_capture=False)
    assert not np.array_equal(base.plan, run.plan)


def test_target_out_of_range_holds_the_start_estimate():
    sc = _world([(-12.0, 0.0), (12.0, 0.0), (0.0, 12.0)], prey=(-3.0, 2.0), periods=300,
                faults=[{"kind": "target_range", "range": 1e-3}])
    run = simulate(sc, stop_on_capture=False)
    end = run.final_pose[:, :2]
    assert np.allclose(np.hypot(end[:, 0] + 3.0, end[:, 1] - 2.0), 9.0, atol=0.05)
    assert np.hypot(*(run.prey_pose[-1, :2] - (-3.0, 2.0))) > 0.5   # the prey moved on


def test_prey_speed_factor_scales_the_prey():
    run = simulate("paper-sim1", seed=0, periods=3,
                   faults=[{"kind": "prey_speed_factor", "factor": 2.0}])
    assert run.prey_pose[0, 3] == pytest.approx(2 * 0.25)


@pytest.mark.parametrize("faults", [
    [{"kind": "robot_loss", "fraction": 1.0, "period": 3, "mode": "vanish"}],
    [{"kind": "robot_loss", "fraction": 1.0, "period": 3, "mode": "stop"}],
    [{"kind": "sensor_noise", "sigma_target": 1e5, "sigma_neighbour": 1e5}],
    [{"kind": "actuation_noise", "sigma_turn": 10.0, "sigma_travel": 10.0},
     {"kind": "sensing_dropout", "p": 0.5}, {"kind": "target_range", "range": 5.0}],
])
def test_no_nonfinite_values_under_extreme_faults(faults):
    for name in ("paper-sim1", "paper-sim2"):
        run = simulate(name, seed=1, periods=80, stop_on_capture=False, faults=faults)
        for key in ("robot_pose", "prey_pose", "plan", "final_pose", "radial_error"):
            assert np.isfinite(run.arrays[key]).all(), (name, key)
        fa = run.fault_applied
        assert not np.isinf(fa).any()
        for v in run.metrics.values():
            assert not (isinstance(v, float) and math.isnan(v))


def test_batch_equals_single_runs_with_faults():
    faults = [[], [{"kind": "sensor_noise", "sigma_target": 0.2, "sigma_neighbour": 0.2}],
              [{"kind": "robot_loss", "fraction": 0.33, "period": 20, "mode": "vanish"},
               {"kind": "actuation_noise", "sigma_turn": 0.05, "sigma_travel": 0.05}],
              [{"kind": "sensing_dropout", "p": 0.3}]]
    for name in ("paper-sim1", "paper-sim2"):
        b = simulate_batch(name, seeds=[0, 1, 2, 3], periods=90, stop_on_capture=False,
                           record=True, faults=faults, max_contacts=4096)
        for i, f in enumerate(faults):
            one = simulate(name, seed=i, periods=90, stop_on_capture=False, faults=f)
            assert b.metrics[i] == one.metrics
            for k, a in b.arrays[i].items():
                assert np.array_equal(a, one.arrays[k], equal_nan=True), (name, i, k)


@pytest.mark.parametrize("fault,field", [
    ({"kind": "robot_loss", "period": 3}, "faults[0]"),
    ({"kind": "robot_loss", "robots": [12], "period": 3}, "faults[0].robots"),
    ({"kind": "robot_loss", "fraction": 1.5, "period": 3}, "faults[0].robot_loss.fraction"),
    ({"kind": "sensor_noise", "sigma_target": -1.0}, "faults[0].sensor_noise.sigma_target"),
    ({"kind": "sensing_dropout", "p": 2.0}, "faults[0].sensing_dropout.p"),
    ({"kind": "warp_drive"}, "faults[0]"),
    ({"kind": "target_range", "range": 5.0, "extra": 1}, "faults[0].target_range.extra"),
    ({"kind": "robot_loss", "fraction": 0.5, "period": 2 ** 63},        # was an OverflowError
     "faults[0].robot_loss.period: allowed 0..10000000"),
    ({"kind": "robot_loss", "fraction": 0.5, "period": 10_000_001},
     "faults[0].robot_loss.period: allowed 0..10000000"),
    ({"kind": "robot_loss", "robots": "0;x", "period": 3},
     "faults[0].robot_loss.robots: '0;x' is not a list of robot indices"),
])
def test_bad_faults_are_errors_naming_the_field(fault, field):
    with pytest.raises(ScenarioError) as e:
        SIM1.with_changes(faults=[fault])
    assert field in str(e.value)


def test_cli_fault_option(tmp_path):
    import json

    from typer.testing import CliRunner

    from swarmhunt.cli import app

    out = tmp_path / "r"
    r = CliRunner().invoke(app, ["run", "paper-sim2", "--periods", "80", "--no-plots",
                                 "--fault", "robot_loss:fraction=0.33,period=50,mode=vanish",
                                 "--fault", "sensor_noise:sigma_target=0.1", "--out", str(out)])
    assert r.exit_code == 0, r.output
    m = json.loads((out / "metrics.json").read_text())
    assert m["faults"] == ["robot_loss", "sensor_noise"] and m["lost_robots"] == 3
    assert "robot_loss" in (out / "scenario.toml").read_text()
    r = CliRunner().invoke(app, ["run", "paper-sim2", "--no-plots", "--out", str(tmp_path / "b"),
                                 "--fault", "robot_loss:fraction=2,period=5"])
    assert r.exit_code == 2 and "faults[0].robot_loss.fraction" in r.output
    assert not (tmp_path / "b").exists()


def test_study_fault_sets_equal_simulate(tmp_path):
    import swarmhunt
    from swarmhunt.studies.runner import run_study

    loss = [{"kind": "robot_loss", "robots": [0, 3], "period": 10, "mode": "vanish"}]
    spec = {"name": "fs", "scenarios": ["paper-sim1"], "seeds": 3, "periods": 60,
            "fault_sets": [{"label": "none", "faults": []}, {"label": "loss", "faults": loss}]}
    run_study(spec, tmp_path / "s", workers=0)
    df = swarmhunt.load_study(tmp_path / "s")
    assert sorted(df.fault_set.unique()) == ["loss", "none"] and len(df) == 6
    for _, row in df.iterrows():
        one = simulate("paper-sim1", seed=int(row.seed), periods=60,
                       faults=loss if row.fault_set == "loss" else [])
        assert row.capture_period == one.metrics["capture_period"] or (
            not row.captured and not one.metrics["captured"])
        assert row.min_robot_distance == one.metrics["min_robot_distance"]
        assert row.lost_robots == (2 if row.fault_set == "loss" else 0)


def test_robot_loss_robots_take_one_index_or_the_list_forms_users_type():
    from swarmhunt.world.faults import parse_robot_list

    for form in ([0, 1], (0, 1), "0;1", "0;1;", "[0,1]", " [0, 1] ", "0,1"):
        assert parse_robot_list(form) == [0, 1], form
    for form in (0, "0", "0;", "[0]"):
        assert parse_robot_list(form) == [0], form
    for bad in ("", "[]", ";", "a", "0;x", "-1", "1.5", "[0,1", True, 1.0, None):
        with pytest.raises(ValueError, match="is not a list of robot indices"):
            parse_robot_list(bad)
    for form in (0, "0", [0]):
        sc = SIM1.with_changes(faults=[{"kind": "robot_loss", "robots": form, "period": 3}])
        assert sc.faults[0].robots == [0]
        assert "robots = [\n    0,\n]" in sc.to_toml()          # written back as a list
    last = SIM1.with_changes(faults=[{"kind": "robot_loss", "fraction": 0.5,
                                      "period": 10_000_000}])
    assert last.faults[0].period == 10_000_000


def test_cli_robot_loss_single_index_and_huge_period(tmp_path):
    import json

    from typer.testing import CliRunner

    from swarmhunt.cli import app

    r = CliRunner().invoke(app, ["run", "paper-sim1", "--periods", "5", "--no-plots",
                                 "--fault", "robot_loss:robots=0,period=2", "--out",
                                 str(tmp_path / "a")])
    assert r.exit_code == 0, r.output
    assert json.loads((tmp_path / "a" / "metrics.json").read_text())["lost_robots"] == 1
    r = CliRunner().invoke(app, ["run", "paper-sim1", "--no-plots", "--out", str(tmp_path / "b"),
                                 "--fault", "robot_loss:fraction=0.5,period=9223372036854775808"])
    assert r.exit_code == 2, r.output
    assert "faults[0].robot_loss.period: allowed 0..10000000" in r.output
    assert "Traceback" not in r.output and "OverflowError" not in r.output


def test_a_fault_kind_typo_in_a_file_is_one_line_naming_the_kinds():
    with pytest.raises(ScenarioError) as e:
        load_scenario("paper-sim1").with_changes(faults=[{"kind": "robot_lost", "period": 3}])
    text = str(e.value)
    assert "faults[0]: kind = 'robot_lost': unknown fault kind; allowed: robot_loss" in text
    assert "Input tag" not in text and len(text.splitlines()) == 2
