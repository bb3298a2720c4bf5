"""Benchmark suite (issue 6): periods/s, robot-periods/s and peak memory for every case.

Run from the repository root::

    python benchmarks/bench_suite.py            # the full suite (a few minutes)
    python benchmarks/bench_suite.py --quick    # a short pass
    python benchmarks/bench_suite.py --cases sim1,batch --budget 60
    python benchmarks/bench_suite.py --profile  # time per period against N (brute force O(N²)?)

Cases: ``compile`` (first call into an empty Numba cache, then with it warm, and the start of
``swarmhunt run``), ``sim1`` and ``sim2`` (one world; ``sim1`` also runs the NumPy-only
per-robot baseline of ``benchmarks/baseline.py`` in the same process and prints the ratio),
``batch-sim1`` (10,000 worlds of paper-sim1), ``batch-sim2`` (1,000 of paper-sim2), each with
both cores (the prange kernel), with one (``parallel=False``, the serial kernel) and with the
prange kernel on one thread (``numba.set_num_threads(1)``; it has run faster than the serial
kernel), and ``n1k``, ``n10k``, ``n100k``, ``n1m`` (one generated world of
that many robots, ``swarmhunt.world.generate``). ``--cases`` takes a comma-separated list of names or
prefixes (``batch`` selects all batch cases).

How it measures:

- Every case runs in a fresh child process (so that the peak RSS is the case's own) that
  shares one Numba cache directory with the others (compiled once by ``compile``; a case's
  first call, which loads the cache and may compile the rest, is reported apart as ``1st s``
  and never timed with the stepping). The one-core batch cases use a copy of that cache
  without the batch kernel (see ``_serial_cache``: the serial and the prange kernels share
  one cache entry).
- **Stepping rate** = (t(P) - t(1)) / (P - 1): periods 2..P of an episode (the cost of a
  period depends on the phase: in paper-sim2 the first 300 periods, robots among the
  obstacles, cost several times what the ring costs after capture), each t the best of a few
  calls (cyclic GC off during each, as ``timeit`` does) of the public API
  (``simulate(..., stop_on_capture=False, record=False)`` or ``simulate_batch(...)``): the
  per-call set-up (validating the scenario, building worlds, metrics) cancels out and is
  reported as ``setup s``. The generated large worlds time ``engine.step`` on copies of one
  built world instead (1 period, then P in one call), because at 100k-1M robots the
  set-up takes seconds and varies more than the periods cost; their ``setup s`` is one
  ``simulate`` end to end minus the periods. periods/s counts world-periods (a batch of W
  worlds running P periods does W·P); robot-periods/s multiplies by the robots.
- **Peak memory**: ``traced MB`` is tracemalloc's peak over one extra call (the long case for
  single worlds, shorter ones where noted: memory does not grow with the periods without
  recording); it sees Python objects and NumPy arrays, not Numba's allocations inside
  kernels. ``RSS MB`` is the
  child's ``resource.getrusage(RUSAGE_SELF).ru_maxrss`` at the end (the whole process:
  interpreter, NumPy, Numba and LLVM take about 150-200 MB of it before the case starts;
  ``RSS0`` is that figure).
- **Budget**: a large-world case whose estimated time (generation, the calls' set-up and
  the periods, extrapolated from the previous sizes with the exponent measured between them,
  or 2 (brute force) before two sizes are known) exceeds ``--budget`` seconds is skipped,
  and its periods are cut to fit when that is enough.

Figures depend on the machine: compare ratios measured in one run, not absolute times across
machines. ``docs/performance.md`` records the figures with the machine they came from.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import platform
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
MARK = "@@RESULT "
BRUTE_MAX = 8000        # --profile times the brute-force loops up to this many robots

# name: (kind, label, args). periods: P of the full pass, P of the quick pass.
CASES = {
    "compile": ("compile", "compile and start", {}),
    "sim1": ("single", "paper-sim1, 1 world", dict(scenario="paper-sim1", periods=(300, 150))),
    "sim2": ("single", "paper-sim2, 1 world", dict(scenario="paper-sim2", periods=(300, 150))),
    # with records (what `swarmhunt run` and a study with record = true do; issue 25)
    "sim1-records": ("single", "paper-sim1, 1 world, records",
                     dict(scenario="paper-sim1", periods=(3000, 600), record=True)),
    "sim2-records": ("single", "paper-sim2, 1 world, records",
                     dict(scenario="paper-sim2", periods=(3000, 600), record=True)),
    # the safety stage and the new controller (issues 21, 22)
    "sim1-bvc": ("single", "paper-sim1, 1 world, safety bvc",
                 dict(scenario="paper-sim1", periods=(300, 150), changes={"safety": "bvc"})),
    "sim2-bvc": ("single", "paper-sim2, 1 world, safety bvc",
                 dict(scenario="paper-sim2", periods=(300, 150), changes={"safety": "bvc"})),
    "sim1-svfplus": ("single", "paper-sim1, 1 world, svf-plus",
                     dict(scenario="paper-sim1", periods=(300, 150),
                          changes={"strategy": "svf-plus"})),
    "sim2-svfplus": ("single", "paper-sim2, 1 world, svf-plus",
                     dict(scenario="paper-sim2", periods=(300, 150),
                          changes={"strategy": "svf-plus"})),
    "batch-sim1": ("batch", "paper-sim1, 10,000 worlds, 2 cores",
                   dict(scenario="paper-sim1", worlds=10_000, parallel=True, periods=(300, 60))),
    "batch-sim1-1core": ("batch", "paper-sim1, 10,000 worlds, 1 core",
                         dict(scenario="paper-sim1", worlds=10_000, parallel=False,
                              periods=(300, 60))),
    "batch-sim1-1k-1core": ("batch", "paper-sim1, 1,000 worlds, 1 core",
                            dict(scenario="paper-sim1", worlds=1_000, parallel=False,
                                 periods=(300, 60))),
    "batch-sim1-bvc-1core": ("batch", "paper-sim1, 1,000 worlds, bvc, 1 core",
                             dict(scenario="paper-sim1", worlds=1_000, parallel=False,
                                  periods=(300, 60), changes={"safety": "bvc"})),
    "batch-sim1-1thread": ("batch", "paper-sim1, 10,000 worlds, prange 1 thr",
                           dict(scenario="paper-sim1", worlds=10_000, parallel=True, threads=1,
                                periods=(300, 60))),
    "batch-sim2": ("batch", "paper-sim2, 1,000 worlds, 2 cores",
                   dict(scenario="paper-sim2", worlds=1_000, parallel=True, periods=(300, 60))),
    "batch-sim2-1core": ("batch", "paper-sim2, 1,000 worlds, 1 core",
                         dict(scenario="paper-sim2", worlds=1_000, parallel=False,
                              periods=(300, 60))),
    "batch-sim2-1thread": ("batch", "paper-sim2, 1,000 worlds, prange 1 thr",
                           dict(scenario="paper-sim2", worlds=1_000, parallel=True, threads=1,
                                periods=(300, 60))),
    "setup-1m": ("setup", "1M robots from an array: set-up", dict(robots=1_000_000)),
    "viz": ("viz", "paper-sim1: plot and the GIF", dict(scenario="paper-sim1")),
    "n1k": ("large", "generated, 1,000 robots", dict(robots=1_000, periods=(50, 10))),
    "n10k": ("large", "generated, 10,000 robots", dict(robots=10_000, periods=(20, 5))),
    "n100k": ("large", "generated, 100,000 robots", dict(robots=100_000, periods=(10, 3))),
    "n1m": ("large", "generated, 1,000,000 robots", dict(robots=1_000_000, periods=(5, 2))),
}
TARGETS = {
    "sim1": ("periods/s", 50_000, "≥ 50,000 periods/s"),
    "batch-sim1-1core": ("robot-periods/s", 2_000_000, "≥ 2,000,000 robot-periods/s, 1 core"),
    "batch-sim1-1k-1core": ("robot-periods/s", 2_000_000,
                            "≥ 2,000,000 robot-periods/s, 1 core (30x VMAS, issue 25)"),
    "batch-sim1-1thread": ("robot-periods/s", 2_000_000,
                           "≥ 2,000,000 robot-periods/s, 1 core"),
    "batch-sim2-1core": ("robot-periods/s", 500_000, "≥ 500,000 robot-periods/s"),
    "batch-sim2-1thread": ("robot-periods/s", 500_000, "≥ 500,000 robot-periods/s"),
    "n100k": ("robot-periods/s", 1_000_000, "≥ 1,000,000 robot-periods/s"),
}


# --------------------------------------------------------------------------------------------
# child side: one case per process
# --------------------------------------------------------------------------------------------
def _rss_mb() -> float:
    import resource

    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0   # KiB on Linux


def _best(fn, repeat):
    """Best wall time of ``repeat`` calls, with the cyclic GC off during each (as timeit)."""
    import gc

    best = math.inf
    for _ in range(repeat):
        gc.collect()
        gc.disable()
        try:
            t0 = time.perf_counter()
            fn()
            best = min(best, time.perf_counter() - t0)
        finally:
            gc.enable()
    return best


def _traced_peak_mb(fn) -> float:
    import tracemalloc

    tracemalloc.start()
    try:
        fn()
        return tracemalloc.get_traced_memory()[1] / 2 ** 20
    finally:
        tracemalloc.stop()


def _simulate_fn(sc, periods, note, record=False):
    """simulate without recording (``record``: with) where the API has ``record``; else
    with recording."""
    import swarmhunt

    def call(p=periods):
        try:
            return swarmhunt.simulate(sc, periods=p, stop_on_capture=False, record=record)
        except TypeError:
            note.add("recording (simulate has no record=)")
            return swarmhunt.simulate(sc, periods=p, stop_on_capture=False)
    return call


def _rate(t_long, t_short, p_long, p_short):
    per = max(t_long - t_short, 1e-12) / (p_long - p_short)
    return per, max(t_short - per * p_short, 0.0)


def child_compile(args):
    """First call into the (empty) cache of this process, then the CLI start, warm."""
    out = {}
    t0 = time.perf_counter()
    import swarmhunt

    swarmhunt.simulate("paper-sim1", periods=2)
    out["first_sim1_s"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    swarmhunt.simulate("paper-sim2", periods=2)
    out["first_sim2_s"] = time.perf_counter() - t0
    if hasattr(swarmhunt, "simulate_batch"):
        # only the prange kernel here: see _serial_cache for why the serial one is apart
        t0 = time.perf_counter()
        swarmhunt.simulate_batch("paper-sim1", seeds=[0, 1], periods=2, parallel=True)
        swarmhunt.simulate_batch("paper-sim2", seeds=[0, 1], periods=2, parallel=True)
        out["first_batch_par_s"] = time.perf_counter() - t0
    out["rss0_mb"] = _rss_mb()
    return out


def child_single(args, spec):
    import swarmhunt

    note = set()
    sc = swarmhunt.load_scenario(spec["scenario"])
    if spec.get("changes"):
        sc = sc.with_changes(**spec["changes"])
    record = bool(spec.get("record"))
    t0 = time.perf_counter()
    _simulate_fn(sc, 2, note, record)()
    first = time.perf_counter() - t0
    rss0 = _rss_mb()
    p_long = spec["periods"][1 if args.quick else 0]
    p_short = 1
    call = _simulate_fn(sc, p_long, note, record)
    repeat = 3 if args.quick else 7
    t_long = _best(lambda: call(p_long), repeat)
    t_short = _best(lambda: call(p_short), repeat)
    per, setup = _rate(t_long, t_short, p_long, p_short)
    m = len(sc.robots)
    out = dict(worlds=1, robots=m, periods=p_long, step_s=per * p_long, per_period_s=per,
               periods_per_s=1 / per, robot_periods_per_s=m / per, setup_s=setup,
               first_call_s=first, rss0_mb=rss0)
    out["traced_mb"] = _traced_peak_mb(lambda: call(p_long))
    if spec["scenario"] == "paper-sim1" and not record and not spec.get("changes"):
        # the NumPy-only baseline, same process
        sys.path.insert(0, str(HERE))
        import baseline

        pb = p_long

        def base():
            w = baseline.BaselineWorld(sc)
            t = time.perf_counter()
            for _ in range(pb):
                w.step()
            return time.perf_counter() - t
        tb = min(base() for _ in range(2 if args.quick else 3))
        out["baseline_periods_per_s"] = pb / tb
        out["baseline_periods"] = pb
        out["ratio"] = out["periods_per_s"] / out["baseline_periods_per_s"]
        # the same world (seed, periods) through the prange kernel on one thread, in one
        # call as simulate makes it (simulate_batch calls in BATCH_CHUNK-period blocks): the
        # like-for-like partner of simulate's rate. A batch of many worlds runs each faster
        # (docs/performance.md, session 4: 100 copies of this seed 4.25 µs a world-period)
        import numba

        import swarmhunt.engine.batch as batch_mod

        numba.set_num_threads(1)
        batch_mod.BATCH_CHUNK = 10 ** 9

        def par(p):
            return swarmhunt.simulate_batch(sc, seeds=[sc.seed], periods=p, parallel=True,
                                            stop_on_capture=False)
        # interleaved, many calls each: a call is about 1 ms, and best-of-7 of each side in
        # turn swung the ratio from 0.84 to 1.00 between two passes on this shared machine
        best = {f: {p: math.inf for p in (p_long, p_short)} for f in (call, par)}
        for _ in range(20 if args.quick else 60):
            for f in (call, par):
                for p in (p_long, p_short):
                    best[f][p] = min(best[f][p], _best(lambda: f(p), 1))
        for f, key in ((call, "simulate"), (par, "prange1")):
            per_f, _ = _rate(best[f][p_long], best[f][p_short], p_long, p_short)
            out[f"{key}_same_world_robot_periods_per_s"] = m / per_f
    out["notes"] = sorted(note)
    out["rss_mb"] = _rss_mb()
    return out


def child_batch(args, spec):
    import swarmhunt

    if not hasattr(swarmhunt, "simulate_batch"):
        return dict(unavailable="n/a (simulate_batch not available)")
    if spec.get("threads"):              # the prange kernel on fewer threads
        import numba

        numba.set_num_threads(spec["threads"])
    sc = swarmhunt.load_scenario(spec["scenario"])
    if spec.get("changes"):
        sc = sc.with_changes(**spec["changes"])
    W, par = spec["worlds"], spec["parallel"]
    p_long = spec["periods"][1 if args.quick else 0]
    p_short = 1
    seeds = list(range(W))

    def call(p):
        return swarmhunt.simulate_batch(sc, seeds, periods=p, stop_on_capture=False,
                                        record=False, parallel=par)
    t0 = time.perf_counter()
    swarmhunt.simulate_batch(sc, seeds[:2], periods=2, stop_on_capture=False, record=False,
                             parallel=par)
    first = time.perf_counter() - t0
    rss0 = _rss_mb()
    call(1)                               # warm the allocator and page cache at full size
    repeat = 1 if args.quick else 2
    wp = {}

    cpu = {}

    def timed(p):
        t, c = time.perf_counter(), time.process_time()
        r = call(p)
        dt = time.perf_counter() - t
        cpu[p] = (time.process_time() - c) / dt
        wp[p] = sum(int(m["periods"]) for m in r.metrics)     # world-periods actually run
        return dt
    t_long = min(timed(p_long) for _ in range(repeat))
    t_short = min(timed(p_short) for _ in range(repeat))
    wp_long, wp_short = wp[p_long], wp[p_short]
    per_wp = (t_long - t_short) / max(wp_long - wp_short, 1)
    m = len(sc.robots)
    out = dict(worlds=W, robots=m, periods=p_long, step_s=per_wp * wp_long,
               per_period_s=per_wp * W, periods_per_s=1 / per_wp,
               robot_periods_per_s=m / per_wp, setup_s=max(t_short - per_wp * wp_short, 0.0),
               first_call_s=first, rss0_mb=rss0, parallel=par)
    out["traced_mb"] = _traced_peak_mb(lambda: call(p_short))
    out["rss_mb"] = _rss_mb()
    out["cpu_per_wall"] = cpu[p_long]
    out["notes"] = [f"traced over a {p_short}-period call",
                    f"CPU time / wall time of the long call: {cpu[p_long]:.2f}"]
    return out


def child_large(args, spec):
    """One generated world of N robots: ``simulate`` end to end once, and the stepping alone
    through ``engine.step`` on two copies of one world (1 period, then P in one call: the
    kernel's own per-call allocations cancel), so that the seconds of scenario validation
    and set-up at 1M robots do not blur the per-period figure."""
    import copy

    from swarmhunt.world.generate import generate_scenario

    note = set()
    n = spec["robots"]
    p_long = args.periods or spec["periods"][1 if args.quick else 0]
    t0 = time.perf_counter()
    sc = generate_scenario(n, seed=0, max_periods=max(p_long, 1))
    gen = time.perf_counter() - t0
    call = _simulate_fn(sc, p_long, note)
    t0 = time.perf_counter()
    call(1)          # load (or compile) this kind of world's kernel: each kind has its own
    first = time.perf_counter() - t0
    rss0 = _rss_mb()
    if "recording (simulate has no record=)" in note:                 # the fallback: fewer
        p_long = max(2, min(p_long, int(2e9 / (220 * n))))
    e2e = _best(lambda: call(p_long), 1)
    try:
        from swarmhunt.engine.loop import step
        from swarmhunt.engine.run import make_world

        res = sc.resolved()
        w0 = make_world(res, res.seed)
        wa, wb = copy.deepcopy(w0), copy.deepcopy(w0)
        t_short = _best(lambda: step(wa, 1, False, None), 1)
        t_long = _best(lambda: step(wb, p_long, False, None), 1)
        del w0, wa, wb
        method = "engine.step"
    except (ImportError, AttributeError, TypeError) as e:
        note.add(f"engine.step unusable ({type(e).__name__}): simulate(P) - simulate(1)")
        t_short = _best(lambda: call(1), 1)
        t_long = e2e
        method = "simulate difference"
    per, _ = _rate(t_long, t_short, p_long, 1)
    out = dict(worlds=1, robots=n, periods=p_long, step_s=per * p_long, per_period_s=per,
               periods_per_s=1 / per, robot_periods_per_s=n / per,
               setup_s=max(e2e - per * p_long, 0.0), end_to_end_s=e2e, generate_s=gen,
               first_call_s=first, rss0_mb=rss0, method=method)
    out["traced_mb"] = _traced_peak_mb(lambda: call(1))
    out["rss_mb"] = _rss_mb()
    out["notes"] = sorted(note | {"traced over a 1-period simulate call",
                                  f"stepping timed by {method}"})
    return out


def child_setup(args, spec):
    """Set-up of a world of N robots given as an array (issue 15): Scenario.from_arrays, its
    resolved copy (headings) and the engine's world, the best of 3; the kernels are not
    called."""
    import numpy as np

    from swarmhunt.engine.run import make_world
    from swarmhunt.world.scenario import Scenario

    n = spec["robots"]
    side = math.sqrt(4.0 * n)
    xy = np.random.default_rng(0).uniform(-side / 2, side / 2, (n, 2))
    best = math.inf
    for _ in range(3):
        t0 = time.perf_counter()
        sc = Scenario.from_arrays(xy, (0.0, 0.0), name="setup", max_periods=10)
        make_world(sc.resolved(), 0)
        best = min(best, time.perf_counter() - t0)
        del sc
    return dict(robots=n, world_setup_s=best, rss_mb=_rss_mb())


def child_viz(args, spec):
    """`swarmhunt plot` (every figure, PNG) and `swarmhunt animate` (GIF) of the reference run,
    timed in process after one warm-up figure (matplotlib's import and font cache apart)."""
    import swarmhunt
    from swarmhunt.viz.animate import animate
    from swarmhunt.viz.plotting import plot_all

    with tempfile.TemporaryDirectory() as d:
        run = swarmhunt.simulate(spec["scenario"])
        run.save(Path(d) / "r")
        t0 = time.perf_counter()
        plot_all(run, Path(d) / "r", ["png"])
        plot_s = time.perf_counter() - t0
        t0 = time.perf_counter()
        frames = animate(run, Path(d) / "r" / "a.gif")
        gif_s = time.perf_counter() - t0
    return dict(plot_s=plot_s, gif_s=gif_s, frames=frames, rss_mb=_rss_mb())


def child_main(args):
    kind, _, spec = CASES[args.child]
    fn = dict(compile=child_compile, single=child_single, batch=child_batch,
              large=child_large, setup=child_setup, viz=child_viz)[kind]
    out = fn(args) if kind == "compile" else fn(args, spec)
    print(MARK + json.dumps(out), flush=True)


# --------------------------------------------------------------------------------------------
# parent side: run the children, estimate, print
# --------------------------------------------------------------------------------------------
def _run_child(name, args, cache_dir, timeout, periods=None):
    cmd = [sys.executable, str(Path(__file__).resolve()), "--child", name]
    if args.quick:
        cmd.append("--quick")
    if periods:
        cmd += ["--periods", str(periods)]
    env = dict(os.environ, NUMBA_CACHE_DIR=str(cache_dir))
    t0 = time.perf_counter()
    try:
        p = subprocess.run(cmd, capture_output=True, text=True, env=env, timeout=timeout,
                           cwd=ROOT)
    except subprocess.TimeoutExpired:
        return dict(error=f"timed out after {timeout:.0f} s")
    wall = time.perf_counter() - t0
    for line in p.stdout.splitlines()[::-1]:
        if line.startswith(MARK):
            out = json.loads(line[len(MARK):])
            out["wall_s"] = wall
            return out
    tail = (p.stderr.strip().splitlines() or ["no output"])[-1]
    return dict(error=f"exit {p.returncode}: {tail[:150]}")


def _serial_cache(cache: Path) -> Path:
    """A copy of the cache without the batch kernel, for the one-core batch cases.

    ``engine.run_batch_serial`` and ``run_batch_parallel`` wrap the same Python function, and
    Numba's cache names an entry by the function (file, name, line) and its signature, not by
    ``parallel=``: both dispatchers share one cache entry, and whichever kernel was stored
    first is served to both (seen here: with the serial kernel stored first, parallel=True
    ran on one core). Separate cache directories give each case its own kernel until the
    engine gives the two kernels distinct functions.
    """
    import shutil

    ser = cache.with_name(cache.name + "-serial")
    if not ser.exists():
        shutil.copytree(cache, ser)
        for f in ser.rglob("*_batch_body*"):
            f.unlink()
    return ser


def _cli_start_s(cache_dir, repeat: int = 3) -> float | None:
    """Wall time of `swarmhunt run paper-sim1 --no-plots` (the best of ``repeat``; with an
    empty cache and repeat=1, the cold start)."""
    exe = Path(sys.executable).with_name("swarmhunt")
    cmd = [str(exe)] if exe.exists() else [sys.executable, "-m", "swarmhunt.cli.main"]
    env = dict(os.environ, NUMBA_CACHE_DIR=str(cache_dir),
               PYTHONPATH=os.pathsep.join([str(ROOT / "src"), os.environ.get("PYTHONPATH", "")]))
    best = math.inf
    with tempfile.TemporaryDirectory() as d:
        for i in range(repeat):
            t0 = time.perf_counter()
            p = subprocess.run(cmd + ["run", "paper-sim1", "--no-plots",
                                      "--out", str(Path(d) / f"r{i}")],
                               capture_output=True, text=True, env=env, cwd=ROOT)
            if p.returncode != 0:
                return None
            best = min(best, time.perf_counter() - t0)
    return best


def _estimate(name, spec, done, quick):
    """(estimated seconds, periods) for a large case from the sizes already measured."""
    known = sorted((r["robots"], r) for r in done if "per_period_s" in r and r.get("large"))
    if not known:
        return None, None
    n = spec["robots"]
    n1, r1 = known[-1]
    alpha = 2.0
    if len(known) >= 2:
        n0, r0 = known[-2]
        alpha = math.log(r1["per_period_s"] / r0["per_period_s"]) / math.log(n1 / n0)
        alpha = min(2.0, max(1.0, alpha))
    scale = n / n1
    per = r1["per_period_s"] * scale ** alpha
    fixed = (r1.get("generate_s", 0) + 5 * r1["setup_s"]) * scale + 10.0   # + start, load
    p = spec["periods"][1 if quick else 0]
    return fixed + (p + 3) * per, (fixed, per, p)


def _fmt_rate(x):
    if x is None:
        return "-"
    if x >= 1e6:
        return f"{x / 1e6:.2f}M"
    if x >= 1e3:
        return f"{x / 1e3:.1f}k"
    return f"{x:.1f}"


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true", help="a short pass (fewer periods)")
    ap.add_argument("--cases", default="", help="comma-separated case names or prefixes: "
                    + ", ".join(CASES))
    ap.add_argument("--budget", type=float, default=None,
                    help="skip a large-world case estimated to take longer (s; default 180, "
                         "quick 45)")
    ap.add_argument("--json", type=Path, default=None, help="also write the results here")
    ap.add_argument("--profile", action="store_true",
                    help="time per period against N (250-2000 robots) and where it goes")
    ap.add_argument("--sizes", default=None,
                    help="--profile: comma-separated robot counts (default 250,500,1000,2000,4000)")
    ap.add_argument("--child", default=None, help=argparse.SUPPRESS)
    ap.add_argument("--periods", type=int, default=None, help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.child:
        return child_main(args)
    if args.profile:
        return profile(args)
    budget = args.budget if args.budget is not None else (45.0 if args.quick else 180.0)
    wanted = [c.strip() for c in args.cases.split(",") if c.strip()]
    names = [n for n in CASES if not wanted or any(n == w or n.startswith(w) for w in wanted)]
    cache = Path(tempfile.mkdtemp(prefix="swarmhunt-suite-cache-"))
    import numba
    import numpy

    cpu = platform.processor() or platform.machine()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    print(f"machine: {cpu}, {os.cpu_count()} cpus; python {platform.python_version()}, "
          f"numpy {numpy.__version__}, numba {numba.__version__}"
          f"{' (quick pass)' if args.quick else ''}; budget {budget:.0f} s per large case")
    try:
        head = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True,
                              text=True, cwd=ROOT).stdout.strip()
        dirty = subprocess.run(["git", "status", "--short", "--untracked-files=no", "src"],
                               capture_output=True, text=True, cwd=ROOT).stdout.split()[1::2]
        if head:
            print(f"code: {head}" + (f" + uncommitted changes to {', '.join(dirty)}" if dirty
                                     else ""))
    except OSError:
        pass
    results = {}
    cold = None
    if "compile" in names:                 # the CLI's cold start, into the empty cache
        cold = _cli_start_s(cache, repeat=1)
        print(f"  cold `swarmhunt run paper-sim1 --no-plots`: {cold:.1f} s" if cold else
              "  cold CLI start failed", flush=True)
    if "compile" not in names:             # the others still need a compiled cache
        _run_child("compile", args, cache, 900)
    for name in names:
        kind, label, spec = CASES[name]
        if kind == "large":
            est, detail = _estimate(name, spec, list(results.values()), args.quick)
            periods = None
            if est is not None and est > budget:
                fixed, per, p = detail
                fit = int((budget - fixed) / per) - 3 if per > 0 else 0
                if fit >= 2:
                    periods = fit
                else:
                    results[name] = dict(label=label, skipped=f"skipped: estimated {est:.0f} s "
                                         f"> budget {budget:.0f} s", robots=spec["robots"])
                    print(f"  {name}: {results[name]['skipped']}", flush=True)
                    continue
            r = _run_child(name, args, cache, timeout=max(3 * budget, 300), periods=periods)
            r["large"] = True
        else:
            serial = kind == "batch" and not spec["parallel"]
            r = _run_child(name, args, _serial_cache(cache) if serial else cache, timeout=1800)
        r["label"] = label
        if name == "compile" and "error" not in r:
            r["cli_start_s"] = _cli_start_s(cache)
            r["cli_cold_s"] = cold
        results[name] = r
        if os.name == "posix":
            r["load"] = os.getloadavg()[0]
        print(f"  {name}: done in {r.get('wall_s', 0):.1f} s"
              + (f" ({r['error']})" if "error" in r else ""), flush=True)
    print_table(results)
    if args.json:
        args.json.write_text(json.dumps(results, indent=1))


def print_table(results):
    c = results.get("compile")
    if c and "error" not in c:
        print("\ncompile (first call into an empty Numba cache, incl. import and 2 periods):")
        print(f"  paper-sim1 {c['first_sim1_s']:.1f} s, then paper-sim2 (obstacle kernels) "
              f"{c['first_sim2_s']:.1f} s"
              + (f", batch kernel (prange) {c['first_batch_par_s']:.1f} s"
                 if "first_batch_par_s" in c else ""))
        if c.get("cli_start_s") is not None:
            print(f"  `swarmhunt run paper-sim1 --no-plots`, cache warm: "
                  f"{c['cli_start_s']:.2f} s wall; cold: "
                  + (f"{c['cli_cold_s']:.1f} s" if c.get("cli_cold_s") else "-"))
    elif c:
        print(f"\ncompile: {c['error']}")
    head = (f"{'case':<38}{'periods':>8}{'periods/s':>11}{'robot-per/s':>13}{'setup s':>9}"
            f"{'1st s':>7}{'traced MB':>10}{'RSS MB':>8}{'RSS0':>6}")
    print("\n" + head)
    print("-" * len(head))
    for name, r in results.items():
        if name == "compile":
            continue
        label = r.get("label", name)
        if name in ("setup-1m", "viz") and "error" not in r:
            print(f"{label:<38}  " + (f"{r['world_setup_s']:.2f} s" if name == "setup-1m" else
                                     f"plot {r['plot_s']:.1f} s, GIF of {r['frames']} frames "
                                     f"{r['gif_s']:.1f} s") + f"  (load {r.get('load', 0):.1f})")
            continue
        if "skipped" in r or "error" in r or "unavailable" in r:
            print(f"{label:<38}  {r.get('skipped') or r.get('unavailable') or r['error']}")
            continue
        print(f"{label:<38}{r['periods']:>8}{_fmt_rate(r['periods_per_s']):>11}"
              f"{_fmt_rate(r['robot_periods_per_s']):>13}{r['setup_s']:>9.3f}"
              f"{r['first_call_s']:>7.1f}{r['traced_mb']:>10.1f}{r['rss_mb']:>8.0f}"
              f"{r['rss0_mb']:>6.0f}")
        if "baseline_periods_per_s" in r:
            print(f"{'  NumPy per-robot baseline, same process':<38}{r['baseline_periods']:>8}"
                  f"{_fmt_rate(r['baseline_periods_per_s']):>11}"
                  f"{_fmt_rate(r['baseline_periods_per_s'] * r['robots']):>13}"
                  f"   -> engine / baseline = {r['ratio']:.0f}x (target ≥ 100x)")
        if "generate_s" in r:
            print(f"{'':<38}  ({r['per_period_s'] * 1e3:.2f} ms per period; generating the "
                  f"scenario {r['generate_s']:.1f} s; simulate() end to end "
                  f"{r.get('end_to_end_s', math.nan):.1f} s)")
        for note in r.get("notes", []):
            if note.startswith("recording") or note.startswith("CPU"):
                print(f"{'':<38}  note: {note}")
    lines = []
    for name, (col, goal, text) in TARGETS.items():
        r = results.get(name)
        if not r or "periods_per_s" not in r:
            continue
        v = r["periods_per_s"] if col == "periods/s" else r["robot_periods_per_s"]
        lines.append(f"  {name}: {_fmt_rate(v)} {col} — target {text}: "
                     f"{'met' if v >= goal else 'not met'}")
    for one in ("batch-sim1-1core", "batch-sim1-1thread"):
        a, b = results.get("batch-sim1"), results.get(one)
        if a and b and "robot_periods_per_s" in a and "robot_periods_per_s" in b:
            s = a["robot_periods_per_s"] / b["robot_periods_per_s"]
            lines.append(f"  batch-sim1: 2 cores / {one[11:]} = {s:.2f}x — target ≥ 1.6x: "
                         f"{'met' if s >= 1.6 else 'not met'}")
    k, mm = results.get("n1k"), results.get("n1m")
    if k and mm and "per_period_s" in k and "per_period_s" in mm:
        s = (mm["per_period_s"] / mm["robots"]) / (k["per_period_s"] / k["robots"])
        lines.append(f"  cost per robot-period, 1M / 1k = {s:.2f}x — target ≤ 2x: "
                     f"{'met' if s <= 2 else 'not met'}")
    for base, other, goal in (("sim1", "sim1-records", 0.8), ("sim2", "sim2-records", 0.8),
                              ("batch-sim1-1k-1core", "batch-sim1-1core", 1.0),
                              ("sim1", "sim1-bvc", None), ("sim2", "sim2-bvc", None),
                              ("sim1", "sim1-svfplus", None), ("sim2", "sim2-svfplus", None),
                              ("batch-sim1-1k-1core", "batch-sim1-bvc-1core", None)):
        a, b = results.get(base), results.get(other)
        if a and b and "robot_periods_per_s" in a and "robot_periods_per_s" in b:
            s = b["robot_periods_per_s"] / a["robot_periods_per_s"]
            lines.append(f"  {other} / {base}, robot-periods/s = {s:.2f}x"
                         + (f" — target ≥ {goal}x: {'met' if s >= goal else 'not met'}"
                            if goal else " (the cost, stated)"))
    r = results.get("sim1")
    if r and "ratio" in r:
        lines.append(f"  engine / NumPy baseline on paper-sim1 = {r['ratio']:.0f}x — target "
                     f"≥ 100x: {'met' if r['ratio'] >= 100 else 'not met'}")
    def target(text, value, ok, fmt):
        lines.append(f"  {text} = {fmt.format(value)}: {'met' if ok else 'not met'}")

    if c and c.get("cli_cold_s"):
        target("cold `swarmhunt run paper-sim1 --no-plots` ≤ 12 s", c["cli_cold_s"],
               c["cli_cold_s"] <= 12, "{:.1f} s")
    if c and c.get("cli_start_s"):
        target("warm `swarmhunt run paper-sim1 --no-plots` ≤ 1.0 s", c["cli_start_s"],
               c["cli_start_s"] <= 1.0, "{:.2f} s")
    r1, r2 = results.get("batch-sim1-1core"), results.get("batch-sim1-1thread")
    if r1 and r2 and "robot_periods_per_s" in r1 and "robot_periods_per_s" in r2:
        s = r1["robot_periods_per_s"] / r2["robot_periods_per_s"]
        target("serial batch / prange 1 thread (paper-sim1) ≥ 0.95x", s, s >= 0.95, "{:.2f}x")
    r0 = results.get("sim1")
    if r0 and "prange1_same_world_robot_periods_per_s" in r0:
        s = (r0["simulate_same_world_robot_periods_per_s"]
             / r0["prange1_same_world_robot_periods_per_s"])
        target("single-world simulate / prange 1 thread, the same world, robot-periods/s "
               "≥ 0.95x", s, s >= 0.95, "{:.2f}x")
    if r0 and r2 and "robot_periods_per_s" in r0 and "robot_periods_per_s" in r2:
        s = r0["robot_periods_per_s"] / r2["robot_periods_per_s"]
        lines.append(f"  (one world by simulate / a world of the 10,000-world prange batch: "
                     f"{s:.2f}x: other worlds, and each side timed best of 7 in turn)")
    r = results.get("setup-1m")
    if r and "world_setup_s" in r:
        target("set-up of a 1M-robot world ≤ 2 s", r["world_setup_s"], r["world_setup_s"] <= 2,
               "{:.2f} s")
    r = results.get("viz")
    if r and "gif_s" in r:
        target(f"GIF of the reference run ({r['frames']} frames) ≤ 20 s", r["gif_s"],
               r["gif_s"] <= 20, "{:.1f} s")
        target("plot (every figure) ≤ 4 s", r["plot_s"], r["plot_s"] <= 4, "{:.1f} s")
    if lines:
        print("\ntargets (docs/performance.md; issues 6 and 15):")
        print("\n".join(lines))
    print("\nperiods/s: world-periods per second of stepping (set-up excluded, see the module "
          "docstring); traced MB: tracemalloc peak (Python and NumPy, not Numba's kernel "
          "allocations); RSS MB: ru_maxrss of the case's process; RSS0: the same before the "
          "case (interpreter, NumPy, Numba, LLVM).")


# --------------------------------------------------------------------------------------------
# --profile: time per period against N, and where it goes
# --------------------------------------------------------------------------------------------
def profile(args):
    """Time per period for 250..2000 robots (generated), split into sensing, the exact
    in-period robot distances, and the rest, with njit loops over the engine's own kernels."""
    import numpy as np
    from numba import njit

    import swarmhunt
    from swarmhunt.world.generate import generate_scenario

    try:
        from swarmhunt.model.motion import min_distance_in_period, travel
        from swarmhunt.model.sensing import nearest_two
    except ImportError as e:              # the engine's internals moved
        print(f"profile: n/a ({e})")
        return

    @njit
    def sense_all(pose, pts, pts_kind, s_r, nbr, nbr_dist):
        for j in range(pose.shape[0]):
            nearest_two(j, pose, pts, pts_kind, s_r, nbr, nbr_dist)

    @njit
    def pairs_all(pose, plan, gamma, a_m, radius):
        m = pose.shape[0]
        best = math.inf
        s = np.empty(m)
        for i in range(m):
            s[i] = travel(gamma - plan[i, 1], plan[i, 2], a_m)
        for i in range(m):
            for j in range(i + 1, m):
                d0 = math.sqrt((pose[i, 0] - pose[j, 0]) ** 2 + (pose[i, 1] - pose[j, 1]) ** 2)
                if d0 < best:
                    best = d0
                if d0 - s[i] - s[j] < max(best, 2.0 * radius):
                    d = min_distance_in_period((pose[i, 0], pose[i, 1], pose[i, 2], plan[i]),
                                               (pose[j, 0], pose[j, 1], pose[j, 2], plan[j]),
                                               gamma, a_m)
                    if d < best:
                        best = d
        return best

    sizes = ([int(x) for x in args.sizes.split(",")] if args.sizes else
             [250, 500, 1000, 2000] + ([] if args.quick else [4000]))
    import swarmhunt.model.sensing as sensing
    brute = not hasattr(sensing, "build_grid")     # the engine still searches all pairs
    if not brute:
        print("the engine has the neighbour grid: the sensing and pair columns time the "
              "brute-force loops (what the engine did before the grid), for comparison only")
    print(f"{'robots':>7}{'ms/period':>11}{'µs/robot-period':>17}{'sensing ms':>12}"
          f"{'pair dist ms':>14}{'rest ms':>9}")
    prev, prev_n = None, None
    for n in sizes:
        sc = generate_scenario(n, seed=0, max_periods=30)
        p_long, p_short = (21, 1) if n <= 20_000 else (6, 1)

        note = set()
        call = _simulate_fn(sc, p_long, note)
        call(1)
        rep = 2 if n <= 20_000 else 1
        t_long = _best(lambda: call(p_long), rep)
        t_short = _best(lambda: call(p_short), rep)
        per, _ = _rate(t_long, t_short, p_long, p_short)
        if n > BRUTE_MAX:
            print(f"{n:>7}{per * 1e3:>11.2f}{per / n * 1e6:>17.2f}{'-':>12}{'-':>14}{'-':>9}"
                  + (f"   x{per / prev:.2f} for {n / prev_n:g}x robots" if prev else ""))
            prev, prev_n = per, n
            continue
        run = swarmhunt.simulate(sc, periods=2, stop_on_capture=False)   # recorded poses/plans
        pose = np.ascontiguousarray(run.robot_pose[1])
        plan = np.ascontiguousarray(run.plan[1][:, :3])
        P = sc.model_params
        pts = np.zeros((0, 2))
        kinds = np.zeros(0, np.int64)
        nbr = np.empty((n, 2), np.int64)
        nd = np.empty((n, 2))
        t_sense = t_pair = math.nan
        if n <= BRUTE_MAX:              # the brute-force loops are O(N²): small N only
            try:
                sense_all(pose, pts, kinds, P.robot_sensing_radius, nbr, nd)
                t_sense = _best(lambda: sense_all(pose, pts, kinds, P.robot_sensing_radius,
                                                  nbr, nd), 3)
            except Exception:           # noqa: BLE001 - signature changed under the grid work
                pass
            pairs_all(pose, plan, sc.control_period, P.robot_max_accel, P.robot_radius)
            t_pair = _best(lambda: pairs_all(pose, plan, sc.control_period,
                                             P.robot_max_accel, P.robot_radius), 3)
        rest = f"{(per - t_sense - t_pair) * 1e3:>9.2f}" if brute else f"{'-':>9}"
        print(f"{n:>7}{per * 1e3:>11.2f}{per / n * 1e6:>17.2f}{t_sense * 1e3:>12.2f}"
              f"{t_pair * 1e3:>14.2f}{rest}"
              + (f"   x{per / prev:.2f} for {n / prev_n:g}x robots" if prev else "")
              + ("   (recording)" if note else ""))
        prev, prev_n = per, n
    print("sensing: nearest_two for every robot (brute force over all objects); pair dist: "
          "the exact in-period minimum robot-robot distance loop over all pairs (with its "
          "pruning); rest: SVF terms, decisions, plans, moves, the prey, metrics.")


if __name__ == "__main__":
    main()
