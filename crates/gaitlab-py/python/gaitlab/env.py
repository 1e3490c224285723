"""The learning task of ``gaitlab experiment`` (thesis Section 4-1) as Gymnasium
environments: ``ZebroEnv``, one robot, and ``ZebroVectorEnv``, many stepped in parallel
Rust threads. Registered as ``gaitlab/Zebro-v0`` (Experiment 1: flat ground, 1.25 Hz) and
``gaitlab/ZebroRough-v0`` (Experiment 2: the varying ground, 3.75 Hz).

Observation (Eq. 4-9): ``z, beta, phi_bar, x_dot, z_dot, beta_dot, phi_bar_dot, phase``
(``observation_names``, ``observation_units``); the gait phase lies in [0, 2 pi], the rest
is unbounded. Action: ``[phi_l, phi_t]`` (rad), the lift-off and touchdown angles held until
the next sample, each in [-pi, pi]; phi_t >= phi_l is allowed but flagged
(``info["constraint_violated"]``), as the thesis's experiments discard such runs. Reward: the
configuration's ``[reward]``; ``info`` carries its terms, the interval's mean velocity and
power and whether the body touched the ground. An episode is the configuration's samples
(20 of 0.8 s for Zebro-v0): it ends truncated, never terminated.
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


def _spaces() -> tuple[gym.spaces.Box, gym.spaces.Box]:
    low = np.full(len(STATE_NAMES), -np.inf)
    high = np.full(len(STATE_NAMES), np.inf)
    phase = STATE_NAMES.index("phase")
    low[phase], high[phase] = 0.0, 2.0 * math.pi
    observation = gym.spaces.Box(low, high, dtype=np.float64)
    action = gym.spaces.Box(
        np.array([-math.pi, -math.pi]), np.array([math.pi, math.pi]), dtype=np.float64
    )
    return observation, action


def _episode_seed(rng: np.random.Generator) -> int:
    """The seed of the next episode (start state, sample jitter) from an env's generator."""
    return int(rng.integers(0, _SEED_RANGE))


def _action(action: Any) -> list[float]:
    a = np.asarray(action, dtype=np.float64)
    if a.shape != (2,):
        raise ValueError(f"action of shape {a.shape}: expected [phi_l, phi_t], shape (2,)")
    return [float(a[0]), float(a[1])]


class ZebroEnv(gym.Env):
    """The hexapod Zebro learning its gait's lift-off and touchdown angles (module docs).

    ``config``: a registered name (``"Zebro-v0"``, ``"ZebroRough-v0"``), a path to an
    experiment's TOML configuration, or ``None`` (the thesis's defaults); keyword
    ``overrides`` are tables over it, ``episode={"duration_s": 8.0}``. An unknown key is a
    ``ValueError`` naming it. ``render_mode="rgb_array"``: ``render()`` returns the robot
    drawn as in the reports, ``height`` x ``width`` x 3.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 10}

    def __init__(
        self,
        config: _config.ConfigArg = "Zebro-v0",
        render_mode: Optional[str] = None,
        width: int = 600,
        height: int = 240,
        **overrides: Any,
    ):
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode {render_mode!r}: expected None or 'rgb_array'")
        self._task = Task(_config.path(config), _config.overrides_json(overrides))
        self.config = tomllib.loads(self._task.config_toml())
        self.observation_space, self.action_space = _spaces()
        self.observation_names = list(STATE_NAMES)
        self.observation_units = list(STATE_UNITS)
        self.render_mode = render_mode
        self._frame_size = (int(width), int(height))
        # one frame per sample: the video plays at the sampling rate
        self.metadata = {**self.metadata, "render_fps": self.config["episode"]["sample_rate_hz"]}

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
            episode_seed = int(options["episode_seed"])
        observation = np.array(self._task.reset(episode_seed))
        return observation, {"episode_seed": episode_seed}

    def step(self, action):
        obs, reward, terminated, truncated, info = self._task.step(_action(action))
        return np.array(obs), reward, terminated, truncated, json.loads(info)

    def render(self):
        if self.render_mode != "rgb_array":
            return None
        width, height = self._frame_size
        frame = self._task.render(width, height)
        return np.frombuffer(frame, dtype=np.uint8).reshape(height, width, 3)


class ZebroVectorEnv(gym.vector.VectorEnv):
    """``num_envs`` copies of ``ZebroEnv``'s task stepped together in Rust threads
    (``threads``: how many; ``None``: one per core; results do not depend on it). Copy ``i``
    of ``reset(seed=s)`` runs exactly as ``ZebroEnv`` reset with seed ``s + i``; an episode
    that ended resets on the copy's next step (Gymnasium's next-step autoreset), drawing its
    seed as ``ZebroEnv.reset()`` would. ``reset(options={"episode_seeds": [...]})`` sets
    each copy's episode seed as ``ZebroEnv``'s ``episode_seed`` option does."""

    metadata = {"autoreset_mode": gym.vector.AutoresetMode.NEXT_STEP}

    def __init__(
        self,
        num_envs: int,
        config: _config.ConfigArg = "Zebro-v0",
        threads: Optional[int] = None,
        **overrides: Any,
    ):
        self._task = VectorTask(
            _config.path(config), _config.overrides_json(overrides), int(num_envs), threads
        )
        self.num_envs = int(num_envs)
        self.single_observation_space, self.single_action_space = _spaces()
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
            episode_seeds = [int(k) for k in options["episode_seeds"]]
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
        outcomes = self._task.step(a.tolist(), resets)
        observations = np.array([o[0] for o in outcomes])
        rewards = np.array([o[1] for o in outcomes])
        terminated = np.array([o[2] for o in outcomes])
        truncated = np.array([o[3] for o in outcomes])
        infos: dict = {}
        for i, o in enumerate(outcomes):
            infos = self._add_info(infos, json.loads(o[4]), i)
        self._autoreset = terminated | truncated
        return observations, rewards, terminated, truncated, infos
