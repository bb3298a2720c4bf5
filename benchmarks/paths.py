"""The three ways a world is stepped, side by side on one core (issue 15, item 3).

    python benchmarks/paths.py [SCENARIO] [WORLDS] [PERIODS]

Builds WORLDS worlds of SCENARIO (default paper-sim1, 2,000 worlds, 300 periods) and times, in
one process and interleaved, best of 3: the serial batch kernel (``run_batch_serial``, also the
path of ``simulate``: a batch of one), the prange kernel on one thread, and ``run_world``
called from Python once per world. Prints robot-periods/s and the serial / prange ratio
(target ≥ 0.95). Compare only figures from one run: the machine is shared.
"""

from __future__ import annotations

import sys
import time

import numba

numba.set_num_threads(1)

from swarmhunt.engine import batch as B  # noqa: E402
from swarmhunt.engine.loop import (  # noqa: E402
    EMPTY_RECORD, call_kernel, control, run_batch_parallel, run_batch_serial, run_world,
    switches,
)
from swarmhunt.engine.run import make_world  # noqa: E402
from swarmhunt.engine.state import Config, WorldState  # noqa: E402


def main(name="paper-sim1", worlds=2000, periods=300):
    base = B.resolve_scenario(name, None, periods)
    ctl = control(periods, False)

    def build():
        ws = [make_world(base.with_changes(seed=s), s, 64) for s in range(worlds)]
        st = B.stack([w.state for w in ws], WorldState)
        cfg = B.stack([w.config for w in ws], Config)
        m = len(base.robots)
        return st, ws[0].geometry, cfg, switches(cfg.sid, ws[0].obstacles.count, False, m,
                                                 m + len(ws[0].geometry.pts_body))

    def timed(kernel):
        def run():
            st, g, cfg, sw = build()
            t = time.perf_counter()
            if kernel is None:
                for w in range(worlds):
                    run_world(w, st, g, cfg, EMPTY_RECORD, ctl, *sw)
            else:
                call_kernel(kernel, st, g, cfg, EMPTY_RECORD, ctl, *sw)
            return time.perf_counter() - t
        return run

    cases = {"serial batch kernel (and simulate)": timed(run_batch_serial),
             "prange kernel, 1 thread": timed(run_batch_parallel),
             "run_world from Python": timed(None)}
    for f in cases.values():                 # compile / load, not timed
        f()
    best = {k: min(f() for _ in range(3)) for k, f in cases.items()}
    n = worlds * periods * len(base.robots)
    for k, t in best.items():
        print(f"{k:36s} {t:7.3f} s  {n / t / 1e6:5.2f}M robot-periods/s")
    ratio = best["prange kernel, 1 thread"] / best["serial batch kernel (and simulate)"]
    print(f"serial / prange 1 thread = {ratio:.2f} (target ≥ 0.95)")


if __name__ == "__main__":
    a = sys.argv[1:]
    main(a[0] if a else "paper-sim1", int(a[1]) if len(a) > 1 else 2000,
         int(a[2]) if len(a) > 2 else 300)
