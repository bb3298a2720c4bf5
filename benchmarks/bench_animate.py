"""Memory and time of ``swarmhunt animate`` (issue 25), each animation in a fresh process.

Prints, for each case, the frames, the peak RSS of the child process that wrote the
animation (``ru_maxrss`` from ``os.wait4``: imports, the run and the rendering together), the
peak RSS before ``animate`` was called (imports and the loaded run), the seconds ``animate``
took (in the child, after start-up) and the seconds per frame:

- paper-sim1 GIF (97 periods, 486 frames), paper-sim2 GIF (349 periods, 1,746 frames),
- paper-sim2 GIF with ``substeps`` 1 and 10 (350 and 3,491 frames): with the 1,746 frames,
  time per frame and peak RSS against the number of frames,
- paper-sim2 MP4 (1,746 frames; only where imageio-ffmpeg is installed).

The runs are simulated once (``swarmhunt run NAME --out DIR --no-plots``, the built-in seed)
into a temporary folder. ``--trees`` names source trees (``src`` folders) to measure side by
side, interleaved, each child with ``PYTHONPATH`` set to its tree (the default: this tree
only); before the figures a warm-up child per tree fills its Numba cache (not counted), so
each measured child starts as a user's second ``animate`` does. The machine is shared and
noisy: compare only figures from one run of this script.

    python benchmarks/bench_animate.py                    # 6-8 minutes a tree here
    python benchmarks/bench_animate.py --quick            # paper-sim1 GIF and MP4 only
    git archive 1076426 src | tar -x -C /tmp/old          # the code before streaming
    python benchmarks/bench_animate.py --trees /tmp/old/src src
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import subprocess
import sys
import tempfile
from pathlib import Path

CHILD = r'''
import json, os, resource, sys, time
from swarmhunt.engine.run import load_run
from swarmhunt.viz import animate as module
from swarmhunt.viz.animate import animate
assert module.__file__.startswith(os.environ["PYTHONPATH"]), module.__file__
run_dir, out, substeps = sys.argv[1], sys.argv[2], int(sys.argv[3])
run = load_run(run_dir)
before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
t = time.perf_counter()
n = animate(run, out, substeps=substeps)
print(json.dumps({"frames": n, "s": time.perf_counter() - t, "rss_before_kb": before}))
'''


def child(tree: str, run_dir: Path, out: Path, substeps: int) -> dict:
    """Run CHILD in a fresh process with ``tree`` first on the path; its figures and its
    peak RSS (kB, ``ru_maxrss`` of that process alone, from ``os.wait4``)."""
    env = dict(os.environ, PYTHONPATH=str(Path(tree).resolve()), MPLBACKEND="Agg")
    with tempfile.TemporaryFile("w+") as so, tempfile.TemporaryFile("w+") as se:
        p = subprocess.Popen([sys.executable, "-c", CHILD, str(run_dir), str(out),
                              str(substeps)], env=env, stdout=so, stderr=se)
        _, status, usage = os.wait4(p.pid, 0)
        p.returncode = os.waitstatus_to_exitcode(status)     # reaped here, not by Popen
        so.seek(0), se.seek(0)
        if p.returncode:
            raise SystemExit(f"child failed ({tree}, {out.name}):\n{se.read()}")
        res = json.loads(so.read().strip().splitlines()[-1])
    res["rss_kb"] = usage.ru_maxrss
    res["bytes"] = out.stat().st_size
    return res


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--trees", nargs="+", default=["src"],
                    help="source trees (src folders) to measure side by side")
    ap.add_argument("--quick", action="store_true", help="paper-sim1 only")
    args = ap.parse_args()
    try:
        import imageio_ffmpeg  # noqa: F401
        mp4 = True
    except ImportError:
        mp4 = False
    import numpy
    print(f"# {platform.processor() or platform.machine()}, {os.cpu_count()} CPUs, "
          f"Python {platform.python_version()}, NumPy {numpy.__version__}, "
          f"load average {os.getloadavg()[0]:.1f}")
    with tempfile.TemporaryDirectory(prefix="bench-animate-") as tmp:
        tmp = Path(tmp)
        names = ["paper-sim1"] + ([] if args.quick else ["paper-sim2"])
        for name in names:
            subprocess.run([sys.executable, "-c", "from swarmhunt.cli import app; app()",
                            "run", name, "--out", str(tmp / name), "--no-plots"], check=True,
                           stdout=subprocess.DEVNULL,
                           env=dict(os.environ, PYTHONPATH=str(Path(args.trees[-1]).resolve())))
        cases = [("paper-sim1", "gif", 5)] + ([("paper-sim1", "mp4", 5)] if mp4 else [])
        if not args.quick:
            cases = [("paper-sim1", "gif", 5), ("paper-sim2", "gif", 1),
                     ("paper-sim2", "gif", 5), ("paper-sim2", "gif", 10)] \
                + ([("paper-sim2", "mp4", 5)] if mp4 else [])
        for i, tree in enumerate(args.trees):    # warm-up: each tree's Numba cache
            child(tree, tmp / "paper-sim1", tmp / f"warm{i}.gif", 1)
        print(f"{'case':<26} {'tree':<22} {'frames':>6} {'peak RSS':>9} {'before':>7} "
              f"{'animate':>8} {'per frame':>9} {'file':>8}")
        for name, fmt, sub in cases:
            for i, tree in enumerate(args.trees):
                out = tmp / f"{name}-{sub}-{i}.{fmt}"
                r = child(tree, tmp / name, out, sub)
                out.unlink()
                print(f"{f'{name} {fmt} substeps {sub}':<26} {tree[-22:]:<22} {r['frames']:>6} "
                      f"{r['rss_kb'] / 1024:>6.0f} MB {r['rss_before_kb'] / 1024:>4.0f} MB "
                      f"{r['s']:>6.1f} s {1e3 * r['s'] / r['frames']:>6.1f} ms "
                      f"{r['bytes'] / 1e6:>5.1f} MB", flush=True)


if __name__ == "__main__":
    main()
