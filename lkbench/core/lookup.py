"""Name lookups in lkbench's small registries, with one error message for all."""

from __future__ import annotations

from collections.abc import Mapping
from typing import TypeVar

from lkbench.core.errors import InputError

T = TypeVar("T")


def lookup(registry: Mapping[str, T], name: str, what: str) -> T:
    """``registry[name]``, or a ValueError that lists the valid names."""
    try:
        return registry[name]
    except KeyError:
        raise InputError(f"unknown {what} {name!r}; choose one of {', '.join(registry)}") from None
