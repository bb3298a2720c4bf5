"""Studies on parallel back ends: 2 local worker processes and a 2-worker Dask LocalCluster give
the same rows as a run in this process (and as simulate); a study killed with SIGKILL resumes to
the same set; a Dask worker killed mid-chunk loses nothing and duplicates nothing; a local worker
killed breaks only the chunks its pool held.

Marked slow (worker start-up, about 30-60 s together on 2 cores); CI runs them.
"""

import os
import signal
import subprocess
import sys
import time

import pytest

from swarmhunt import load_scenario, simulate, simulate_batch
from swarmhunt.studies import runner as rn
from swarmhunt.studies import store

pytestmark = pytest.mark.slow

# ~200 short episodes: 2 scenarios × 2 c_1 × 2 Γ × 25 seeds, 30 periods each
SPEC200 = dict(name="two-hundred", scenarios=["paper-sim1", "paper-sim2"], seeds=25, periods=30,
               stop_on_capture=False,
               grid={"attraction_gain": [0.6, 1.0], "control_period": [0.45, 0.6]})
# longer episodes in small chunks, so that a kill lands mid-study: paper-sim2, 1500 periods
LONG = dict(name="long", scenarios=["paper-sim2"], seeds=24, stop_on_capture=False,
            chunk_size=2)


def _rows(out):
    return sorted(({k: v for k, v in r.items() if k != "wall_s"}
                   for r in store.read_table(out).to_pylist()), key=lambda r: r["id"])


@pytest.fixture(scope="module")
def here(tmp_path_factory):
    # compile the serial kernel once in this process, so that workers load it from the
    # session's cache rather than each compiling it (test time only)
    simulate_batch("paper-sim1", [0], periods=2, parallel=False)
    out = tmp_path_factory.mktemp("here")
    res = rn.run_study(SPEC200, out, workers=0)
    assert res.ok and res.ran == 200
    return _rows(out)


@pytest.fixture(scope="module")
def cluster():
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=2, processes=True, threads_per_worker=1,
                                  dashboard_address=None, silence_logs=40) as c:
        with distributed.Client(c) as client:
            yield c, client


def test_in_process_equals_simulate(here):
    assert len(here) == 200 and len({r["id"] for r in here}) == 200
    for r in here[::7]:
        sc = load_scenario(r["scenario"]).with_changes(
            control_period=r["control_period"], params={"attraction_gain": r["attraction_gain"]})
        m = simulate(sc, seed=r["seed"], periods=30, stop_on_capture=False, record=False).metrics
        assert {k: r[k] for k in ("periods", "capture_period", "radius_error_max",
                                  "ring_gap_deg_max", "min_robot_distance", "collisions",
                                  "following_barriers_entries")} == {
            k: m[k] for k in ("periods", "capture_period", "radius_error_max", "ring_gap_deg_max",
                              "min_robot_distance", "collisions", "following_barriers_entries")}


def test_two_local_workers_equal_in_process(here, tmp_path):
    res = rn.run_study(SPEC200, tmp_path, workers=2)
    assert res.ok and res.mode == "processes" and res.ran == 200
    assert res.chunks == 8 * 4          # 4 groups of 50: ceil(50 / (4 × 2)) = 7 a chunk
    assert _rows(tmp_path) == here


def test_local_cluster_equals_in_process(here, cluster, tmp_path):
    _, client = cluster
    res = rn.run_study(SPEC200, tmp_path, scheduler=client)
    assert res.ok and res.mode == "dask" and res.ran == 200
    assert _rows(tmp_path) == here


@pytest.fixture(scope="module")
def long_reference(here, tmp_path_factory):
    out = tmp_path_factory.mktemp("long")
    res = rn.run_study(LONG, out, workers=0)
    assert res.ok and res.ran == 24 and res.chunks == 12
    return _rows(out)


def test_sigkill_and_resume(long_reference, tmp_path):
    spec = tmp_path / "long.toml"
    spec.write_text('name = "long"\nscenarios = ["paper-sim2"]\nseeds = 24\n'
                    'stop_on_capture = false\nchunk_size = 2\n')
    out = tmp_path / "out"
    proc = subprocess.Popen([sys.executable, "-m", "swarmhunt.cli.main", "study", str(spec),
                             "--out", str(out), "--workers", "0"],
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    deadline = time.monotonic() + 180
    while time.monotonic() < deadline and proc.poll() is None:
        if len(list((out / "results").glob("*.parquet"))) >= 3:
            break
        time.sleep(0.02)
    assert proc.poll() is None, f"the study ended before the kill: {proc.stderr.read()!r}"
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    kept = _rows(out)
    assert 6 <= len(kept) < 24                    # whole chunks of 2 survived, the rest is gone
    ref = {r["id"]: r for r in long_reference}
    assert all(ref[r["id"]] == r for r in kept)
    res = rn.run_study(spec, out, workers=0)
    assert res.present == len(kept) and res.ran == 24 - len(kept) and res.ok
    assert _rows(out) == long_reference           # every episode once, as uninterrupted
    assert not list((out / "results").glob("*.tmp"))


def test_dask_worker_killed_mid_chunk(long_reference, cluster, tmp_path):
    _, client = cluster
    killed = []

    def kill_a_busy_worker(state):
        if killed or state["chunks_done"] != 1:
            return
        busy = [w for w, keys in client.processing().items() if keys]
        assert busy, "no worker was running a chunk"
        pid = client.run(os.getpid, workers=[busy[0]])[busy[0]]
        os.kill(pid, signal.SIGKILL)
        killed.append((busy[0], pid))

    res = rn.run_study({**LONG, "chunk_size": 3}, tmp_path, scheduler=client,
                       progress=kill_a_busy_worker)
    assert killed
    assert res.ok and res.failed_chunks == 0 and res.ran == 24
    assert _rows(tmp_path) == long_reference      # every episode exactly once
    assert len(list((tmp_path / "results").glob("*.parquet"))) == 8


def test_cli_on_a_scheduler_address(here, cluster, tmp_path):
    from typer.testing import CliRunner

    from swarmhunt.cli.main import app

    c, _ = cluster
    spec = tmp_path / "s.toml"
    spec.write_text('name = "s"\nscenarios = ["paper-sim1"]\nseeds = 8\nperiods = 30\n'
                    'stop_on_capture = false\n[grid]\nattraction_gain = [0.6, 1.0]\n')
    out = tmp_path / "o"
    args = ["study", str(spec), "--out", str(out), "--scheduler", c.scheduler_address]
    res = CliRunner().invoke(app, args, env={"COLUMNS": "200"})
    assert res.exit_code == 0, res.output
    assert "ran 16 in" in res.output and "on the Dask cluster tcp://" in res.output
    rows = _rows(out)
    ref = {(r["attraction_gain"], r["seed"]): r for r in here
           if r["scenario"] == "paper-sim1" and r["control_period"] == 0.45}
    # the same episodes (paper-sim1, Γ 0.45, seeds 0-7) as in the 200-episode study: the
    # same ids (an id names what an episode computes, not the study it is in) and rows
    assert len(rows) == 16
    assert all({k: v for k, v in r.items() if k != "study"}
               == {k: v for k, v in ref[r["attraction_gain"], r["seed"]].items()
                   if k != "study"} for r in rows)
    res = CliRunner().invoke(app, args, env={"COLUMNS": "200"})
    assert res.exit_code == 0 and "all 16 episodes already present" in res.output


@pytest.mark.parametrize("at", [1, 10])
def test_local_worker_killed(long_reference, tmp_path, at):
    """A local worker process that dies breaks the pool: the chunks it and its pool held are
    recorded as failed, a fresh pool runs the rest, and a rerun completes the study. The pool
    breaks before the runner goes on: after chunk 1 of 12 its next submit raises
    BrokenProcessPool itself; after chunk 10 nothing is left to submit and the wait sees the
    queued chunks fail."""
    import psutil

    killed = []
    before = {p.pid for p in psutil.Process().children(recursive=True)}   # e.g. Dask's workers

    def kill_a_worker(state):
        if killed or state["chunks_done"] != at:
            return
        workers = [p for p in psutil.Process().children(recursive=True)
                   if p.pid not in before and "spawn_main" in " ".join(p.cmdline())]
        assert workers, "no worker process found"
        workers[0].kill()
        workers[0].wait(timeout=30)
        time.sleep(1.0)      # the pool sees the death before the runner submits again (CI's race)
        killed.append(workers[0].pid)

    res = rn.run_study(LONG, tmp_path, workers=2, progress=kill_a_worker)
    assert killed and 1 <= res.failed_chunks <= 4          # at most 2 queued per worker
    assert res.ran + res.failed_episodes == 24 and res.ran >= 24 - 8
    errors = store.read_errors(tmp_path)
    assert len(errors) == res.failed_chunks
    assert all("BrokenProcessPool" in e["error"] for e in errors)
    again = rn.run_study(LONG, tmp_path, workers=0)
    assert again.ok and again.ran == res.failed_episodes
    assert _rows(tmp_path) == long_reference
