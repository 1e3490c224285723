"""The constant lift-off and touchdown angles optimised with the `cmaes` package through
gaitlab.ZebroEnv: each candidate is one episode's return from its own seed (the start
state is random, Section 5-1), the mean's return measured on fixed seeds before and after.

    python examples/python/cmaes_angles.py [--generations 15] [--seed 1]
"""

import argparse

import numpy as np
from cmaes import CMA

import gaitlab


def episode_return(env: gaitlab.ZebroEnv, angles, seed: int) -> float:
    env.reset(seed=seed)
    total, done = 0.0, False
    while not done:
        _, reward, terminated, truncated, _ = env.step(angles)
        total += reward
        done = terminated or truncated
    return total / env.samples


def evaluate(env, angles, seeds) -> float:
    return float(np.mean([episode_return(env, angles, s) for s in seeds]))


def optimise(generations: int = 15, seed: int = 1, config: str = "Zebro-v0") -> dict:
    """CMA-ES from the thesis's initial angles; the mean return (per sample, as the
    experiments report it) of the initial and the final mean on ten fixed seeds."""
    env = gaitlab.ZebroEnv(config)
    start = np.array([0.4, -0.4])
    optimizer = CMA(mean=start.copy(), sigma=0.1, seed=seed,
                    bounds=np.array([[-np.pi, np.pi], [-np.pi, np.pi]]))
    rng = np.random.default_rng(seed)
    for _ in range(generations):
        candidates = []
        for _ in range(optimizer.population_size):
            x = optimizer.ask()
            # cmaes minimises: the negative return
            candidates.append((x, -episode_return(env, x, int(rng.integers(2**31)))))
        optimizer.tell(candidates)
    seeds = range(1000, 1010)
    final = optimizer.mean
    return {"initial": evaluate(env, start, seeds), "final": evaluate(env, final, seeds),
            "angles": final.tolist(), "episodes": generations * optimizer.population_size}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--generations", type=int, default=15)
    parser.add_argument("--seed", type=int, default=1)
    args = parser.parse_args()
    r = optimise(args.generations, args.seed)
    print(f"{r['episodes']} episodes: mean return {r['initial']:.4f} -> {r['final']:.4f} "
          f"at phi_l = {r['angles'][0]:.3f}, phi_t = {r['angles'][1]:.3f} rad")


if __name__ == "__main__":
    main()
