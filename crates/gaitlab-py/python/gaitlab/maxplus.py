"""Max-plus algebra (thesis Section 2-2-1), ``gaitlab maxplus``'s operations: matrices as
nested lists or NumPy arrays, ``-inf`` (or ``None``) for epsilon; results as float arrays
with ``-inf`` for epsilon."""

from __future__ import annotations

import json
from typing import Any

import numpy as np

from gaitlab import _gaitlab

__all__ = ["eigen", "mul", "star"]


def _text(matrix: Any) -> str:
    rows = [[None if v is None or v == -np.inf else float(v) for v in row] for row in matrix]
    return json.dumps(rows)


def _array(rows) -> np.ndarray:
    return np.array([[-np.inf if v is None else v for v in row] for row in rows], dtype=np.float64)


def _vector(values) -> np.ndarray:
    return np.array([-np.inf if v is None else v for v in values], dtype=np.float64)


def star(a: Any) -> np.ndarray:
    """Kleene star A* = E (+) A (+) A^2 (+) ... (Eq. 2-46); ``ValueError`` if A has a
    positive cycle."""
    return _array(json.loads(_gaitlab.maxplus_op("star", [_text(a)]))["star"])


def eigen(a: Any) -> dict:
    """Eigenvalue per node, an eigenvector (Eq. 2-48) and the cycle time, by Howard's
    policy iteration."""
    e = json.loads(_gaitlab.maxplus_op("eigen", [_text(a)]))
    return {
        "eigenvalue": _vector(e["eigenvalue"]),
        "eigenvector": _vector(e["eigenvector"]),
        "cycle_time": e["cycle_time"],
    }


def mul(a: Any, b: Any) -> np.ndarray:
    """The max-plus product A (x) B (Eq. 2-41)."""
    return _array(json.loads(_gaitlab.maxplus_op("mul", [_text(a), _text(b)]))["product"])
