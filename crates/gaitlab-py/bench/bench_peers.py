"""Off-the-shelf optimisers on gaitlab's Experiment 1 task, beside gaitlab's own Bayesian
optimisation (a benchmark, not a test; docs/learning.md, "Peers from Python", has the table).

Each peer gets the same box as `[learner] kind = "bayes"` in configs/exp1-flat.toml (phi_l
in [0, 2], phi_t in [-1.5, 0.8]) or, with `--task timing`, configs/exp1-timing.toml (and
tau_f in [0.4, 0.8] s, tau_Delta in [0.1, 0.3] s), and an episode budget. One evaluation is
one episode of `gaitlab.ZebroEnv(config)` (its body margin, penalty and random start state
included) with the constant action, its return the mean reward per sample (the timing task,
which the Gymnasium environments do not act in: one `gaitlab.simulate` of the thesis's task
with the action's timing, scored as the reference search scored it, bench/timing_grid.py:
the mean velocity over 0.5 m/s where the body stays 15 mm clear, else -1; its start seeds
reduced to a TOML integer's 63 bits); a point that
breaks phi_t <= phi_l - 0.02 is not simulated and returns the penalty, -1 (Egor is given the
constraint as a cheap one instead, so it never proposes such a point). After 15, 30 and 60
evaluations the peer's incumbent (the point of its best observed return) is judged as
gaitlab judges a handed-over policy: its deterministic return from the nominal start, as a
share of the best feasible return (configs/landscape/exp1-flat.json's; the timing task's
`experiment.best_return`). Seed s gives evaluation k the random start of update k of the
experiment's run s (seed 1), so that each peer starts its episodes where gaitlab's Bayesian
optimisation does.

    python crates/gaitlab-py/bench/bench_peers.py [--task flat|timing] [--seeds 10] [--budget 60]
        [--peers egor,skopt,tpe]
"""

import argparse
import json
import time
import tomllib
from pathlib import Path

import numpy as np

import gaitlab
from timing_grid import timed_return  # this folder's reference search: one score for both

ROOT = Path(__file__).resolve().parents[3]
# each task's configuration and box (its [learner] bounds)
TASKS = {"flat": "configs/exp1-flat.toml", "timing": "configs/exp1-timing.toml"}
CONFIG = str(ROOT / TASKS["flat"])
BOX = [(0.0, 2.0), (-1.5, 0.8)]
CHECKPOINTS = (15, 30, 60)
PENALTY = -1.0


def select(task: str) -> float:
    """Points CONFIG and BOX at `task`'s; its best feasible return."""
    global CONFIG, BOX
    CONFIG = str(ROOT / TASKS[task])
    config = tomllib.loads(Path(CONFIG).read_text())
    BOX = [tuple(b) for b in config["learner"]["bounds"]]
    best = config["experiment"].get("best_return")
    if best is None:
        landscape = ROOT / "configs" / config["experiment"]["landscape"]
        best = json.loads(landscape.read_text())["best"]["average_return"]
    return best


def allowed(x) -> bool:
    return x[1] <= x[0] - 0.02


def episode(x, seed) -> float:
    """One episode's return from the random start `seed` (None: the nominal start)."""
    if len(x) == 4:  # the timing task
        out = gaitlab.simulate(None, policy={"phi_l": x[0], "phi_t": x[1]},
                               gait={"flight_time_s": x[2], "double_stance_s": x[3]},
                               episode={} if seed is None else {"seed": seed % 2**63})
        return timed_return(out)
    env = gaitlab.ZebroEnv(CONFIG, **({"episode": {"start_sigma": 0.0}} if seed is None else {}))
    env.reset(options={"episode_seed": 0 if seed is None else seed})
    total, done = 0.0, False
    while not done:
        _, reward, terminated, truncated, _ = env.step(list(x))
        total += reward
        done = terminated or truncated
    return total / env.samples


class Task:
    """Counts evaluations and keeps them in order: `(x, return)`."""

    def __init__(self, seed: int, budget: int):
        # the starts of the experiment's run `seed` (experiment seed 1), update by update
        self.starts = gaitlab._gaitlab.bayes_episode_seeds(1, seed, 2 * budget)
        self.history: list[tuple[list[float], float]] = []

    def __call__(self, x) -> float:
        x = [float(v) for v in x]
        value = episode(x, self.starts[len(self.history)]) if allowed(x) else PENALTY
        self.history.append((x, value))
        return value


def nominal_return(x) -> float:
    """The deterministic return from the nominal start (no random start velocities)."""
    return episode(list(x), None)


def run_egor(task: Task, budget: int, seed: int) -> None:
    import egobox as eg

    def fun(xs):
        return np.array([[-task(x)] for x in xs])

    def cheap(x, return_grad):
        gradient = np.zeros(len(BOX))
        gradient[:2] = [-1.0, 1.0]
        return gradient if return_grad else x[1] - x[0] + 0.02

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
    names = ["phi_l", "phi_t", "tau_f", "tau_delta"]
    study.optimize(lambda t: task([t.suggest_float(n, *b) for n, b in zip(names, BOX)]),
                   n_trials=budget)


PEERS = {"egor": run_egor, "skopt": run_skopt, "tpe": run_tpe}


def incumbent(history, n):
    return max(history[:n], key=lambda h: h[1])[0]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--task", choices=sorted(TASKS), default="flat")
    parser.add_argument("--seeds", type=int, default=10)
    parser.add_argument("--budget", type=int, default=60)
    parser.add_argument("--peers", default="egor,skopt,tpe")
    parser.add_argument("--json", help="also write every run's figures here")
    args = parser.parse_args()
    best = select(args.task)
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
