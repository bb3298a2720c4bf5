"""Hardening (issue 16): every bad-input fixture's outcome, bounded records, stops that keep
the run, safe output folders, honest summaries, batches that equal lone runs."""

import json
import os
import signal
import subprocess
import sys
import time
import warnings
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

import swarmhunt
from swarmhunt.cli.main import app
from swarmhunt.viz import save_figures
from swarmhunt.engine import run as run_mod
from swarmhunt.engine.batch import simulate_batch
from swarmhunt.engine.run import RunFolderError, load_run, simulate
from swarmhunt.world.scenario import (
    ScenarioError, ScenarioWarning, load_scenario, validate_scenario,
)

FIX = Path(__file__).parent / "fixtures"
BAD = FIX / "bad-input"
runner = CliRunner()

# Every bad-input fixture and what `swarmhunt run` must do with it: ("error", words the
# one message must hold: the field, the value or the problem), ("warn", words of the start
# warning; the run goes on), or ("run", ...): a finite run.
EXPECTED = {
    "16_robots_coincident": ("warn", ["robots[0] and robots[1]", "0 L apart",
                                      "2·robot_radius"]),
    "18_robot_inside_polygon": ("warn", ["robots[0] starts inside obstacle", "obstacles[0]"]),
    "19_prey_inside_polygon": ("warn", ["the prey starts inside obstacle", "obstacles[0]"]),
    "27_huge_polygon_1e12": ("error", ["obstacles[0].polygon.vertices[0][0]", "1000000000",
                                       "1000000000000.0"]),
    "28_huge_cross_arm_1e12": ("error", ["obstacles[0].cross.arm_length", "1000000000000.0"]),
    "36_name_with_slash": ("error", ["name:", "A-Z a-z 0-9", "'../../escaped/dir'"]),
    "37_name_300_chars": ("error", ["name:", "300 characters", "1-64"]),
    "38_name_with_nul": ("error", ["name:", "'a\\x00b'"]),
    "42_max_periods_1e7_allowed": ("run", []),
    "45_gamma_1e300": ("error", ["control_period", "1000", "1e+300"]),
    "48_param_boundary_resolution_1e-9": ("error", ["params.boundary_resolution", "1e-09",
                                                    "[1e-06, 1e+06]"]),
    "65_param_robot_max_accel_1e-300": ("error", ["params.robot_max_accel", "a_m^H", "1e-300",
                                                  "params.robot_max_turn_accel"]),
    "69_binary": ("error", ["69_binary.toml", "not UTF-8", "0x80", "offset 128"]),
    "71_latin1_name": ("error", ["71_latin1_name.toml", "not UTF-8", "0xe9"]),
    "72_utf16_bom": ("error", ["72_utf16_bom.toml", "UTF-16", "save it as UTF-8"]),
}


def _flat(text):
    return " ".join(text.split())


def test_every_bad_input_fixture_has_an_expected_outcome():
    assert {p.stem for p in BAD.glob("*.toml")} == set(EXPECTED)


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_bad_input_fixture_outcome(name, tmp_path):
    kind, words = EXPECTED[name]
    out = tmp_path / "out"
    res = runner.invoke(app, ["run", str(BAD / f"{name}.toml"), "--no-plots", "--out", str(out)])
    text = _flat(res.output)
    if kind == "error":
        assert res.exit_code == 2, res.output
        assert "Traceback" not in res.output and not out.exists()     # never started
        for w in words:
            assert w in text, (w, text)
        if name.startswith("7") or name.startswith("69"):     # one line (rich may wrap it)
            with pytest.raises(ScenarioError) as e:
                load_scenario(BAD / f"{name}.toml")
            assert "\n" not in str(e.value) and text.count("error:") == 1
        return
    assert res.exit_code == 0, res.output
    for w in words:
        assert w in text and "warning:" in text, (w, text)
    metrics = json.loads((out / "metrics.json").read_text())
    for key in ("radius_error_max", "ring_gap_deg_min", "ring_gap_deg_max"):
        assert np.isfinite(metrics[key]), key
    run = load_run(out)
    for key in ("robot_pose", "prey_pose", "plan", "final_pose"):
        assert np.isfinite(run.arrays[key]).all(), key


@pytest.mark.parametrize("name", ["16_robots_coincident", "18_robot_inside_polygon",
                                  "19_prey_inside_polygon"])
def test_strict_refuses_a_suspect_start(name, tmp_path):
    res = runner.invoke(app, ["run", str(BAD / f"{name}.toml"), "--strict",
                              "--out", str(tmp_path / "o")])
    assert res.exit_code == 2 and "--strict" in _flat(res.output)
    assert not (tmp_path / "o").exists()
    with pytest.warns(ScenarioWarning):
        load_scenario(BAD / f"{name}.toml")


def test_fuzz_1851_exponent_is_rejected_naming_the_field():
    with pytest.raises(ScenarioError) as e:
        load_scenario(FIX / "crashes" / "fuzz-1851-min.toml")
    msg = _flat(str(e.value))
    assert "params.prey_static_exponent" in msg and "285665" in msg and "[0, 10]" in msg


def test_boundary_point_limit_names_the_obstacle_and_the_numbers():
    with pytest.warns(ScenarioWarning):
        data = load_scenario(BAD / "18_robot_inside_polygon.toml").model_dump()
    data["params"]["boundary_resolution"] = 1e-5       # a 4 x 4 square: 1.6 million points
    data["obstacles"][0]["name"] = "box"
    with pytest.raises(ScenarioError) as e:
        validate_scenario(data)
    msg = _flat(str(e.value))
    assert "obstacles[0] (box)" in msg and "1,600,000 points" in msg and "200,000" in msg


def test_records_grow_with_the_run_not_with_max_periods(monkeypatch):
    asked = []
    real = run_mod.new_record
    monkeypatch.setattr(run_mod, "new_record",
                        lambda m, n, *faults: asked.append(n) or real(m, n, *faults))
    run = simulate(BAD / "42_max_periods_1e7_allowed.toml")          # max_periods = 10^7
    k = run.metrics["periods"]
    assert run.metrics["captured"] and k < 1000
    assert max(asked) <= run_mod.FIRST_RECORD_ROWS                   # not 10^7 rows
    assert run.robot_pose.shape[0] == k + 1 and run.plan.shape[0] == k
    asked.clear()
    long = simulate("paper-sim1", periods=3000, stop_on_capture=False)   # to its limit:
    assert asked == [3000]                                               # all rows at once
    asked.clear()
    monkeypatch.setattr(run_mod, "WHOLE_RECORD_ROBOT_ROWS", 0)           # too many for once:
    grown = simulate("paper-sim1", periods=3000, stop_on_capture=False)  # grows twice
    assert asked[0] == run_mod.FIRST_RECORD_ROWS and max(asked) == 3000 and len(asked) == 3
    for name, a in long.arrays.items():
        assert np.array_equal(a, grown.arrays[name]), name
    short = simulate("paper-sim1", periods=300, stop_on_capture=False)
    for name, a in short.arrays.items():
        if name in run_mod.STATE_RECORDS or name in ("plan", "control_mode", "prey_mode"):
            assert np.array_equal(a, long.arrays[name][: len(a)]), name


def test_record_every_keeps_every_nth_row_and_the_same_metrics():
    full = simulate("paper-sim2", periods=120, stop_on_capture=False)
    thin = simulate("paper-sim2", periods=120, stop_on_capture=False, record_every=7)
    assert thin.record_every == 7 and thin.metrics.pop("record_every") == 7
    from swarmhunt.engine.metrics import RECORDED_METRICS  # need every period: None when thin
    assert full.metrics["path_length"] is not None
    for k in RECORDED_METRICS:
        assert thin.metrics.pop(k) is None, k
        full.metrics.pop(k)
    assert thin.metrics == full.metrics
    for name in ("robot_pose", "plan", "neighbour_kind", "obstacle_clearance", "prey_mode"):
        assert np.array_equal(thin.arrays[name], full.arrays[name][::7]), name
    with pytest.raises(ValueError, match="record_every"):
        simulate("paper-sim1", record_every=0)


def test_chunks_follow_the_world_size_and_the_rate(monkeypatch):
    calls = []
    real = run_mod.step
    monkeypatch.setattr(run_mod, "step",
                        lambda w, k_stop, *a: calls.append(k_stop) or real(w, k_stop, *a))
    ref = simulate("paper-sim1", periods=300, stop_on_capture=False, record=False)
    assert calls == [300]            # 10^6 / (12 robots × 12 objects) periods: one call
    calls.clear()
    monkeypatch.setattr(run_mod, "FIRST_CHUNK_PAIRS", 1)           # as a huge world would
    run = simulate("paper-sim1", periods=300, stop_on_capture=False, record=False)
    assert calls[0] == 1 and calls[-1] == 300 and len(calls) <= 4   # then by the rate
    assert np.array_equal(run.final_pose, ref.final_pose) and run.metrics == ref.metrics


def test_stop_between_chunks_keeps_a_consistent_prefix(tmp_path):
    calls = []
    run = simulate("paper-sim1", periods=10_000_000, stop_on_capture=False,
                   stop=lambda: len(calls) > 3 or calls.append(1))
    m = run.metrics
    k = m["last_period"]
    assert m["interrupted"] and m["stopped_by"] == "stop" and m["periods"] == k > 0
    assert run.robot_pose.shape[0] == k + 1 and run.plan.shape[0] == k
    ref = simulate("paper-sim1", periods=k, stop_on_capture=False)
    assert np.array_equal(ref.robot_pose, run.robot_pose)
    run.save(tmp_path / "r")
    assert load_run(tmp_path / "r").metrics["interrupted"] is True
    at_once = simulate("paper-sim2", stop=lambda: "SIGINT")       # before the first chunk
    assert at_once.metrics["last_period"] == 0 and at_once.metrics["stopped_by"] == "SIGINT"
    assert at_once.robot_pose.shape[0] == 1 and np.isfinite(at_once.robot_pose).all()
    at_once.save(tmp_path / "z")
    save_figures(at_once, tmp_path / "z")                           # figures of one state
    assert (tmp_path / "z" / "trajectory.png").is_file()


def test_sigint_saves_a_loadable_plottable_run(tmp_path):
    simulate("paper-sim1", periods=3)         # kernels into this session's cache first
    out = tmp_path / "run"
    cmd = [sys.executable, "-c", "from swarmhunt.cli.main import app; app()", "run",
           "paper-sim1", "--periods", "10000000", "--keep-going", "--record-every", "1000",
           "--out", str(out)]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                            env={**os.environ, "COLUMNS": "200"})
    first = proc.stdout.readline()            # the Γ warning, printed just before running
    assert "warning" in first, first
    time.sleep(3)
    proc.send_signal(signal.SIGINT)
    rest, _ = proc.communicate(timeout=300)
    assert proc.returncode == 130, first + rest
    assert "interrupted" in rest and "saved" in rest
    run = load_run(out)
    m = run.metrics
    assert m["interrupted"] is True and m["stopped_by"] == "SIGINT"
    assert m["periods"] == m["last_period"] < 10_000_000
    assert run.robot_pose.shape[0] == m["last_period"] // 1000 + 1
    assert not list(out.glob(".*"))           # no temporary file left
    res = runner.invoke(app, ["plot", str(out)])
    assert res.exit_code == 0, res.output
    assert (out / "trajectory.png").is_file()


def test_out_onto_a_file_or_a_full_folder_refuses_before_running(tmp_path):
    f = tmp_path / "file.txt"
    f.write_text("mine")
    res = runner.invoke(app, ["run", "paper-sim1", "--out", str(f)])
    assert res.exit_code == 2 and "existing file" in _flat(res.output)
    assert f.read_text() == "mine" and "captured" not in res.output
    d = tmp_path / "old"
    assert runner.invoke(app, ["run", "paper-sim1", "--out", str(d)]).exit_code == 0
    (d / "animation.gif").write_bytes(b"GIF89a")
    (d / "notes.txt").write_text("keep me")
    res = runner.invoke(app, ["run", "paper-sim1", "--out", str(d), "--no-plots"])
    assert res.exit_code == 2 and "--overwrite" in _flat(res.output)
    res = runner.invoke(app, ["run", "paper-sim1", "--seed", "3", "--out", str(d),
                              "--no-plots", "--overwrite"])
    assert res.exit_code == 0, res.output
    assert "kept 1 other(s)" in _flat(res.output) and "notes.txt" in res.output
    names = {p.name for p in d.iterdir()}
    assert names == {"run.npz", "metrics.json", "scenario.toml", "notes.txt"}  # no old figures
    assert load_run(d).metrics["seed"] == 3


def test_load_run_explains_incomplete_and_damaged_folders(tmp_path):
    d = tmp_path / "r"
    simulate("paper-sim1", periods=20).save(d)
    (d / "metrics.json").unlink()
    (d / ".run.npz.123.tmp").write_bytes(b"partial")
    with pytest.raises(RunFolderError, match="incomplete run folder: missing metrics.json.*"
                                             "a save was interrupted"):
        load_run(d)
    res = runner.invoke(app, ["plot", str(d)])
    assert res.exit_code == 2 and "incomplete run folder" in _flat(res.output)
    simulate("paper-sim1", periods=20).save(d)
    (d / "run.npz").write_bytes((d / "run.npz").read_bytes()[:500])
    with pytest.raises(RunFolderError, match="run.npz is damaged"):
        load_run(d)
    with pytest.raises(RunFolderError, match="not a run folder"):
        load_run(tmp_path)


def test_summary_shows_contacts_in_the_table(tmp_path):
    res = runner.invoke(app, ["run", str(BAD / "16_robots_coincident.toml"), "--no-plots",
                              "--out", str(tmp_path / "c")])
    assert res.exit_code == 0, res.output
    m = json.loads((tmp_path / "c" / "metrics.json").read_text())
    text = _flat(res.output)
    assert m["robot_collisions"] > 0
    assert f"robot_collisions │ {m['robot_collisions']} │" in text
    assert "(with contacts)" in text and "min_obstacle_clearance" in text


def test_batch_contacts_equal_lone_runs_when_the_small_buffer_overflows():
    with pytest.warns(ScenarioWarning):
        sc = load_scenario(BAD / "16_robots_coincident.toml")
    seeds = [0, 1, 2]
    batch = simulate_batch(sc, seeds, periods=150, max_contacts=2, parallel=False, record=True)
    for i, s in enumerate(seeds):
        lone = simulate(sc, seed=s, periods=150)
        assert lone.metrics["collisions"] > 2                  # the batch buffer overflowed
        assert batch.metrics[i] == lone.metrics
        assert not batch.metrics[i]["contacts_truncated"]
        assert np.array_equal(batch.arrays[i]["contacts"], lone.contacts)


def test_batch_refuses_per_world_boundary_resolution():
    with pytest.raises(ValueError, match=r"params\[1\]\.boundary_resolution = 0\.5.*same"):
        simulate_batch("paper-sim2", [0, 1], periods=5,
                       params=[{}, {"boundary_resolution": 0.5}])


def test_scenario_names_are_folder_safe_when_loaded(tmp_path):
    sc = load_scenario("paper-sim1")
    for bad in ("", ".hidden", "a/b", "a b", "é", "x" * 65, "-rf"):
        with pytest.raises(ScenarioError, match="name"):
            sc.with_changes(name=bad)
    assert sc.with_changes(name="A_b-1.2").name == "A_b-1.2"


def test_loading_a_clean_scenario_warns_nothing():
    with warnings.catch_warnings():
        warnings.simplefilter("error", ScenarioWarning)
        for name in ("paper-sim1", "paper-sim2"):
            load_scenario(name)
    assert swarmhunt.load_scenario is not None


def test_overwrite_knows_every_figure_a_run_writes():
    from swarmhunt.viz.plotting import PLOTS

    assert set(run_mod.FIGURES) == set(PLOTS)


def test_prey_speed_factor_that_leaves_the_speed_range_is_refused_on_loading():
    sc = load_scenario("paper-sim1")
    with pytest.raises(ScenarioError, match=r"faults\[0\]\.factor = 1e-06 scales prey_max_speed "
                                            r"to 9e-07, outside its range"):
        sc.with_changes(faults=[{"kind": "prey_speed_factor", "factor": 1e-6}])
    ok = sc.with_changes(faults=[{"kind": "prey_speed_factor", "factor": 2.0}])
    assert simulate(ok, periods=3).metrics["periods"] == 3


def test_unfilled_records_are_written_whole(monkeypatch):
    """new_records leaves WRITTEN_RECORDS unfilled (issue 25): every entry a run keeps must be
    written by the kernel. The same runs with those arrays pre-filled with their old
    "nothing" value and with a poison value must give the same arrays: an entry left
    unwritten would show the poison. Covers a capture stop, record_every, faults, a stop
    between chunks and a batch whose worlds end at different periods."""
    import swarmhunt
    from swarmhunt.engine import state

    def runs():
        calls = iter([False, False, True])
        yield simulate("paper-sim1", seed=3).arrays
        yield simulate("paper-sim2", periods=200, stop_on_capture=False, record_every=3).arrays
        yield simulate("paper-sim1", periods=120, faults=[
            {"kind": "sensor_noise", "sigma_target": 0.05, "sigma_neighbour": 0.02},
            {"kind": "robot_loss", "fraction": 0.25, "period": 40, "mode": "vanish"}]).arrays
        yield simulate("paper-sim1", periods=5000, stop=lambda: next(calls, True)).arrays
        batch = swarmhunt.simulate_batch("paper-sim1", seeds=[0, 1, 2, 5], periods=400,
                                         record=True, parallel=False)
        yield from batch.arrays

    got = {}
    for fill in ("nothing", "poison"):
        def filled(shape, nothing, dtype=np.float64, fill=fill):
            return np.full(shape, nothing if fill == "nothing" else 77, dtype=dtype)
        monkeypatch.setattr(state, "_unfilled", filled)
        got[fill] = list(runs())
    for a, b in zip(got["nothing"], got["poison"]):
        for name in state.WRITTEN_RECORDS:
            if name in a:
                assert np.array_equal(a[name], b[name], equal_nan=True), name
    assert any(len(a["plan"]) < 400 for a in got["poison"][-4:])   # worlds ended apart


def test_ctrl_c_while_compiling_stops_the_command(monkeypatch):
    """A Ctrl-C during `run`'s first compile (simulate keeps a KeyboardInterrupt as a stopped
    run) ends the command with exit 130 and says so, instead of going on to the real run."""
    import swarmhunt._cache as cache
    import swarmhunt.engine.run as run_mod
    from typer.testing import CliRunner

    from swarmhunt.cli.main import app

    ran = []
    real = run_mod.simulate

    def interrupted(sc, **kw):
        ran.append(kw.get("periods"))
        return real(sc, periods=kw.get("periods"), stop=lambda: "KeyboardInterrupt")
    monkeypatch.setattr(cache, "missing_kernels", lambda kernel, switches: [switches[0]])
    monkeypatch.setattr(run_mod, "simulate", interrupted)
    res = CliRunner().invoke(app, ["run", "paper-sim1", "--no-plots", "--periods", "50"])
    assert res.exit_code == 130, res.output
    assert "interrupted while compiling the kernels: nothing was run" in res.output
    assert ran == [1]                                   # the compile's one period, no run
