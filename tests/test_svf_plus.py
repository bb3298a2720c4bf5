"""svf-plus (issue 22): its decisions on hand-made sensed bundles against values worked out
by hand (docs/svf-plus.md gives the law), each mechanism's switch changing the decision where
it should, finite decisions under extreme inputs, and one short run that captures."""

import math

import numpy as np
import pytest

from swarmhunt import simulate, strategies
from swarmhunt.strategies.base import N_MEMORY
from swarmhunt.strategies.common import saturate
from swarmhunt.strategies.dispatch import decide
from test_strategies import _sensed

SVF_PLUS = strategies.get("svf-plus").sid
ALL_OFF = {"bearing_spacing": 0, "outer_ring": 0, "tangent_follow": 0, "guard": 0}


def _v(j, s, mem=None, **params):
    """Robot j's (vx, vy, entered) under svf-plus with ``params`` at sensed state s."""
    row = strategies.param_row({"name": "svf-plus", **params})[1]
    mem = np.zeros((s.pose.shape[0], N_MEMORY)) if mem is None else mem
    vx, vy, entered = decide(SVF_PLUS, j, s, row, mem)
    assert math.isfinite(vx) and math.isfinite(vy)
    return vx, vy, entered


def _ring(bearings_deg, radius=9.0):
    return [(radius * math.cos(math.radians(b)), radius * math.sin(math.radians(b)), 0.0)
            for b in bearings_deg]


def _with_obstacle(s, pts, kind=2):
    """s with boundary points ``pts`` (one obstacle, static) and its nearest objects redone."""
    from swarmhunt.model.sensing import nearest_two
    from swarmhunt.model.svf import N_TERMS, svf_terms

    pts = np.asarray(pts, float)
    m = s.pose.shape[0]
    kinds = np.full(len(pts), kind, np.int64)
    nbr, nd = np.empty((m, 2), np.int64), np.empty((m, 2))
    terms = np.empty((m, N_TERMS))
    for j in range(m):
        nearest_two(j, s.pose, pts, kinds, 50.0, nbr, nd)
    for j in range(m):
        terms[j] = svf_terms(j, s.pose, (nbr, nd), (pts, kinds), (s.tx, s.ty), 100, s.P)
    return s._replace(nbr=nbr, nbr_dist=nd, terms=terms, pts=pts,
                      pts_obs=np.zeros(len(pts), np.int64), pts_kind=kinds)


def test_registered_with_switches_and_finite_ranges():
    info = strategies.get("svf-plus")
    assert "svf-plus" in strategies.names() and info.senses and info.source
    full = strategies.resolve("svf-plus")
    for p in ("bearing_spacing", "outer_ring", "tangent_follow", "guard"):
        assert full[p] == 1
        with pytest.raises(ValueError, match=f"strategy.{p} = 2"):
            strategies.resolve({"name": "svf-plus", p: 2})
    with pytest.raises(ValueError, match="strategy.gap_rate"):
        strategies.resolve({"name": "svf-plus", "gap_rate": math.inf})


def test_alone_on_the_circle_holds_still():
    # one robot on the circle (radius error 0, k past l), nothing sensed: v = v_h = 0
    s = _sensed(_ring([-90]), (0.0, 0.0))
    assert _v(0, s)[:2] == pytest.approx((0.0, 0.0), abs=1e-12)


def test_bearing_spacing_moves_toward_the_wider_gap():
    # three robots on the circle at -90°, -60°, 90°: robot 0 has g⁺ = 30° (ccw, to -60°) and
    # g⁻ = 180° (to 90°, clockwise). f_gap = 1·9·(π/6 - π)/2 = -11.8 → clipped to -0.9 along
    # x̂' (robot at (0, -9): ŷ' = +y, x̂' = +x, the ccw tangent), so vx = -0.9; eq 9 counts no
    # robot beyond a_dis^1 = 1.1 L (f_t = 0 on the circle).
    s = _sensed(_ring([-90, -60, 90]), (0.0, 0.0))
    vx, vy, _ = _v(0, s)
    assert (vx, vy) == pytest.approx((-0.9, 0.0), abs=1e-9)
    # off: SVF's eq 9 as printed: 5.1 (1.1/4.66)^1.2 φ(-0.966) + 5.1 (1.1/18)^1.2 φ(0) ≈ -0.69
    from swarmhunt.model.svf import T_FAB
    off = _v(0, s, bearing_spacing=0, guard=0)
    assert off[0] == pytest.approx(s.terms[0, T_FAB], rel=1e-9) and off[1] == pytest.approx(0)
    assert off[0] == pytest.approx(-0.69, abs=0.01)


def test_even_ring_is_an_equilibrium_of_bearing_spacing():
    s = _sensed(_ring([-90, 30, 150]), (0.0, 0.0))
    for j in range(3):
        assert _v(j, s)[:2] == pytest.approx((0.0, 0.0), abs=1e-9)


def test_outer_ring_sends_robots_beyond_the_capacity_out():
    # ring_spacing 20 L on c_r = 9: N_cap = floor(2π·9/20) = 2; robot 2, third nearest,
    # aims at c_r + Δ_out = 11.5 from 10 L: f_t = 0.8 (10 - 11.5) = -1.2 → moves out (-y)
    # (robots 0, 1 at (±9, 0): their eq 9 pushes on robot 2 cancel)
    s = _sensed([(9, 0, 0), (-9, 0, 0), (0, -10, 0)], (0.0, 0.0))
    on = _v(2, s, ring_spacing=20.0, bearing_spacing=0, guard=0)
    off = _v(2, s, ring_spacing=20.0, bearing_spacing=0, guard=0, outer_ring=0)
    assert on[:2] == pytest.approx((0.0, -0.9), abs=1e-9)
    assert off[:2] == pytest.approx((0.0, 0.8), abs=1e-9)      # off: pulled in to c_r
    # robot 0, on the inner ring and on the circle: no radial motion (ŷ' = -x)
    assert _v(0, s, ring_spacing=20.0, bearing_spacing=0, guard=0)[0] == pytest.approx(0.0)


def test_tangent_follow_slides_along_a_wall_in_the_way():
    # robot at (0, -20), target at the origin, a wall y = -17.1 (x from -5 to 5) in the way
    # at 2.9 L (d_f = 3): the free velocity, sat(8.8 ŷ' + 1.78 x̂') (eq 9's static push
    # 5.1 (1.8/2.9)^2.2), points into it: follow along the wall at v_m^H on the side it
    # leans to (+x), tilted away by α = (π/4)(3 - 2.9) (following_velocity)
    wall = [(x, -17.1) for x in np.arange(-5.0, 5.01, 0.25)]
    s = _with_obstacle(_sensed([(0.0, -20.0, 0.0)], (0.0, 0.0)), wall)
    mem = np.zeros((1, N_MEMORY))
    vx, vy, entered = _v(0, s, mem=mem, guard=0, follow_distance=3.0)
    a = math.pi / 4 * 0.1
    assert entered == 1
    assert (vx, vy) == pytest.approx((0.9 * math.cos(a), -0.9 * math.sin(a)), rel=1e-6)
    assert mem[0, 0] == 1.0 and mem[0, 1] == 1.0 and mem[0, 2] == 1.0
    # next period, same place: it keeps following (the wall still hides the target)
    assert _v(0, s, mem=mem, guard=0, follow_distance=3.0)[:2] == pytest.approx((vx, vy))
    off = _v(0, s, tangent_follow=0, guard=0, follow_distance=3.0)
    off = _v(0, s, tangent_follow=0, guard=0)
    assert off[2] == 0 and off[1] > 0.0      # off: heads on into the wall (eq 9 is sideways)


def test_guard_removes_the_closing_component():
    # two robots 1 L apart on the line to the target: the rear one's free velocity (+y at
    # v_m) points at the front one; the guard removes it and pushes back (d_g = 1.5)
    # (eq 9 pushes it sideways too: that part stays)
    s = _sensed([(0.0, -20.0, 0.0), (0.0, -19.0, 0.0)], (0.0, 0.0))
    on = _v(0, s, bearing_spacing=0)
    off = _v(0, s, bearing_spacing=0, guard=0)
    assert off[1] > 0.0                                  # closing in
    assert on[0] == pytest.approx(off[0]) and on[1] == pytest.approx(-0.9 * 0.5 / 1.5)


def test_all_off_is_svf_free_law():
    # every switch off and no obstacle: SVF's eq 14 (no following barriers in the open)
    from swarmhunt.strategies.svf import decide as svf_decide
    s = _sensed([(3.0, -20.0, 0.0), (-2.0, -15.0, 0.0), (1.0, -12.0, 0.0)], (0.0, 0.0))
    for j in range(3):
        want = svf_decide(j, s, np.zeros(0), np.zeros((3, N_MEMORY)))
        got = _v(j, s, **ALL_OFF)
        assert got[:2] == pytest.approx(saturate(want[0], want[1], 0.9), abs=1e-12)


@pytest.mark.parametrize("scale", [1e-9, 1e9])
def test_finite_under_extreme_inputs(scale):
    robots = [(scale, -scale, 0.0), (scale, -scale, 0.0), (-scale, 2 * scale, 1.0)]
    s = _sensed(robots, (0.0, 0.0))
    s = _with_obstacle(s, [(scale, -scale + 1e-12), (0.0, 0.0)])
    row = strategies.param_row({"name": "svf-plus", "gap_rate": 1e6, "ring_spacing": 1e-6,
                                "outer_gap": 1e6, "guard_margin": 1e6,
                                "follow_distance": 1e6})[1]
    mem = np.zeros((3, N_MEMORY))
    for k in range(3):
        for j in range(3):
            vx, vy, _ = decide(SVF_PLUS, j, s, row, mem)
            assert math.isfinite(vx) and math.isfinite(vy) and math.hypot(vx, vy) <= 0.9 + 1e-9


def test_three_robots_capture_with_an_even_ring():
    # sec6-m3: SVF never passes the termination test there in 300 periods, its final gap std
    # 9° (docs/comparison.md); the test itself asks equal neighbour distances within ε_2
    r = simulate("sec6-m3", seed=0, strategy="svf-plus", periods=150)
    assert r.metrics["captured"] and r.metrics["capture_period"] < 150
    assert r.metrics["ring_gap_std_deg"] < 5.0 and r.metrics["robot_collisions"] == 0


def _gap_std_deg(run, first):
    """Mean over states ``first``.. of the std (degrees) of the bearing gaps about the prey."""
    rp, pp = run.arrays["robot_pose"], run.arrays["prey_pose"]
    out = []
    for k in range(first, rp.shape[0]):
        b = np.sort(np.arctan2(rp[k, :, 1] - pp[k, 1], rp[k, :, 0] - pp[k, 0]))
        out.append(np.degrees(np.diff(np.r_[b, b[0] + 2 * np.pi]).std()))
    return float(np.mean(out))


def test_bearing_spacing_bound_predicts_settling():
    # docs/svf-plus.md: the ring's bearings follow φ(k+1) = φ(k) - (κ_b / 2) L φ(k), so the
    # gaps settle iff κ_b λ_max < 4; for m = 3 (λ_max = 3) κ_b < 4/3. Inside the bound the
    # gaps settle, past it they keep oscillating (the clip at v_m^H bounds them).
    from swarmhunt.cli.main import strategy_conditions
    from swarmhunt.world.scenario import load_scenario

    for k_b, settles in ((1.1, True), (1.6, False)):
        spec = {"name": "svf-plus", "gap_rate": k_b}
        sc = load_scenario("sec6-m3").with_changes(strategy=spec)
        row = next(r for r in strategy_conditions(sc) if r.name.startswith("Theorems 2-3"))
        assert row.holds is settles, (k_b, row)
        std = _gap_std_deg(simulate("sec6-m3", seed=0, strategy=spec, periods=300,
                                    stop_on_capture=False), 250)
        assert (std < 0.2) if settles else (std > 0.4), (k_b, std)


def test_guard_ranges_follow_the_period():
    from swarmhunt.strategies.svf_plus import guard_ranges

    # Table 1: r = 0.25, v_m^H = 0.9; Γ = 0.45 gives the robot range 1.5 L at Δ_g = 0.19
    robot, static, dynamic = guard_ranges(0.25, 0.9, 0.45, 0.19)
    assert robot == pytest.approx(1.5) and static == pytest.approx(0.845)
    assert dynamic == pytest.approx(1.25)
    assert guard_ranges(0.25, 0.9, 0.6, 0.19)[0] == pytest.approx(1.77)


def test_check_prints_svf_plus_conditions():
    from typer.testing import CliRunner

    from swarmhunt.cli.main import app

    runner = CliRunner()
    res = runner.invoke(app, ["check", "paper-sim2", "--strategy", "svf-plus"],
                        env={"COLUMNS": "200"})
    assert res.exit_code == 0, res.output
    for text in ("strategy svf-plus", "Theorem 1 (unchanged)",
                 "Theorems 2-3 replaced (bearing spacing)", "Section 4.7 replaced",
                 "N_cap = ⌊2π c_r / d_ring⌋ = 31", "guard (new)", "d_g = 1.77",
                 "Section 4.6 obstacle cross (d_f for f_dis)"):
        assert text in res.output, text
    # a broken assumption fails --strict: k_b past the bound, the guard off
    res = runner.invoke(app, ["check", "sec6-m3", "--strict", "--strategy",
                              "svf-plus:gap_rate=1.6,guard=0"], env={"COLUMNS": "200"})
    assert res.exit_code == 1 and "no guard" in res.output
    res = runner.invoke(app, ["check", "sec6-m3", "--strategy", "nope"])
    assert res.exit_code == 2 and "nope" in res.output


def test_dead_reckoning_moves_a_held_estimate():
    from swarmhunt.strategies.svf_plus import M_STALE, dead_reckon

    mem = np.zeros((1, N_MEMORY))
    # a reading with a velocity is kept as it is, and stored
    assert dead_reckon(0, 1.0, 2.0, 0.2, -0.1, 5, 0.5, mem) == (1.0, 2.0, 0.2, -0.1)
    # the same estimate and no v_h: no new reading; the estimate moves on by v_h Γ a period
    assert dead_reckon(0, 1.0, 2.0, 0.0, 0.0, 6, 0.5, mem) == pytest.approx((1.1, 1.95, 0.2, -0.1))
    assert dead_reckon(0, 1.0, 2.0, 0.0, 0.0, 7, 0.5, mem) == pytest.approx((1.2, 1.9, 0.2, -0.1))
    assert mem[0, M_STALE] == 2
    # a new reading resets it
    assert dead_reckon(0, 1.3, 2.0, 0.0, 0.0, 8, 0.5, mem) == (1.3, 2.0, 0.0, 0.0)
    assert mem[0, M_STALE] == 0


def test_dead_reckoning_carries_the_hunt_through_dropouts():
    # docs/svf-plus.md, robustness: with a third of the readings dropped, the held estimate
    # lags the prey by v Γ a dropped period and no robot stays within ε_1 of c_r
    drop = [{"kind": "sensing_dropout", "p": 0.3}]
    on = simulate("paper-sim1", seed=0, strategy="svf-plus", faults=drop)
    off = simulate("paper-sim1", seed=0, strategy={"name": "svf-plus", "dead_reckoning": 0},
                   faults=drop)
    assert on.metrics["captured"] and not off.metrics["captured"]


def test_the_guard_closes_on_no_robot_in_a_crowd():
    # robot 0 heads for robot 1; robot 2 sits behind it, a little aside. One object after
    # another, 2's push sends robot 0 back onto 1 (the first version's contacts in hard-m100);
    # the projection sweeps of keep_clear leave it closing on neither.
    from swarmhunt.strategies.svf_plus import _guard_one, guard_ranges, keep_clear

    s = _sensed([(0.0, 0.0, 0.0), (1.0, 0.0, 0.0), (-1.0, 0.3, 0.0)], (0.0, 9.0))
    d_g = guard_ranges(0.25, 0.9, 0.45, 0.19)
    v, hj = (0.5, 0.0), (0.0, 0.0)
    for o in ((1.0, 0.0), (-1.0, 0.3)):                   # the one-sweep form, by hand
        v = _guard_one(v, hj, o, d_g[0], 1e-9, 0.0)
        v = _guard_one(v, hj, o, d_g[0], 1e-9, 0.9)
    assert v[0] > 1e-3                                   # it closes on robot 1
    vx, vy = keep_clear(0, 0.5, 0.0, s, d_g, 1e-9, 0.9)
    for o in ((1.0, 0.0), (-1.0, 0.3)):
        n = -np.array(o) / math.hypot(*o)
        assert vx * n[0] + vy * n[1] >= -1e-12, (vx, vy, o)


def test_a_follower_keeps_to_the_middle_of_a_narrow_gap():
    # hard-narrow's 2.5 L gap: tilting toward d_f = 1.5 L from either wall pushed the robot
    # from wall to wall, and it stalled in the gap (seed 17 of the first measurement)
    from swarmhunt.strategies.svf_plus import across

    pts = np.array([[-4.75, y] for y in np.arange(0.0, 1.6, 0.25)]
                   + [[-2.25, y] for y in np.arange(0.0, 1.6, 0.25)])
    obs = np.array([0] * 7 + [1] * 7)
    # robot in the gap at x = -3.4, following the right wall (n̂ points left, to the far wall)
    assert across(-3.4, 0.75, -1.0, 0.0, pts, (obs, 1), 3.0) == pytest.approx(1.35)
    # the followed obstacle's own points never count, and nothing beyond reach
    assert across(-3.4, 0.75, -1.0, 0.0, pts, (obs, 0), 3.0) == 3.0
    r = simulate("hard-narrow", seed=17, strategy="svf-plus", periods=400)
    assert r.metrics["captured"] and r.metrics["robot_collisions"] == 0
