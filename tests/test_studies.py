"""Studies: spec validation, episode ids, the Parquet store, resuming, errors, summaries, CLI.

The parallel back ends (local processes, Dask) and the kill tests are in
tests/test_studies_parallel.py.
"""

import json
import math

import pytest
from typer.testing import CliRunner

from swarmhunt import load_scenario, load_study, simulate
from swarmhunt.cli.main import app
from swarmhunt.studies import runner as rn
from swarmhunt.studies import store
from swarmhunt.studies.spec import (StudyError, builtin_study_names, episode_id, expand,
                                    load_study_spec, validate_study_spec)
from swarmhunt.world.scenario import ScenarioError

cli = CliRunner()

SMALL = dict(name="small", scenarios=["paper-sim1", "paper-sim2"], seeds=6, periods=30,
             stop_on_capture=False, chunk_size=4,
             grid={"mode": "product", "attraction_gain": [0.6, 1.0], "control_period": [0.45, 0.6]})


def _rows(out):
    return sorted(store.read_table(out).to_pylist(), key=lambda r: r["id"])


def _same(a, b):
    """Rows equal except the wall time."""
    strip = [{k: v for k, v in r.items() if k != "wall_s"} for r in a]
    return strip == [{k: v for k, v in r.items() if k != "wall_s"} for r in b]


# --- specs ---------------------------------------------------------------------------------------

@pytest.mark.parametrize("change, match", [
    ({"colour": "red"}, r"colour: unknown key"),
    ({"grid": {"attraction_gain": []}}, r"grid\.attraction_gain = \[\]: empty"),
    ({"grid": {"mode": "zip"}}, r"grid: only mode is given"),
    ({"grid": {"attraction_gian": [1.0]}}, r"grid\.attraction_gian: unknown parameter"),
    ({"grid": {"attraction_gain": [0.5, -1.0]}}, r"params\.attraction_gain"),
    ({"grid": {"mode": "zip", "attraction_gain": [1.0, 2.0], "control_period": [0.5]}},
     r"mode 'zip' needs lists of one length"),
    ({"grid": {"mode": "sideways", "attraction_gain": [1.0]}}, r"grid\.mode = 'sideways'"),
    ({"strategies": ["svf", "teleport"]},
     r"strategies\[1\]: strategy.name = 'teleport': unknown strategy; allowed: svf, pursuit"),
    ({"strategies": [{"name": "pursuit", "speed": 2.0}]},
     r"strategies\[0\]: strategy.speed: unknown parameter of strategy 'pursuit'"),
    ({"strategies": [{"name": "pursuit", "speed_fraction": 2.0}]},
     r"strategies\[0\]: strategy.speed_fraction"),
    ({"strategies": ["pursuit", {"name": "pursuit", "speed_fraction": 1.0}]},
     r"strategies\[1\]: .* is listed twice"),
    ({"strategies": [{"gain": 2}]}, r"strategies\[0\]: a table needs name"),
    ({"seeds": -3}, r"seeds = -3: a count must be >= 1"),
    ({"seeds": [1, -2]}, r"seeds: -2 is negative"),
    ({"seeds": [1, 1]}, r"seeds: 1 is listed twice"),
    ({"periods": 0}, r"periods: Input should be greater than or equal to 1"),
    ({"scenarios": ["no-such-arena"]}, r"scenarios\[0\]: no scenario 'no-such-arena'"),
    ({"name": "a/b"}, r"name: String should match pattern"),
])
def test_bad_specs_name_the_field_and_write_nothing(tmp_path, change, match):
    out = tmp_path / "never"
    with pytest.raises(StudyError, match=match):
        rn.run_study({**SMALL, **change}, out)
    assert not out.exists()


def test_bad_spec_file_on_the_command_line(tmp_path):
    spec = tmp_path / "s.toml"
    spec.write_text('name = "s"\nscenarios = ["paper-sim1"]\nseeds = 3\n[grid]\nc1 = [1.0]\n')
    res = cli.invoke(app, ["study", str(spec), "--out", str(tmp_path / "o")])
    assert res.exit_code == 2 and "grid.c1: unknown parameter" in res.output
    assert not (tmp_path / "o").exists()


def test_builtin_studies_load_and_match_check_sweep():
    from swarmhunt.studies import sweep as sw

    names = builtin_study_names()
    assert {"paper-gamma-sweep", "paper-seeds"} <= set(names)
    for name in names:                                  # every shipped study loads and expands
        assert len(expand(*load_study_spec(name))) > 0, name
    spec, folder = load_study_spec("paper-gamma-sweep")
    exp = expand(spec, folder)
    gammas, gains = sw.parse_values(sw.DEFAULT_GAMMAS, "g"), sw.parse_values(sw.DEFAULT_GAINS, "c")
    assert len(exp) == len(gammas) * len(gains) * sw.DEFAULT_SEEDS == 300
    seeds = sw.seed_list(load_scenario("paper-sim1").seed, sw.DEFAULT_SEEDS)
    grid = [(exp.points[e.point].values["attraction_gain"],
             exp.points[e.point].values["control_period"], e.seed) for e in exp.episodes]
    assert grid == [(c, g, s) for c in gains for g in gammas for s in seeds]   # check's order
    assert spec.measure_mu
    exp = expand(*load_study_spec("paper-seeds"))
    assert len(exp) == 400 and [g.label for g in exp.groups] == ["paper-sim1", "paper-sim2"]
    assert sorted({e.seed for e in exp.episodes}) == list(range(200))


def test_episode_ids_are_stable_and_depend_on_what_changes_a_run():
    a, b = expand(validate_study_spec(SMALL)), expand(validate_study_spec(SMALL))
    assert [e.id for e in a.episodes] == [e.id for e in b.episodes]
    assert len({e.id for e in a.episodes}) == len(a) == 2 * 4 * 6
    e, p = a.episodes[0], a.points[a.episodes[0].point]
    base = dict(scenario_digest=p.digest, strategy='{"name":"svf"}', seed=e.seed, periods=30,
                stop_on_capture=False, version=a.version)
    assert episode_id(**base) == e.id
    for k, v in dict(seed=e.seed + 1, periods=31, stop_on_capture=True, version="9",
                     strategy='{"name":"pursuit"}', scenario_digest="0" * 64).items():
        assert episode_id(**{**base, k: v}) != e.id, k
    # the id does not depend on the seed list's order or on chunking
    c = expand(validate_study_spec({**SMALL, "seeds": [5, 4, 3, 2, 1, 0], "chunk_size": 1}))
    assert {x.id for x in c.episodes} == {x.id for x in a.episodes}


def test_chunk_size_rule():
    sim1, sim2 = load_scenario("paper-sim1").resolved(), load_scenario("paper-sim2").resolved()
    # paper-sim1: 300 periods × 12 robots = 3600 units: ~1100 a chunk, capped at MAX_CHUNK
    assert rn.chunk_size_for(sim1, 100_000, 0) == rn.MAX_CHUNK == 1024
    assert rn.chunk_size_for(sim1.with_changes(max_periods=600), 100_000, 0) == int(4e6 / 7200)
    assert rn.chunk_size_for(sim1, 200, 2) == 25                  # 4 chunks per worker
    n2 = rn.chunk_size_for(sim2, 100_000, 0)                       # obstacles cost more
    assert 10 <= n2 < 100
    # recording every period for μ: 64 MB / (100 B × 12 robots × 300 periods) = 186
    assert rn.chunk_size_for(sim1, 100_000, 0, measure_mu=True) == 186
    assert rn.chunk_size_for(sim2, 1, 16) == 1


# --- running in this process ---------------------------------------------------------------------

@pytest.fixture(scope="module")
def small_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("small")
    res = rn.run_study(SMALL, out, workers=0)
    return out, res


def test_in_process_rows_equal_simulate(small_run):
    out, res = small_run
    assert res.ok and res.ran == res.total == 48 and res.present == 0
    assert res.chunks == 4 * 3                       # 4 scenario × Γ groups, 12 episodes each
    rows = _rows(out)
    assert len(rows) == 48 and len({r["id"] for r in rows}) == 48
    assert len(list((out / "results").glob("*.parquet"))) == 12
    for r in rows:
        sc = load_scenario(r["scenario"]).with_changes(
            control_period=r["control_period"], params={"attraction_gain": r["attraction_gain"]})
        m = simulate(sc, seed=r["seed"], periods=30, stop_on_capture=False, record=False).metrics
        for k, v in m.items():
            if k == "prey_mode_periods":
                for mode, n in v.items():
                    assert r[f"prey_{mode}_periods"] == n
            elif k == "faults":                              # the fault kinds, as one text
                assert r[k] == ",".join(v)
            elif k == "path_length":                         # per robot: rows keep mean, max
                assert k not in r and r["path_length_mean"] is None
            elif k not in ("scenario", "seed", "version"):
                assert r[k] == v, (k, r[k], v)
        assert r["period_limit"] == 30 and r["strategy"] == "svf" and r["study"] == "small"
        assert r["wall_s"] > 0


def test_rerun_runs_nothing_and_load_study(small_run):
    out, _ = small_run
    before = {f.name: f.stat().st_mtime_ns for f in (out / "results").glob("*.parquet")}
    res = rn.run_study(SMALL, out, workers=0)
    assert res.present == 48 and res.ran == 0 and res.chunks == 0
    assert {f.name: f.stat().st_mtime_ns for f in (out / "results").glob("*.parquet")} == before
    df = load_study(out)
    assert len(df) == 48 and df["id"].is_unique
    assert list(df.columns[:5]) == ["id", "study", "scenario", "scenario_digest", "strategy"]
    assert set(df["attraction_gain"]) == {0.6, 1.0} and set(df["control_period"]) == {0.45, 0.6}
    assert str(df["capture_period"].dtype) == "Int64"


def test_changed_spec_is_an_error_that_says_what_changed(small_run, tmp_path):
    out, _ = small_run
    # fewer seeds: the folder would hold rows the spec does not have (a folder grows only)
    with pytest.raises(store.StoreError, match=r"spec\.seeds: 6 → 5") as e:
        rn.run_study({**SMALL, "seeds": 5}, out, workers=0)
    assert "--force" in str(e.value) and "8 stored episode(s) are not episodes" in str(e.value)
    with pytest.raises(store.StoreError, match=r"spec\.periods: 30 → 20(.|\n)*spec\.periods "
                                               r"changes what every stored episode means"):
        rn.run_study({**SMALL, "periods": 20}, out, workers=0)
    with pytest.raises(store.StoreError, match=r"spec\.measure_mu: False → True"):
        rn.run_study({**SMALL, "measure_mu": True}, out, workers=0)   # same ids, other rows
    # an edited scenario file changes the study too
    sc = tmp_path / "arena.toml"
    sc.write_text(load_scenario("paper-sim1").to_toml())
    spec = {**SMALL, "scenarios": [str(sc)], "seeds": 2}
    rn.run_study(spec, tmp_path / "o", workers=0)
    sc.write_text(load_scenario("paper-sim1").with_changes(prey={"x": -3.0, "y": 2.1}).to_toml())
    with pytest.raises(store.StoreError, match=r"scenarios\.paper-sim1: '[0-9a-f]+' → "):
        rn.run_study(spec, tmp_path / "o", workers=0)
    res = rn.run_study(spec, tmp_path / "o", workers=0, force=True)   # --force: all again
    assert res.present == 0 and res.ran == len(_rows(tmp_path / "o")) == 2 * 4 * 1


def test_a_finished_study_grows_and_runs_only_the_new_episodes(tmp_path):
    spec = dict(name="grow", scenarios=["paper-sim1"], seeds=2, periods=20,
                grid={"attraction_gain": [0.6, 1.0]})
    out = tmp_path / "g"
    assert rn.run_study(spec, out, workers=0).ran == 4
    files = {f.name: f.read_bytes() for f in (out / "results").glob("*.parquet")}
    before = _rows(out)
    res = rn.run_study({**spec, "seeds": 3}, out, workers=0)        # 2 seeds → 3
    assert (res.total, res.present, res.ran) == (6, 4, 2)
    rows = _rows(out)
    new = [r for r in rows if r["id"] not in {b["id"] for b in before}]
    assert sorted((r["seed"], r["attraction_gain"]) for r in new) == [(2, 0.6), (2, 1.0)]
    assert _same([r for r in rows if r not in new], before)        # the old rows, unchanged
    assert all((out / "results" / n).read_bytes() == b for n, b in files.items())
    assert json.loads((out / "study.json").read_text())["spec"]["seeds"] == 3
    # a new grid value grows it too (and a description is no change at all)
    res = rn.run_study({**spec, "seeds": 3, "description": "more",
                        "grid": {"attraction_gain": [0.6, 1.0, 1.4]}}, out, workers=0)
    assert (res.present, res.ran) == (6, 3)
    assert rn.run_study({**spec, "seeds": 3, "grid": {"attraction_gain": [0.6, 1.0, 1.4]}},
                        out, workers=0).ran == 0
    # a changed parameter of an existing case is an error that says what changed
    with pytest.raises(store.StoreError, match=r"spec\.grid\.attraction_gain: \[0\.6, 1\.0, "
                                               r"1\.4\] → \[0\.6, 1\.0, 1\.5\]") as e:
        rn.run_study({**spec, "seeds": 3, "grid": {"attraction_gain": [0.6, 1.0, 1.5]}}, out,
                     workers=0)
    assert "3 stored episode(s) are not episodes of the new spec" in str(e.value)
    assert len(_rows(out)) == 9                                   # and it ran nothing


def test_a_spec_with_several_mistakes_lists_every_one(tmp_path):
    spec = tmp_path / "s.toml"
    spec.write_text('name = "s"\nscenarios = ["paper-sim1"]\nseed = 3\n'
                    'strategies = ["svf", "apff"]\n[grid]\nattraction_gian = [1.0]\n')
    res = cli.invoke(app, ["study", str(spec), "--out", str(tmp_path / "o")])
    text = " ".join(res.output.split())              # as rendered, rich's wrapping undone
    assert res.exit_code == 2 and "invalid study (4 problems):" in text
    for problem in ["seeds: Field required",
                    "seed: unknown key; allowed: name, description",
                    "record, chunk_size, fault_sets, safety; did you mean 'seeds'?",
                    "strategies[1]: strategy.name = 'apff': unknown strategy; allowed: svf",
                    "grid.attraction_gian: unknown parameter; allowed: mode",
                    "(see `swarmhunt params`); did you mean 'attraction_gain'?"]:
        assert problem in text, problem
    assert not (tmp_path / "o").exists()


def test_every_field_is_checked_when_another_fails_its_type():
    fs = [{"label": "a", "faults": []}, {"label": "a", "faults": []}]
    with pytest.raises(StudyError) as e:
        validate_study_spec({**SMALL, "periods": 0, "seeds": [1, -1], "fault_sets": fs,
                             "strategies": ["svf", "svf"], "grid": {"c1": [1.0]}})
    lines = str(e.value).splitlines()
    assert lines[0] == "<study>: invalid study (5 problems):" and len(lines) == 6
    for want in ("periods: Input should be greater than or equal to 1, got 0",
                 "seeds: -1 is negative", "grid.c1: unknown parameter",
                 "strategies[1]: 'svf' is listed twice", "fault_sets: label 'a' is used twice"):
        assert any(line.strip().startswith(want) for line in lines[1:]), want


# the fuzzer's study finds (tests/fixtures/bad-input/studies-and-env/): each a clear error
# that names the field, stated before anything is built or written
STUDY_FIXTURES = {
    "study-9e6-episodes.toml": "9,000,000 episodes (1 scenario(s) × 1 grid point(s) × 1 "
                               "strateg(y/ies) × 9,000,000 seed(s)): more than 1,000,000, the "
                               "most one study may hold",
    "study-grid-range-overflow.toml": "grid.attraction_gain '1e-300:1e300:1e-300': STEP = "
                                      "1e-300 gives more values than a float can count from "
                                      "START to STOP, more than 10000 (the most a range may have)",
    "study-grid-step-subnormal.toml": "grid.attraction_gain '1:2:1e-320': STEP = 9.99989e-321 "
                                      "gives more values than a float can count",
}


@pytest.mark.parametrize("name", sorted(STUDY_FIXTURES))
def test_study_fixtures_are_clear_errors(tmp_path, name):
    from pathlib import Path

    path = Path(__file__).parent / "fixtures/bad-input/studies-and-env" / name
    res = cli.invoke(app, ["study", str(path), "--out", str(tmp_path / "o")])
    text = " ".join(res.output.split())
    assert res.exit_code == 2 and STUDY_FIXTURES[name] in text, text
    assert "Traceback" not in text and not (tmp_path / "o").exists()


def test_the_size_is_stated_before_the_expansion_and_the_cap_counts_fault_sets():
    from swarmhunt.studies.spec import MAX_EPISODES, episode_count

    spec = validate_study_spec(SMALL)
    assert episode_count(spec) == (48, "48 episodes (2 scenario(s) × 4 grid point(s) × 1 "
                                       "strateg(y/ies) × 6 seed(s))")
    fs = [{"label": f"f{i}", "faults": []} for i in range(10)]
    with pytest.raises(StudyError, match=r"1,200,000 episodes \(1 scenario\(s\) × 10 fault "
                                         r"set\(s\) × 1 grid point\(s\) × 1 strateg\(y/ies\) × "
                                         r"120,000 seed\(s\)\): more than 1,000,000"):
        validate_study_spec(dict(name="x", scenarios=["paper-sim1"], seeds=120_000,
                                 fault_sets=fs))
    assert MAX_EPISODES == 1_000_000


def test_progress_starts_before_the_expansion(tmp_path):
    calls = []

    def progress(state):
        calls.append(dict(state))
        if len(calls) == 1:              # the first call comes before any scenario is loaded
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        rn.run_study({**SMALL, "scenarios": ["no-such-arena"]}, tmp_path / "o", workers=0,
                     progress=progress)
    assert calls[0]["done"] == 0 and calls[0]["total"] == 24
    assert calls[0]["size"].startswith("24 episodes") and not (tmp_path / "o").exists()


def test_killed_write_leaves_no_half_file(small_run, tmp_path):
    out = tmp_path / "t"
    rn.run_study({**SMALL, "seeds": 1}, out, workers=0)
    (out / "results" / "part-deadbeef.parquet.tmp").write_bytes(b"PAR1 half a file")
    res = rn.run_study({**SMALL, "seeds": 1}, out, workers=0)
    assert res.ran == 0 and not list((out / "results").glob("*.tmp"))


def test_raising_chunk_is_recorded_and_the_rest_completes(tmp_path, monkeypatch):
    real = rn.run_chunk

    def broken(payload):
        if 3 in payload["seeds"] and payload["label"] == "paper-sim2":
            raise RuntimeError("disk on fire")
        return real(payload)

    monkeypatch.setattr(rn, "run_chunk", broken)
    spec = tmp_path / "s.toml"
    spec.write_text('name = "s"\nscenarios = ["paper-sim1", "paper-sim2"]\nseeds = 8\n'
                    'periods = 20\nchunk_size = 4\n')
    out = tmp_path / "o"
    res = cli.invoke(app, ["study", str(spec), "--out", str(out), "--workers", "0"],
                     env={"COLUMNS": "200"})
    assert res.exit_code == 1, res.output
    assert res.output.startswith("s: 16 episodes (2 scenario(s) × 1 grid point(s) × 1 "
                                 "strateg(y/ies) × 8 seed(s))\n")   # the size, stated first
    assert "1 chunk(s) failed" in res.output and "errors.jsonl" in res.output
    errs = store.read_errors(out)
    assert len(errs) == 1 and errs[0]["error"] == "RuntimeError: disk on fire"
    assert errs[0]["seeds"] == [0, 1, 2, 3] and errs[0]["scenario"] == "paper-sim2"
    assert "broken" in errs[0]["traceback"]
    assert len(load_study(out)) == 12                       # 16 episodes, 4 failed
    monkeypatch.setattr(rn, "run_chunk", real)              # fixed: a rerun completes them
    res = cli.invoke(app, ["study", str(spec), "--out", str(out), "--workers", "0"],
                     env={"COLUMNS": "200"})
    assert res.exit_code == 0, res.output
    assert "16 episodes, 12 already present, ran 4" in res.output
    df = load_study(out)
    assert len(df) == 16 and df["id"].is_unique
    res = cli.invoke(app, ["study", str(spec), "--out", str(out), "--workers", "0"],
                     env={"COLUMNS": "200"})
    assert res.exit_code == 0 and "all 16 episodes already present" in res.output


def test_two_strategies_equal_simulate(tmp_path):
    spec = dict(name="two", scenarios=["paper-sim1"], seeds=4, periods=60,
                strategies=["svf", {"name": "pursuit", "speed_fraction": 0.5}],
                grid={"attraction_gain": [0.6, 1.0]})
    res = rn.run_study(spec, tmp_path, workers=0)
    assert res.ok and res.ran == 2 * 2 * 4
    rows = _rows(tmp_path)
    assert {r["strategy"] for r in rows} == {"svf", "pursuit"}
    assert {r["strategy_speed_fraction"] for r in rows if r["strategy"] == "pursuit"} == {0.5}
    for r in rows:
        strategy = ("svf" if r["strategy"] == "svf"
                    else {"name": "pursuit", "speed_fraction": r["strategy_speed_fraction"]})
        sc = load_scenario("paper-sim1").with_changes(
            params={"attraction_gain": r["attraction_gain"]})
        m = simulate(sc, seed=r["seed"], periods=60, record=False, strategy=strategy).metrics
        assert m["strategy"] == r["strategy"]
        assert (r["periods"], r["capture_period"], r["ring_gap_deg_max"]) == (
            m["periods"], m["capture_period"], m["ring_gap_deg_max"])
    by = {(r["strategy"], r["attraction_gain"], r["seed"]): r for r in rows}
    assert any(by["svf", 0.6, s]["ring_gap_deg_max"] != by["pursuit", 0.6, s]["ring_gap_deg_max"]
               for s in range(4))
    # a strategy named with its default parameters is the same episode as its bare name
    a = expand(validate_study_spec({**spec, "strategies": ["pursuit"]}))
    b = expand(validate_study_spec({**spec, "strategies": [{"name": "pursuit",
                                                             "speed_fraction": 1.0}]}))
    assert [e.id for e in a.episodes] == [e.id for e in b.episodes]


def test_fault_sets_equal_simulate_under_each_fault(tmp_path):
    loss = [{"kind": "robot_loss", "fraction": 0.25, "period": 10, "mode": "vanish"}]
    spec = dict(name="faulty", scenarios=["paper-sim1"], seeds=3, periods=60,
                fault_sets=[{"label": "none"}, {"label": "loss", "faults": loss}])
    res = rn.run_study(spec, tmp_path, workers=0)
    assert res.ok and res.ran == 2 * 3
    rows = _rows(tmp_path)
    assert sorted((r["fault_set"], r["seed"]) for r in rows) == [
        (f, s) for f in ("loss", "none") for s in range(3)]
    for r in rows:
        faults = loss if r["fault_set"] == "loss" else []
        m = simulate(load_scenario("paper-sim1").with_changes(faults=faults), seed=r["seed"],
                     periods=60, record=False).metrics
        assert r["faults"] == ",".join(m["faults"]) == ("robot_loss" if faults else "")
        assert (r["lost_robots"], r["periods"], r["ring_gap_deg_max"]) == (
            m["lost_robots"], m["periods"], m["ring_gap_deg_max"])
    assert {r["lost_robots"] for r in rows if r["fault_set"] == "loss"} == {3}
    with pytest.raises(StudyError, match="fault_sets: label 'none' is used twice"):
        rn.run_study({**spec, "fault_sets": [{"label": "none"}, {"label": "none"}]},
                     tmp_path / "x")
    with pytest.raises(StudyError, match=r"scenarios\[0\] \(paper-sim1\)"):
        rn.run_study({**spec, "fault_sets": [{"label": "bad", "faults": [
            {"kind": "robot_loss", "fraction": 2.0, "period": 1}]}]}, tmp_path / "y")
    assert not (tmp_path / "x").exists() and not (tmp_path / "y").exists()


# --- summaries -----------------------------------------------------------------------------------

def test_summary_numbers():
    import pandas as pd

    from swarmhunt.studies.summary import summarize

    df = pd.DataFrame(dict(
        scenario=["a"] * 5 + ["b"] * 2, strategy="svf",
        captured=[True, True, True, True, False, False, False],
        capture_period=pd.array([10, 20, 30, 40, None, None, None], dtype="Int64"),
        ring_gap_deg_max=[31.0, 32, 33, 34, 90, 100, 120], ring_gap_deg_min=[29.0] * 7,
        collisions=[0, 0, 2, 0, 1, 0, 0], min_robot_distance=[1.0, 0.8, 0.4, 1, 1, 2, 3]))
    s = summarize(df).set_index("scenario")
    a, b = s.loc["a"], s.loc["b"]
    assert a["episodes"] == 5 and a["captured"] == 4 and a["capture_rate"] == 0.8
    assert (a["capture_period_q1"], a["capture_period_median"], a["capture_period_q3"]) == (
        17.5, 25.0, 32.5)
    assert a["ring_gap_deg_max_median"] == 33 and a["collisions_mean"] == 0.6
    assert a["episodes_with_collisions"] == 2 and a["min_robot_distance_min"] == 0.4
    assert b["capture_rate"] == 0 and math.isnan(b["capture_period_median"])
    with pytest.raises(ValueError, match="no column 'colour'"):
        summarize(df, ["colour"])
    import sys

    from swarmhunt.studies.summary import plot_summary

    fig = plot_summary(df)
    box = next(p for p in fig.axes[0].patches if p.get_gid() == "box-1")     # scenario a
    assert (box.get_y(), box.get_y() + box.get_height()) == (17.5, 32.5)
    assert not any(p.get_gid() == "box-2" for p in fig.axes[0].patches)    # b: none captured
    assert "matplotlib.pyplot" not in sys.modules


def test_cli_summary(small_run):
    import csv

    out, _ = small_run
    res = cli.invoke(app, ["study", "summary", str(out), "--by", "scenario,control_period"],
                     env={"COLUMNS": "200"})
    assert res.exit_code == 0, res.output
    with (out / "summary.csv").open() as fh:
        rows = list(csv.DictReader(fh))
    assert len(rows) == 4 and sum(int(r["episodes"]) for r in rows) == 48
    assert {r["control_period"] for r in rows} == {"0.45", "0.6"}
    df = load_study(out)
    sim1 = df[(df.scenario == "paper-sim1") & (df.control_period == 0.45)]
    row = next(r for r in rows if r["scenario"] == "paper-sim1" and r["control_period"] == "0.45")
    assert float(row["capture_rate"]) == sim1["captured"].mean()
    assert (out / "summary.png").stat().st_size > 0
    res = cli.invoke(app, ["study", "summary", str(out), "--by", "colour"])
    assert res.exit_code == 2 and "no column 'colour'" in res.output


def test_study_json_is_the_resolved_spec(small_run):
    out, _ = small_run
    st = json.loads((out / "study.json").read_text())
    assert st["spec"]["seeds"] == 6 and st["spec"]["grid"]["attraction_gain"] == [0.6, 1.0]
    assert set(st["scenarios"]) == {"paper-sim1", "paper-sim2"}


def test_study_file_not_utf8_is_one_line_naming_the_file(tmp_path):
    from swarmhunt.studies.spec import StudyError, load_study_spec

    f = tmp_path / "latin1.toml"
    f.write_bytes('name = "caf\xe9"\nscenarios = ["paper-sim1"]\nseeds = 2\n'.encode("latin-1"))
    with pytest.raises(StudyError, match="latin1.toml: not UTF-8") as e:
        load_study_spec(f)
    assert "\n" not in str(e.value) and "study files must be UTF-8" in str(e.value)


# --- one TOML loader for scenario and study files (world.tomlfile) ---------------------------

@pytest.mark.parametrize("raw, words", [
    (b"name = 'x'\nseeds = 3 4\n", ["bad.toml: not valid TOML", "(at line 2, column 11)"]),
    (b"\xff\xfename = 'x'\n", ["bad.toml: the file is UTF-16", "study files must be UTF-8"]),
    (b"name = 'x'\x00\n", ["bad.toml: contains NUL bytes at offset 10", "not a TOML study"]),
])
def test_study_and_scenario_files_share_one_loader(tmp_path, raw, words):
    """The same bytes fail the same way as a study and as a scenario, each error one line
    naming the file (and the line of a TOML syntax error), the file's kind in the words."""
    f = tmp_path / "bad.toml"
    f.write_bytes(raw)
    with pytest.raises(StudyError) as st:
        load_study_spec(f)
    with pytest.raises(ScenarioError) as sc:
        load_scenario(f)
    for w in words:
        assert w in str(st.value), str(st.value)
        assert w.replace("study", "scenario") in str(sc.value), str(sc.value)
    assert "\n" not in str(st.value) and "\n" not in str(sc.value)


def test_a_file_over_the_size_limit_is_refused_before_it_is_read(tmp_path, monkeypatch):
    from swarmhunt.world import tomlfile

    monkeypatch.setattr(tomlfile, "MAX_FILE_BYTES", 64)
    f = tmp_path / "big.toml"
    f.write_text("name = 'x'\n" + "# padding\n" * 10)
    with pytest.raises(StudyError, match=r"big.toml: 111 bytes, more than the 64 a study file "
                                         r"may have: not a TOML study"):
        load_study_spec(f)
    with pytest.raises(ScenarioError, match=r"big.toml: 111 bytes, .* a scenario file"):
        load_scenario(f)
