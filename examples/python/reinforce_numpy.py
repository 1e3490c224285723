"""REINFORCE in NumPy, CleanRL style (one file, no framework), on the vectorised
environment: a Gaussian policy over the constant angles [phi_l, phi_t] (the thesis's
policy with constant features), each copy's episode return its score, advantages
normalised over the batch.

    python examples/python/reinforce_numpy.py [--iterations 30] [--num-envs 8] [--seed 1]
"""

import argparse
import time

import numpy as np

import gaitlab


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--iterations", type=int, default=30)
    parser.add_argument("--num-envs", type=int, default=8)
    parser.add_argument("--learning-rate", type=float, default=0.5)
    parser.add_argument("--seed", type=int, default=1)
    args = parser.parse_args()
    envs = gaitlab.ZebroVectorEnv(args.num_envs)
    rng = np.random.default_rng(args.seed)
    mean = np.array([0.4, -0.4])        # the thesis's initial angles (rad)
    sigma = np.array([0.1, 0.06])       # fixed exploration, as configs/exp1-flat.toml
    samples = gaitlab.ZebroEnv().samples
    started = time.perf_counter()
    envs.reset(seed=args.seed)
    for iteration in range(args.iterations):
        # one constant action per episode and copy: the policy's constant features
        actions = mean + sigma * rng.standard_normal((args.num_envs, 2))
        returns = np.zeros(args.num_envs)
        for _ in range(samples):
            _, rewards, _, _, _ = envs.step(actions)
            returns += rewards
        envs.step(actions)  # the copies' next-step autoreset
        returns /= samples
        advantages = (returns - returns.mean()) / (returns.std() + 1e-12)
        # the score function of the Gaussian's mean, (a - mu) / sigma^2, times sigma^2: a
        # step in units of sigma (the natural gradient's scaling, docs/learning.md)
        step = (advantages[:, None] * (actions - mean)).mean(axis=0)
        mean = mean + args.learning_rate * step
        print(f"iteration {iteration + 1:3d}: mean return {returns.mean():.4f}, "
              f"mean angles ({mean[0]:.3f}, {mean[1]:.3f}) rad")
    wall = time.perf_counter() - started
    episodes = args.iterations * args.num_envs
    print(f"{episodes} episodes ({episodes * samples * 0.8:.0f} simulated s) in {wall:.1f} s")


if __name__ == "__main__":
    main()
