"""Regression digests: paper-sim1 and paper-sim2 runs reproduce stored SHA-256 digests of
every recorded array, bit for bit.

The digests in ``tests/data/regression_digests.json`` were written before the engine was
refactored. A change that alters results on purpose regenerates them with
``SWARMHUNT_REGEN_DIGESTS=1 python -m pytest tests/test_regression.py`` and says so in its
commit message.
"""

import hashlib
from pathlib import Path

import numpy as np
import pytest

import swarmhunt
from swarmhunt.engine.metrics import RECORDED_METRICS
from stored import check_stored  # tests/stored.py

DATA = Path(__file__).parent / "data" / "regression_digests.json"
# The recorded hunting metrics of the same runs, as engine.metrics computed them before it
# was vectorised (issue 25: a Python loop per state then).
HUNTING = Path(__file__).parent / "data" / "regression_hunting_metrics.json"
CASES = [("paper-sim1", 0, 150), ("paper-sim1", 1, 150), ("paper-sim1", 6, 150),
         ("paper-sim2", 0, 400), ("paper-sim2", 3, 400)]


def _digests(name, seed, periods):
    run = swarmhunt.simulate(name, seed=seed, periods=periods, stop_on_capture=False)
    out = {}
    for key in sorted(run.arrays):
        a = np.ascontiguousarray(run.arrays[key])
        out[key] = hashlib.sha256(str(a.dtype).encode() + str(a.shape).encode()
                                  + a.tobytes()).hexdigest()
    out["capture_period"] = run.metrics["capture_period"]
    return out


@pytest.mark.parametrize("name,seed,periods", CASES)
def test_run_matches_stored_digests(name, seed, periods):
    key = f"{name}/seed{seed}/periods{periods}"
    check_stored(DATA, key, _digests(name, seed, periods), "recorded arrays")


@pytest.mark.parametrize("name,seed,periods", CASES)
def test_hunting_metrics_match_stored_values(name, seed, periods):
    run = swarmhunt.simulate(name, seed=seed, periods=periods, stop_on_capture=False)
    got = {k: run.metrics[k] for k in RECORDED_METRICS}
    check_stored(HUNTING, f"{name}/seed{seed}/periods{periods}", got, "hunting metrics")
