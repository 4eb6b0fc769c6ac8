"""The Gymnasium environments and the native vector env."""

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env
from gymnasium.vector import AutoresetMode

import wlv
from wlv.envs import OBSERVATION_NAMES, WlvEnv, WlvVectorEnv

# short episodes keep the tests quick: 0.6 s, the wheels from 0.3 s
SHORT = {"duration_s": 0.6}


def test_check_env_passes_for_both_tasks():
    check_env(gym.make("wlv/Level-v0", set=SHORT).unwrapped, skip_render_check=True)
    check_env(gym.make("wlv/Course-v0", set=SHORT).unwrapped, skip_render_check=True)


def test_the_observation_is_what_the_robot_measures():
    env = WlvEnv(set=SHORT)
    obs, _ = env.reset(seed=3)
    assert obs.shape == (len(OBSERVATION_NAMES) + 3,)
    assert env.observation_space.contains(obs)
    # standing level and symmetric: small roll and pitch, the left legs' encoders read what
    # the right ones do (to their 0.022 deg resolution and noise), no set speed yet
    name = OBSERVATION_NAMES.index
    assert abs(obs[name("roll_rad")]) < 0.01 and abs(obs[name("pitch_rad")]) < 0.01
    for joint in ("hip_rad", "knee_rad"):
        for front, rear in (("fl", "fr"), ("rl", "rr")):
            assert obs[name(f"{front}_{joint}")] == pytest.approx(obs[name(f"{rear}_{joint}")], abs=1e-3)
    assert obs[name("set_speed_m_s")] == 0.0
    truth = WlvEnv(set=SHORT, truth=True)
    assert truth.reset(seed=3)[0].shape == (len(OBSERVATION_NAMES) + 3 + 8,)


def test_seeded_resets_are_bit_identical_and_seeds_differ():
    def episode(seed):
        env = WlvEnv(set=SHORT)
        obs, _ = env.reset(seed=seed)
        rng = np.random.default_rng(0)
        trace = [obs]
        done = False
        while not done:
            obs, r, term, trunc, _ = env.step(rng.uniform(-1, 1, 3).astype(np.float32))
            trace.append(obs)
            trace.append(np.array([r], np.float32))
            done = term or trunc
        return np.concatenate(trace)

    a, b, c = episode(5), episode(5), episode(6)
    assert np.array_equal(a, b)
    assert not np.array_equal(a, c)


def test_random_terrains_differ_by_seed_and_fixed_ones_do_not():
    env = WlvEnv(set=SHORT)
    env.reset(seed=1)
    t1 = env.episode_toml()
    env.reset(seed=2)
    assert env.episode_toml() != t1
    fixed = WlvEnv(set=SHORT, terrain="fixed")
    fixed.reset(seed=1)
    f1 = fixed.episode_toml().split("[sensors]")[0]
    fixed.reset(seed=2)
    assert fixed.episode_toml().split("[sensors]")[0] == f1


def test_a_collapse_terminates_the_episode():
    # every motor at its full negative torque: the legs fold and the body hits the ground
    env = WlvEnv(action="torques", set={"duration_s": 3.0})
    env.reset(seed=0)
    for _ in range(300):
        _, r, term, trunc, info = env.step(-np.ones(12, np.float32))
        if term or trunc:
            break
    assert term and not trunc, info
    assert "failure" in info and r == 0.0


def test_a_step_reports_its_reward_terms():
    env = WlvEnv(set=SHORT)
    env.reset(seed=0)
    _, r, _, _, info = env.step(np.zeros(3, np.float32))
    terms = info["reward_terms"]
    assert set(terms) == set(wlv.REWARD_TERMS)
    assert r == pytest.approx(1.0 + sum(terms.values()))


def test_bad_actions_and_arguments_are_errors():
    env = WlvEnv(set=SHORT)
    with pytest.raises(wlv.SimulationError, match="reset"):
        env.core.step(np.zeros(3, np.float32))
    env.reset(seed=0)
    with pytest.raises(ValueError):
        env.step(np.zeros(4, np.float32))
    with pytest.raises(wlv.ScenarioError, match="allowed `posture`"):
        WlvEnv(action="thrust")
    with pytest.raises(wlv.ScenarioError, match="course"):
        WlvEnv(task="course")  # learn-level has no course
    # NaN actions are no action
    obs, r, term, _, _ = env.step(np.full(3, np.nan, np.float32))
    assert np.all(np.isfinite(obs)) and not term


def test_make_vec_gives_the_native_vector_env():
    venv = gym.make_vec("wlv/Level-v0", num_envs=3, set=SHORT)
    assert isinstance(venv, WlvVectorEnv)
    assert venv.metadata["autoreset_mode"] == AutoresetMode.NEXT_STEP
    obs, _ = venv.reset(seed=10)
    assert obs.shape == (3, len(OBSERVATION_NAMES) + 3)


@pytest.mark.parametrize("mode", [AutoresetMode.NEXT_STEP, AutoresetMode.SAME_STEP])
def test_the_vector_env_matches_single_envs(mode):
    n = 3
    venv = WlvVectorEnv(n, set=SHORT, autoreset_mode=mode)
    obs, _ = venv.reset(seed=20)
    singles = [WlvEnv(set=SHORT) for _ in range(n)]
    # environment i of reset(seed=s) is a single env's reset(seed=s + i)
    for i, e in enumerate(singles):
        so, _ = e.reset(seed=20 + i)
        assert np.array_equal(obs[i], so)
    rng = np.random.default_rng(1)
    ended = np.zeros(n, bool)
    for _ in range(70):
        a = rng.uniform(-1, 1, (n, 3)).astype(np.float32)
        vo, vr, vterm, vtrunc, info = venv.step(a)
        for i, e in enumerate(singles):
            if ended[i]:
                continue
            so, sr, sterm, strunc, _ = e.core.step(a[i])
            if mode == AutoresetMode.SAME_STEP and (sterm or strunc):
                assert info["_final_obs"][i]
                assert np.array_equal(info["final_obs"][i], so)
            else:
                assert np.array_equal(vo[i], so)
            assert vr[i] == sr and vterm[i] == sterm and vtrunc[i] == strunc
            if sterm or strunc:
                ended[i] = True
    # 0.6 s of 10 ms steps: every episode ended
    assert ended.all()


def test_the_vector_env_takes_a_seed_for_each_env():
    venv = WlvVectorEnv(2, set=SHORT)
    obs, _ = venv.reset(seed=[7, 3])
    for i, seed in enumerate([7, 3]):
        so, _ = WlvEnv(set=SHORT).reset(seed=seed)
        assert np.array_equal(obs[i], so)
