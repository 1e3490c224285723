"""A random policy on gaitlab/Zebro-v0, filmed at 30 frames per simulated second
(render_mode="rgb_array_list") and written with Gymnasium's save_video (needs moviepy: pip
install moviepy). Writes videos/zebro-episode-0.mp4.

    python examples/python/random_rollout_video.py [--out videos] [--seed 0]
"""

import argparse

import gymnasium as gym
import numpy as np
from gymnasium.utils.save_video import save_video

import gaitlab  # noqa: F401  (registers the environments)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="videos")
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    env = gym.make("gaitlab/Zebro-v0", render_mode="rgb_array_list")
    rng = np.random.default_rng(args.seed)
    env.reset(seed=args.seed)
    total, done = 0.0, False
    while not done:
        # around the thesis's initial angles (0.4, -0.4) rad, with phi_t < phi_l
        action = np.array([0.4, -0.4]) + rng.normal(0.0, [0.1, 0.06])
        _, reward, terminated, truncated, info = env.step(action)
        total += reward
        done = terminated or truncated
    save_video(env.render(), args.out, fps=env.metadata["render_fps"], name_prefix="zebro",
               episode_trigger=lambda e: True)
    env.close()
    print(f"return {info['episode_return']:.4f} (the mean of the rewards; their sum {total:.4f}); last interval {info['mean_velocity']:.3f} m/s, "
          f"{info['mean_power']:.1f} W; video in {args.out}/")


if __name__ == "__main__":
    main()
