"""What a new user sees first: one warning line, readable `params` at 80 columns, help texts
that keep their brackets, and a `--help` that loads neither Numba nor matplotlib."""

import os
import subprocess
import sys

import pytest

from typer.testing import CliRunner

from swarmhunt.cli.main import app

runner = CliRunner()


def _cli(*args, columns=80):
    env = dict(os.environ, COLUMNS=str(columns), TERM="dumb")
    code = ("import sys; from swarmhunt.cli.main import app\n"
            "try:\n    app(sys.argv[1:])\nexcept SystemExit as e:\n    code = e.code\n"
            "print('MODULES', sorted(m for m in ('numba', 'matplotlib') if m in sys.modules))")
    return subprocess.run([sys.executable, "-c", code, *args], capture_output=True, text=True,
                          env=env, timeout=120)


def test_help_imports_neither_numba_nor_matplotlib():
    for args in (["--help"], ["run", "--help"], ["animate", "--help"], ["params"]):
        out = _cli(*args)
        assert "MODULES []" in out.stdout, (args, out.stdout[-300:], out.stderr[-500:])


def test_params_fits_80_columns_and_animate_help_keeps_brackets():
    out = _cli("params")
    lines = out.stdout.splitlines()
    assert any(line.startswith("attraction_gain") and "c_1" in line for line in lines)
    assert max(len(line) for line in lines[:-1]) <= 80, max(lines, key=len)
    out = _cli("animate", "--help")
    assert "swarmhunt[anim]" in out.stdout, out.stdout


def test_reference_run_warns_in_one_line_before_and_one_after(tmp_path):
    """paper-sim1 (Γ = 0.45): Theorem 4 before the run; Theorem 2, with μ measured from the
    run, after it (before the summary)."""
    res = runner.invoke(app, ["run", "paper-sim1", "--no-plots", "--out", str(tmp_path / "r")])
    assert res.exit_code == 0, res.output
    lines = res.output.splitlines()
    warn = [i for i, line in enumerate(lines) if "warning" in line]
    assert len(warn) == 2, res.output
    first, second = lines[warn[0]], lines[warn[1]]
    assert "Theorem 4" in first.split(" not met")[0] and "goes on" in first
    assert "Theorem 2" not in first.split(" not met")[0]
    assert second.startswith("warning: Theorem 2") and "either" in second
    assert "measured from this run" in second
    assert all("swarmhunt check paper-sim1" in line for line in (first, second))
    assert warn[1] < next(i for i, line in enumerate(lines) if "capture_period" in line)


def test_cold_cache_says_it_compiles_then_runs(tmp_path, monkeypatch):
    from swarmhunt.engine import loop

    cache_file = loop.run_batch_serial._cache._cache_file
    monkeypatch.setattr(cache_file, "_index_path", str(tmp_path / "absent" / "x.nbi"))
    res = runner.invoke(app, ["run", "paper-sim1", "--periods", "2", "--no-plots",
                              "--out", str(tmp_path / "r")])
    assert res.exit_code == 0, res.output
    assert "compiling the simulation kernels, once, about 15 s" in res.output
    assert "capture_period" in res.output
    # a warm cache says nothing
    monkeypatch.undo()
    res = runner.invoke(app, ["run", "paper-sim1", "--periods", "2", "--no-plots",
                              "--out", str(tmp_path / "r2")])
    assert res.exit_code == 0 and "compiling" not in res.output, res.output


def test_cold_means_no_kernel_for_this_runs_switches(tmp_path, monkeypatch):
    """A cache holding only another strategy's kernel (pursuit, id 1) is cold for an SVF run
    (id 0): the run says it compiles; one holding the SVF kernel without obstacles or faults is
    warm for paper-sim1."""
    from swarmhunt.engine import loop

    monkeypatch.delenv("SWARMHUNT_KERNELS", raising=False)     # the specialised kernels
    cache_file = loop.run_batch_serial._cache._cache_file
    sig = "(WorldState(...), Control(...), {}, none, none, none)"
    monkeypatch.setattr(cache_file, "_load_index",
                        lambda: {(sig.format("Literal[int](1)"), (), ""): "x"})
    res = runner.invoke(app, ["run", "paper-sim1", "--periods", "2", "--no-plots",
                              "--out", str(tmp_path / "r")])
    assert res.exit_code == 0, res.output
    assert "compiling the simulation kernels" in res.output
    monkeypatch.setattr(cache_file, "_load_index",
                        lambda: {(sig.format("Literal[int](0)"), (), ""): "x"})
    res = runner.invoke(app, ["run", "paper-sim1", "--periods", "2", "--no-plots",
                              "--out", str(tmp_path / "r2")])
    assert res.exit_code == 0 and "compiling" not in res.output, res.output


def test_batch_progress_is_a_callback_and_the_bar_lives_in_viz(capsys):
    from swarmhunt.engine.batch import simulate_batch
    from swarmhunt.viz.progress import progress_bar

    seen = []
    a = simulate_batch("paper-sim1", seeds=[1, 2], periods=60, parallel=False,
                       progress=lambda k, t: seen.append((k, t)))
    assert seen == [(50, 60), (60, 60)]                      # after each chunk of 50
    with progress_bar("paper-sim1 [2 worlds]", 60) as cb:    # brackets: not markup
        b = simulate_batch("paper-sim1", seeds=[1, 2], periods=60, parallel=False,
                           progress=cb)
    assert [m["periods"] for m in a.metrics] == [m["periods"] for m in b.metrics]
    assert (a.final_pose == b.final_pose).all()
    with pytest.raises(TypeError, match="progress = True: give a callable.*progress_bar"):
        simulate_batch("paper-sim1", seeds=[1], periods=5, progress=True)


def test_check_says_it_compiles_on_a_cold_cache(monkeypatch):
    from swarmhunt.engine import loop

    cache_file = loop.run_batch_serial._cache._cache_file
    monkeypatch.setattr(cache_file, "_load_index", lambda: {})
    res = runner.invoke(app, ["check", "paper-sim1", "--periods", "3"])
    assert res.exit_code == 0, res.output
    assert res.output.count("compiling the simulation kernels, once, about") == 1, res.output
    assert "Theorem 1" in res.output


def test_missing_kernels_reads_the_index():
    from swarmhunt._cache import missing_kernels

    class Index:
        def __init__(self, keys):
            self._cache = type("C", (), {"_cache_file": self})()
            self.keys = keys

        def _load_index(self):
            return {(k, (), ""): "x" for k in self.keys}

    held = Index(["(WorldState(...), Control(...), Literal[int](0), none, bool, none)"])
    assert missing_kernels(held, [(0, None, True, None), (0, None, True, None)]) == []
    assert missing_kernels(held, [(0, True, True, None), (1, None, True, None)]) == [
        (0, True, True, None), (1, None, True, None)]
    assert missing_kernels(object(), [(0, None, None, None)]) is None     # caching off


def _fake_run_study(calls):
    """A run_study that reports as the real one does (start, then each chunk) and runs
    nothing."""
    from swarmhunt.studies.runner import StudyResult

    def fake(sp, out, **kw):
        calls.append(kw)
        state = dict(done=0, total=4, present=0, failed_chunks=0, failed_episodes=0,
                     chunks_done=0, chunks=2, rows=[])
        kw["progress"](dict(state, size="4 episodes (2 scenario(s) × 2 seed(s))"))  # as the
        kw["progress"](dict(state))                     # runner does: the size, then the start
        kw["progress"](dict(state, done=2, chunks_done=1))
        kw["progress"](dict(state, done=4, chunks_done=2))
        res = StudyResult(out, 4, 0, chunks=2, mode="in-process", workers=0)
        res.ran, res.seconds = 4, 1.0
        return res
    return fake


def test_study_says_it_compiles_and_names_its_kernels(tmp_path, monkeypatch):
    import swarmhunt._cache as cache
    import swarmhunt.studies.runner as runner_mod

    monkeypatch.delenv("SWARMHUNT_KERNELS", raising=False)     # the specialised kernels
    calls = []
    monkeypatch.setattr(runner_mod, "run_study", _fake_run_study(calls))
    monkeypatch.setattr(cache, "missing_kernels", lambda kernel, kinds: list(dict.fromkeys(kinds)))
    res = runner.invoke(app, ["study", "paper-seeds", "--seeds", "2", "--workers", "0",
                              "--out", str(tmp_path / "s")])
    assert res.exit_code == 0, res.output
    # paper-sim1 and paper-sim2 (obstacles): two kinds of world, two kernels
    assert "compiling 2 simulation kernels (one per kind of world), once" in res.output
    assert "ran 4 in 1.0 s" in res.output and len(calls) == 1
    monkeypatch.setattr(cache, "missing_kernels", lambda kernel, kinds: [])
    res = runner.invoke(app, ["study", "paper-seeds", "--seeds", "2", "--workers", "0",
                              "--out", str(tmp_path / "s2")])
    assert res.exit_code == 0 and "compiling" not in res.output, res.output


def test_compare_says_it_compiles(tmp_path, monkeypatch):
    import swarmhunt._cache as cache
    import swarmhunt.studies.compare as compare_mod

    monkeypatch.delenv("SWARMHUNT_KERNELS", raising=False)
    seen = []

    def fake(study, out, names, seeds, workers, trajectories, progress, force, safety=None):
        res = _fake_run_study([])(None, out, progress=progress)
        return dict(study=res, verdicts=[], files=[])

    monkeypatch.setattr(compare_mod, "compare", fake)
    monkeypatch.setattr(cache, "missing_kernels",
                        lambda kernel, kinds: seen.append(kinds) or list(dict.fromkeys(kinds)))
    res = runner.invoke(app, ["compare", "--strategies", "pursuit", "--seeds", "2",
                              "--out", str(tmp_path / "c")])
    assert res.exit_code == 0, res.output
    assert "simulation kernels (one per kind of world), once" in res.output
    # the kinds are those of svf and pursuit only (compare restricts the strategies)
    assert {k[0] for k in seen[0]} == {0, 1}


def test_check_sweep_says_it_compiles_its_kernel(tmp_path, monkeypatch):
    """check's run uses the serial kernel (warm here), the sweep the prange one (cold here):
    one line, for the sweep."""
    import swarmhunt._cache as cache
    from swarmhunt.engine import loop

    monkeypatch.setattr(cache, "missing_kernels", lambda kernel, kinds: list(kinds)
                        if kernel is loop.run_batch_parallel else [])
    res = runner.invoke(app, ["check", "paper-sim1", "--periods", "20", "--sweep",
                              "--gammas", "0.5,1.0", "--c1", "0.8", "--seeds", "1",
                              "--out", str(tmp_path / "s")])
    assert res.exit_code == 0, res.output
    lines = res.output.splitlines()
    at = [i for i, line in enumerate(lines) if "compiling the simulation kernels" in line]
    assert len(at) == 1 and at[0] > next(i for i, line in enumerate(lines)
                                         if "Theorem 1" in line), res.output
    assert "sweep: 2 of 2 runs" in res.output
