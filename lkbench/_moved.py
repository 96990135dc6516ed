"""Where lkbench 0.2.0's flat modules went (docs/architecture.md): an old import path
still works, as the new module, with a DeprecationWarning naming where it lives now.

One old name cannot be kept: ``lkbench.scr`` (the SCR sensors, now
:mod:`lkbench.task.sensors`) is the SCR protocol package's name since 0.3.0."""

from __future__ import annotations

import importlib
import importlib.abc
import importlib.machinery
import importlib.util
import sys
import warnings
from types import ModuleType

#: Old module -> new module.
MOVED: dict[str, str] = {
    "lkbench.errors": "lkbench.core.errors",
    "lkbench.records": "lkbench.core.jsonio",
    "lkbench.registry": "lkbench.core.lookup",
    "lkbench.segments": "lkbench.world.segments",
    "lkbench.track": "lkbench.world.track",
    "lkbench.kernels": "lkbench.world.rays",
    "lkbench.dynamics": "lkbench.world.dynamics",
    "lkbench.plots": "lkbench.scenario.render",
    "lkbench.rewards": "lkbench.task.rewards",
    "lkbench.termination": "lkbench.task.termination",
    "lkbench.metrics": "lkbench.task.metrics",
    "lkbench.env": "lkbench.task.env",
    "lkbench.render": "lkbench.task.render",
    "lkbench.drivers": "lkbench.agents.scripted",
    "lkbench.agents.registry": "lkbench.agents.builtin",
    "lkbench.agents.checks": "lkbench.agents.param_checks",
    "lkbench.train": "lkbench.run.train",
    "lkbench.evaluation": "lkbench.run.evaluation",
    "lkbench.checkpoints": "lkbench.run.checkpoints",
    "lkbench.runinfo": "lkbench.run.provenance",
    "lkbench.stats": "lkbench.report.stats",
    "lkbench.leaderboard": "lkbench.report.leaderboard",
    "lkbench.claims": "lkbench.report.claims",
    "lkbench.figures": "lkbench.report.figures",
    "lkbench.webpage": "lkbench.report.webpage",
    "lkbench.publish": "lkbench.report.publish",
    "lkbench.scr_protocol": "lkbench.scr.protocol",
    "lkbench.scr_server": "lkbench.scr.server",
    "lkbench.scr_client": "lkbench.scr.client",
}


class MovedModuleFinder(importlib.abc.MetaPathFinder, importlib.abc.Loader):
    """Answers an old module name with the module at its new place."""

    def find_spec(
        self, fullname: str, path: object = None, target: object = None
    ) -> importlib.machinery.ModuleSpec | None:
        if fullname not in MOVED:
            return None
        return importlib.util.spec_from_loader(fullname, self)

    def create_module(self, spec: importlib.machinery.ModuleSpec) -> ModuleType:
        new = MOVED[spec.name]
        warnings.warn(
            f"{spec.name} moved to {new} in lkbench 0.3.0; import it from there",
            DeprecationWarning,
            stacklevel=2,
        )
        return importlib.import_module(new)

    def exec_module(self, module: ModuleType) -> None:
        """The new module is already executed."""


def install() -> None:
    """Put the finder after the regular ones (idempotent)."""
    if not any(isinstance(f, MovedModuleFinder) for f in sys.meta_path):
        sys.meta_path.append(MovedModuleFinder())
