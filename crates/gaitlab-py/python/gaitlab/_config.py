"""How the package passes configurations to Rust: a TOML path, a registered name, or None,
with keyword overrides, tables over the file's (``episode={"duration_s": 8.0}``) or dotted
keys (``{"gait.flight_time_s": 0.5}``, for search spaces)."""

from __future__ import annotations

import json
import math
import operator
import os
from typing import Any, Mapping, Optional, Union

ConfigArg = Union[str, "os.PathLike[str]", None]


def nested(overrides: Mapping[str, Any]) -> dict:
    """Dotted keys as nested tables: {"a.b": 1, "c": {"d": 2}} -> {"a": {"b": 1}, "c": {"d": 2}}."""
    out: dict = {}
    for key, value in overrides.items():
        *sections, last = key.split(".")
        table = out
        for s in sections:
            table = table.setdefault(s, {})
            if not isinstance(table, dict):
                raise ValueError(f"override {key!r}: {s!r} is both a value and a table")
        if isinstance(value, Mapping) and isinstance(table.get(last), dict):
            table[last] = merge(table[last], nested(value))
        else:
            table[last] = nested(value) if isinstance(value, Mapping) else _plain(key, value)
    return out


def whole(name: str, value: Any) -> Optional[int]:
    """A count or seed argument as the extension takes it (``None`` stays ``None``): a whole
    number of 0 or more, else a ``ValueError`` naming `name` (the extension's unsigned
    integers would raise a bare ``OverflowError`` or ``TypeError``). Ranges beyond that are
    the command line's to check."""
    if value is None:
        return None
    try:
        number = operator.index(value)
    except TypeError:
        number = None
    if isinstance(value, bool) or number is None or number < 0:
        raise ValueError(f"{name} = {value!r}: expected a whole number, 0 or more")
    return number


def merge(base: Mapping[str, Any], top: Mapping[str, Any]) -> dict:
    """`top` over `base`, table into table."""
    out = dict(base)
    for key, value in top.items():
        if isinstance(value, Mapping) and isinstance(out.get(key), Mapping):
            out[key] = merge(out[key], value)
        else:
            out[key] = value
    return out


def _plain(key: str, value: Any) -> Any:
    """NumPy scalars and arrays as plain Python values (JSON takes no NumPy types); a
    number that is not finite is an error naming `key`."""
    if hasattr(value, "tolist"):
        value = value.tolist()
    if isinstance(value, (list, tuple)):
        return [_plain(key, v) for v in value]
    if isinstance(value, float) and not math.isfinite(value):
        raise ValueError(f"{key} = {value}: expected a finite number")
    return value


def overrides_json(overrides: Mapping[str, Any]) -> str:
    """The overrides as the JSON text the extension takes."""
    return json.dumps(nested(overrides))


def path(config: ConfigArg) -> Optional[str]:
    """A configuration argument as the extension takes it: a registered name
    (``"Zebro-v0"``, ``"ZebroRough-v0"``) as the file of its configuration, which comes with
    the package; a path as it is."""
    if config is None:
        return None
    from gaitlab import _gaitlab

    given = os.fspath(config)
    registered = _gaitlab.builtin_config(given)
    if registered is not None:
        return os.fspath(registered)
    if not os.path.exists(given):
        names = ", ".join(_gaitlab.BUILTIN_NAMES)
        raise FileNotFoundError(
            f"{given}: no such configuration file, nor a registered name ({names})"
        )
    return given
