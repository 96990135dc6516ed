"""What a wheel needs: every package listed, every third-party import declared.

A dependency that a machine happens to have (scipy came with an old highway-env)
hides from tests run on that machine; an unlisted subpackage is missing only from a
built wheel. Both are checked here from the source, without installing anything.
"""

from __future__ import annotations

import ast
import sys
import tomllib
from importlib.metadata import packages_distributions
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = ROOT / "lkbench"
PYPROJECT = tomllib.loads((ROOT / "pyproject.toml").read_text())
#: Imported only where an optional extra is asked for (with a message naming the extra).
OPTIONAL = {"ray": "ray", "tensorboard": "tensorboard"}


def _requirement_name(spec: str) -> str:
    for stop in "<>=!~[ ;":
        spec = spec.split(stop)[0]
    return spec.strip().lower().replace("_", "-")


def _imported_top_levels() -> set[str]:
    names = set()
    for path in PACKAGE.rglob("*.py"):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.Import):
                names.update(a.name.split(".")[0] for a in node.names)
            elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
                names.add(node.module.split(".")[0])
    return names - {"lkbench"} - set(sys.stdlib_module_names)


def test_every_package_of_the_source_is_in_the_wheel():
    listed = set(PYPROJECT["tool"]["setuptools"]["packages"])
    found = {
        ".".join(p.parent.relative_to(ROOT).parts)
        for p in PACKAGE.rglob("__init__.py")
        if "__pycache__" not in p.parts
    }
    assert found - listed == set(), "add these to [tool.setuptools] packages"


def test_every_third_party_import_is_a_declared_dependency():
    declared = {_requirement_name(d) for d in PYPROJECT["project"]["dependencies"]}
    extras = {
        _requirement_name(d)
        for group in PYPROJECT["project"]["optional-dependencies"].values()
        for d in group
    }
    distributions = packages_distributions()
    undeclared = {}
    for name in sorted(_imported_top_levels()):
        if name not in distributions:
            if name in OPTIONAL:
                continue  # an extra this machine does not have
            pytest.fail(f"{name} is imported by lkbench but not installed here")
        dists = {d.lower().replace("_", "-") for d in distributions[name]}
        allowed = declared | (extras if name in OPTIONAL else set())
        if not dists & allowed:
            undeclared[name] = sorted(dists)
    assert undeclared == {}, "imported but not in pyproject's dependencies"
