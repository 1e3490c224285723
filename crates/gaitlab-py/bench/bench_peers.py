"""Off-the-shelf optimisers on gaitlab's Experiment 1 task, beside gaitlab's own Bayesian
optimisation (a benchmark, not a test; docs/learning.md, "Peers from Python", has the table).

Each peer gets the same 2-D box as `[learner] kind = "bayes"` in configs/exp1-flat.toml
(phi_l in [0, 2], phi_t in [-1.5, 0.8]) and an episode budget. One evaluation is one episode
of `gaitlab.ZebroEnv("configs/exp1-flat.toml")` (its body margin, penalty and random start
state included) with the constant action, its return the mean reward per sample; a point
that breaks phi_t <= phi_l - 0.02 is not simulated and returns the penalty, -1 (Egor is
given the constraint as a cheap one instead, so it never proposes such a point). After 15,
30 and 60 evaluations the peer's incumbent (the point of its best observed return) is judged
as gaitlab judges a handed-over policy: its deterministic return from the nominal start, as
a share of the landscape's best feasible return (configs/landscape/exp1-flat.json). Seed s
gives evaluation k the random start of update k of the main job's run s (seed 1), so that
each peer starts its episodes where gaitlab's Bayesian optimisation does.

    python crates/gaitlab-py/bench/bench_peers.py [--seeds 10] [--budget 60] [--peers egor,skopt,tpe]
"""

import argparse
import json
import time
from pathlib import Path

import numpy as np

import gaitlab

ROOT = Path(__file__).resolve().parents[3]
CONFIG = str(ROOT / "configs/exp1-flat.toml")
BOX = [(0.0, 2.0), (-1.5, 0.8)]
CHECKPOINTS = (15, 30, 60)
PENALTY = -1.0


def allowed(x) -> bool:
    return x[1] <= x[0] - 0.02


class Task:
    """Counts evaluations and keeps them in order: `(x, return)`."""

    def __init__(self, seed: int, budget: int):
        self.env = gaitlab.ZebroEnv(CONFIG)
        # the starts of the main job's run `seed` (experiment seed 1), update by update
        self.starts = gaitlab._gaitlab.bayes_episode_seeds(1, seed, 2 * budget)
        self.history: list[tuple[list[float], float]] = []

    def __call__(self, x) -> float:
        x = [float(v) for v in x]
        value = PENALTY
        if allowed(x):
            self.env.reset(options={"episode_seed": self.starts[len(self.history)]})
            total, done = 0.0, False
            while not done:
                _, reward, terminated, truncated, _ = self.env.step(x)
                total += reward
                done = terminated or truncated
            value = total / self.env.samples
        self.history.append((x, value))
        return value


def nominal_return(x) -> float:
    """The deterministic return from the nominal start (no random start velocities)."""
    env = gaitlab.ZebroEnv(CONFIG, episode={"start_sigma": 0.0})
    env.reset(options={"episode_seed": 0})
    total, done = 0.0, False
    while not done:
        _, reward, terminated, truncated, _ = env.step(list(x))
        total += reward
        done = terminated or truncated
    return total / env.samples


def run_egor(task: Task, budget: int, seed: int) -> None:
    import egobox as eg

    def fun(xs):
        return np.array([[-task(x)] for x in xs])

    def cheap(x, return_grad):
        return np.array([-1.0, 1.0]) if return_grad else x[1] - x[0] + 0.02

    egor = eg.Egor([list(b) for b in BOX], n_doe=5, seed=seed)
    egor.minimize(fun, fcstrs=[cheap], max_iters=budget - 5)


def run_skopt(task: Task, budget: int, seed: int) -> None:
    from skopt import gp_minimize

    gp_minimize(lambda x: -task(x), BOX, n_calls=budget, random_state=seed)


def run_tpe(task: Task, budget: int, seed: int) -> None:
    import optuna

    optuna.logging.set_verbosity(optuna.logging.WARNING)
    study = optuna.create_study(direction="maximize",
                                sampler=optuna.samplers.TPESampler(seed=seed))
    study.optimize(lambda t: task([t.suggest_float("phi_l", *BOX[0]),
                                   t.suggest_float("phi_t", *BOX[1])]), n_trials=budget)


PEERS = {"egor": run_egor, "skopt": run_skopt, "tpe": run_tpe}


def incumbent(history, n):
    return max(history[:n], key=lambda h: h[1])[0]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=10)
    parser.add_argument("--budget", type=int, default=60)
    parser.add_argument("--peers", default="egor,skopt,tpe")
    parser.add_argument("--json", help="also write every run's figures here")
    args = parser.parse_args()
    best = json.loads((ROOT / "configs/landscape/exp1-flat.json").read_text())["best"]["average_return"]
    checkpoints = [c for c in CHECKPOINTS if c <= args.budget]
    rows = {}
    for name in args.peers.split(","):
        shares, walls = [], []
        for seed in range(args.seeds):
            task = Task(seed, args.budget)
            start = time.perf_counter()
            PEERS[name](task, args.budget, seed)
            walls.append(time.perf_counter() - start)
            shares.append([nominal_return(incumbent(task.history, c)) / best for c in checkpoints])
            print(f"{name} seed {seed}: " + ", ".join(f"{c}: {100 * s:.1f}%"
                                                       for c, s in zip(checkpoints, shares[-1])),
                  flush=True)
        rows[name] = {"shares": shares, "wall_s": walls}
    print(f"\nshare of the best feasible return {best:.4f}, median (worst) over {args.seeds} seeds")
    print("peer    " + "".join(f"{c:>18}" for c in checkpoints) + "   wall s per run")
    for name, r in rows.items():
        s = np.array(r["shares"])
        cells = "".join(f"{100 * np.median(s[:, i]):>10.1f}% ({100 * s[:, i].min():.1f}%)"
                        for i in range(len(checkpoints)))
        print(f"{name:<8}{cells}   {np.median(r['wall_s']):.1f}")
    if args.json:
        Path(args.json).write_text(json.dumps(rows, indent=1))


if __name__ == "__main__":
    main()
