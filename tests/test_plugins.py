"""Plug-in strategies (issue 24): a strategy in a file of a temporary folder outside the
package (not importable until named) through simulate, a mixed batch, the CLI, compare and
studies on 2 local workers and on Dask; an installed distribution's entry point; an edited
file is a new kernel; bad plug-ins give one error naming the file; the Python prototype path
gives the same run as its compiled twin.

Every plug-in here is the `new-strategy` skeleton (one compiled kernel for the module's tests;
the edited file and the entry point's module are their own), or a bad one (never compiled into
a kernel).
"""

import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from swarmhunt import load_scenario, simulate, simulate_batch
from swarmhunt import strategies as reg
from swarmhunt.cli.main import app
from swarmhunt.cli.new_strategy import write_skeleton
from swarmhunt.engine.loop import MIXED, switches
from swarmhunt.model.params import P_HUNTING_RADIUS, P_ROBOT_MAX_SPEED
from swarmhunt.strategies.plugins import PLUGIN_BASE, PluginError
from swarmhunt.engine.prototype import simulate_python

PERIODS = 120


def _text(res):
    return " ".join(res.output.split())            # rich wraps long lines: join them


@pytest.fixture(scope="module")
def plug(tmp_path_factory):
    """mine.py (the skeleton) in a folder of its own; its lone run (the scenario's seed)."""
    d = tmp_path_factory.mktemp("user")
    path = write_skeleton("mine", d)
    assert "mine" not in sys.modules and str(d) not in sys.path
    run = simulate("paper-sim1", strategy=f"{path}:mine", periods=PERIODS, record=False)
    yield path, run
    reg.unregister("mine")


def test_simulate_runs_the_plugin_and_keeps_where_it_is(plug):
    path, run = plug
    assert run.scenario.strategy == {"name": "mine", "module": str(path), "gain": 0.8}
    e = reg.entry("mine")
    assert e.info.sid >= PLUGIN_BASE and e.where == str(path)
    assert "mine" in reg.names()
    start = load_scenario("paper-sim1").robot_poses()
    assert not np.allclose(run.final_pose[:, :2], start[:, :2])     # the robots moved
    svf = simulate("paper-sim1", periods=PERIODS, record=False)
    assert not np.array_equal(svf.final_pose, run.final_pose)
    # its parameters are validated as a built-in's are
    with pytest.raises(ValueError, match=r"strategy\.gain = 99"):
        simulate("paper-sim1", strategy={"name": f"{path}:mine", "gain": 99}, periods=2)
    with pytest.raises(ValueError, match=r"strategy\.speed: unknown parameter"):
        reg.resolve({"name": "mine", "module": str(path), "speed": 1})


def test_a_mixed_batch_equals_lone_runs_and_never_runs_the_plugin_as_svf(plug):
    path, run = plug
    strategies = ["svf", f"{path}:mine", "pursuit"]
    seed = load_scenario("paper-sim1").seed                   # the seed of the lone runs
    res = simulate_batch("paper-sim1", [seed] * 3, periods=PERIODS, strategies=strategies,
                         parallel=False)
    assert np.array_equal(res.final_pose[1], run.final_pose)
    for i in (0, 2):
        lone = simulate("paper-sim1", strategy=strategies[i], periods=PERIODS, record=False)
        assert np.array_equal(res.final_pose[i], lone.final_pose)
    # a batch with a plug-in has its own chain kernel: never MIXED's (compiled without it)
    sid = reg.get("mine").sid
    kind = switches(np.array([0, sid]), 0, False, 4, 4)[0]
    assert kind != MIXED and kind < 0
    assert switches(np.array([0, 1]), 0, False, 4, 4)[0] == MIXED


def test_cli_run_params_and_strategies(plug, tmp_path, monkeypatch):
    path, run = plug
    monkeypatch.chdir(path.parent)
    out = tmp_path / "run"
    res = CliRunner().invoke(app, ["run", "paper-sim1", "--strategy", "./mine.py:mine:gain=0.8",
                                   "--periods", str(PERIODS), "--no-plots", "--out", str(out)])
    assert res.exit_code == 0, res.output
    with np.load(out / "run.npz") as z:
        assert np.array_equal(z["final_pose"], run.final_pose)
    assert f'module = "{path}"' in (out / "scenario.toml").read_text()
    res = CliRunner().invoke(app, ["params", "--strategy", "./mine.py:mine"])
    assert res.exit_code == 0 and "gain" in res.output and "[0, 10]" in _text(res)
    res = CliRunner().invoke(app, ["strategies"])
    assert res.exit_code == 0 and "mine" in res.output and "plug-in" in _text(res)
    # a scenario file naming it by [strategy] name and module
    sc = tmp_path / "mine-sim1.toml"
    sc.write_text((out / "scenario.toml").read_text())
    assert simulate(sc, periods=PERIODS, record=False).final_pose.tolist() == \
        run.final_pose.tolist()


def test_editing_the_file_runs_the_new_code(tmp_path):
    """The id is a hash of the file's text: the edited file is another kernel, in this process
    and in a new one (which finds the old version's kernel in the on-disk cache)."""
    path = write_skeleton("edited", tmp_path)
    ref = f"{path}:edited"
    start = load_scenario("paper-sim1").robot_poses()
    first = simulate("paper-sim1", strategy=ref, periods=40, record=False).final_pose
    assert not np.allclose(first[:, :2], start[:, :2])
    old_sid = reg.get("edited").sid
    text = path.read_text()
    path.write_text(text.replace("    m = s.pose.shape[0]\n",
                                 "    return 0.0, 0.0, 0   # edited: stand still\n"
                                 "    m = s.pose.shape[0]\n"))
    again = simulate("paper-sim1", strategy=ref, periods=40, record=False).final_pose
    assert reg.get("edited").sid != old_sid
    assert np.array_equal(again[:, :2], start[:, :2])      # stale code would have moved them
    code = (f"import swarmhunt as sh; r = sh.simulate('paper-sim1', strategy={ref!r}, "
            "periods=40, record=False); print(r.final_pose[:, :2].tolist())")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         env=os.environ.copy(), timeout=900)
    assert out.returncode == 0, out.stderr
    assert eval(out.stdout) == start[:, :2].tolist()
    reg.unregister("edited")


def _write(folder, name, body):
    path = folder / f"{name}.py"
    path.write_text(body)
    return path


HEAD = ("import math\nfrom numba import njit\n"
        "from swarmhunt.strategies import StrategyInfo, StrategyParam\n")
INFO = 'INFO = StrategyInfo(name="{n}", title="t", source="s", senses="target", params=())\n'
GOOD = ("@njit\ndef decide(j, s, S, mem):\n"
        "    return s.tgt[j, 0] - s.pose[j, 0], s.tgt[j, 1] - s.pose[j, 1], 0\n")


@pytest.mark.parametrize("name, body, says", [
    ("noinfo", HEAD + GOOD, "no INFO here"),
    ("plain", HEAD + INFO.format(n="plain") + "def decide(j, s, S, mem):\n    return 0.0, 0.0, 0\n",
     "is not compiled: decorate it with @numba.njit"),
    ("nodecide", HEAD + INFO.format(n="nodecide"), "no decide"),
    ("twoargs", HEAD + INFO.format(n="twoargs") + "@njit\ndef decide(j, s):\n"
     "    return 0.0, 0.0, 0\n",
     "decide(j, s) has the wrong signature"),
    ("badtype", HEAD + INFO.format(n="badtype") + "@njit\ndef decide(j, s, S, mem):\n"
     "    return s.nothing[j], 0.0, 0\n", "does not compile or run"),
    ("badret", HEAD + INFO.format(n="badret") + "@njit\ndef decide(j, s, S, mem):\n"
     "    return 1.0\n", "must return (vx, vy, entered)"),
    ("infinite", HEAD + 'INFO = StrategyInfo(name="infinite", title="t", source="s", senses="x",'
     ' params=(StrategyParam("g", "g", "-", 1.0, 0.0, math.inf),))\n' + GOOD,
     "range (0.0, inf) must be finite"),
    ("norange", HEAD + 'INFO = StrategyInfo(name="norange", title="t", source="s", senses="x",'
     ' params=(StrategyParam("g", "g", "-", 1.0),))\n' + GOOD, "missing 2 required"),
    ("builtin", HEAD + INFO.format(n="svf") + GOOD, "'svf' is defined twice"),
])
def test_a_bad_plugin_is_one_error_naming_its_file(tmp_path, name, body, says):
    path = _write(tmp_path, name, body)
    want = "svf" if name == "builtin" else name
    with pytest.raises(PluginError) as e:
        reg.resolve(f"{path}:{want}")
    msg = str(e.value)
    assert str(path) in msg and says in msg, msg
    assert name not in reg.names() or name == "builtin"
    res = CliRunner().invoke(app, ["run", "paper-sim1", "--strategy", f"{path}:{want}",
                                   "--out", str(tmp_path / "never")])
    assert res.exit_code == 2 and "error:" in res.output and says in _text(res)
    assert "Traceback" not in res.output and not (tmp_path / "never").exists()


def test_the_same_name_in_two_places_is_an_error_naming_both(tmp_path):
    a = _write(tmp_path, "a", HEAD + INFO.format(n="twin") + GOOD)
    (tmp_path / "b").mkdir()
    b = _write(tmp_path / "b", "b", HEAD + INFO.format(n="twin") + GOOD)
    try:
        assert reg.resolve(f"{a}:twin")["module"] == str(a)
        with pytest.raises(PluginError) as e:
            reg.resolve(f"{b}:twin")
        assert str(a) in str(e.value) and str(b) in str(e.value)
        assert "defined twice" in str(e.value)
        with pytest.raises(PluginError, match="defines strategy 'twin', not 'other'"):
            reg.resolve(f"{a}:other")
    finally:
        reg.unregister("twin")


def test_an_installed_entry_point_shows_up_everywhere(plug, tmp_path, monkeypatch):
    """A distribution installed on the path (its dist-info with entry_points.txt, as pip
    leaves it) whose ``swarmhunt.strategies`` entry point names its module."""
    path, run = plug
    site = tmp_path / "site"
    (site / "mineplug-0.1.dist-info").mkdir(parents=True)
    (site / "mineplug.py").write_text(path.read_text())          # the same law and name
    (site / "mineplug-0.1.dist-info" / "METADATA").write_text(
        "Metadata-Version: 2.1\nName: mineplug\nVersion: 0.1\n")
    (site / "mineplug-0.1.dist-info" / "entry_points.txt").write_text(
        "[swarmhunt.strategies]\nmine = mineplug\n")
    env = {**os.environ, "PYTHONPATH": str(site), "COLUMNS": "400"}     # no wrapped paths
    exe = Path(sys.executable).parent / "swarmhunt"                # the installed command
    out = subprocess.run([str(exe), "strategies"], env=env,
                         capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr
    assert "mine" in out.stdout and "mineplug.py" in " ".join(out.stdout.split())
    reg.unregister("mine")
    monkeypatch.syspath_prepend(str(site))
    monkeypatch.setattr(reg, "_ENTRY_POINTS_LOADED", [])
    try:
        assert reg.resolve("mine") == {"name": "mine", "module": "mineplug", "gain": 0.8}
        m = simulate("paper-sim1", strategy="mine", periods=PERIODS, record=False)
        assert np.array_equal(m.final_pose, run.final_pose)          # the same law
        with pytest.raises(PluginError, match="defined twice"):       # vs the file plug-in
            reg.resolve(f"{path}:mine")
    finally:
        reg.unregister("mine")
        reg.resolve(f"{path}:mine")                         # as the other tests expect it


def _law(f):
    """The skeleton's law in NumPy, operation for operation."""
    m = len(f.pose)
    angle = 2.0 * math.pi * np.arange(m) / m
    cos = np.array([math.cos(a) for a in angle])      # libm's, as the compiled decide's
    sin = np.array([math.sin(a) for a in angle])
    vx = 0.8 * (f.target[0] + f.P[P_HUNTING_RADIUS] * cos - f.pose[:, 0])
    vy = 0.8 * (f.target[1] + f.P[P_HUNTING_RADIUS] * sin - f.pose[:, 1])
    speed, top = np.sqrt(vx * vx + vy * vy), f.P[P_ROBOT_MAX_SPEED]
    fast = speed > top
    safe = np.where(fast, speed, 1.0)
    return np.stack([np.where(fast, vx * top / safe, vx), np.where(fast, vy * top / safe, vy)],
                    axis=1)


def test_the_python_prototype_equals_its_compiled_twin_bit_for_bit(plug):
    path, run = plug
    proto = simulate_python("paper-sim1", _law, periods=PERIODS)
    assert np.array_equal(proto.final_pose, run.final_pose)
    keys = ("periods", "capture_period", "min_robot_distance", "collisions")
    assert {k: proto.metrics[k] for k in keys} == {k: run.metrics[k] for k in keys}
    with pytest.raises(ValueError, match=r"law returned \(2,\) velocities at period 0"):
        simulate_python("paper-sim1", lambda f: np.zeros(2), periods=3)


@pytest.mark.slow
def test_compare_and_studies_on_local_workers_and_dask(plug, tmp_path, monkeypatch):
    """compare --strategies ./mine.py:mine; the same study on 2 local worker processes and on
    a 2-worker Dask LocalCluster: the workers load the plug-in from the path the resolved
    strategy carries (``module``), on first use."""
    from swarmhunt.studies import runner as rn
    from swarmhunt.studies import store

    path, run = plug
    monkeypatch.chdir(path.parent)
    spec = dict(name="plug", scenarios=["paper-sim1"], strategies=["svf", "./mine.py:mine"],
                seeds=4, periods=PERIODS, stop_on_capture=False)

    def rows(out):
        return sorted(({k: v for k, v in r.items() if k != "wall_s"}
                       for r in store.read_table(out).to_pylist()), key=lambda r: r["id"])

    res = rn.run_study(spec, tmp_path / "local", workers=2)
    assert res.ok and res.mode == "processes" and res.ran == 8
    local = rows(tmp_path / "local")
    mine = [r for r in local if r["strategy"] == "mine"]
    assert len(mine) == 4 and {r["strategy_module"] for r in mine} == {str(path)}
    lone = next(r for r in mine if r["seed"] == run.scenario.seed)    # as simulate ran it
    assert lone["min_robot_distance"] == run.metrics["min_robot_distance"]
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=2, processes=True, threads_per_worker=1,
                                  dashboard_address=None, silence_logs=40) as c:
        with distributed.Client(c) as client:
            res = rn.run_study(spec, tmp_path / "dask", scheduler=client)
    assert res.ok and res.mode == "dask" and res.ran == 8
    assert rows(tmp_path / "dask") == local
    toml = tmp_path / "plug.toml"
    toml.write_text(f'name = "plug"\nscenarios = ["paper-sim1"]\nstrategies = ["svf"]\n'
                    f"seeds = 3\nperiods = {PERIODS}\nstop_on_capture = false\nrecord = true\n")
    res = CliRunner().invoke(app, ["compare", "--study", str(toml), "--strategies",
                                   "./mine.py:mine", "--out", str(tmp_path / "cmp"),
                                   "--workers", "2", "--no-trajectories"])
    assert res.exit_code == 0, res.output
    table = (tmp_path / "cmp" / "comparison.md").read_text()
    assert "| paper-sim1 | mine | 3 |" in table and "| paper-sim1 | svf | 3 |" in table


def test_a_study_spec_names_it_either_way_and_its_ids_follow_its_code(tmp_path, monkeypatch):
    """``"FILE.py:NAME"`` and ``{name, module}`` in a study's strategies: the expansion keeps
    the name and the absolute path (what workers load); an edited file changes the episode
    ids (a resumed study reruns them)."""
    from swarmhunt.studies.spec import expand, validate_study_spec

    monkeypatch.chdir(tmp_path)
    path = _write(tmp_path, "spec_plug", HEAD + INFO.format(n="spec-plug") + GOOD)
    try:
        for entry in ("./spec_plug.py:spec-plug", {"name": "spec-plug", "module": "spec_plug.py"}):
            spec = validate_study_spec(dict(name="s", scenarios=["paper-sim1"], seeds=2,
                                            strategies=["svf", entry]))
            exp = expand(spec)
            assert exp.strategies[1] == ("spec-plug", {"module": str(path)})
        ids = {e.id for e in exp.episodes}
        path.write_text(path.read_text().replace("], 0\n", "], 0  # edited\n"))
        edited = {e.id for e in expand(spec).episodes}
        assert len(ids) == len(edited) == 4 and len(ids & edited) == 2     # svf's stay
    finally:
        reg.unregister("spec-plug")


def test_new_strategy_writes_the_skeleton_once(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    res = CliRunner().invoke(app, ["new-strategy", "ring"])
    assert res.exit_code == 0, res.output
    assert "run it: swarmhunt run paper-sim1 --strategy ./ring.py:ring" in _text(res)
    text = (tmp_path / "ring.py").read_text()
    assert 'name="ring"' in text and "[strategy] table" in text     # brackets kept
    assert reg.resolve("./ring.py:ring")["gain"] == 0.8               # a valid plug-in
    reg.unregister("ring")
    res = CliRunner().invoke(app, ["new-strategy", "ring"])
    assert res.exit_code == 2 and "exists already" in _text(res)
    res = CliRunner().invoke(app, ["new-strategy", "2ring"])
    assert res.exit_code == 2 and "NAME = '2ring': must be a Python identifier" in _text(res)


def test_a_module_registers_two_strategies_with_the_decorator(tmp_path):
    body = HEAD + "from swarmhunt.strategies import register\n" + "".join(
        f'\n@register(StrategyInfo(name="{n}", title="t", source="s", senses="target"))\n'
        f"@njit\ndef decide_{n}(j, s, S, mem):\n    return {k}, 0.0, 0\n"
        for n, k in (("one", "1.0"), ("two", "2.0")))
    path = _write(tmp_path, "pair", body)
    try:
        assert reg.resolve(f"{path}:two") == {"name": "two", "module": str(path)}
        assert reg.resolve(f"{path}:one") == {"name": "one", "module": str(path)}
        assert reg.get("one").sid != reg.get("two").sid
        with pytest.raises(PluginError, match="defines strategy 'one', 'two', not 'three'"):
            reg.resolve(f"{path}:three")
    finally:
        reg.unregister("one")
        reg.unregister("two")


COND = '''

from swarmhunt.model.stability import Condition


def conditions(params, control_period, n_robots, values, obstacle_speeds, obstacle_names):
    return [Condition("gain bound", "gain < 0.5", f"gain = {values['gain']:g}",
                      values["gain"] < 0.5, "a made-up bound of the test")]
'''


def test_check_prints_a_plugins_own_conditions(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    path = write_skeleton("cond", tmp_path)
    path.write_text(path.read_text() + COND)
    try:
        run = CliRunner().invoke
        res = run(app, ["check", "paper-sim1", "--strict", "--strategy", "./cond.py:cond:gain=0.8"])
        assert res.exit_code == 1 and "gain bound" in _text(res) and "gain = 0.8" in _text(res)
        res = run(app, ["check", "paper-sim1", "--strict", "--strategy", "./cond.py:cond:gain=0.1"])
        assert res.exit_code == 0 and "strategy cond" in _text(res)
        write_skeleton("plain", tmp_path)               # no conditions: the paper's do not apply
        res = run(app, ["check", "paper-sim1", "--strategy", "./plain.py:plain"])
        assert res.exit_code == 0 and "do not apply to strategy" in _text(res)
    finally:
        reg.unregister("cond")
        reg.unregister("plain")
