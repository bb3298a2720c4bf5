"""Throughput of the RL environment (issue 14) on one core, with a trivial policy.

Prints env-steps/s (one step = one control period of one world) and agent-steps/s (× the
robots) of:

- ``parallel_env`` (PettingZoo API, one world, dict in / dict out),
- the Gymnasium wrapper (one world, flattened arrays),
- ``BatchHuntEnv`` with 1,000 and 10,000 worlds (NumPy arrays in and out, autoreset),

on paper-sim1 (12 robots, no obstacles; 300 periods per episode, so resets are included),
with the policy "every robot heads at the target at half speed" (a constant action
(x', y') = (0, 0.5)), and, for reference, SVF through the env (``action="residual"`` with a
zero residual: the engine's own decision), and the engine alone on the same worlds
(``run_batch_serial``, SVF, many periods per call: no env around it), with the ratio
BatchHuntEnv / engine alone of agent-steps/s (issue 25: at least 0.8). One core:
NUMBA_NUM_THREADS=1 is set before Numba loads, and the batch runs its serial kernel. Each
figure is the best of ``--repeats`` timed runs after a warm-up (compilation excluded).

Then the wrappers' own cost per step (issue 25): ``parallel_env`` and ``gym_env`` stepping
one world for ``--overhead-steps`` periods from ``reset(seed=0)`` (trivial policy, no episode
end), against the compiled step alone on the same world and actions (``step_serial`` called
from a compiled loop: nothing of Python per step); overhead = the difference, µs per step.

    python benchmarks/bench_env.py               # about a minute here
    python benchmarks/bench_env.py --quick       # fewer steps
    python benchmarks/bench_env.py --worlds 1000,10000
    PYTHONPATH=OLD/src python benchmarks/bench_env.py   # another tree, for before/after
"""

from __future__ import annotations

import argparse
import os
import platform
import time

os.environ.setdefault("NUMBA_NUM_THREADS", "1")

import numpy as np  # noqa: E402


def _rate(fn, steps: int, repeats: int) -> float:
    best = float("inf")
    for _ in range(repeats):
        t = time.perf_counter()
        fn(steps)
        best = min(best, time.perf_counter() - t)
    return steps / best


def bench_parallel(scenario, action, value, steps, repeats):
    from swarmhunt.env import parallel_env

    env = parallel_env(scenario, action=action)
    env.reset(seed=0)
    act = {a: np.array([0.0, value], dtype=np.float32) for a in env.possible_agents}

    def run(n):
        for _ in range(n):
            if not env.agents:
                env.reset()
            env.step(act)

    run(5)
    return _rate(run, steps, repeats), len(env.possible_agents)


def bench_gym(scenario, steps, repeats):
    from swarmhunt.env import gym_env

    env = gym_env(scenario)
    env.reset(seed=0)
    act = np.tile(np.array([0.0, 0.5], dtype=np.float32), env.worlds.m)
    state = {"done": False}

    def run(n):
        for _ in range(n):
            if state["done"]:
                env.reset()
            _, _, te, tr, _ = env.step(act)
            state["done"] = te or tr

    run(5)
    return _rate(run, steps, repeats), env.worlds.m


def bench_batch(scenario, worlds, action, value, steps, repeats):
    from swarmhunt.env import BatchHuntEnv

    t = time.perf_counter()
    env = BatchHuntEnv(scenario, num_envs=worlds, action=action)
    env.reset(seed=0)
    setup = time.perf_counter() - t
    act = np.zeros((worlds, env.num_agents, 2))
    act[..., 1] = value
    env.step(act)

    def run(n):
        for _ in range(n):
            env.step(act)

    return _rate(run, steps, repeats) * worlds, env.num_agents, setup


def bench_engine(scenario, worlds, steps, repeats):
    """The engine alone on the same worlds (SVF, no env): ``run_batch_serial`` for ``steps``
    periods in one call (through ``call_kernel``: no retyping per call), the reference for the
    env's own overhead."""
    from swarmhunt.engine.loop import (
        EMPTY_RECORD, call_kernel, control, run_batch_serial, switches,
    )
    from swarmhunt.env import BatchHuntEnv

    env = BatchHuntEnv(scenario, num_envs=worlds, action="residual")
    env.reset(seed=0)
    w = env.worlds
    k = {"k": 1}
    m = w.state.pose.shape[1]
    sw = switches(w.config.sid, len(w.geometry.obs_kind), False, m, m + len(w.geometry.pts_body))
    call_kernel(run_batch_serial, w.state, w.geometry, w.config, EMPTY_RECORD,
                control(1, False), *sw)

    def run(n):
        k["k"] += n
        call_kernel(run_batch_serial, w.state, w.geometry, w.config, EMPTY_RECORD,
                    control(k["k"], False), *sw)

    return _rate(run, steps, repeats) * worlds, env.num_agents


_DRIVE = {}


def _compiled_steps(worlds, value):
    """A function n -> None that steps ``worlds`` n periods with the constant action (0, value)
    from a compiled loop (nothing of Python per step)."""
    from numba import njit

    from swarmhunt.env import kernels as K

    if not _DRIVE:
        if hasattr(worlds, "buffers"):
            @njit
            def drive(n, st, g, cfg, rec, ctl, b):
                for _ in range(n):
                    K.step_serial(st, g, cfg, rec, ctl, b)
        else:        # the tree before issue 25 passed its 16 arrays one by one
            @njit
            def drive(n, st, g, cfg, rec, ctl, *arrays):
                for _ in range(n):
                    K.step_serial(st, g, cfg, rec, ctl, *arrays)
        _DRIVE["drive"] = drive
    drive = _DRIVE["drive"]
    w = worlds
    if hasattr(w, "buffers"):
        w.buffers.actions[..., 0], w.buffers.actions[..., 1] = 0.0, value
        args = w._args
    else:
        from swarmhunt.engine.loop import EMPTY_RECORD

        a = np.zeros((w.num, w.m, 2))
        a[..., 1] = value
        args = (w.state, w.geometry, w.config, EMPTY_RECORD, w.ctl, a, w.frame, w.last_act,
                w.last_action, w.weights, w.obs, w.rew, w.radial, w.spacing, w.n_robot,
                w.n_obstacle)
    return lambda n: drive(n, *args)


def bench_overhead(scenario, steps, repeats):
    """Per step of one world: (face, µs of the face's step, µs of the compiled step alone)."""
    from swarmhunt.env import gym_env, parallel_env

    out = []
    for face in ("parallel_env", "gym_env"):
        env = (parallel_env if face == "parallel_env" else gym_env)(
            scenario, max_periods=steps + 10)
        if face == "parallel_env":
            act = {a: np.array([0.0, 0.5], dtype=np.float32) for a in env.possible_agents}
        else:
            act = np.tile(np.array([0.0, 0.5], dtype=np.float32), env.worlds.m)
        env.reset(seed=0)
        env.step(act)
        compiled = _compiled_steps(env.worlds, 0.5)
        compiled(1)

        def wrapped(n):
            env.reset(seed=0)
            for _ in range(n):
                env.step(act)

        def bare(n):
            env.reset(seed=0)
            compiled(n)

        best_w = best_c = float("inf")
        for _ in range(repeats):            # interleaved, so that both see the same load
            for fn, which in ((wrapped, "w"), (bare, "c")):
                t = time.perf_counter()
                fn(steps)
                dt = time.perf_counter() - t
                if which == "w":
                    best_w = min(best_w, dt)
                else:
                    best_c = min(best_c, dt)
        out.append((face, best_w / steps * 1e6, best_c / steps * 1e6))
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenario", default="paper-sim1")
    ap.add_argument("--worlds", default="1000,10000")
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--overhead-steps", type=int, default=250)
    args = ap.parse_args(argv)
    import numba

    single = 300 if args.quick else 3000
    batch_steps = 5 if args.quick else 30
    print(f"# bench_env: {args.scenario}, NUMBA_NUM_THREADS={numba.config.NUMBA_NUM_THREADS}, "
          f"{platform.processor() or platform.machine()}, numba {numba.__version__}, "
          f"load {os.getloadavg()[0]:.1f}")
    print(f"{'case':<46} {'env-steps/s':>12} {'agent-steps/s':>14}")
    rows = []
    for label, action, value in (("trivial (0, 0.5)", "velocity", 0.5),
                                 ("SVF (residual 0)", "residual", 0.0)):
        r, m = bench_parallel(args.scenario, action, value, single, args.repeats)
        rows.append((f"parallel_env, 1 world, {label}", r, r * m))
    r, m = bench_gym(args.scenario, single, args.repeats)
    rows.append(("gym_env, 1 world, trivial (0, 0.5)", r, r * m))
    for row in rows:
        print(f"{row[0]:<46} {row[1]:>12,.0f} {row[2]:>14,.0f}")
    for n in (int(x) for x in args.worlds.split(",")):
        batch = {}
        for label, action, value in (("trivial", "velocity", 0.5), ("SVF", "residual", 0.0)):
            r, m, setup = bench_batch(args.scenario, n, action, value, batch_steps,
                                      args.repeats)
            batch[label] = r
            print(f"{f'BatchHuntEnv, {n:,} worlds, {label}':<46} {r:>12,.0f} {r * m:>14,.0f}"
                  f"   (set-up {setup:.2f} s)")
        r, m = bench_engine(args.scenario, n, batch_steps, args.repeats)
        print(f"{f'engine alone, {n:,} worlds, SVF, {batch_steps} per call':<46} {r:>12,.0f} "
              f"{r * m:>14,.0f}")
        print(f"{f'  BatchHuntEnv / engine alone, {n:,} worlds':<46} "
              f"trivial {batch['trivial'] / r:.2f}, SVF {batch['SVF'] / r:.2f}")
    print(f"# per step of one world, {args.overhead_steps} steps from reset, best of "
          f"{args.repeats}")
    print(f"{'face':<14} {'step (µs)':>10} {'compiled step (µs)':>19} {'overhead (µs)':>14}")
    for face, t_face, t_bare in bench_overhead(args.scenario, args.overhead_steps,
                                               args.repeats):
        print(f"{face:<14} {t_face:>10.1f} {t_bare:>19.1f} {t_face - t_bare:>14.1f}")


if __name__ == "__main__":
    main()
