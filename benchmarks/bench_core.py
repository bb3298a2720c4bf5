"""Core engine benchmark: periods/s and robot-periods/s, compile time reported separately.

Run: ``python benchmarks/bench_core.py`` (add ``--quick`` for a short pass). Figures depend on
the machine; compare ratios measured in one run, never absolute times across machines.
"""

from __future__ import annotations

import argparse
import os
import platform
import tempfile
import time

import numpy as np


def _timed(fn, repeat):
    best = float("inf")
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def synthetic(n, seed=0):
    """n robots at random in a disc of radius sqrt(n) * 1.5 around a prey at the origin."""
    from swarmhunt import load_scenario

    rng = np.random.default_rng(seed)
    r = 1.5 * np.sqrt(n) * np.sqrt(rng.uniform(0, 1, n)) + 10.0
    a = rng.uniform(-np.pi, np.pi, n)
    robots = [dict(x=float(x), y=float(y)) for x, y in zip(r * np.cos(a), r * np.sin(a))]
    return load_scenario("paper-sim1").with_changes(
        name=f"synthetic-{n}", robots=robots, prey=dict(x=0.0, y=0.0))


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--quick", action="store_true", help="fewer periods and repeats")
    args = ap.parse_args()
    os.environ.setdefault("NUMBA_CACHE_DIR", tempfile.mkdtemp(prefix="swarmhunt-bench-"))
    from swarmhunt import simulate

    t0 = time.perf_counter()
    simulate("paper-sim1", periods=2)
    compile_s = time.perf_counter() - t0
    print(f"machine: {platform.machine()} {platform.processor() or ''} "
          f"{os.cpu_count()} cpus, python {platform.python_version()}")
    print(f"first call (Numba compile into an empty cache + run): {compile_s:.2f} s")
    periods = 100 if args.quick else 400
    repeat = 2 if args.quick else 5
    print(f"{'case':<28}{'periods':>9}{'s (best)':>11}{'periods/s':>12}{'robot-periods/s':>17}")
    cases = [("paper-sim1 (12 robots)", "paper-sim1", periods),
             ("synthetic 1,000 robots", synthetic(1000), 10 if args.quick else 40)]
    for label, sc, n in cases:
        m = 12 if isinstance(sc, str) else len(sc.robots)
        dt = _timed(lambda: simulate(sc, periods=n, stop_on_capture=False), repeat)
        print(f"{label:<28}{n:>9}{dt:>11.4f}{n / dt:>12.0f}{n * m / dt:>17.0f}")
    print("(times include recording every period and computing metrics)")


if __name__ == "__main__":
    main()
