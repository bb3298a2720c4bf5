"""The RL environment (issue 14): the ecosystem's conformance tests, spaces, the SVF equality
with ``simulate``, BatchHuntEnv against lone envs, finiteness under random actions."""

import hashlib
import math
import re
from pathlib import Path

import numpy as np

from swarmhunt.model.status import control_modes, saved_fb_state
import pytest

pytest.importorskip("pettingzoo")
pytest.importorskip("gymnasium")

import gymnasium  # noqa: E402
from gymnasium.utils.env_checker import check_env  # noqa: E402
from pettingzoo.test import parallel_api_test, parallel_seed_test  # noqa: E402

from swarmhunt import load_scenario, simulate  # noqa: E402
from swarmhunt.engine.run import make_world  # noqa: E402
from swarmhunt.engine.state import CLK_CONTACTS, MIN_ROBOT_ROBOT, WorldState  # noqa: E402
from swarmhunt.env import (  # noqa: E402
    OBS_FIELDS, OBS_OFFSET, BatchHuntEnv, gym_env, parallel_env,
)
from swarmhunt.env.worlds import HuntWorlds  # noqa: E402
from stored import check_stored  # noqa: E402  (tests/stored.py)


def test_parallel_api_conformance():
    parallel_api_test(parallel_env("paper-sim2", max_periods=40), num_cycles=1000)


def test_parallel_seed_conformance():
    parallel_seed_test(lambda: parallel_env("paper-sim1", max_periods=30))


@pytest.mark.filterwarnings("ignore:.*Box observation space m:UserWarning")
def test_gym_check_env_and_registry():
    # (the target's distance and velocity are unbounded: ±inf bounds, which check_env flags)
    env = gym_env("paper-sim1", max_periods=20)
    check_env(env, skip_render_check=True)
    made = gymnasium.make("swarmhunt/Hunt-v0", scenario="paper-sim1", max_periods=5)
    obs, _ = made.reset(seed=3)
    assert obs.shape == made.observation_space.shape == (12 * env.worlds.obs_size,)
    assert made.observation_space.contains(obs)
    made.close()


@pytest.mark.parametrize("name", ["paper-sim1", "paper-sim2"])
def test_spaces_contain_every_observation(name):
    env = parallel_env(name, max_periods=60, last_action=True)
    for seed in (0, 7):
        obs, _ = env.reset(seed=seed)
        for a in env.possible_agents:
            env.action_space(a).seed(seed)
        seen_kinds = np.zeros(3)
        while True:
            for a, o in obs.items():
                assert env.observation_space(a).contains(o), (a, o)
                seen_kinds += o[OBS_OFFSET["a_kind"]:OBS_OFFSET["a_kind"] + 3]
            assert env.state_space.contains(env.state())
            # the actions are outside the box half the time: the env clips them
            acts = {a: 2.0 * env.action_space(a).sample() for a in env.agents}
            obs, rew, term, trunc, _ = env.step(acts)
            assert all(math.isfinite(r) for r in rew.values())
            if not env.agents:
                break
        if name == "paper-sim2":
            assert seen_kinds[1] > 0, "the obstacles' points were never sensed"


def _svf_through_env(scenario, periods):
    """Step the env with the zero residual (SVF's own decision) and compare every state with
    simulate's records, bit for bit."""
    run = simulate(scenario, periods=periods)
    env = parallel_env(scenario, action="residual", max_periods=periods)
    env.reset(seed=run.scenario.seed)
    w = env.worlds
    zero = {a: np.zeros(2, dtype=np.float32) for a in env.possible_agents}
    contacts = []
    k = 0
    while env.agents:
        np.testing.assert_array_equal(w.state.pose[0], run.robot_pose[k])
        np.testing.assert_array_equal(w.state.prey[0, :2], run.prey_pose[k, :2])
        _, _, term, trunc, _ = env.step(zero)
        n = w.state.clock[0, CLK_CONTACTS]
        contacts.append(w.state.contacts[0, :n].copy())
        k += 1
        if k < len(run.control_mode):     # (a robot lost at period k's start is not yet)
            keep = w.config.loss_at[0] != k
            modes = control_modes(w.state.fb[0, :, 0], w.state.status[0])
            np.testing.assert_array_equal(modes[keep], run.control_mode[k - 1, keep])
    np.testing.assert_array_equal(w.state.pose[0], run.final_pose)
    np.testing.assert_array_equal(saved_fb_state(w.state.fb[0], w.state.status[0]), run.fb_state)
    np.testing.assert_array_equal(np.concatenate(contacts), run.contacts)
    assert k == run.metrics["periods"]
    assert all(term.values()) == run.metrics["captured"]
    # the exact minimum robot distance over the episode (the robot-pair search, grid or not)
    assert float(w.state.minima[0, MIN_ROBOT_ROBOT]) == run.metrics["min_robot_distance"]
    return run


def test_svf_policy_reproduces_simulate_sim1():
    run = _svf_through_env("paper-sim1", 300)
    assert run.metrics["captured"]          # the episode ended by termination, not the limit


def test_svf_policy_reproduces_simulate_sim2():
    run = _svf_through_env("paper-sim2", 400)
    assert run.metrics["following_barriers_entries"] > 0   # following barriers was exercised
    assert run.metrics["captured"]


@pytest.mark.parametrize("on_collision", ["record", "disable"])
def test_svf_policy_reproduces_simulate_with_contacts(on_collision):
    """Larger robots (r = 0.8) touch on paper-sim1: contact records, and with "disable" the
    inert robots, go through the env unchanged."""
    sc = load_scenario("paper-sim1").with_changes(params={"robot_radius": 0.8},
                                                  on_collision=on_collision)
    run = _svf_through_env(sc, 300)
    assert len(run.contacts) > 0
    assert (run.metrics["disabled_robots"] > 0) == (on_collision == "disable")


def test_svf_policy_reproduces_simulate_with_the_grid():
    """A world large enough for the neighbour grid (hard-clutter: 12 robots, 375 objects):
    the env's step starts each period from the sensing the step before left (the grid's cells
    built again from the held state), and every state equals simulate's."""
    from swarmhunt.engine.run import make_world
    from swarmhunt.model.sensing import uses_grid

    sc = load_scenario("hard-clutter")
    w = make_world(sc, sc.seed)
    assert uses_grid(len(sc.robots), len(sc.robots) + len(w.geometry.pts_body))
    _svf_through_env(sc, 150)


def test_parallel_batch_equals_the_serial_one():
    """``BatchHuntEnv(parallel=True)`` (prange over worlds, a scratch per world) gives the
    serial step's outputs bit for bit: with the safety stage (its scratch arrays), faults (a
    vanish loss, sensing noise) and autoreset. (An inlined prange body once made them
    differ.)"""
    faults = [{"kind": "robot_loss", "robots": [0, 3], "period": 5, "mode": "vanish"},
              {"kind": "sensor_noise", "sigma_target": 0.2, "sigma_neighbour": 0.1}]
    for sc, action in ((load_scenario("paper-sim1").with_changes(safety={"kind": "bvc"}),
                        "residual"),
                       (load_scenario("paper-sim1").with_changes(faults=faults), "velocity")):
        outs = []
        for parallel in (False, True):
            env = BatchHuntEnv(sc, num_envs=5, action=action, max_periods=20,
                               parallel=parallel)
            out = [env.reset(seed=3)]
            rng = np.random.default_rng(1)
            for k in range(45):
                act = rng.uniform(-1.2, 1.2, (5, env.num_agents, 2))
                if action == "residual" and k % 2 == 0:
                    act[:] = 0.0
                obs, rew, term, trunc, info = env.step(act)
                out += [obs, rew, term, trunc, info["final_obs"], env.state()]
            outs.append(out)
        assert any(o.any() for o in outs[0][4::6])          # some episode was truncated
        for a, b in zip(*outs):
            np.testing.assert_array_equal(a, b)


def test_run_world_refuses_a_held_control():
    """``Control.held`` says the scratch holds the state's sensing from the call before:
    only run_world_held, whose caller keeps that scratch, may be given it; run_world
    allocates a fresh scratch, so it refuses (instead of deciding on garbage)."""
    from swarmhunt.engine.loop import EMPTY_RECORD, call_kernel, control, run_batch_serial
    from swarmhunt.engine.loop import world_switches

    w = make_world(load_scenario("paper-sim1"), 0)
    with pytest.raises(ValueError, match="Control.held needs run_world_held"):
        call_kernel(run_batch_serial, w.state, w.geometry, w.config, EMPTY_RECORD,
                    control(5, False, held=True), *world_switches(w, False))
    assert w.state.clock[0, 0] == 0                 # nothing ran


def test_svf_policy_reproduces_simulate_with_faults():
    """Faults drawn from the seed (a vanish loss, sensing noise, actuation noise) go through
    the env's reset and step exactly as through simulate."""
    faults = [{"kind": "robot_loss", "robots": [0, 3], "period": 15, "mode": "vanish"},
              {"kind": "sensor_noise", "sigma_target": 0.2, "sigma_neighbour": 0.1},
              {"kind": "actuation_noise", "sigma_turn": 0.05, "sigma_travel": 0.05}]
    sc = load_scenario("paper-sim1").with_changes(faults=faults, seed=4)
    run = _svf_through_env(sc, 120)
    assert run.metrics["lost_robots"] == 2 and run.metrics["disabled_robots"] == 0


def test_no_capture_when_every_robot_is_disabled():
    # r = 1.2 with "disable": every robot is disabled in period 0; Fig 4's test skips disabled
    # robots, and with none left it does not pass (the engine needs one robot taking part):
    # no termination, no bonus, the episode runs to its truncation
    sc = load_scenario("paper-sim1").with_changes(params={"robot_radius": 1.2},
                                                  on_collision="disable")
    env = parallel_env(sc, action="residual", max_periods=3)
    env.reset(seed=1)
    for k in range(3):
        _, rew, term, trunc, _ = env.step({a: np.zeros(2) for a in env.agents})
        assert not any(term.values()) and max(rew.values()) < 0.0
    assert all(trunc.values())
    assert simulate(sc, seed=1, periods=30).metrics["captured"] is False


def test_batch_equals_single_envs():
    n, periods = 4, 25
    batch = BatchHuntEnv("paper-sim2", num_envs=n, max_periods=periods)
    obs = batch.reset(seed=10)
    singles = [parallel_env("paper-sim2", max_periods=periods) for _ in range(n)]
    first = [s.reset(seed=10 + i)[0] for i, s in enumerate(singles)]
    rng = np.random.default_rng(5)
    for i in range(n):
        np.testing.assert_array_equal(obs[i], np.stack(list(first[i].values())))
    for _ in range(periods):
        act = rng.uniform(-1, 1, (n, batch.num_agents, 2))
        obs, rew, term, trunc, info = batch.step(act)
        for i, s in enumerate(singles):
            o, r, te, tr, _ = s.step({a: act[i, j] for j, a in enumerate(s.possible_agents)})
            np.testing.assert_array_equal(info["final_obs"][i], np.stack(list(o.values())))
            np.testing.assert_array_equal(rew[i], list(r.values()))
            assert term[i] == te["robot_0"] and trunc[i] == tr["robot_0"]
    # every world reached the limit at the last step and was reset with seed 10 + i + n
    assert trunc.all() and (info["seed"] == 10 + np.arange(n) + n).all()
    np.testing.assert_array_equal(info["episode_length"], periods)
    for i in range(n):
        fresh = parallel_env("paper-sim2", max_periods=periods).reset(seed=10 + i + n)[0]
        np.testing.assert_array_equal(obs[i], np.stack(list(fresh.values())))


def test_reset_state_equals_make_world():
    w = HuntWorlds("paper-sim2", num=3)
    w.reset_worlds([0, 1, 2], [4, 5, 6])
    for i, seed in enumerate([4, 5, 6]):
        ref = make_world(w.scenario, seed, max_contacts=w.state.contacts.shape[1]).state
        for f in WorldState._fields:
            if f not in ("pts", "obs_near"):       # these two are re-sensed at reset
                np.testing.assert_array_equal(getattr(w.state, f)[i], getattr(ref, f)[0], f)


def test_random_actions_with_obstacles_stay_finite():
    env = BatchHuntEnv("paper-sim2", num_envs=6, max_periods=80, last_action=True)
    obs = env.reset(seed=0)
    rng = np.random.default_rng(1)
    hits = 0
    for _ in range(200):
        obs, rew, term, trunc, info = env.step(rng.uniform(-1.5, 1.5, (6, env.num_agents, 2)))
        body = obs[..., [i for name, size, _ in OBS_FIELDS if name not in
                         ("target_position", "target_velocity")
                         for i in range(OBS_OFFSET[name], OBS_OFFSET[name] + size)]]
        assert np.all(np.isfinite(obs)) and np.all(np.isfinite(rew))
        assert body.min() >= -1.0 and body.max() <= 1.0
        hits += int(np.sum(env.worlds.n_obstacle) + np.sum(env.worlds.n_robot))
    assert hits > 0, "random actions never produced a contact: the penalty went untested"


def test_action_frame_and_reward_terms():
    """A pure ŷ' action drives each robot straight at the target (they start facing it, so no
    turn), a pure x̂' action sideways; the reward is the documented radial term."""
    env = parallel_env("paper-sim1", max_periods=5, reward=dict(spacing=0.0))
    env.reset(seed=2)
    w = env.worlds
    p0 = w.state.pose[0, :, :2].copy()
    to_target = w.state.prey[0, :2] - p0
    to_target /= np.linalg.norm(to_target, axis=1, keepdims=True)
    _, rew, _, _, info = env.step({a: np.array([0.0, 1.0]) for a in env.agents})
    d = w.state.pose[0, :, :2] - p0
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    np.testing.assert_allclose(d, to_target, atol=1e-12)
    after = np.array([info[a]["radial_error"] for a in env.possible_agents])
    np.testing.assert_allclose(list(rew.values()), -np.abs(after) / 9.0)   # c_r = 9
    # x' = (ŷ' rotated by -90°): a sideways step turns each robot to ŷ' rotated by -90°
    yx, yy = w.frame[0, :, 0].copy(), w.frame[0, :, 1].copy()
    env.step({a: np.array([1.0, 0.0]) for a in env.agents})
    th = w.state.pose[0, :, 2]
    np.testing.assert_allclose(np.cos(th), yy, atol=1e-9)
    np.testing.assert_allclose(np.sin(th), -yx, atol=1e-9)


def test_bad_options_are_rejected():
    with pytest.raises(ValueError, match="action"):
        parallel_env("paper-sim1", action="torque")
    with pytest.raises(ValueError, match="reward.radius"):
        parallel_env("paper-sim1", reward=dict(radius=1.0))
    with pytest.raises(ValueError, match="hunting_radius"):
        parallel_env("paper-sim1", params=dict(hunting_radius=-1.0))
    with pytest.raises(ValueError, match="max_periods"):
        BatchHuntEnv("paper-sim1", max_periods=0)
    env = BatchHuntEnv("paper-sim1", num_envs=2, max_periods=3)
    env.reset()
    with pytest.raises(ValueError, match="shape"):
        env.step(np.zeros((2, 3, 2)))
    with pytest.raises(ValueError, match="finite"):
        env.step(np.full((2, 12, 2), np.nan))


def test_params_option_reaches_the_engine():
    env = parallel_env("paper-sim1", max_periods=3, params=dict(hunting_radius=7.0))
    obs, info = env.reset(seed=0)
    w = env.worlds
    d = np.hypot(*(w.state.prey[0, :2] - w.state.pose[0, 0, :2]))
    assert info["robot_0"]["radial_error"] == pytest.approx(d - 7.0)
    assert obs["robot_0"][OBS_OFFSET["target_position"] + 1] == pytest.approx(d / 7.0, rel=1e-6)


def test_render_rgb_array():
    env = parallel_env("paper-sim2", max_periods=3, render_mode="rgb_array")
    env.reset(seed=0)
    env.step({a: np.zeros(2) for a in env.agents})
    img = env.render()
    assert img.dtype == np.uint8 and img.ndim == 3 and img.shape[2] == 3
    assert img.std() > 0                 # something was drawn


def test_both_faces_render_the_same_frame():
    """One render for the Gymnasium and the PettingZoo face: the same world, the same
    pixels; None without render_mode; an error before reset()."""
    par = parallel_env("paper-sim2", max_periods=3, render_mode="rgb_array")
    gym = gym_env("paper-sim2", max_periods=3, render_mode="rgb_array")
    with pytest.raises(RuntimeError, match="before reset"):
        gym.render()
    par.reset(seed=4)
    gym.reset(seed=4)
    for _ in range(2):
        par.step({a: np.array([0.3, 0.5]) for a in par.agents})
        gym.step(np.tile([0.3, 0.5], par.worlds.m))
    a, b = par.render(), gym.render()
    assert a.shape == b.shape and a.dtype == np.uint8 and a.std() > 0
    np.testing.assert_array_equal(a, b)
    par.reset(seed=5)
    assert not np.array_equal(par.render(), a)        # another world, another frame
    assert gym_env("paper-sim2", max_periods=3).render() is None


# --- bad input (issue 23): one clear error naming the argument, the value, what is allowed ------

BAD_SEEDS = [2 ** 63, 2 ** 64, -1, "abc", float("nan"), [1], 1.5, -0.5, "3", True,
             np.float64(2.0)]


@pytest.fixture(scope="module")
def faces():
    return (parallel_env("paper-sim1", max_periods=2), gym_env("paper-sim1", max_periods=2),
            BatchHuntEnv("paper-sim1", num_envs=3, max_periods=2))


def test_bad_seeds_are_refused_by_every_face(faces):
    par, gym, batch = faces
    for bad in BAD_SEEDS:
        for reset in (par.reset, gym.reset, batch.reset):
            with pytest.raises(ValueError) as e:
                reset(seed=bad)
            assert str(e.value).startswith(f"seed = {bad!r}: must be a whole number in "
                                           "[0, 2^63)"), (bad, str(e.value))
    # the largest seed works; reset() then goes on with seed 0, not 2^63
    par.reset(seed=2 ** 63 - 1)
    assert par.worlds.seeds[0] == 2 ** 63 - 1
    par.reset()
    assert par.worlds.seeds[0] == 0
    gym.reset(seed=np.int64(5))                        # NumPy integers are whole numbers
    assert gym.worlds.seeds[0] == 5
    # the batch's worlds take seed + i: the largest base leaves room for all three
    batch.reset(seed=2 ** 63 - 3)
    assert list(batch.worlds.seeds) == [2 ** 63 - 3, 2 ** 63 - 2, 2 ** 63 - 1]
    with pytest.raises(ValueError, match=r"seed = 9223372036854775806: world i starts with "
                                         r"seed \+ i, .* \[0, 2\^63 - 3\]"):
        batch.reset(seed=2 ** 63 - 2)
    # its autoreset seeds (seed + i + e·N) past 2^63 are an error, never a wrapped seed
    with pytest.raises(ValueError, match=r"seed = 9223372036854775808: must be"):
        for _ in range(3):
            batch.step(np.zeros((3, 12, 2)))


def test_bad_rewards_are_refused():
    with pytest.raises(ValueError, match=r"reward.radial = 1e\+308: must be a finite number "
                                         r"in \[-1e\+06, 1e\+06\]"):
        parallel_env("paper-sim1", reward={"radial": 1e308})
    with pytest.raises(ValueError, match=r"reward.time = inf: must be a finite number"):
        BatchHuntEnv("paper-sim1", reward={"time": math.inf})
    with pytest.raises(ValueError, match=r"reward = \[1, 2\]: give a mapping of term to weight"):
        gym_env("paper-sim1", reward=[1, 2])
    # the largest weights allowed give finite rewards even far from the circle
    big = {k: 1e6 for k in ("radial", "spacing", "collision", "obstacle", "capture", "time")}
    env = BatchHuntEnv("paper-sim1", num_envs=2, max_periods=5, reward=big)
    env.reset(seed=0)
    for _ in range(5):
        _, r, *_ = env.step(np.ones((2, 12, 2)))
        assert np.all(np.isfinite(r))


def test_gym_action_shape_and_episode_order(faces):
    _, gym, _ = faces
    with pytest.raises(RuntimeError, match=r"before reset\(\): call reset\(\) first"):
        gym_env("paper-sim1").step(np.zeros(24))
    gym.reset(seed=0)
    for bad in (np.zeros(25), np.zeros((12, 2)), np.zeros(23)):
        with pytest.raises(ValueError, match=rf"action: shape {re.escape(str(bad.shape))}, "
                                             r"expected \(24,\)"):
            gym.step(bad)
    with pytest.raises(ValueError, match=r"action: must be 24 numbers, got 'left'"):
        gym.step("left")
    ends = [gym.step(np.zeros(24))[2:4] for _ in range(2)]    # max_periods = 2
    assert ends == [(False, False), (False, True)]
    with pytest.raises(RuntimeError, match=r"after the episode ended \(terminated or "
                                           r"truncated\): call reset\(\) first"):
        gym.step(np.zeros(24))
    gym.reset(seed=1)
    gym.step(np.zeros(24))                                     # a reset makes it steppable


def test_parallel_step_before_reset_says_so():
    env = parallel_env("paper-sim1", max_periods=1)
    with pytest.raises(RuntimeError, match=r"step\(\) before reset\(\): call reset\(\) first"):
        env.step({})
    env.reset(seed=0)
    env.step({a: np.zeros(2) for a in env.agents})
    with pytest.raises(RuntimeError, match=r"after the episode ended: call reset\(\) first"):
        env.step({})


def test_num_envs_is_refused_before_allocating():
    from swarmhunt.env.worlds import MAX_WORLD_BYTES

    with pytest.raises(ValueError, match=r"num_envs = 1000000000: the worlds would take about "
                                         r"[0-9.,]+ GiB \([0-9,]+ bytes each\), more than the "
                                         r"cap of 16 GiB; at most [0-9,]+ worlds") as e:
        BatchHuntEnv("paper-sim1", num_envs=10 ** 9)
    most = int(str(e.value).rsplit("at most ", 1)[1].split()[0].replace(",", ""))
    per = int(str(e.value).split("(")[1].split()[0].replace(",", ""))
    assert most * per <= MAX_WORLD_BYTES < (most + 1) * per


def test_batch_env_has_spaces():
    env = BatchHuntEnv("paper-sim1", num_envs=4, max_periods=3, last_action=True)
    assert isinstance(env.action_space, gymnasium.spaces.Box)
    assert env.action_space.shape == (4, 12, 2) and env.action_space.dtype == np.float32
    assert env.observation_space.shape == (4, 12, env.obs_size) == (4, 12, 25)
    obs = env.reset(seed=0)
    assert env.observation_space.contains(obs)
    env.action_space.seed(0)
    obs, *_ = env.step(env.action_space.sample())
    assert env.observation_space.contains(obs)


def test_batch_spaces_without_gymnasium(monkeypatch):
    from swarmhunt.env import spaces as sp

    monkeypatch.setattr(sp, "find_spec", lambda name: None)
    act, obs = sp.batch_spaces(3, 12, False)
    assert isinstance(act, sp.ArrayBox) and act.shape == (3, 12, 2)
    assert obs.shape == (3, 12, 23) and act.contains(np.zeros((3, 12, 2)))
    assert not act.contains(np.full((3, 12, 2), 1.5)) and not act.contains(np.zeros((3, 12)))


# the fuzzer's RL-env finds (tests/fixtures/bad-input/studies-and-env/env_inputs.py prints
# "label -> result" per case): each line's expected outcome
ENV_FIXTURE_EXPECTED = {
    "parallel reset(seed=2**63)": "ValueError seed = 9223372036854775808: must be a whole "
                                  "number in [0, 2^63)",
    "batch reset(seed=2**63-1)": "ValueError seed = 9223372036854775807: world i starts with "
                                 "seed + i",
    "parallel reset(seed='abc')": "ValueError seed = 'abc': must be a whole number in [0, 2^63)",
    "parallel reset(seed=-0.5)": "ValueError seed = -0.5: must be a whole number in [0, 2^63)",
    "gym step x5 with max_periods=2 (terminated, truncated, period)":
        "RuntimeError step() after the episode ended (terminated or truncated): call reset()",
    "parallel reward={'radial': 1e308}": "ValueError reward.radial = 1e+308: must be a finite "
                                         "number in [-1e+06, 1e+06]",
    "parallel env reward=[1,2]": "ValueError reward = [1, 2]: give a mapping of term to weight",
    "gym action of 2m+1 numbers": "ValueError action: shape (25,), expected (24,)",
}


def test_env_fixture_cases_each_give_their_error(capsys):
    import runpy
    from pathlib import Path

    path = Path(__file__).parent / "fixtures/bad-input/studies-and-env/env_inputs.py"
    runpy.run_path(str(path), run_name="__main__")
    lines = capsys.readouterr().out.splitlines()
    got = dict(line.split(" -> ", 1) for line in lines)
    assert set(got) == set(ENV_FIXTURE_EXPECTED)
    for label, want in ENV_FIXTURE_EXPECTED.items():
        assert got[label].startswith(want), (label, got[label])


def test_a_cold_env_says_it_compiles_once(monkeypatch, capsys):
    """Issue 23: the first reset() compiled for up to two minutes in silence."""
    import swarmhunt._cache
    from swarmhunt.env import BatchHuntEnv, worlds

    monkeypatch.setattr(worlds, "_SAID", [])
    monkeypatch.setattr(swarmhunt._cache, "cold", lambda kernel: True)
    BatchHuntEnv("paper-sim1", num_envs=1)
    BatchHuntEnv("paper-sim1", num_envs=1)
    assert capsys.readouterr().err.count("compiling the environment's kernels") == 1
    monkeypatch.setattr(worlds, "_SAID", [])
    monkeypatch.setattr(swarmhunt._cache, "cold", lambda kernel: False)
    BatchHuntEnv("paper-sim1", num_envs=1)
    assert "compiling" not in capsys.readouterr().err


# --- the outputs as before the restructured step (issue 25) -----------------------------------
# tests/data/env_digests.json was written from the env before its step was restructured (the
# buffers bundle, the observation without a second call of svf_terms, preallocated outputs).
# Each case runs a fixed sequence of seeded actions through one face and hashes every array it
# returns (observations, rewards, terminations, truncations, each info field), step after step.
# A change that alters the env's outputs on purpose regenerates them with
# SWARMHUNT_REGEN_DIGESTS=1 python -m pytest tests/test_env.py -k digests, and says so.
ENV_DIGESTS = Path(__file__).parent / "data" / "env_digests.json"
FAULTS = [{"kind": "robot_loss", "robots": [0, 3], "period": 6, "mode": "vanish"},
          {"kind": "sensor_noise", "sigma_target": 0.2, "sigma_neighbour": 0.1},
          {"kind": "actuation_noise", "sigma_turn": 0.05, "sigma_travel": 0.05}]


def _scenario(name):
    if name == "sim1-contacts":       # larger robots touch; "disable" makes them inert
        return load_scenario("paper-sim1").with_changes(params={"robot_radius": 0.8},
                                                        on_collision="disable")
    if name == "sim1-faults":
        return load_scenario("paper-sim1").with_changes(faults=FAULTS, seed=4)
    return name


class _Hash:
    """Running SHA-256 digests of arrays, one per output name."""

    def __init__(self):
        self.h = {}

    def add(self, key, value):
        a = np.ascontiguousarray(np.asarray(value))
        h = self.h.setdefault(key, hashlib.sha256())
        h.update(str(a.dtype).encode() + str(a.shape).encode() + a.tobytes())

    def digests(self):
        return {k: h.hexdigest() for k, h in sorted(self.h.items())}


def _batch(name, action, steps, n=3, max_periods=20, last_action=True, svf_every=3):
    env = BatchHuntEnv(_scenario(name), num_envs=n, action=action, max_periods=max_periods,
                       last_action=last_action)
    out = _Hash()
    out.add("reset_obs", env.reset(seed=7))
    rng = np.random.default_rng(3)
    for k in range(steps):
        act = rng.uniform(-1.3, 1.3, (n, env.num_agents, 2))
        if action == "residual" and k % svf_every == 0:
            act[:] = 0.0                       # SVF's own decision on some steps
        obs, rew, term, trunc, info = env.step(act)
        for key, value in (("obs", obs), ("rew", rew), ("term", term), ("trunc", trunc),
                           *sorted(info.items())):
            out.add(key, value)
        out.add("state", env.state())
    return out.digests()


def _parallel(name, action, steps, max_periods=20):
    env = parallel_env(_scenario(name), action=action, max_periods=max_periods,
                       last_action=True)
    out = _Hash()
    rng = np.random.default_rng(4)
    obs, infos = env.reset(seed=2)
    for k in range(steps):
        if not env.agents:
            obs, infos = env.reset()
        out.add("obs", np.stack([obs[a] for a in env.agents]))
        out.add("infos", [[float(v) for v in i.values()] for i in infos.values()])
        act = {a: rng.uniform(-1.3, 1.3, 2) for a in env.agents}
        obs, rew, term, trunc, infos = env.step(act)
        out.add("agents", [int(a.split("_")[1]) for a in rew])
        out.add("rew", list(rew.values()))
        out.add("term", list(term.values()) + list(trunc.values()))
    out.add("state", env.state())
    return out.digests()


def _gym(name, action, steps, max_periods=20):
    env = gym_env(_scenario(name), action=action, max_periods=max_periods)
    out = _Hash()
    rng = np.random.default_rng(5)
    obs, info = env.reset(seed=2)
    for k in range(steps):
        out.add("obs", obs)
        out.add("info", list(info.values()))
        obs, r, te, tr, info = env.step(rng.uniform(-1.3, 1.3, env.action_space.shape))
        out.add("rew", r)
        out.add("done", [te, tr])
        if te or tr:
            obs, info = env.reset()
    return out.digests()


DIGEST_CASES = {
    "batch/paper-sim1/velocity": lambda: _batch("paper-sim1", "velocity", 50),
    "batch/paper-sim1/residual": lambda: _batch("paper-sim1", "residual", 50),
    # SVF alone to capture (termination, the capture bonus, autoreset after it)
    "batch/paper-sim1/svf": lambda: _batch("paper-sim1", "residual", 320, n=2, max_periods=300,
                                           last_action=False, svf_every=1),
    "batch/paper-sim2/velocity": lambda: _batch("paper-sim2", "velocity", 45),
    "batch/sim1-contacts/residual": lambda: _batch("sim1-contacts", "residual", 45),
    "batch/sim1-faults/velocity": lambda: _batch("sim1-faults", "velocity", 45),
    "parallel/paper-sim1/velocity": lambda: _parallel("paper-sim1", "velocity", 50),
    "parallel/paper-sim2/residual": lambda: _parallel("paper-sim2", "residual", 45),
    "gym/paper-sim1/velocity": lambda: _gym("paper-sim1", "velocity", 50),
    "gym/sim1-faults/residual": lambda: _gym("sim1-faults", "residual", 45),
}


@pytest.mark.parametrize("case", sorted(DIGEST_CASES))
def test_env_outputs_match_stored_digests(case):
    check_stored(ENV_DIGESTS, case, DIGEST_CASES[case]())
