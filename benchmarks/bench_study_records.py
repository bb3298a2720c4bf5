"""Episodes/s of a study with records (issue 25): paper-sim1, sec6-m16 and paper-sim2 × svf and
lp-rule, run to their period limits (stop_on_capture = false, record = true, as paper-sec6),
in this process (workers = 0), best of two runs after a warm-up. Compare two trees side by
side: ``PYTHONPATH=OLD/src NUMBA_CACHE_DIR=/tmp/old python benchmarks/bench_study_records.py 10``
against the same without PYTHONPATH (its own NUMBA_CACHE_DIR).
"""
import sys, time, tempfile, swarmhunt
from swarmhunt.studies.runner import run_study
spec = dict(name="eps", scenarios=["paper-sim1", "sec6-m16", "paper-sim2"], strategies=["svf", "lp-rule"],
            seeds=int(sys.argv[1]), stop_on_capture=False, record=True)
out = tempfile.mkdtemp()
run_study(dict(spec, seeds=1), out + "/warm", workers=0)          # compile / load kernels
best = 1e9
for _ in range(2):
    t = time.perf_counter(); r = run_study(spec, out + "/run", workers=0, force=True); best = min(best, time.perf_counter() - t)
n = 3 * 2 * int(sys.argv[1])
print(swarmhunt.__file__, f"{n} episodes in {best:.2f} s: {n/best:.2f} episodes/s")
