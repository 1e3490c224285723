"""gaitlab past one machine, with Ray (docs/python.md).

- ``run_experiment``: ``gaitlab experiment`` with each independent run a Ray task, on a
  local Ray (default) or the cluster at ``address``; the run folder, results.json included,
  is the one the command line writes for the same configuration and seed, bit for bit.
- ``tune_gait``: the outer loop the thesis proposes (Section 4-1) and never ran: Ray Tune
  searches gait and tracker settings (tau_f, tau_Delta, K_p, K_d, ...), each trial a whole
  experiment of the inner learner; the trials' folders, a table, the best trial and its
  learning curve in one folder.

Every machine of a cluster needs the gaitlab package installed (``pip install
./crates/gaitlab-py``); the workers get the configuration, and the ground profile it
names, from the driver.
"""

from __future__ import annotations

import csv
import html
import json
import os
import shutil
import time
import tomllib
from pathlib import Path
from typing import Any, Mapping, Optional

from gaitlab import _config, _gaitlab, _request, load_results

__all__ = ["run_experiment", "tune_gait"]


def _run(portable: str, r: int) -> str:
    return _gaitlab.run_portable(portable, r)


def _init(address: Optional[str], num_cpus: Optional[int]) -> bool:
    """Starts Ray unless it runs; whether this call started it."""
    import ray

    if ray.is_initialized():
        return False
    if address is None:
        ray.init(num_cpus=num_cpus, include_dashboard=False, log_to_driver=False)
    else:
        ray.init(address=address, log_to_driver=False)
    return True


def run_experiment(
    config: _config.ConfigArg,
    *,
    runs: Optional[int] = None,
    updates: Optional[int] = None,
    seed: Optional[int] = None,
    out: Optional[os.PathLike | str] = None,
    learner: Optional[str] = None,
    address: Optional[str] = None,
    num_cpus: Optional[int] = None,
    quiet: bool = False,
    **overrides: Any,
) -> dict:
    """``gaitlab experiment CONFIG`` with every run a Ray task (one CPU each). ``address``:
    a Ray cluster (``None``: a local Ray of ``num_cpus`` CPUs, default all); a Ray already
    initialised is used as it is. A new experiment only (resume with the command line).
    Prints progress and the command's summary (unless ``quiet``); returns ``load_results``
    of the folder."""
    import ray

    path, folder = _request(config, out)
    prepared = _gaitlab.PreparedExperiment(_gaitlab.ExperimentRequest(
        path, _config.overrides_json(overrides), runs=_config.whole("runs", runs),
        updates=_config.whole("updates", updates), seed=_config.whole("seed", seed), out=folder,
        learner=learner))
    started = _init(address, num_cpus)
    try:
        n = prepared.runs()
        portable = ray.put(prepared.portable())
        task = ray.remote(num_cpus=1)(_run)
        began = time.perf_counter()
        pending = {task.remote(portable, r): r for r in range(n)}
        records: list[Optional[str]] = [None] * n
        while pending:
            done, _ = ray.wait(list(pending), num_returns=1)
            r = pending.pop(done[0])
            records[r] = ray.get(done[0])
            if not quiet:
                print(f"run {r} finished ({n - len(pending)} of {n}) after {time.perf_counter() - began:.1f} s", flush=True)
        wall = time.perf_counter() - began
        cpus = int(ray.cluster_resources().get("CPU", 1))
        text = prepared.finish(records, wall, cpus)
    finally:
        if started:
            ray.shutdown()
    if not quiet:
        print(text, end="")
    return load_results(prepared.path())


#: The score of a trial: the mean over its valid runs of the final policy's deterministic
#: return (results.json's summary.final_deterministic_return).
SCORE = "final_deterministic_return"


def gait_trial(params: Mapping[str, Any], base: Mapping[str, Any], config: str, runs: int,
           updates: Optional[int], seed: int, trials: str) -> None:
    from ray import tune

    context = tune.get_context()
    folder = Path(trials) / context.get_trial_name()
    overrides = _config.merge(_config.nested(base), _config.nested(params))
    path, out = _request(config, folder)
    _gaitlab.experiment(_gaitlab.ExperimentRequest(
        path, _config.overrides_json(overrides), runs=runs, updates=updates, seed=seed, out=out,
        jobs=1))
    summary = json.loads((folder / "results.json").read_text())["summary"]
    score = summary.get(SCORE)
    tune.report({"score": float("nan") if score is None else score, "valid_runs": summary["valid"],
                 "folder": str(folder)})


def tune_gait(
    config: _config.ConfigArg,
    search_space: Mapping[str, Any],
    *,
    num_samples: int = 8,
    runs: int = 2,
    updates: Optional[int] = None,
    seed: int = 1,
    out: os.PathLike | str = "runs/tune",
    address: Optional[str] = None,
    num_cpus: Optional[int] = None,
    **overrides: Any,
) -> dict:
    """Ray Tune over the settings of ``search_space`` (dotted configuration keys to Tune
    domains, e.g. ``{"gait.flight_time_s": tune.uniform(0.4, 0.8),
    "robot.pd.kp_v_per_rad": tune.loguniform(100, 600)}``), ``num_samples`` trials, each an
    experiment of ``runs`` runs of the configuration's learner (same ``seed``) scored by its
    final deterministic return. The first trial runs the configuration's own settings (the
    baseline); the others are drawn at random from ``seed``, so the same call samples the
    same trials. Writes ``out``: ``trials/<trial>/`` (each trial's run
    folder), ``tune.csv``, ``best.json``, ``best-returns.svg`` (the best trial's learning
    curve) and ``report.html``. Returns the best trial: its parameters, score and folder."""
    import ray
    from ray import tune
    from ray.tune.search import BasicVariantGenerator

    if config is None:
        raise ValueError("config: expected the path of an experiment's TOML configuration")
    out = Path(out).resolve()
    if out.exists():
        raise FileExistsError(f"{out} already exists: give another out")
    # every key is checked before any trial runs: a bad one is an error naming it here
    probe = {k: (v.sample() if hasattr(v, "sample") else v) for k, v in search_space.items()}
    _gaitlab.Task(_config.path(config), _config.overrides_json(_config.merge(_config.nested(overrides),
                                                                         _config.nested(probe))))
    # the first trial runs the configuration's own settings, the baseline the others beat
    resolved = tomllib.loads(_gaitlab.Task(_config.path(config), _config.overrides_json(overrides)).config_toml())
    own = {}
    for key in search_space:
        value = resolved
        for part in key.split("."):
            value = value[part]
        own[key] = value
    trials = out / "trials"
    trials.mkdir(parents=True)
    started = _init(address, num_cpus)
    try:
        trainable = tune.with_parameters(
            gait_trial, base=dict(overrides), config=str(Path(_config.path(config)).resolve()), runs=runs,
            updates=updates, seed=seed, trials=str(trials))
        tuner = tune.Tuner(
            tune.with_resources(trainable, {"cpu": 1}),
            param_space=dict(search_space),
            tune_config=tune.TuneConfig(
                metric="score", mode="max", num_samples=num_samples,
                search_alg=BasicVariantGenerator(points_to_evaluate=[own], random_state=seed)),
            run_config=tune.RunConfig(name="ray", storage_path=str(out), verbose=0),
        )
        grid = tuner.fit()
    finally:
        if started:
            ray.shutdown()
    rows = []
    for result in grid:
        if result.error is not None or not result.metrics:
            rows.append({"trial": result.path, "score": None, "error": str(result.error)})
            continue
        m = result.metrics
        rows.append({"trial": Path(m["folder"]).name, **result.config, "score": m["score"],
                     "valid_runs": m["valid_runs"], "folder": m["folder"], "error": ""})
    scored = [r for r in rows if isinstance(r.get("score"), float) and r["score"] == r["score"]]
    if not scored:
        raise RuntimeError(f"no trial of {out} finished with a score: {rows}")
    best = max(scored, key=lambda r: r["score"])
    names = sorted({k for r in rows for k in r})
    with open(out / "tune.csv", "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=names)
        writer.writeheader()
        writer.writerows(rows)
    baseline = next((r for r in scored if all(r.get(k) == v for k, v in own.items())), None)
    best_out = {"params": {k: best[k] for k in search_space}, "score": best["score"],
                "folder": best["folder"], "trials": len(rows), "scored": len(scored),
                "baseline": {"params": own, "score": baseline["score"] if baseline else None}}
    (out / "best.json").write_text(json.dumps(best_out, indent=2) + "\n")
    shutil.copyfile(Path(best["folder"]) / "returns.svg", out / "best-returns.svg")
    _report(out, rows, best_out, list(search_space))
    return best_out


def _number(v) -> str:
    return "n/a" if v is None else f"{v:.4f}"


def _report(out: Path, rows: list[dict], best: dict, keys: list[str]) -> None:
    """report.html: the trials' table, best first, and the best trial's learning curve."""
    head = "".join(f"<th>{html.escape(k)}</th>" for k in [*keys, "score", "valid runs", "folder"])
    ranked = sorted(rows, key=lambda r: -(r["score"] if isinstance(r.get("score"), float) else -1e300))

    def cell(v):
        return f"<td>{v:.4g}</td>" if isinstance(v, float) else f"<td>{html.escape(str(v))}</td>"

    body = "".join(
        "<tr>" + "".join(cell(r.get(k, "")) for k in keys)
        + cell(r.get("score")) + cell(r.get("valid_runs", "")) + cell(Path(str(r.get("folder", ""))).name)
        + "</tr>" for r in ranked)
    params = ", ".join(f"{k} = {v:.4g}" if isinstance(v, float) else f"{k} = {v}" for k, v in best["params"].items())
    (out / "report.html").write_text(
        f"<!doctype html><meta charset='utf-8'><title>gaitlab tune</title><h1>Gait tuning</h1>"
        f"<p>{best['trials']} trials ({best['scored']} scored); score: the final policy's deterministic "
        f"return, mean over a trial's valid runs. Best: {html.escape(params)}, score {best['score']:.4f} "
        f"(<a href='trials/{html.escape(Path(best['folder']).name)}/report.html'>its report</a>); "
        f"the configuration's own settings: score {_number(best['baseline']['score'])}.</p>"
        f"<img src='best-returns.svg' alt='the best trial learning curve'>"
        f"<table border=1 cellpadding=3><tr>{head}</tr>{body}</table>\n")
