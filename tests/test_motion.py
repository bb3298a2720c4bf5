"""Closed-form period motion, eqs (12)-(16), and the exact in-period minimum distance."""

import math

import numpy as np
import pytest

from swarmhunt.model.motion import (
    cruise_speed, min_distance_in_period, plan_period, pose_at, turn_time, turned_angle,
)

W_M, W_AM, V_M, A_M = 8.0, 180.0, 0.9, 40.0  # Table 1
ZS = 1e-12                                    # zero_speed, the reading knob's default
KIN = (A_M, W_M, W_AM)                        # the kinematic limits bundle of motion.py


def test_turn_time_long_branch_is_the_paper_half_turn():
    # |Δθ| = π ≥ ω_am t1²/2 = 0.17778: t = t1 + (π - 0.17778)/ω_m = 0.04444 + 0.37048
    assert turn_time(math.pi, W_M, W_AM) == pytest.approx(0.41492, abs=1e-5)
    assert turn_time(-math.pi, W_M, W_AM) == pytest.approx(0.41492, abs=1e-5)


def test_turn_time_short_branch():
    # |Δθ| = 0.1 < 0.17778: t = sqrt(2·0.1/180) = 0.033333
    assert turn_time(0.1, W_M, W_AM) == pytest.approx(math.sqrt(0.2 / 180.0))
    # the branches meet at the threshold
    thr = 0.5 * W_AM * (W_M / W_AM) ** 2
    assert turn_time(thr, W_M, W_AM) == pytest.approx(W_M / W_AM)
    assert turned_angle(turn_time(1.3, W_M, W_AM), W_M, W_AM) == pytest.approx(1.3)


def test_cruise_speed_both_branches_and_cap():
    # Γ = 0.45, t_n = 0.1: Γ_m = 0.35; |v_je| = 0.5: disc = 0.35² - 2·0.5·0.45/40 = 0.11125
    vc = cruise_speed(0.5, 0.45, 0.1, V_M, A_M)
    assert vc == pytest.approx((0.35 - math.sqrt(0.11125)) * 40.0)
    assert vc == pytest.approx(0.658336, abs=1e-6)
    # the distance covered in Γ_m is |v_je|·Γ
    assert vc * 0.35 - vc ** 2 / (2 * A_M) == pytest.approx(0.5 * 0.45)
    # |v_je| = 10: disc < 0, so v_m^H
    assert cruise_speed(10.0, 0.45, 0.1, V_M, A_M) == V_M
    # |v_je| = 2: disc ≥ 0 but v_jc = 2.864 > v_m^H: capped
    assert (0.35 - math.sqrt(0.35 ** 2 - 2 * 2 * 0.45 / 40)) * 40 == pytest.approx(2.8645, abs=1e-3)
    assert cruise_speed(2.0, 0.45, 0.1, V_M, A_M) == V_M


def test_feasible_period_covers_exactly_speed_times_gamma_along_theta_e():
    gamma, speed, th_e = 0.45, 0.5, 1.0
    turn, t_turn, v_f = plan_period(0.0, th_e, speed, gamma, KIN, V_M, ZS)
    assert turn == pytest.approx(1.0) and t_turn == pytest.approx(turn_time(1.0, W_M, W_AM))
    x, y, th = pose_at((2.0, -1.0, 0.0), (turn, t_turn, v_f), KIN, gamma)
    assert th == pytest.approx(th_e)
    assert math.hypot(x - 2.0, y + 1.0) == pytest.approx(speed * gamma, rel=1e-12)
    assert math.atan2(y + 1.0, x - 2.0) == pytest.approx(th_e, abs=1e-12)


def test_only_turns_when_gamma_not_above_turn_time():
    gamma, th_e = 0.3, math.pi - 0.01      # needs t_n = 0.4137 > Γ
    assert turn_time(th_e, W_M, W_AM) > gamma
    turn, t_turn, v_f = plan_period(0.0, th_e, 0.5, gamma, KIN, V_M, ZS)
    assert v_f == 0.0 and t_turn == gamma
    assert turn == pytest.approx(0.5 * W_AM * (W_M / W_AM) ** 2 + W_M * (gamma - W_M / W_AM))
    assert turn == pytest.approx(2.22222, abs=1e-5)
    x, y, th = pose_at((1.0, 1.0, 0.0), (turn, t_turn, v_f), KIN, gamma)
    assert (x, y) == (1.0, 1.0) and th == pytest.approx(turn)


def test_turns_the_short_way_and_zero_speed_means_no_motion():
    turn, _, _ = plan_period(3.0, -3.0, 0.5, 0.45, KIN, V_M, ZS)
    assert turn == pytest.approx(2 * math.pi - 6.0)  # +0.283 rad across ±π, not -6
    assert plan_period(0.0, 2.0, 0.0, 0.45, KIN, V_M, ZS) == (0.0, 0.0, 0.0)


def test_pose_inside_a_period_is_continuous_and_monotone():
    turn, t_turn, v_f = plan_period(0.0, -2.0, 0.8, 0.6, KIN, V_M, ZS)
    ts = np.linspace(0.0, 0.6, 601)
    poses = np.array([pose_at((0.0, 0.0, 0.0), (turn, t_turn, v_f), KIN, t) for t in ts])
    assert np.all(np.diff(poses[:, 2]) <= 1e-15)           # turning one way only
    s = np.hypot(poses[:, 0], poses[:, 1])
    assert np.all(np.diff(s) >= -1e-15)                    # never backs up
    assert np.max(np.abs(np.diff(s))) <= V_M * 0.001 + 1e-12  # speed never above v_m^H


def _sampled_min(a, pa, b, pb, gamma, n=20001):
    ts = np.linspace(0.0, gamma, n)
    d = [math.dist(pose_at(tuple(a), tuple(pa), KIN, t)[:2],
                   pose_at(tuple(b), tuple(pb), KIN, t)[:2]) for t in ts]
    return min(d)


def _random_robot(rng, gamma):
    """A random start pose near the origin and a random period plan from it."""
    pose = np.array([*rng.uniform(-1, 1, 2), rng.uniform(-math.pi, math.pi)])
    plan = np.array(plan_period(pose[2], rng.uniform(-math.pi, math.pi), rng.uniform(0, 2),
                                gamma, KIN, V_M, ZS))
    return pose, plan


def test_exact_min_distance_matches_dense_sampling_on_random_periods():
    rng = np.random.default_rng(7)
    gamma = 0.45
    for _ in range(60):
        a, pa = _random_robot(rng, gamma)
        b, pb = _random_robot(rng, gamma)
        exact = min_distance_in_period((*a, pa), (*b, pb), gamma, A_M)
        sampled = _sampled_min(a, pa, b, pb, gamma)
        assert exact <= sampled + 1e-12            # never above any sampled distance
        assert exact == pytest.approx(sampled, abs=1e-4)


def test_exact_min_distance_head_on_crossing():
    # two robots already facing each other, 1.0 apart, both cruising toward each other:
    # they pass through the same point, so the minimum is 0 although both ends are 1.0 apart
    gamma = 0.6
    pa = np.array(plan_period(0.0, 0.0, 0.9, gamma, KIN, V_M, ZS))
    pb = np.array(plan_period(math.pi, math.pi, 0.9, gamma, KIN, V_M, ZS))
    d = min_distance_in_period((0.0, 0.0, 0.0, pa), (0.6, 0.0, math.pi, pb), gamma, A_M)
    assert d == pytest.approx(0.0, abs=1e-7)  # sqrt of a squared distance ~1e-16


def test_cutoff_keeps_the_minimum_exact_below_it():
    rng = np.random.default_rng(8)
    gamma = 0.6
    for _ in range(300):
        a, pa = _random_robot(rng, gamma)
        b, pb = _random_robot(rng, gamma)
        exact = min_distance_in_period((*a, pa), (*b, pb), gamma, A_M)
        cutoff = rng.uniform(0, 2)
        got = min_distance_in_period((*a, pa), (*b, pb), gamma, A_M, cutoff)
        if exact < cutoff:
            assert got == exact
        else:
            assert got >= cutoff and got >= exact
