"""Type and range checks of hyperparameter values, from YAML files and ``--hp`` alike.

A value of the wrong type used to travel into SB3 and fail there (``--hp
learning_rate=1e-3`` arrives as the string '1e-3': YAML 1.1 reads exponents without a
dot as text). Every value is checked against its field's annotation when the
hyperparameters are resolved; a number written as text is read as one; a bad value is
one line naming the algorithm, the key and what was expected.
"""

from __future__ import annotations

import dataclasses
import math
import typing
from typing import Any

from lkbench.core.errors import InputError

#: Inclusive ranges by hyperparameter name (the same meaning in every algorithm).
RANGES: dict[str, tuple[float, float]] = {
    **dict.fromkeys(
        (
            "total_steps",
            "tiles",
            "tilings",
            "table_size",
            "steer_tiles",
            "buffer_size",
            "batch_size",
            "train_freq",
            "target_update_interval",
        ),
        (1, math.inf),
    ),
    "learning_starts": (0, math.inf),
    "gradient_steps": (-1, math.inf),  # SB3: -1 = as many as env steps
    **dict.fromkeys(
        (
            "gamma",
            "tau",
            "epsilon_start",
            "epsilon_end",
            "epsilon_fraction",
            "exploration_fraction",
            "exploration_initial_eps",
            "exploration_final_eps",
        ),
        (0.0, 1.0),
    ),
    "learning_rate": (1e-12, math.inf),
    "alpha": (1e-12, math.inf),
    "initial_q": (-math.inf, math.inf),
    "noise_theta": (0.0, math.inf),
    "noise_sigma": (0.0, math.inf),
    "net_arch": (1, math.inf),
}


class BadValue(InputError):
    """A hyperparameter value of the wrong type or out of its range."""


def _number(value: Any, kind: type, where: str) -> float | int:
    if isinstance(value, str):  # YAML 1.1 reads 1e-3 as text
        try:
            value = float(value) if kind is float else int(value)
        except ValueError:
            raise BadValue(f"{where}: expected {kind.__name__}, got {value!r}") from None
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise BadValue(f"{where}: expected {kind.__name__}, got {value!r}")
    if kind is int:
        if isinstance(value, float) and not value.is_integer():
            raise BadValue(f"{where}: expected an integer, got {value!r}")
        return int(value)
    if not math.isfinite(value):
        raise BadValue(f"{where}: expected a finite number, got {value!r}")
    return float(value)


def check_value(value: Any, annotation: Any, where: str) -> Any:
    """``value`` as the annotation's type (numbers written as text are read), or BadValue."""
    origin = typing.get_origin(annotation)
    if annotation in (int, float):
        return _number(value, annotation, where)
    if annotation is str:
        if not isinstance(value, str):
            raise BadValue(f"{where}: expected text, got {value!r}")
        return value
    if annotation is bool:
        if not isinstance(value, bool):
            raise BadValue(f"{where}: expected true or false, got {value!r}")
        return value
    if origin is list:
        if not isinstance(value, list | tuple):
            raise BadValue(f"{where}: expected a list, got {value!r}")
        (item,) = typing.get_args(annotation)
        return [check_value(v, item, f"{where}[{k}]") for k, v in enumerate(value)]
    if origin is dict:
        if not isinstance(value, dict):
            raise BadValue(f"{where}: expected a mapping, got {value!r}")
        key_type, item = typing.get_args(annotation)
        return {
            check_value(k, key_type, where): check_value(v, item, f"{where}.{k}")
            for k, v in value.items()
        }
    raise TypeError(f"no check for {annotation!r} ({where})")  # a schema lkbench must extend


def _in_range(name: str, value: Any, where: str) -> None:
    low, high = RANGES.get(name, (-math.inf, math.inf))
    values = value if isinstance(value, list) else [value]
    for v in values:
        if isinstance(v, int | float) and not low <= v <= high:
            raise BadValue(f"{where}: {v!r} is outside [{low:g}, {high:g}]")


def checked(schema: type, values: dict[str, Any], algo: str) -> dict[str, Any]:
    """``values`` with every field checked against ``schema``'s annotations and ranges."""
    hints = typing.get_type_hints(schema)
    out = {}
    for f in dataclasses.fields(schema):
        if f.name in values:
            where = f"hyperparameter {f.name} of {algo}"
            value = check_value(values[f.name], hints[f.name], where)
            _in_range(f.name, value, where)
            out[f.name] = value
    return out
