"""svf-plus measurements for docs/svf-plus.md (issue 22): per case and variant, the capture
rate (paper's termination test), median and worst capture period (censored at limit + 1),
enclosure rate, contacts, deadlocked robots, safety cuts, path length and rotation, over
seeds 0..N-1, with the study's settings (paper-sec6: stop_on_capture false, every period
recorded). One process, run it under ``nice``:

    nice -n 10 python benchmarks/svf_plus_measure.py --seeds 20 --safety bvc
    nice -n 10 python benchmarks/svf_plus_measure.py --seeds 10 --ablation \
        --cases sec6-m3,paper-sim1,sec6-m28,sec6-sim2-static
"""

import argparse
import time

import numpy as np

from swarmhunt import simulate_batch

CASES = ["paper-sim1", "sec6-collinear", "sec6-m3", "sec6-m4", "paper-sim2",
         "sec6-sim2-static", "sec6-m16", "sec6-m22", "sec6-m28"]
MECHANISMS = ["bearing_spacing", "outer_ring", "tangent_follow", "guard", "dead_reckoning"]


def row(case, label, ms):
    limit = ms[0]["periods"]
    cp = np.array([m["capture_period"] if m["capture_period"] is not None else limit + 1
                   for m in ms])
    caught = cp <= limit
    worst = int(cp.max())
    med = float(np.median(cp))
    fmt = lambda v: f"> {limit}" if v > limit else f"{v:.0f}"   # noqa: E731
    return (f"| {case} | {label} | {len(ms)} | {caught.mean():.2f} | {fmt(med)} | "
            f"{fmt(worst)} (seed {ms[int(np.argmax(cp))]['seed']}) | "
            f"{np.mean([m['enclosed'] for m in ms]):.2f} | "
            f"{np.mean([m['robot_collisions'] for m in ms]):.2f} | "
            f"{np.mean([m['obstacle_collisions'] for m in ms]):.2f} | "
            f"{np.mean([m['deadlocked_robots'] for m in ms]):.2f} | "
            f"{np.mean([m['safety_cuts'] for m in ms]):.0f} | "
            f"{np.mean([m['path_length_mean'] for m in ms]):.1f} | "
            f"{np.mean([m['rotation_total'] for m in ms]):.0f} |")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--seeds", type=int, default=20)
    ap.add_argument("--first", type=int, default=0, help="first seed")
    ap.add_argument("--cases", default=",".join(CASES))
    ap.add_argument("--strategies", default="svf-plus")
    ap.add_argument("--safety", default="none")
    ap.add_argument("--ablation", action="store_true",
                    help="svf-plus with each mechanism off in turn (and all on)")
    a = ap.parse_args()
    seeds = list(range(a.first, a.first + a.seeds))
    variants = [(s, s) for s in a.strategies.split(",")]
    if a.ablation:
        variants = [("svf-plus", "svf-plus")] + [
            (f"{k} off", {"name": "svf-plus", k: 0}) for k in MECHANISMS]
    print("| case | variant | n | capture | median period | worst (seed) | enclosed | "
          "robot contacts | obstacle contacts | deadlocked | safety cuts | path L | "
          "rotation rad |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    t0 = time.time()
    for case in a.cases.split(","):
        for label, spec in variants:
            b = simulate_batch(case, seeds, stop_on_capture=False, record=True,
                               strategies=[spec] * len(seeds), safety=[a.safety] * len(seeds),
                               parallel=False)
            print(row(case, label + ("" if a.safety == "none" else f" +{a.safety}"),
                      b.metrics), flush=True)
    print(f"\n({time.time() - t0:.0f} s, safety {a.safety}, seeds {a.first}..{a.first + a.seeds - 1})")


if __name__ == "__main__":
    main()
