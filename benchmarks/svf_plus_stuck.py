"""Robots left behind (issue 22's "no robot left stuck behind an obstacle"), checked over every
seed: at the last state of each episode (every period run), a robot farther than
2 c_r from the prey is left behind; the table gives, per case and strategy, the episodes with
one, the most in one episode and those episodes' seeds. One process, under ``nice``:

    nice -n 10 python benchmarks/svf_plus_stuck.py --seeds 100 \
        --cases paper-sim2,sec6-sim2-static,hard-narrow,hard-rotating,hard-clutter
"""

import argparse

import numpy as np

from swarmhunt import simulate_batch


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--seeds", type=int, default=20)
    ap.add_argument("--cases", default="paper-sim2,sec6-sim2-static")
    ap.add_argument("--strategies", default="svf-plus,svf")
    ap.add_argument("--chunk", type=int, default=25)
    a = ap.parse_args()
    print("| case | strategy | episodes with a robot beyond 2 c_r at the end | most in one | seeds |")
    print("|---|---|---|---|---|")
    for case in a.cases.split(","):
        for strategy in a.strategies.split(","):
            left = {}
            for i in range(0, a.seeds, a.chunk):
                part = list(range(i, min(a.seeds, i + a.chunk)))
                b = simulate_batch(case, part, stop_on_capture=False, record=True,
                                   strategies=[strategy] * len(part), parallel=False)
                for w, seed in enumerate(part):
                    arr = b.arrays[w]
                    rp, pp = arr["robot_pose"][-1], arr["prey_pose"][-1]
                    c_r = b.scenarios[w].model_params.hunting_radius
                    d = np.hypot(rp[:, 0] - pp[0], rp[:, 1] - pp[1])
                    n = int(np.sum(np.isfinite(d) & (d > 2 * c_r)))
                    if n:
                        left[seed] = n
            seeds = ", ".join(map(str, sorted(left))) or "-"
            print(f"| {case} | {strategy} | {len(left)} / {a.seeds} | "
                  f"{max(left.values(), default=0)} | {seeds} |", flush=True)


if __name__ == "__main__":
    main()
