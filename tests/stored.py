"""Stored reference values of the regression tests (tests/data/*.json): compare, or rewrite
them with ``SWARMHUNT_REGEN_DIGESTS=1`` (a change that alters results on purpose says so in
its commit message)."""

import json
import os

import pytest


def check_stored(path, key, got: dict, what: str = "outputs") -> None:
    """Assert that ``got`` equals the entry ``key`` of the JSON file ``path``, naming the
    entries that differ; with SWARMHUNT_REGEN_DIGESTS=1 store ``got`` there and skip."""
    if os.environ.get("SWARMHUNT_REGEN_DIGESTS") == "1":
        stored = json.loads(path.read_text()) if path.is_file() else {}
        stored[key] = got
        path.write_text(json.dumps(stored, indent=1, sort_keys=True) + "\n")
        pytest.skip("digests regenerated")
    stored = json.loads(path.read_text())[key]
    assert set(got) == set(stored), f"{key}: {what} changed: {set(got) ^ set(stored)}"
    differ = sorted(k for k in stored if stored[k] != got[k])
    assert not differ, f"{key}: {what} differ from the stored digests: {differ}"
