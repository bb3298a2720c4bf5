"""Regression digests: paper-sim1 and paper-sim2 runs reproduce stored SHA-256 digests of
every recorded array, bit for bit.

The digests in ``tests/data/regression_digests.json`` were written before the engine was
refactored. A change that alters results on purpose regenerates them with
``SWARMHUNT_REGEN_DIGESTS=1 python -m pytest tests/test_regression.py`` and says so in its
commit message.
"""

import hashlib
import json
import os
from pathlib import Path

import numpy as np
import pytest

import swarmhunt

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
    got = _digests(name, seed, periods)
    if os.environ.get("SWARMHUNT_REGEN_DIGESTS") == "1":
        stored = json.loads(DATA.read_text()) if DATA.is_file() else {}
        stored[key] = got
        DATA.write_text(json.dumps(stored, indent=1, sort_keys=True) + "\n")
        pytest.skip("digests regenerated")
    stored = json.loads(DATA.read_text())[key]
    differ = sorted(k for k in stored if stored[k] != got.get(k))
    assert not differ, f"{key}: arrays differ from the stored digests: {differ}"
    assert set(got) == set(stored), f"{key}: recorded arrays changed: {set(got) ^ set(stored)}"


@pytest.mark.parametrize("name,seed,periods", CASES)
def test_hunting_metrics_match_stored_values(name, seed, periods):
    run = swarmhunt.simulate(name, seed=seed, periods=periods, stop_on_capture=False)
    stored = json.loads(HUNTING.read_text())[f"{name}/seed{seed}/periods{periods}"]
    got = {k: run.metrics[k] for k in stored}
    assert got == stored, {k: (got[k], stored[k]) for k in stored if got[k] != stored[k]}
