"""The contestant API: what an algorithm is to lkbench, and where one comes from.

A :class:`Contestant` is everything the harness needs of an algorithm: how to build an
agent (from the env, its hyperparameters and a seed), how to load a saved one, what its
hyperparameters are (a frozen dataclass, checked as the built-ins' are, or ``None``: a
plain mapping passed through) and their settings per scenario. The agent it builds
follows :class:`lkbench.agents.base.Agent`: ``learn`` (a step budget and the per-step
callback the harness uses for convergence, checkpoints and progress), ``act``
(deterministic), ``save``; ``save_checkpoint``/``restore_checkpoint`` are optional
(without them a killed cell starts over). docs/contestants.md has the contract and a
worked example.

A contestant is named wherever an algorithm is (``--algo``, a suite's ``algorithms``)
in one of three ways, resolved by :func:`lkbench.agents.discovery.resolve`:

- a registered name: the six built-ins (:mod:`lkbench.agents.builtin`) or a name a
  pip-installed package registers in the entry-point group ``lkbench.algorithms``
  (the entry point names a zero-argument factory or a Contestant);
- ``package.module:factory``, importable from the current environment;
- ``path/to/file.py:factory``, a file loaded by path (made absolute, hashed).

The built-ins are reached the same way and nothing else: ``lkbench.agents.builtin:dqn``
is the contestant ``dqn`` itself, so a record made through either is the same record.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

from lkbench.agents.param_checks import checked
from lkbench.core.errors import InputError

#: The entry-point group through which installed packages add contestants.
ENTRY_POINT_GROUP = "lkbench.algorithms"


@dataclass(frozen=True)
class Contestant:
    """One algorithm as the harness sees it (the public API; see the module docstring)."""

    name: str
    """What records, cell ids and leaderboards call it (letters, digits, ``-``, ``_``)."""
    build: Callable[..., Any]
    """``build(env, params, seed, tensorboard)`` -> an Agent (tensorboard: a log
    directory or None)."""
    load: Callable[..., Any]
    """``load(directory, env, params)`` -> the Agent ``save`` wrote into directory."""
    description: str = ""
    params: type | None = None
    """A frozen dataclass of the hyperparameters (an unknown key, a wrong type is an
    error), or None: the resolved settings are passed to ``build`` as a dict."""
    settings: Mapping[str, Mapping[str, Any]] = field(default_factory=dict)
    """Hyperparameters per scenario: ``{"default": {...}, "<scenario>": {...}}``, the
    shape of lkbench/hyperparams/*.yml. ``total_steps`` is the default budget."""
    version: str = ""
    origin: str = "built-in"
    """Where it came from (set by discovery): built-in, entry point, module, file."""
    source: str | None = None
    """The spec that finds it again (recorded in config.json); None: by its name."""
    source_sha256: str | None = None
    """The hash of the file that defines it (part of a cell's identity); None for the
    built-ins, whose code lkbench's source digest already covers."""

    def __post_init__(self) -> None:
        if not self.name or not all(c.isalnum() or c in "-_" for c in self.name):
            raise InputError(f"contestant name {self.name!r}: letters, digits, - and _ only")
        if self.params is not None and not dataclasses.is_dataclass(self.params):
            raise InputError(f"contestant {self.name}: params must be a dataclass or None")

    def hyperparameters(self, scenario: str, overrides: Mapping[str, Any]) -> Any:
        """The resolved hyperparameters: settings' default < the scenario's entry <
        ``overrides``; an instance of ``params``, or a dict when it is None."""
        values: dict[str, Any] = dict(self.settings.get("default") or {})
        values.update(self.settings.get(scenario) or {})
        values.update(overrides)
        if self.params is None:
            return values
        known = {f.name for f in dataclasses.fields(self.params)}
        unknown = sorted(set(values) - known)
        if unknown:
            raise InputError(
                f"unknown hyperparameter(s) {', '.join(unknown)} for {self.name}; "
                f"known: {', '.join(sorted(known))}"
            )
        return self.params(**checked(self.params, values, self.name))

    def identity(self) -> dict[str, Any]:
        """What a record and a cell id hold of the contestant beyond its settings: for
        one from outside lkbench its name, where it comes from (the spec that finds it
        again, None for an entry point: its name does) and the hash of its code;
        nothing for the built-ins (lkbench's source digest covers them)."""
        if self.source is None and self.origin == "built-in":
            return {}
        return {
            "contestant_name": self.name,
            "contestant_source": self.source,
            "contestant_origin": self.origin,
            "contestant_sha256": self.source_sha256,
            "contestant_version": self.version,
        }


def recorded_spec(config: Mapping[str, Any]) -> str:
    """What finds a recorded run's contestant again: its spec, or its name."""
    return config.get("contestant_source") or config["algo"]


def as_dict(params: Any) -> dict[str, Any]:
    """Resolved hyperparameters as the JSON a record holds."""
    if dataclasses.is_dataclass(params) and not isinstance(params, type):
        return dataclasses.asdict(params)
    return dict(params)


def budget(params: Any) -> int | None:
    """The ``total_steps`` of resolved hyperparameters, None when they have none."""
    value = params.get("total_steps") if isinstance(params, Mapping) else params.total_steps
    return None if value is None else int(value)


def with_budget(params: Any, steps: int) -> Any:
    """The hyperparameters with ``total_steps`` set to the budget a run uses."""
    if isinstance(params, Mapping):
        return {**params, "total_steps": steps}
    return dataclasses.replace(params, total_steps=steps)


def from_record(contestant: Contestant, values: Mapping[str, Any]) -> Any:
    """Hyperparameters as a record holds them, back as ``build`` and ``load`` take them."""
    schema = contestant.params
    return dict(values) if schema is None else schema(**values)
