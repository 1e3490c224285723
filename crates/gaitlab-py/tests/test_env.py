"""The Gymnasium environments: the checker, reproducibility, the vector env against single
envs, frames, errors."""

import math
import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import gaitlab

SHORT = {"episode": {"duration_s": 2.4}}  # three samples at 1.25 Hz: quick episodes


def rollout(env, seed, actions):
    obs, info = env.reset(seed=seed)
    out = [(obs, info["episode_seed"])]
    for a in actions:
        obs, reward, terminated, truncated, info = env.step(a)
        out.append((obs, reward, terminated, truncated, info))
    return out


@pytest.mark.parametrize("env_id", ["gaitlab/Zebro-v0", "gaitlab/ZebroRough-v0"])
def test_the_registered_envs_pass_the_checker(env_id):
    env = gym.make(env_id, render_mode="rgb_array")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the checker's advice on unbounded boxes
        check_env(env.unwrapped, skip_render_check=False)
    assert env.unwrapped.observation_names == [
        "z", "beta", "phi_bar", "x_dot", "z_dot", "beta_dot", "phi_bar_dot", "phase"]
    assert env.observation_space.high[7] == pytest.approx(2 * math.pi)
    rough = env.unwrapped.config
    assert rough["episode"]["sample_rate_hz"] == (3.75 if "Rough" in env_id else 1.25)


def test_equal_seeds_give_bit_identical_episodes_and_other_seeds_do_not():
    env = gaitlab.ZebroEnv()
    actions = [np.array([0.5, -0.3])] * env.samples
    a, b = rollout(env, 11, actions), rollout(env, 11, actions)
    for x, y in zip(a[1:], b[1:]):
        assert np.array_equal(x[0], y[0]) and x[1] == y[1] and x[4] == y[4]
    c = rollout(env, 12, actions)
    assert not np.array_equal(a[1][0], c[1][0])
    assert a[-1][3] and not a[-1][2], "the episode ends truncated, never terminated"
    assert len(a) == 21, "20 samples of 0.8 s in Zebro-v0"


def test_the_info_carries_the_reward_terms_velocity_power_and_contact():
    env = gaitlab.ZebroEnv(**SHORT)
    env.reset(seed=1)
    _, reward, _, _, info = env.step([0.4, -0.4])
    assert info["reward"] == reward == info["velocity_term"]  # alpha = 1
    assert info["mean_power"] > 0 and info["mean_velocity"] > 0
    assert info["body_touched"] is False and info["constraint_violated"] is False
    _, _, _, _, info = env.step([0.2, 0.3])
    assert info["constraint_violated"] is True


def test_the_vector_env_equals_single_envs_through_resets():
    n, seed = 3, 40
    vec = gaitlab.ZebroVectorEnv(n, threads=2, **SHORT)
    singles = [gaitlab.ZebroEnv(**SHORT) for _ in range(n)]
    rng = np.random.default_rng(0)
    obs, info = vec.reset(seed=seed)
    single_obs = [e.reset(seed=seed + i)[0] for i, e in enumerate(singles)]
    assert np.array_equal(obs, np.array(single_obs))
    pending = [False] * n
    # three samples per episode: seven steps run through two autoresets
    for _ in range(7):
        actions = np.column_stack([rng.uniform(0.3, 0.6, n), rng.uniform(-0.5, -0.2, n)])
        obs, rewards, terminated, truncated, infos = vec.step(actions)
        for i, e in enumerate(singles):
            if pending[i]:
                o, r, d = e.reset()[0], 0.0, False
            else:
                o, r, _, d, inf = e.step(actions[i])
                assert infos["mean_power"][i] == inf["mean_power"]
            assert np.array_equal(obs[i], o) and rewards[i] == r and truncated[i] == d
            pending[i] = d


def test_the_vector_env_does_not_depend_on_threads():
    results = []
    for threads in (1, 2):
        vec = gaitlab.ZebroVectorEnv(4, threads=threads, **SHORT)
        vec.reset(seed=3)
        results.append(vec.step(np.tile([0.5, -0.3], (4, 1)))[:2])
    assert np.array_equal(results[0][0], results[1][0])
    assert np.array_equal(results[0][1], results[1][1])


def test_make_vec_builds_the_rust_vector_env():
    vec = gym.make_vec("gaitlab/Zebro-v0", num_envs=2, vectorization_mode="vector_entry_point")
    assert isinstance(vec, gaitlab.ZebroVectorEnv)
    assert vec.observation_space.shape == (2, 8)


def test_frames_show_the_robot_and_record_video(tmp_path):
    env = gaitlab.ZebroEnv(render_mode="rgb_array", width=320, height=160, **SHORT)
    env.reset(seed=0)
    frame = env.render()
    assert frame.shape == (160, 320, 3) and frame.dtype == np.uint8
    assert (frame == 80).all(axis=2).sum() > 100, "the grey body is drawn"
    assert (frame == 255).all(axis=2).sum() > 0.5 * 320 * 160, "on white"
    env.step([0.4, -0.4])
    assert not np.array_equal(env.render(), frame), "the robot moved"
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        video = gym.wrappers.RecordVideo(env, str(tmp_path), episode_trigger=lambda e: True,
                                         disable_logger=True)
        video.reset(seed=0)
        done = False
        while not done:
            *_, truncated, _ = video.step([0.4, -0.4])
            done = truncated
        video.close()
    assert list(tmp_path.glob("*.mp4")), "RecordVideo wrote a video"


def test_bad_configuration_and_actions_are_clear_errors():
    with pytest.raises(ValueError, match="unknown key episod;"):
        gaitlab.ZebroEnv(episod={"duration_s": 1.0})
    with pytest.raises(ValueError, match="unknown key policy.phi_k"):
        gaitlab.ZebroEnv(policy={"phi_k": 1.0})
    with pytest.raises(ValueError, match="unknown field `duration`"):
        gaitlab.ZebroEnv(episode={"duration": 1.0})
    with pytest.raises(ValueError, match=r"episode.duration_s = -1"):
        gaitlab.ZebroEnv(**{"episode.duration_s": -1.0})
    with pytest.raises(ValueError, match="episode.duration_s = nan: expected a finite number"):
        gaitlab.ZebroEnv(**{"episode.duration_s": float("nan")})
    with pytest.raises(OSError, match="no-such.toml"):
        gaitlab.ZebroEnv("no-such.toml")
    env = gaitlab.ZebroEnv(**SHORT)
    with pytest.raises(RuntimeError, match="call reset"):
        env.step([0.4, -0.4])
    env.reset(seed=0)
    with pytest.raises(ValueError, match="not finite"):
        env.step([math.nan, -0.4])
    with pytest.raises(ValueError, match="shape"):
        env.step([0.4, -0.4, 0.0])
    with pytest.raises(ValueError, match="num_envs = 0"):
        gaitlab.ZebroVectorEnv(0)
