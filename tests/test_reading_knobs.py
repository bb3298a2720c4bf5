"""The reading knobs that were hidden constants (issue 9): kernel indices, metadata, the CLI
listing, and each knob acting where the model uses it."""

import dataclasses
import math

import numpy as np
import pytest
from typer.testing import CliRunner

from swarmhunt.cli.main import app
from swarmhunt.model import params as pm
from swarmhunt.model.barriers import EXIT_INSIDE, FB_MODE, MODE_FOLLOW, N_FB, STAY
from swarmhunt.model.barriers import choose_side, following_step
from swarmhunt.model.motion import plan_period

NEW = ("side_tie_tolerance", "following_exit_depth", "zero_speed", "phi_zero_tolerance",
       "following_side_memory")


def test_kernel_indices_follow_the_field_order():
    names = [f.name for f in dataclasses.fields(pm.Params)]
    assert [getattr(pm, "P_" + n.upper()) for n in names] == list(range(len(names)))
    assert pm.P_GAMMA == len(names) and pm.N_PARAMS == len(names) + 1
    p = pm.Params()
    v = p.to_array(0.45)
    for i, n in enumerate(names):
        assert v[i] == float(getattr(p, n)), n
    assert v[pm.P_GAMMA] == 0.45


def test_index_check_is_not_an_assert(monkeypatch):
    pm.check_indices()
    monkeypatch.setattr(pm, "P_ZERO_SPEED", pm.P_ZERO_SPEED + 1)
    with pytest.raises(ImportError, match="zero_speed"):
        pm.check_indices()


@pytest.mark.parametrize("name", NEW)
def test_new_knobs_have_metadata_and_are_listed(name):
    row = {r["name"]: r for r in pm.Params.describe()}[name]
    assert row["symbol"] and row["table"].startswith("reading") and row["unit"] and row["doc"]
    assert row["range"].startswith("[0, ")
    with pytest.raises(ValueError, match=name):
        pm.Params(**{name: -1.0})
    res = CliRunner().invoke(app, ["params"], env={"COLUMNS": "250"})
    assert res.exit_code == 0 and name in res.output


def test_side_tie_tolerance_decides_when_the_side_comes_from_f_ab():
    # unit(p_aj) = (0, -1) (barrier straight ahead toward the target ŷ' = (0, 1)): t₊ = (1, 0),
    # t₊·ŷ' = 0, so the side is sign((t₊·x̂')·f_ab) with x̂' = (1, 0): the sign of f_ab
    assert choose_side(0.0, -1.0, 0.0, 1.0, 1.0, 0.0, -2.0, 1e-9) == -1
    assert choose_side(0.0, -1.0, 0.0, 1.0, 1.0, 0.0, 2.0, 1e-9) == 1
    # unit(p_aj) = (sin 0.01, -cos 0.01): t₊ = (cos 0.01, sin 0.01), t₊·ŷ' = sin(0.01) ≈ 0.01
    # is above the tolerance: the side faces the target (+1) whatever f_ab
    c, s = math.cos(0.01), math.sin(0.01)
    assert choose_side(s, -c, 0.0, 1.0, 1.0, 0.0, -2.0, 1e-9) == 1
    # ... unless the tolerance is raised above it
    assert choose_side(s, -c, 0.0, 1.0, 1.0, 0.0, -2.0, 0.1) == -1


def test_following_exit_depth_is_the_inside_exit():
    fb = np.zeros((1, N_FB), np.int64)
    fb[0, FB_MODE] = MODE_FOLLOW
    # ‖p_j1‖ - c_r = -1.5: inside by more than the paper's 1 L, but not by more than 2 L
    assert following_step(fb, 0, False, 1.0, 0.25, -1.5, 2.5, 1.0) == EXIT_INSIDE
    assert following_step(fb, 0, False, 1.0, 0.25, -1.5, 2.5, 2.0) == STAY


def test_zero_speed_means_no_turn_and_no_move():
    # Table 1 limits; a desired speed of 1e-6 L/T toward heading 2 rad
    args = (0.0, 2.0, 1e-6, 0.45, (40.0, 8.0, 180.0), 0.9)
    assert plan_period(*args, 1e-5) == (0.0, 0.0, 0.0)
    turn, t_turn, v_f = plan_period(*args, 1e-12)
    assert turn == pytest.approx(2.0) and t_turn > 0 and v_f > 0
