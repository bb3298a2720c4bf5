"""What a new user sees first: one warning line, readable `params` at 80 columns, help texts
that keep their brackets, and a `--help` that loads neither Numba nor matplotlib."""

import os
import subprocess
import sys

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


def test_reference_run_prints_one_warning_line(tmp_path):
    res = runner.invoke(app, ["run", "paper-sim1", "--periods", "3", "--no-plots",
                              "--out", str(tmp_path / "r")])
    assert res.exit_code == 0, res.output
    warn = [line for line in res.output.splitlines() if "warning" in line]
    assert len(warn) == 1, res.output
    assert "Theorem 4" in warn[0] and "swarmhunt check paper-sim1" in warn[0]
    assert "goes on" in warn[0]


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


def test_batch_progress_option(capsys):
    from swarmhunt.engine.batch import _progress_bar, simulate_batch

    assert _progress_bar(None, "x", 10)[0] is None          # off under pytest / in pipes
    assert _progress_bar(False, "x", 10)[0] is None
    seen = []
    cb, close = _progress_bar(lambda k, t: seen.append(k), "x", 10)
    cb(3, 10), close()
    assert seen == [3]
    cb, close = _progress_bar(True, "x", 10)
    cb(5, 10), close()
    a = simulate_batch("paper-sim1", seeds=[1, 2], periods=60, parallel=False, progress=True)
    b = simulate_batch("paper-sim1", seeds=[1, 2], periods=60, parallel=False, progress=False)
    assert [m["periods"] for m in a.metrics] == [m["periods"] for m in b.metrics]
    assert (a.final_pose == b.final_pose).all()
