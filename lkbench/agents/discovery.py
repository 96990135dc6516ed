"""Where contestants are found: the built-ins, installed packages' entry points, a
``package.module:factory`` or a ``file.py:factory`` (see :mod:`lkbench.agents.contestant`)."""

from __future__ import annotations

import dataclasses
import hashlib
import importlib
import importlib.metadata
import importlib.util
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from lkbench.agents.builtin import BUILTINS
from lkbench.agents.contestant import ENTRY_POINT_GROUP, Contestant, as_dict
from lkbench.core.errors import InputError


@dataclass(frozen=True)
class ContestantRow:
    """A line of ``lkbench algos``: a contestant, where it comes from, its settings."""

    name: str
    origin: str
    version: str
    description: str
    hyperparameters: dict[str, Any]
    """The settings that apply on the scenario asked for (empty when it failed)."""
    problem: str | None = None
    """Why an installed contestant could not be loaded."""


def contestant_rows(scenario: str) -> list[ContestantRow]:
    """Every registered contestant with its settings on ``scenario`` (a name): the
    built-ins, then the installed packages' (one that fails to load says why)."""
    rows = []
    for name, entry in registered().items():
        try:
            found = entry.resolve() if isinstance(entry, _Deferred) else entry
            settings = as_dict(found.hyperparameters(scenario, {}))
        except InputError as err:
            rows.append(ContestantRow(name, entry.origin, "", "", {}, str(err)))
            continue
        rows.append(ContestantRow(name, found.origin, found.version, found.description, settings))
    return rows


def registered() -> dict[str, Contestant]:
    """Every contestant known by name: the built-ins, then the installed packages'."""
    found: dict[str, Contestant] = dict(BUILTINS)
    for entry in importlib.metadata.entry_points(group=ENTRY_POINT_GROUP):
        if entry.name in found:
            continue  # a package cannot shadow a built-in
        dist = entry.dist
        where = f"entry point {entry.value}" + (f" ({dist.name} {dist.version})" if dist else "")
        found[entry.name] = _Deferred(entry.name, entry.value, where, dist)  # type: ignore[assignment]
    return found


@dataclass(frozen=True)
class _Deferred:
    """An entry point not imported yet (``lkbench algos`` lists them without importing
    every package; :func:`resolve` loads the one asked for)."""

    name: str
    value: str
    origin: str
    dist: Any

    def resolve(self) -> Contestant:
        contestant = _from_factory(import_spec(self.value)[0], self.value)
        if contestant.name != self.name:
            raise InputError(
                f"entry point {self.name} ({self.value}) builds a contestant named "
                f"{contestant.name!r}; the two names must agree"
            )
        version = contestant.version or (self.dist.version if self.dist else "")
        return dataclasses.replace(contestant, origin=self.origin, version=version)


def resolve(spec: str) -> Contestant:
    """The contestant a name or a ``module:factory`` / ``file.py:factory`` spec means."""
    known = registered()
    if spec in known:
        entry: Any = known[spec]
        return entry.resolve() if isinstance(entry, _Deferred) else entry
    if ":" not in spec:
        raise InputError(
            f"unknown algorithm {spec!r}; choose one of {', '.join(known)}, or name your "
            "own as package.module:factory or path/to/file.py:factory (lkbench algos)"
        )
    found, file = import_spec(spec)
    contestant = _from_factory(found, spec)
    if known.get(contestant.name) is contestant:
        return contestant  # lkbench.agents.builtin:dqn is dqn itself
    if contestant.name in known:
        raise InputError(
            f"--algo {spec}: its contestant is named {contestant.name!r}, which "
            f"{known[contestant.name].origin} already is; give it another name"
        )
    target, _, attribute = spec.rpartition(":")
    by_path = target.endswith(".py")
    return dataclasses.replace(
        contestant,
        origin=f"file {file}" if by_path else f"module {target}",
        source=f"{file}:{attribute}" if by_path else spec,
        source_sha256=file_sha256(file),
    )


def import_spec(spec: str) -> tuple[Any, Path | None]:
    """What ``package.module:name`` or ``path/to/file.py:name`` names, and the file
    that defines it (absolute; None for a module without one)."""
    target, _, attribute = spec.rpartition(":")
    if target.endswith(".py"):
        path = Path(target).expanduser().resolve()
        if not path.is_file():
            raise InputError(f"{target}: no such file (from {spec})")
        return _import_file(path, attribute, spec), path
    try:
        module = importlib.import_module(target)
    except ImportError as err:
        raise InputError(f"{spec}: cannot import {target} ({err})") from None
    file = getattr(module, "__file__", None)
    return _attribute(module, attribute, spec), Path(file) if file else None


def file_sha256(path: Path | None) -> str | None:
    """The SHA-256 of a file (what a record says of external code), None without one."""
    return hashlib.sha256(path.read_bytes()).hexdigest() if path and path.is_file() else None


def _import_file(path: Path, attribute: str, spec: str) -> Any:
    digest = hashlib.sha256(str(path).encode()).hexdigest()[:12]
    module_name = f"lkbench_contestant_{path.stem}_{digest}"
    module = sys.modules.get(module_name)
    if module is None:
        loader_spec = importlib.util.spec_from_file_location(module_name, path)
        assert loader_spec is not None and loader_spec.loader is not None
        module = importlib.util.module_from_spec(loader_spec)
        sys.modules[module_name] = module
        try:
            loader_spec.loader.exec_module(module)
        except Exception as err:
            del sys.modules[module_name]
            raise InputError(f"{path}: {type(err).__name__}: {err}") from None
    return _attribute(module, attribute, spec)


def _attribute(module: Any, attribute: str, spec: str) -> Any:
    if not attribute or not hasattr(module, attribute):
        raise InputError(f"{spec}: {module.__name__} has no {attribute or 'factory'!r}")
    return getattr(module, attribute)


def _from_factory(obj: Any, spec: str) -> Contestant:
    """A Contestant, or what a zero-argument factory returns (it must be one)."""
    made = obj if isinstance(obj, Contestant) else obj() if callable(obj) else obj
    if not isinstance(made, Contestant):
        raise InputError(
            f"{spec}: expected a lkbench.agents.contestant.Contestant (or a function "
            f"returning one), got {type(made).__name__}"
        )
    return made


def contestant_lines(scenario: str) -> list[str]:
    """``lkbench algos``' lines (rich markup): each contestant, its origin and
    version, and its settings on ``scenario``."""
    lines = []
    for row in contestant_rows(scenario):
        version = f" {row.version}" if row.version else ""
        lines.append(
            f"[bold]{row.name}[/bold]: {row.description} [dim]({row.origin}{version})[/dim]"
        )
        if row.problem:
            lines.append(f"    [red]cannot be loaded[/red]: {row.problem}")
        lines += [f"    {key} = {value}" for key, value in row.hyperparameters.items()]
    return lines
