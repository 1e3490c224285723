"""The learning task of ``gaitlab experiment`` (thesis Section 4-1) as Gymnasium
environments: ``ZebroEnv``, one robot, and ``ZebroVectorEnv``, many stepped in parallel
Rust threads. Registered as ``gaitlab/Zebro-v0`` (Experiment 1: flat ground, 1.25 Hz) and
``gaitlab/ZebroRough-v0`` (Experiment 2: the varying ground, 3.75 Hz), and with normalised
actions as ``gaitlab/ZebroNormalized-v0`` and ``gaitlab/ZebroRoughNormalized-v0``.

Observation (Eq. 4-9): ``z, beta, phi_bar, x_dot, z_dot, beta_dot, phi_bar_dot, phase``
(``observation_names``, ``observation_units``); the gait phase lies in [0, 2 pi], the rest
is unbounded. Action: ``[phi_l, phi_t]`` (rad), the lift-off and touchdown angles held until
the next sample, each in [-pi, pi]; the useful region is the experiments' box
(``useful_region``: phi_l in [0, 2], phi_t in [-1.5, 0.8] for both registered tasks). With
``normalized=True`` the action is in [-1, 1]^2, mapped linearly onto that box.
Rendering: ``render_mode="rgb_array"`` draws the robot now (a frame a step, ``render_fps``
the sampling rate); ``"rgb_array_list"`` keeps the robot at 30 frames per simulated second
and ``render()`` returns those since the last call, for
``gymnasium.utils.save_video.save_video(frames, folder, fps=env.metadata["render_fps"])``. The
experiments' rule on phi_t >= phi_l (they discard such a run) applies: the action runs
nothing, earns the reward's body-contact penalty (-1 for both registered tasks) and ends
the episode, terminated. Reward: the configuration's ``[reward]`` per sample; ``info``
carries its terms, the interval's mean velocity and power, whether the body touched the
ground, and ``episode_return``, the mean of the episode's rewards so far: the thesis's
return (the average return, what ``gaitlab experiment`` reports; about the mean velocity
over x_dot_max for the velocity reward), where Gymnasium's episode statistics sum them. An
episode is the configuration's samples (20 of 0.8 s for Zebro-v0): it ends truncated.
"""

from __future__ import annotations

import json
import math
import tomllib
from typing import Any, Optional

import gymnasium as gym
import numpy as np
from gymnasium.utils import seeding
from gymnasium.vector.utils import batch_space

from gaitlab import _config
from gaitlab._gaitlab import STATE_NAMES, STATE_UNITS, Task, VectorTask

__all__ = ["ZebroEnv", "ZebroVectorEnv"]

_SEED_RANGE = 2**63
#: Frames per second of simulated time that ``render_mode="rgb_array_list"`` keeps.
FRAME_RATE = 30
# the experiments' box of [phi_l, phi_t] (rad) where a configuration's [learner] sets none:
# the landscape's, configs/exp1-flat.toml's bounds
_USEFUL_REGION = ((0.0, 2.0), (-1.5, 0.8))


def _spaces(normalized: bool) -> tuple[gym.spaces.Box, gym.spaces.Box]:
    low = np.full(len(STATE_NAMES), -np.inf)
    high = np.full(len(STATE_NAMES), np.inf)
    phase = STATE_NAMES.index("phase")
    low[phase], high[phase] = 0.0, 2.0 * math.pi
    observation = gym.spaces.Box(low, high, dtype=np.float64)
    bound = 1.0 if normalized else math.pi
    action = gym.spaces.Box(np.full(2, -bound), np.full(2, bound), dtype=np.float64)
    return observation, action


def _useful_region(config: dict) -> np.ndarray:
    """The box of [phi_l, phi_t] (rad) the configuration's learner searches, rows (low, high)."""
    bounds = config.get("learner", {}).get("bounds", _USEFUL_REGION)
    return np.array(bounds, dtype=np.float64)


class _Actions:
    """Actions as the task takes them: in radians, or in [-1, 1] mapped onto the useful
    region (``normalized``)."""

    def __init__(self, config: dict, normalized: bool):
        self.region = _useful_region(config)
        self.normalized = bool(normalized)

    def radians(self, action: np.ndarray) -> np.ndarray:
        if not self.normalized:
            return action
        low, high = self.region[:, 0], self.region[:, 1]
        return low + (np.clip(action, -1.0, 1.0) + 1.0) / 2.0 * (high - low)


def _episode_seed(rng: np.random.Generator) -> int:
    """The seed of the next episode (start state, sample jitter) from an env's generator."""
    return int(rng.integers(0, _SEED_RANGE))


def _action(action: Any, actions: _Actions) -> list[float]:
    a = np.asarray(action, dtype=np.float64)
    if a.shape != (2,):
        raise ValueError(f"action of shape {a.shape}: expected [phi_l, phi_t], shape (2,)")
    return [float(x) for x in actions.radians(a)]


class ZebroEnv(gym.Env):
    """The hexapod Zebro learning its gait's lift-off and touchdown angles (module docs).

    ``config``: a registered name (``"Zebro-v0"``, ``"ZebroRough-v0"``), a path to an
    experiment's TOML configuration, or ``None`` (the thesis's defaults); keyword
    ``overrides`` are tables over it, ``episode={"duration_s": 8.0}``. An unknown key is a
    ``ValueError`` naming it. ``normalized``: actions in [-1, 1]^2 mapped onto
    ``useful_region`` (module docs). ``render_mode="rgb_array"``: ``render()`` returns the
    robot drawn as in the reports, ``height`` x ``width`` x 3; ``"rgb_array_list"``: the
    frames at 30 per simulated second since the last ``render()``.
    """

    metadata = {"render_modes": ["rgb_array", "rgb_array_list"], "render_fps": 10}

    def __init__(
        self,
        config: _config.ConfigArg = "Zebro-v0",
        render_mode: Optional[str] = None,
        width: int = 600,
        height: int = 240,
        normalized: bool = False,
        **overrides: Any,
    ):
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode {render_mode!r}: expected None, 'rgb_array' or 'rgb_array_list'")
        film = render_mode == "rgb_array_list"
        self._task = Task(_config.path(config), _config.overrides_json(overrides),
                          FRAME_RATE if film else None)
        self.config = tomllib.loads(self._task.config_toml())
        self._actions = _Actions(self.config, normalized)
        self.useful_region = self._actions.region
        self.observation_space, self.action_space = _spaces(normalized)
        self.observation_names = list(STATE_NAMES)
        self.observation_units = list(STATE_UNITS)
        self.render_mode = render_mode
        self._frame_size = (int(width), int(height))
        # rgb_array: a frame per sample, so a video plays at the sampling rate; rgb_array_list:
        # the frames at FRAME_RATE of the simulated time since the last render
        fps = FRAME_RATE if film else self.config["episode"]["sample_rate_hz"]
        self.metadata = {**self.metadata, "render_fps": fps}

    @property
    def samples(self) -> int:
        """Steps per episode."""
        return self._task.samples()

    def reset(self, *, seed: Optional[int] = None, options: Optional[dict] = None):
        """``options={"episode_seed": k}`` runs the episode the Rust task runs from seed
        ``k`` (``gaitlab bench --task`` uses 0, 1, ...); otherwise the seed is drawn from
        the env's generator."""
        super().reset(seed=seed)
        episode_seed = _episode_seed(self.np_random)
        if options and "episode_seed" in options:
            episode_seed = _config.whole("episode_seed", options["episode_seed"])
        observation = np.array(self._task.reset(episode_seed))
        return observation, {"episode_seed": episode_seed}

    def step(self, action):
        obs, reward, terminated, truncated, info = self._task.step(_action(action, self._actions))
        return np.array(obs), reward, terminated, truncated, json.loads(info)

    def render(self):
        width, height = self._frame_size
        shape = (height, width, 3)
        if self.render_mode == "rgb_array_list":
            frames = self._task.render_frames(width, height)
            return [np.frombuffer(f, dtype=np.uint8).reshape(shape) for f in frames]
        if self.render_mode != "rgb_array":
            return None
        return np.frombuffer(self._task.render(width, height), dtype=np.uint8).reshape(shape)


class ZebroVectorEnv(gym.vector.VectorEnv):
    """``num_envs`` copies of ``ZebroEnv``'s task stepped together in Rust threads
    (``threads``: how many; ``None``: one per core; results do not depend on it). Copy ``i``
    of ``reset(seed=s)`` runs exactly as ``ZebroEnv`` reset with seed ``s + i``; an episode
    that ended resets on the copy's next step (Gymnasium's next-step autoreset), drawing its
    seed as ``ZebroEnv.reset()`` would. ``reset(options={"episode_seeds": [...]})`` sets
    each copy's episode seed as ``ZebroEnv``'s ``episode_seed`` option does. ``normalized``
    and ``render_mode`` as ``ZebroEnv``'s; ``render()`` draws the first copy (the one a
    video of a vector env shows)."""

    metadata = {"autoreset_mode": gym.vector.AutoresetMode.NEXT_STEP, "render_modes": ["rgb_array"]}

    def __init__(
        self,
        num_envs: int,
        config: _config.ConfigArg = "Zebro-v0",
        threads: Optional[int] = None,
        normalized: bool = False,
        render_mode: Optional[str] = None,
        width: int = 600,
        height: int = 240,
        **overrides: Any,
    ):
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode {render_mode!r}: expected None or 'rgb_array'")
        self.render_mode = render_mode
        self._frame_size = (int(width), int(height))
        self._task = VectorTask(
            _config.path(config), _config.overrides_json(overrides), int(num_envs), threads
        )
        self.num_envs = int(num_envs)
        self.config = tomllib.loads(self._task.config_toml())
        self._actions = _Actions(self.config, normalized)
        self.useful_region = self._actions.region
        self.single_observation_space, self.single_action_space = _spaces(normalized)
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self.observation_names = list(STATE_NAMES)
        self._rngs = [seeding.np_random(None)[0] for _ in range(self.num_envs)]
        self._autoreset = np.zeros(self.num_envs, dtype=bool)

    def reset(self, *, seed=None, options: Optional[dict] = None):
        if seed is None:
            seeds = [None] * self.num_envs
        elif isinstance(seed, int):
            seeds = [seed + i for i in range(self.num_envs)]
        else:
            seeds = list(seed)
            if len(seeds) != self.num_envs:
                raise ValueError(f"{len(seeds)} seeds for {self.num_envs} environments")
        self._rngs = [seeding.np_random(s)[0] for s in seeds]
        episode_seeds = [_episode_seed(rng) for rng in self._rngs]
        if options and "episode_seeds" in options:
            episode_seeds = [_config.whole("episode_seeds", k) for k in options["episode_seeds"]]
            if len(episode_seeds) != self.num_envs:
                raise ValueError(f"{len(episode_seeds)} episode_seeds for {self.num_envs} environments")
        outcomes = self._task.step([[0.0, 0.0]] * self.num_envs, episode_seeds)
        self._autoreset[:] = False
        observations = np.array([o[0] for o in outcomes])
        return observations, {"episode_seed": np.array(episode_seeds, dtype=np.uint64)}

    def step(self, actions):
        a = np.asarray(actions, dtype=np.float64)
        if a.shape != (self.num_envs, 2):
            raise ValueError(
                f"actions of shape {a.shape}: expected ({self.num_envs}, 2), [phi_l, phi_t] per copy"
            )
        resets = [
            _episode_seed(rng) if done else None for rng, done in zip(self._rngs, self._autoreset)
        ]
        radians = np.array([self._actions.radians(row) for row in a])
        outcomes = self._task.step(radians.tolist(), resets)
        observations = np.array([o[0] for o in outcomes])
        rewards = np.array([o[1] for o in outcomes])
        terminated = np.array([o[2] for o in outcomes])
        truncated = np.array([o[3] for o in outcomes])
        infos: dict = {}
        for i, o in enumerate(outcomes):
            infos = self._add_info(infos, json.loads(o[4]), i)
        self._autoreset = terminated | truncated
        return observations, rewards, terminated, truncated, infos

    def render(self):
        if self.render_mode != "rgb_array":
            return None
        width, height = self._frame_size
        frame = self._task.render(0, width, height)
        return np.frombuffer(frame, dtype=np.uint8).reshape(height, width, 3)
