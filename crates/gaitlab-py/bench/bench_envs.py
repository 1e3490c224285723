"""Simulated seconds per wall-clock second from Python (docs/python.md, "Speed"): the same
episodes of Zebro-v0's task (seeds 0, 1, ...; the initial angles held) stepped by the Rust
command line (`gaitlab bench --task`), by gaitlab.ZebroEnv and by gaitlab.ZebroVectorEnv,
and Gymnasium's MuJoCo HalfCheetah-v5 (pip install "gymnasium[mujoco]") on the same machine
with random actions, one thread unless said. A benchmark, not a test: it prints the figures.

    python crates/gaitlab-py/bench/bench_envs.py [--episodes 50] [--num-envs 10] [--repeats 5]
        [--cli target/release/gaitlab] [--json out.json]
"""

import argparse
import json
import statistics
import subprocess
import time
from pathlib import Path

import numpy as np

import gaitlab

ROOT = Path(__file__).resolve().parents[3]
CONFIG = ROOT / "configs" / "exp1-flat.toml"


def timed(run):
    started = time.perf_counter()
    value = run()
    return time.perf_counter() - started, value


def single(episodes, action):
    env = gaitlab.ZebroEnv(CONFIG)

    def run():
        returns = []
        for k in range(episodes):
            env.reset(options={"episode_seed": k})
            total, done = 0.0, False
            while not done:
                _, r, terminated, truncated, _ = env.step(action)
                total += r
                done = terminated or truncated
            returns.append(total)
        return returns

    return run, env.samples


def vector(episodes, action, num_envs, threads):
    envs = gaitlab.ZebroVectorEnv(num_envs, CONFIG, threads=threads)
    samples = gaitlab.ZebroEnv(CONFIG).samples
    actions = np.tile(action, (num_envs, 1))

    def run():
        returns = []
        for first in range(0, episodes, num_envs):
            envs.reset(options={"episode_seeds": list(range(first, first + num_envs))})
            totals = np.zeros(num_envs)
            for _ in range(samples):
                _, r, _, _, _ = envs.step(actions)
                totals += r
            returns.extend(totals.tolist())
        return returns

    return run


def cheetah(steps, num_envs=None):
    import gymnasium as gym

    dt = gym.make("HalfCheetah-v5").unwrapped.dt  # simulated seconds per step
    if num_envs is None:
        env = gym.make("HalfCheetah-v5")
    else:
        env = gym.make_vec("HalfCheetah-v5", num_envs=num_envs, vectorization_mode="sync")
    space = env.action_space
    rng = np.random.default_rng(0)
    actions = rng.uniform(space.low, space.high, size=(steps, *space.shape))

    def run():
        env.reset(seed=0)
        for a in actions:
            env.step(a)

    return run, steps * dt * (num_envs or 1)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--episodes", type=int, default=50)
    parser.add_argument("--num-envs", type=int, default=10)
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--cli", default=str(ROOT / "target" / "release" / "gaitlab"))
    parser.add_argument("--json")
    args = parser.parse_args()
    n = args.episodes
    assert n % args.num_envs == 0, "--episodes must be a multiple of --num-envs"
    import tomllib

    policy = tomllib.loads(CONFIG.read_text())["policy"]
    action = np.array([policy["phi_l"], policy["phi_t"]])
    duration = tomllib.loads(CONFIG.read_text())["episode"]["duration_s"]
    simulated = n * duration

    def cli():
        out = subprocess.run([args.cli, "bench", "--task", str(CONFIG), "--episodes", str(n), "--json"],
                             capture_output=True, text=True, check=True).stdout
        r = json.loads(out)
        return r["wall_time_s"], r["returns"]

    run_single, samples = single(n, action)
    candidates = [("Rust CLI (gaitlab bench --task)", cli, simulated),
                  ("ZebroEnv", run_single, simulated)]
    for threads in (1, 2):
        candidates.append((f"ZebroVectorEnv({args.num_envs}, threads={threads})",
                           vector(n, action, args.num_envs, threads), simulated))
    try:
        steps = 2000
        candidates.append(("MuJoCo HalfCheetah-v5 (gymnasium)", *cheetah(steps)))
        candidates.append((f"MuJoCo HalfCheetah-v5, sync vector of {args.num_envs}",
                           *cheetah(steps // args.num_envs, args.num_envs)))
    except ImportError as e:
        print(f"(HalfCheetah-v5 skipped: {e})")
    for _, run, _ in candidates[1:]:
        run()  # warm-up (the command line warms up inside)
    # interleaved: every repeat runs each once, and the ratios to the command line are
    # taken repeat by repeat, so that a drift of the machine's speed cancels
    walls = {name: [] for name, _, _ in candidates}
    ratios = {name: [] for name, _, _ in candidates}
    same = {}
    reference = None
    for _ in range(args.repeats):
        cli_wall, reference = cli()
        walls[candidates[0][0]].append(cli_wall)
        for name, run, _ in candidates[1:]:
            wall, value = timed(run)
            walls[name].append(wall)
            ratios[name].append(wall / cli_wall)
            if value is not None:
                same[name] = value == reference
    rows = [(name, statistics.median(walls[name]), sim,
             statistics.median(ratios[name]) if ratios[name] else 1.0, same.get(name, True))
            for name, _, sim in candidates]
    steps_total = n * samples
    print(f"{n} episodes of Zebro-v0's task ({steps_total} steps, {simulated:.0f} simulated s), "
          f"median of {args.repeats} interleaved repeats")
    print(f"{'':46} {'wall s':>8} {'sim s / wall s':>15} {'us / step':>10} {'vs CLI':>8}")
    report = []
    for name, wall, sim, ratio, equal in rows:
        zebro = not name.startswith("MuJoCo")
        per_step = f"{1e6 * wall / steps_total:10.1f}" if zebro else f"{'':>10}"
        vs = f"{ratio:8.3f}" if zebro else f"{'':>8}"
        note = "" if equal else "  (returns differ from the command line's!)"
        print(f"{name:46} {wall:8.3f} {sim / wall:15.0f} {per_step} {vs}{note}")
        report.append({"name": name, "wall_s": wall, "simulated_s": sim, "real_time_factor": sim / wall,
                       "wall_vs_cli": ratio if zebro else None, "same_returns": equal if zebro else None})
    if args.json:
        Path(args.json).write_text(json.dumps(report, indent=2) + "\n")


if __name__ == "__main__":
    main()
