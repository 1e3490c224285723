"""gaitlab from Python: the hexapod Zebro's gait learning (Knobel, TU Delft, 2011) as
Gymnasium environments (``ZebroEnv``, ``ZebroVectorEnv``; ``gaitlab/Zebro-v0`` and
``gaitlab/ZebroRough-v0``), the simulator (``simulate``), the gait scheduler (``gait``),
max-plus algebra (``gaitlab.maxplus``), the experiments (``run_experiment``,
``load_results``) and, past one machine, Ray (``gaitlab.ray``). Each function is the
command line's own code; its errors are ``ValueError`` (``OSError`` for files) with the
command line's messages, and a simulation that blows up is a ``SimulationError``.
docs/python.md has the whole guide."""

from __future__ import annotations

import json as _json
import os as _os
import tomllib as _tomllib
from importlib import metadata as _metadata
from pathlib import Path as _Path
from typing import Any, Optional

import gymnasium as _gym
import numpy as _np

from gaitlab import _config, _gaitlab, maxplus
from gaitlab._gaitlab import BUILTIN_NAMES, CODE_VERSION, SimulationError
from gaitlab.env import ZebroEnv, ZebroVectorEnv

__version__ = _metadata.version("gaitlab")

__all__ = [
    "BUILTIN_NAMES",
    "CODE_VERSION",
    "SimulationError",
    "ZebroEnv",
    "ZebroVectorEnv",
    "__version__",
    "gait",
    "load_results",
    "maxplus",
    "resolve_config",
    "run_experiment",
    "simulate",
]

# the registered ids: each task in radians and with actions normalised onto its useful box
for _name in ("Zebro", "ZebroRough"):
    for _suffix, _normalized in (("", False), ("Normalized", True)):
        _gym.register(
            id=f"gaitlab/{_name}{_suffix}-v0",
            entry_point="gaitlab.env:ZebroEnv",
            vector_entry_point="gaitlab.env:ZebroVectorEnv",
            kwargs={"config": f"{_name}-v0", "normalized": _normalized},
        )


def _columns(csv: str) -> dict[str, _np.ndarray]:
    """A CSV table (a header row of names) as a column per name."""
    header, _, body = csv.partition("\n")
    names = header.strip().split(",")
    rows = [line.split(",") for line in body.splitlines() if line]
    columns = list(zip(*rows)) if rows else [()] * len(names)

    def array(values):
        try:
            return _np.array(values, dtype=_np.float64)
        except ValueError:
            return _np.array(values, dtype=str)

    return {n: array(c) for n, c in zip(names, columns)}


def simulate(config: _config.ConfigArg = None, *, trajectory: bool = True, **overrides: Any) -> dict:
    """One episode of ``gaitlab simulate``: ``config`` a TOML path (``None``: the thesis's
    initial walk), keyword overrides tables over it (``policy={"phi_l": 0.5}``). The summary
    of ``gaitlab simulate --json`` as a dict; with ``trajectory``, also ``"trajectory"`` and
    ``"events"``, the columns of trajectory.csv and events.csv as NumPy arrays."""
    summary, record = _gaitlab.simulate(
        _config.path(config), _config.overrides_json(overrides), trajectory
    )
    out = _json.loads(summary)
    if record is not None:
        out["trajectory"], out["events"] = _columns(record[0]), _columns(record[1])
    return out


def gait(
    gait: str = "tripod",
    *,
    legs: int = 6,
    flight_time: float = 0.6,
    double_stance: float = 0.2,
    cycles: int = 3,
) -> dict:
    """The Switching Max-Plus-linear schedule of a gait, ``gaitlab gait --json``: ground and
    cycle time, the gait matrix (``None`` for epsilon), its eigenvector and the next cycles
    of touchdowns and lift-offs."""
    return _json.loads(
        _gaitlab.gait_schedule(
            str(gait),
            _config.whole("legs", legs),
            float(flight_time),
            float(double_stance),
            _config.whole("cycles", cycles),
        )
    )


def _request(config: _config.ConfigArg, out: Optional[_os.PathLike | str]) -> tuple[str, Optional[str]]:
    """The configuration's path and the folder's, as the Rust side takes them."""
    if config is None:
        raise ValueError("config: expected the path of an experiment's TOML configuration or a registered name")
    return _config.path(config), None if out is None else _os.fspath(out)


def run_experiment(
    config: _config.ConfigArg,
    *,
    runs: Optional[int] = None,
    updates: Optional[int] = None,
    jobs: Optional[int] = None,
    seed: Optional[int] = None,
    out: Optional[_os.PathLike | str] = None,
    learner: Optional[str] = None,
    resume: bool = False,
    quiet: bool = False,
    **overrides: Any,
) -> dict:
    """``gaitlab experiment CONFIG`` with its flags as keywords and keyword overrides over
    the configuration: the same run folder (default ``runs/<name>``), the same results for
    the same seed. ``config``: a TOML path or a registered name (``"Zebro-v0"``). Prints the
    command's summary (unless ``quiet``); returns ``load_results`` of the folder."""
    path, folder = _request(config, out)
    text, folder = _gaitlab.experiment(_gaitlab.ExperimentRequest(
        path, _config.overrides_json(overrides), runs=_config.whole("runs", runs),
        updates=_config.whole("updates", updates), jobs=_config.whole("jobs", jobs),
        seed=_config.whole("seed", seed), out=folder, learner=learner, resume=resume,
    ))
    if not quiet:
        print(text, end="")
    return load_results(folder)


def resolve_config(config: _config.ConfigArg = None, **overrides: Any) -> dict:
    """The experiment configuration ``run_experiment(config, **overrides)`` would run, every
    default filled in and checked as the experiment checks it before its runs start (a
    ``ValueError`` names the field and its range; nothing is written): ``gaitlab config
    CONFIG``. ``config``: a TOML path, a registered name or ``None`` (the defaults); its paths
    come back absolute."""
    path = _config.path(config)
    text = _gaitlab.resolved_config(
        None if path is None else _os.path.abspath(path), _config.overrides_json(overrides)
    )
    return _tomllib.loads(text)


def load_results(folder: _os.PathLike | str) -> dict:
    """What a run folder of ``gaitlab experiment`` holds: ``results`` (results.json),
    ``config`` (config.toml), ``meta`` (meta.json), ``returns`` and ``summary`` (the CSV
    tables, columns as NumPy arrays) and ``folder``."""
    folder = _Path(folder)
    results_file = folder / "results.json"
    if not results_file.exists():
        raise FileNotFoundError(f"{results_file}: not a finished experiment's folder")
    out: dict = {"folder": folder, "results": _json.loads(results_file.read_text())}
    out["config"] = _tomllib.loads((folder / "config.toml").read_text())
    out["meta"] = _json.loads((folder / "meta.json").read_text())
    for name in ("returns", "summary"):
        table = folder / f"{name}.csv"
        if table.exists():
            out[name] = _columns(table.read_text())
    return out
