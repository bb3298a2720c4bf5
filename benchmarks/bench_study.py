"""Study runner benchmark: episodes/s of the ``paper-seeds`` study in this process, on 1 and 2
local worker processes and on a 2-worker Dask LocalCluster; the overhead per chunk; the scaling
efficiency (2 workers / 1 worker); the peak memory of expanding a 100,000-episode study and
holding its id set.

Run: ``python benchmarks/bench_study.py`` (``--quick``: paper-seeds over 40 seeds, not 200).
The kernels are compiled (or loaded from the cache) in this process first; worker start-up
(a spawned interpreter importing NumPy, Numba and the package, loading the cached kernels) is
inside the timed wall time and reported apart as "start-up". Figures depend on the machine and
its load: compare within one run.

``python benchmarks/bench_study.py --compare [OUT]`` measures ``swarmhunt compare`` instead
(issue 25): without OUT it runs ``compare --seeds 3`` (paper-sec6, 2 workers) into a scratch
folder, timed end to end (episodes apart) and again resumed (no episode: the report alone,
the trajectory runs loaded from ``OUT/study/trajectories``); then, on OUT's rows resampled to
``--seeds-report`` (100) seeds per case and strategy, the statistics, the report files and
each figure. It uses the package's own kernel cache (a cold cache compiles first: run it
twice, or after a ``swarmhunt compare``).
"""

from __future__ import annotations

import argparse
import os
import platform
import shutil
import tempfile
import time
import tracemalloc


def _study(seeds):
    from swarmhunt.studies.spec import load_study_spec

    spec, _ = load_study_spec("paper-seeds")
    return spec.model_copy(update={"seeds": seeds})


def _run(spec, **kw):
    from swarmhunt.studies.runner import run_study
    from swarmhunt.studies.store import read_table

    out = tempfile.mkdtemp(prefix="swarmhunt-bench-study-")
    try:
        t0 = time.perf_counter()
        res = run_study(spec, out, **kw)
        wall = time.perf_counter() - t0
        chunk_s = sum(read_table(out).column("wall_s").to_pylist())
    finally:
        shutil.rmtree(out, ignore_errors=True)
    assert res.ok and res.ran == res.total, res
    return res, wall, chunk_s


def _timed(label, f, *args, repeats=1, **kw):
    """f(*args, **kw) ``repeats`` times; prints the best and the spread; returns the result."""
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        out = f(*args, **kw)
        times.append(time.perf_counter() - t0)
    spread = f" (of {repeats}: {min(times):.2f}-{max(times):.2f})" if repeats > 1 else ""
    print(f"  {label:<58}{min(times):8.2f} s{spread}")
    return out


def _resampled(df, seeds: int):
    """df's rows of each (scenario, strategy) drawn with replacement to ``seeds`` rows,
    numbered 0..seeds-1 (a seeded draw): a results table of that size, real values."""
    import numpy as np
    import pandas as pd

    rng = np.random.default_rng(7)
    parts = []
    for _, g in df.groupby(["scenario", "strategy"], sort=False):
        take = g.iloc[rng.integers(0, len(g), seeds)].copy()
        take["seed"] = np.arange(seeds)
        parts.append(take)
    return pd.concat(parts, ignore_index=True)


def compare_bench(out, seeds_report: int):
    """The compare section (module docstring)."""
    from pathlib import Path

    from swarmhunt.studies import compare as cmp
    from swarmhunt.studies.store import load_study

    print(f"machine: {platform.machine()} {os.cpu_count()} cpus, python "
          f"{platform.python_version()}, load average {os.getloadavg()[0]:.2f} at the start")
    made = out is None
    if made:
        out = Path(tempfile.mkdtemp(prefix="swarmhunt-bench-compare-"))
        print("\nswarmhunt compare --seeds 3 (paper-sec6, 2 workers), end to end:")
        t0 = time.perf_counter()
        rep = cmp.compare("paper-sec6", out, seeds=3, workers=2)
        wall = time.perf_counter() - t0
        ep = rep["study"].seconds
        print(f"  {'end to end':<58}{wall:8.2f} s")
        print(f"  {'of which the episodes (the study runner)':<58}{ep:8.2f} s")
        print(f"  {'the rest: expansion, statistics, report, figures':<58}{wall - ep:8.2f} s")
        t0 = time.perf_counter()
        cmp.compare("paper-sec6", out, seeds=3, workers=2)
        print(f"  {'again, resumed (no episode; trajectory runs kept)':<58}"
              f"{time.perf_counter() - t0:8.2f} s")
    out = Path(out)
    df = _resampled(load_study(out / "study"), seeds_report)
    n_cases, n_strats = df["scenario"].nunique(), df["strategy"].nunique()
    print(f"\nthe report of {len(df)} rows ({n_cases} cases x {n_strats} strategies x "
          f"{seeds_report} seeds, resampled from {out / 'study'}):")
    scratch = Path(tempfile.mkdtemp(prefix="swarmhunt-bench-report-"))
    try:
        t = _timed("comparison_table (bootstrap, Mann-Whitney, Fisher, Holm)",
                   cmp.comparison_table, df, repeats=3)
        v = _timed("verdicts", cmp.verdicts, t, df, repeats=3)
        _timed("markdown_table", cmp.markdown_table, t, repeats=3)
        assert len(v) == 7
        _timed("plot_box (capture_box.png; the first loads matplotlib)", cmp.plot_box, df,
               scratch / "capture_box.png", repeats=2)
        _timed("plot_box (enclosure_box.png)", cmp.plot_box, df, scratch / "e.png",
               "enclosure_period", "enclosed", repeats=2)
        _timed("plot_success (success.png)", cmp.plot_success, t, scratch / "success.png",
               repeats=2)
        _timed("write_report without the trajectory figures", cmp.write_report, df, scratch,
               None, None, False, repeats=2)
        from swarmhunt.studies.spec import load_study_spec

        spec, _ = load_study_spec("paper-sec6")       # OUT is a compare of paper-sec6
        kept = out / "study" / cmp.TRAJECTORY_RUNS
        strategies = cmp.strategy_order(df["strategy"])
        cases = list(dict.fromkeys(df["scenario"]))
        if kept.is_dir():
            runs = _timed(f"trajectory runs loaded ({len(cases) * len(strategies)}, kept)",
                          cmp.trajectory_runs, spec, strategies, cases, kept)
        fresh = scratch / "runs"
        runs = _timed(f"trajectory runs simulated and saved "
                      f"({len(cases) * len(strategies)})", cmp.trajectory_runs, spec,
                      strategies, cases, fresh)
        from swarmhunt.viz.studies import plot_trajectory_grid

        _timed(f"trajectory figures drawn ({len(cases)} files)", plot_trajectory_grid, runs,
               scratch)
    finally:
        shutil.rmtree(scratch, ignore_errors=True)
        if made:
            shutil.rmtree(out, ignore_errors=True)


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--quick", action="store_true", help="paper-seeds over 40 seeds")
    ap.add_argument("--compare", nargs="?", const="", default=None, metavar="OUT",
                    help="measure swarmhunt compare (on OUT, a compare folder, or a fresh "
                         "--seeds 3 run) instead of the runner")
    ap.add_argument("--seeds-report", type=int, default=100,
                    help="seeds per case and strategy of the timed report (default 100)")
    args = ap.parse_args()
    if args.compare is not None:
        compare_bench(args.compare or None, args.seeds_report)
        return
    os.environ.setdefault("NUMBA_CACHE_DIR", tempfile.mkdtemp(prefix="swarmhunt-bench-"))
    from swarmhunt import simulate_batch

    t0 = time.perf_counter()
    simulate_batch("paper-sim1", [0], periods=2, parallel=False)
    simulate_batch("paper-sim1", [0], periods=2, parallel=True)
    print(f"machine: {platform.machine()} {os.cpu_count()} cpus, python "
          f"{platform.python_version()}, load average {os.getloadavg()[0]:.2f} at the start")
    print(f"kernels compiled or loaded in this process: {time.perf_counter() - t0:.1f} s")

    seeds = 40 if args.quick else 200
    spec = _study(seeds)
    print(f"\npaper-seeds over {seeds} seeds: {2 * seeds} episodes (paper-sim1 and paper-sim2, "
          "stop at capture)")
    print(f"{'back end':<34}{'chunks':>7}{'wall s':>9}{'episodes/s':>12}{'chunk s':>10}"
          f"{'start-up s':>12}")
    rates = {}
    cases = [("in this process (prange, 2 cores)", dict(workers=0)),
             ("1 local worker process", dict(workers=1)),
             ("2 local worker processes", dict(workers=2))]
    for label, kw in cases:
        res, wall, chunk_s = _run(spec, **kw)
        workers = max(kw["workers"], 1)
        startup = max(wall - chunk_s / workers, 0.0) if kw["workers"] else 0.0
        rates[label] = res.total / wall
        print(f"{label:<34}{res.chunks:>7}{wall:>9.2f}{res.total / wall:>12.1f}{chunk_s:>10.2f}"
              f"{startup:>12.2f}")
    try:
        import distributed
    except ImportError:
        print("2-worker Dask LocalCluster: skipped (pip install 'swarmhunt[cluster]')")
    else:
        t0 = time.perf_counter()
        with distributed.LocalCluster(n_workers=2, processes=True, threads_per_worker=1,
                                      dashboard_address=None, silence_logs=40) as cluster, \
                distributed.Client(cluster) as client:
            up = time.perf_counter() - t0
            res, wall, chunk_s = _run(spec, scheduler=client)
        label = "2-worker Dask LocalCluster"
        rates[label] = res.total / wall
        print(f"{label:<34}{res.chunks:>7}{wall:>9.2f}{res.total / wall:>12.1f}{chunk_s:>10.2f}"
              f"{max(wall - chunk_s / 2, 0):>12.2f}   (+ {up:.1f} s to start the cluster)")
        # the Dask run plans chunks for one worker (the cluster may grow): sizes as in-process
    eff = rates["2 local worker processes"] / rates["1 local worker process"]
    print(f"scaling efficiency, 2 workers / 1 worker: {eff:.2f} (target >= 1.7 on 2 free cores)")

    # per-chunk overhead: 200 one-period episodes as 200 chunks and as 1 chunk
    from swarmhunt.studies.spec import validate_study_spec

    tiny = dict(name="tiny", scenarios=["paper-sim1"], seeds=200, periods=1,
                stop_on_capture=False)
    print("\noverhead per chunk (200 one-period paper-sim1 episodes, 200 chunks vs 1 chunk):")
    for label, kw in (("in this process", dict(workers=0)), ("1 local worker", dict(workers=1))):
        _, w_many, _ = _run(validate_study_spec({**tiny, "chunk_size": 1}), **kw)
        _, w_one, _ = _run(validate_study_spec({**tiny, "chunk_size": 200}), **kw)
        print(f"  {label:<18}{w_many:8.2f} s vs {w_one:6.2f} s: "
              f"{1000 * (w_many - w_one) / 199:6.1f} ms per chunk")

    # memory: a 100,000-episode study expanded, its ids as a set
    from swarmhunt.studies.spec import expand

    big = validate_study_spec(dict(name="big", scenarios=["paper-sim1"], seeds=1000,
                                   grid={"attraction_gain": [0.4 + 0.1 * i for i in range(10)],
                                         "control_period": [0.3 + 0.05 * i for i in range(10)]}))
    tracemalloc.start()
    t0 = time.perf_counter()
    exp = expand(big)
    ids = {e.id for e in exp.episodes}
    dt = time.perf_counter() - t0
    cur, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    print(f"\n100,000-episode study ({len(exp.points)} grid points × 1,000 seeds): expanded with "
          f"its id set in {dt:.1f} s; memory held {cur / 2 ** 20:.0f} MB, peak "
          f"{peak / 2 ** 20:.0f} MB (tracemalloc); {len(ids)} distinct ids")


if __name__ == "__main__":
    main()
