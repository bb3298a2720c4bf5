"""The hard-cases study (issue 22) measured per seed, for docs/svf-plus.md "Harder cases":
every episode's outcome into a CSV (one row per case, strategy and seed) and a summary table
(markdown) on stdout. Settings as the study's (stop_on_capture false, every period recorded,
each scenario's own period limit, no safety layer). One process, serial kernel; run it under
``nice``:

    nice -n 10 python benchmarks/hard_cases_measure.py --seeds 100 \
        --strategies svf,svf-plus,lp-rule,encirclement --out docs/comparison/hard-cases-seeds.csv
    python benchmarks/hard_cases_measure.py --from-csv docs/comparison/hard-cases-seeds.csv

Success is the paper's termination test (Fig 4), except on hard-m100, where no ring holds
the 100 robots and success is the enclosure test (docs/svf-plus.md "Capture test") for every
strategy. Periods of an episode that never succeeds count as limit + 1 (censored) in the
median and the worst seed.
"""

import argparse
import csv
import math
import time
from pathlib import Path

import numpy as np

from swarmhunt import simulate_batch

CASES = ["hard-narrow", "hard-rotating", "hard-m100", "hard-clutter", "hard-fast-prey",
         "hard-far"]
ENCLOSURE_CASES = {"hard-m100"}
COLUMNS = ["case", "strategy", "seed", "period_limit", "success_test", "success",
           "success_period", "captured", "capture_period", "enclosed", "enclosure_period",
           "robot_collisions", "obstacle_collisions", "deadlocked_robots", "on_ring_max",
           "path_length_mean", "rotation_total", "min_robot_distance",
           "min_obstacle_clearance"]


def episode_row(case, strategy, m):
    """One CSV row: the episode's success by the case's test, and its raw metrics."""
    test = "enclosure" if case in ENCLOSURE_CASES else "capture"
    period = m["enclosure_period"] if test == "enclosure" else m["capture_period"]
    row = {"case": case, "strategy": strategy, "seed": m["seed"], "period_limit": m["periods"],
           "success_test": test, "success": period is not None, "success_period": period}
    for k in COLUMNS[7:]:
        v = m.get(k)
        row[k] = round(v, 4) if isinstance(v, float) else v
    return row


def wilson_low(k, n, z=1.959964):
    """Lower end of the Wilson 95% interval of k successes in n."""
    p = k / n
    centre = p + z * z / (2 * n)
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n))
    return (centre - half) / (1 + z * z / n)


def read_csv(path):
    """The rows of a CSV this script wrote, with their types back."""
    out = []
    with open(path, newline="") as fh:
        for r in csv.DictReader(fh):
            for k in ("seed", "period_limit", "robot_collisions", "obstacle_collisions",
                      "deadlocked_robots", "on_ring_max"):
                r[k] = int(r[k])
            for k in ("success", "captured", "enclosed"):
                r[k] = r[k] == "True"
            for k in ("success_period", "capture_period", "enclosure_period"):
                r[k] = int(r[k]) if r[k] else None
            for k in ("path_length_mean", "rotation_total"):
                r[k] = float(r[k])
            out.append(r)
    return out


def summary_line(case, strategy, rows):
    limit = rows[0]["period_limit"]
    p = np.array([r["success_period"] if r["success"] else limit + 1 for r in rows])
    fmt = lambda v: f"> {limit}" if v > limit else f"{v:.0f}"
    worst = int(np.argmax(p))
    failed = [r["seed"] for r in rows if not r["success"]]
    mean = lambda k: np.mean([r[k] for r in rows])
    contact = [r["seed"] for r in rows if r["robot_collisions"] or r["obstacle_collisions"]]
    ok = len(rows) - len(failed)
    shown = ", ".join(map(str, failed)) if len(failed) <= 12 else f"{len(failed)} seeds"
    return (f"| {case} | {strategy} | {len(rows)} | {rows[0]['success_test']} | "
            f"{ok / len(rows):.2f} ({wilson_low(ok, len(rows)):.2f}) | "
            f"{np.mean([r['enclosed'] for r in rows]):.2f} | {fmt(np.median(p))} | "
            f"{fmt(p[worst])} (seed {rows[worst]['seed']}) | "
            f"{mean('robot_collisions'):.2f} / {mean('obstacle_collisions'):.2f} | "
            f"{len(contact)} | {mean('deadlocked_robots'):.2f} | "
            f"{mean('path_length_mean'):.1f} | {mean('rotation_total'):.0f} | "
            f"{shown or '-'} |")


def print_summary(rows):
    print("| case | strategy | n | test | success (Wilson 95% low) | enclosed | median period | "
          "worst (seed) | robot / obstacle contacts per episode | episodes with a contact | "
          "deadlocked | path L | rotation rad | failed seeds |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    groups = {}
    for r in rows:
        groups.setdefault((r["case"], r["strategy"]), []).append(r)
    for (case, strategy), got in groups.items():
        print(summary_line(case, strategy, got))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--seeds", type=int, default=10)
    ap.add_argument("--first", type=int, default=0, help="first seed")
    ap.add_argument("--cases", default=",".join(CASES))
    ap.add_argument("--strategies", default="svf,svf-plus,lp-rule")
    ap.add_argument("--out", default="hard-cases-seeds.csv", help="per-seed CSV")
    ap.add_argument("--safety", default="none", help="safety stage of every episode (e.g. bvc)")
    ap.add_argument("--from-csv", help="print the summary of a CSV this script wrote; run nothing")
    ap.add_argument("--chunk", type=int, default=25,
                    help="seeds per simulate_batch call (bounds the recorded arrays' memory)")
    a = ap.parse_args()
    if a.from_csv:
        print_summary(read_csv(a.from_csv))
        return
    seeds = list(range(a.first, a.first + a.seeds))
    rows = []
    t_all = time.time()
    for case in a.cases.split(","):
        for strategy in a.strategies.split(","):
            t0 = time.time()
            got = []
            for i in range(0, len(seeds), a.chunk):
                part = seeds[i:i + a.chunk]
                b = simulate_batch(case, part, stop_on_capture=False, record=True,
                                   strategies=[strategy] * len(part),
                                   safety=[a.safety] * len(part), parallel=False)
                got += [episode_row(case, strategy, m) for m in b.metrics]
            rows += got
            print(f"{case} {strategy}: {time.time() - t0:.0f} s", flush=True)
    out = Path(a.out)
    with out.open("w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=COLUMNS)
        w.writeheader()
        w.writerows(rows)
    print()
    print_summary(rows)
    print(f"\n({time.time() - t_all:.0f} s, seeds {seeds[0]}..{seeds[-1]}, per-seed rows in "
          f"{out})")


if __name__ == "__main__":
    main()
