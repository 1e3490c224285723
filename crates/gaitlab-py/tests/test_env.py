"""The Gymnasium environments: the checker, reproducibility, the vector env against single
envs, frames, errors."""

import math
import pathlib
import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import gaitlab

SHORT = {"episode": {"duration_s": 2.4}}  # three samples at 1.25 Hz: quick episodes
CONFIGS = pathlib.Path(__file__).resolve().parents[3] / "configs"


def rollout(env, seed, actions):
    obs, info = env.reset(seed=seed)
    out = [(obs, info["episode_seed"])]
    for a in actions:
        obs, reward, terminated, truncated, info = env.step(a)
        out.append((obs, reward, terminated, truncated, info))
    return out


IDS = ["gaitlab/Zebro-v0", "gaitlab/ZebroRough-v0",
       "gaitlab/ZebroNormalized-v0", "gaitlab/ZebroRoughNormalized-v0"]


@pytest.mark.parametrize("env_id", IDS)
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


@pytest.mark.parametrize("env_id", ["gaitlab/Zebro-v0", "gaitlab/ZebroRough-v0"])
def test_a_constant_forbidden_action_earns_no_more_than_the_penalty(env_id):
    env = gym.make(env_id)
    penalty = env.unwrapped.config["reward"]["penalty"]
    env.reset(seed=0)
    total, steps, done = 0.0, 0, False
    while not done:
        obs, reward, terminated, truncated, info = env.step([-1.0, 1.0])
        total, steps, done = total + reward, steps + 1, terminated or truncated
    assert terminated and not truncated and steps == 1, "a forbidden action ends the episode"
    assert total <= penalty and info["episode_return"] <= penalty
    assert info["constraint_violated"] and info["mean_velocity"] == 0.0


def test_a_forbidden_action_late_in_an_episode_ends_it_with_the_penalty_in_the_return():
    env = gaitlab.ZebroEnv()
    env.reset(seed=2)
    rewards = [env.step([0.4, -0.4])[1] for _ in range(3)]
    _, reward, terminated, _, info = env.step([0.3, 0.3])  # phi_t = phi_l is forbidden too
    assert terminated and reward == -1.0
    assert info["episode_return"] == pytest.approx(np.mean(rewards + [reward]))
    with pytest.raises(RuntimeError, match="call reset"):
        env.step([0.4, -0.4])


def test_the_episode_return_is_the_mean_of_the_rewards_the_experiments_report():
    env = gaitlab.ZebroEnv(**SHORT)
    env.reset(seed=4)
    rewards, done = [], False
    while not done:
        _, reward, _, done, info = env.step([0.4, -0.4])
        rewards.append(reward)
        assert info["episode_return"] == pytest.approx(np.mean(rewards), rel=1e-12)
    assert 0.0 < info["episode_return"] < 1.0, "the velocity reward's scale"


def test_normalized_actions_map_onto_the_useful_region_and_run_the_same_episode():
    raw, norm = gaitlab.ZebroEnv(**SHORT), gaitlab.ZebroEnv(normalized=True, **SHORT)
    assert np.array_equal(norm.useful_region, [[0.0, 2.0], [-1.5, 0.8]])
    assert norm.action_space.low.tolist() == [-1.0, -1.0] and norm.action_space.high.tolist() == [1.0, 1.0]
    raw.reset(seed=5), norm.reset(seed=5)
    a = np.array([-0.6, -0.25])  # phi_l = 0.4, phi_t = -1.5 + 0.375 * 2.3
    mapped = [0.4, -1.5 + 0.375 * 2.3]
    x, y = raw.step(mapped), norm.step(a)
    assert np.array_equal(x[0], y[0]) and x[1] == y[1]
    vec = gaitlab.ZebroVectorEnv(2, normalized=True, **SHORT)
    vec.reset(seed=5)
    obs, rewards, *_ = vec.step(np.tile(a, (2, 1)))
    assert np.array_equal(obs[0], y[0]) and rewards[0] == y[1]


def test_the_vector_env_ends_a_forbidden_episode_and_resets_it_next_step():
    vec = gaitlab.ZebroVectorEnv(2, **SHORT)
    vec.reset(seed=9)
    _, rewards, terminated, truncated, _ = vec.step(np.array([[0.4, -0.4], [-1.0, 1.0]]))
    assert terminated.tolist() == [False, True] and rewards[1] == -1.0
    _, rewards, terminated, _, infos = vec.step(np.array([[0.4, -0.4], [0.4, -0.4]]))
    assert rewards[1] == 0.0 and not terminated[1], "the next step reset copy 1"


def test_the_package_namespace_is_clean_and_versioned():
    assert gaitlab.__version__ == "0.1.0"
    public = {n for n in dir(gaitlab) if not n.startswith("_")}
    assert not public & {"np", "os", "json", "io", "gym", "tomllib", "Path"}
    assert set(gaitlab.__all__) <= set(dir(gaitlab))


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


def test_frames_at_video_rate_make_a_watchable_clip(tmp_path):
    env = gaitlab.ZebroEnv(render_mode="rgb_array_list", width=160, height=64, **SHORT)
    assert env.metadata["render_fps"] == 30
    env.reset(seed=0)
    done = False
    while not done:
        *_, terminated, truncated, _ = env.step([0.4, -0.4])
        done = terminated or truncated
    frames = env.render()
    # 2.4 s at 30 frames a second, and the start
    assert abs(len(frames) - 73) <= 2, len(frames)
    assert frames[0].shape == (64, 160, 3) and not np.array_equal(frames[0], frames[-1])
    assert env.render() == [], "render() returns the frames since the last call"
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        from gymnasium.utils.save_video import save_video
        save_video(frames, str(tmp_path), fps=env.metadata["render_fps"], name_prefix="clip")
    assert list(tmp_path.glob("clip*.mp4")), "a clip at 30 fps"


def test_the_vector_env_renders_its_first_copy():
    vec = gaitlab.ZebroVectorEnv(2, render_mode="rgb_array", width=320, height=160, **SHORT)
    single = gaitlab.ZebroEnv(render_mode="rgb_array", width=320, height=160, **SHORT)
    vec.reset(seed=7), single.reset(seed=7)
    vec.step(np.tile([0.4, -0.4], (2, 1))), single.step([0.4, -0.4])
    assert np.array_equal(vec.render(), single.render())
    assert gaitlab.ZebroVectorEnv(1, **SHORT).render() is None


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
    unregistered = r"Zebro-v1: no such configuration file, nor a registered name \(Zebro-v0, ZebroRough-v0\)"
    with pytest.raises(OSError, match=unregistered):
        gaitlab.ZebroEnv("Zebro-v1")
    with pytest.raises(ValueError, match="policy.timing"):
        gaitlab.ZebroEnv(str(CONFIGS / "exp1-timing.toml"))
    env = gaitlab.ZebroEnv(**SHORT)
    with pytest.raises(RuntimeError, match="call reset"):
        env.step([0.4, -0.4])
    env.reset(seed=0)
    with pytest.raises(ValueError, match="not finite"):
        env.step([math.nan, -0.4])
    with pytest.raises(ValueError, match="episode_seed = -5: expected a whole number"):
        env.reset(options={"episode_seed": -5})
    with pytest.raises(ValueError, match="shape"):
        env.step([0.4, -0.4, 0.0])
    with pytest.raises(ValueError, match="num_envs = 0"):
        gaitlab.ZebroVectorEnv(0)
