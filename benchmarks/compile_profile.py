"""What a cold first run compiles, function by function (issue 15, item 1).

    NUMBA_CACHE_DIR=$(mktemp -d) python benchmarks/compile_profile.py [SCENARIO] [--top N]

Run it with an empty kernel cache (the command above). Records Numba's compile events
(``numba.core.event``) during import and a first 2-period ``simulate`` and prints the wall
time, the number of functions and compilations (a function compiled for several signatures
counts once per signature), and each function's exclusive compile time (its callees' time
subtracted), largest first, then the totals per module. With a warm cache it prints nothing
compiled.
"""

from __future__ import annotations

import argparse
import collections
import time

from numba.core import event


class _Listener(event.Listener):
    def __init__(self):
        self.stack, self.times, self.counts = [], collections.Counter(), collections.Counter()

    def on_start(self, ev):
        self.stack.append([time.perf_counter(), 0.0])

    def on_end(self, ev):
        t, child = self.stack.pop()
        dt = time.perf_counter() - t
        if self.stack:
            self.stack[-1][1] += dt
        f = ev.data["dispatcher"].py_func
        name = f"{f.__module__.replace('swarmhunt.', '')}.{f.__qualname__}"
        self.times[name] += dt - child
        self.counts[name] += 1


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("scenario", nargs="?", default="paper-sim1")
    ap.add_argument("--top", type=int, default=25)
    args = ap.parse_args()
    lis = _Listener()
    event.register("numba:compile", lis)
    t0 = time.perf_counter()
    from swarmhunt.engine.run import simulate
    t1 = time.perf_counter()
    simulate(args.scenario, periods=2)
    t2 = time.perf_counter()
    print(f"import {t1 - t0:.1f} s, first simulate {t2 - t1:.1f} s; functions compiled: "
          f"{len(lis.counts)}, compilations: {sum(lis.counts.values())}, exclusive total "
          f"{sum(lis.times.values()):.1f} s")
    for name, t in lis.times.most_common(args.top):
        print(f"{t:7.2f} s  x{lis.counts[name]}  {name}")
    groups = collections.Counter()
    for name, t in lis.times.items():
        parts = name.split(".")
        groups["numba (library code)" if parts[0] == "numba" else ".".join(parts[:2])] += t
    print("per module:", ", ".join(f"{k} {v:.2f} s" for k, v in groups.most_common()))


if __name__ == "__main__":
    main()
